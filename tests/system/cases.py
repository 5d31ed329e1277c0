"""Inputs the system tests share: a firmware that drives straight, and course
files written from a few numbers (one writer instead of a TOML text per test)."""
from __future__ import annotations

from typing import Sequence

# Drives straight at speed 40 until the side sonar 5 reads under 15 cm (never, on
# a straight course), so a run ends by reaching the end of the wall; never halts.
DRIVE = """\
        ORG     0
Start:  LOAD    Sonar5       ; enable sonar 5 (LOAD: SCASM 2011's LOADI is a NOP word)
        OUT     SONAREN
Go:     LOAD    Speed
        OUT     LVELCMD
        OUT     RVELCMD
        JUMP    Go
Sonar5: DW      &B100000
Speed:  DW      40
SONAREN: EQU &HB2
LVELCMD: EQU &H83
RVELCMD: EQU &H8B
"""

#: switch words of a right-wall and a left-wall run (SW5 starts; SW10 picks the left)
RIGHT_SW, LEFT_SW = 0x0020, 0x0420


def _value(v) -> str:
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_value(x)}" for k, x in v.items()) + " }"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    return str(v)


def run(name: str, side: str, y_cm: float, *, follow: str = "A", x_cm: float = 15, heading_deg: float = 0,
        switches: int | None = None, **extra) -> dict:
    """One ``[[runs]]`` entry: started at (x_cm, y_cm) facing heading_deg."""
    r = {"name": name, "side": side, "follow": follow,
         "start": {"x_cm": x_cm, "y_cm": y_cm, "heading_deg": heading_deg}}
    sw = switches if switches is not None else (RIGHT_SW if side == "right" else LEFT_SW)
    return {**r, "switches": f"0x{sw:04X}", **extra}


def course_toml(name: str, walls: dict[str, Sequence[Sequence[float]]], runs: Sequence[dict],
                **top) -> str:
    """A course file: ``top`` keys (time_limit_s, description), the walls by id, the runs."""
    lines = [f"name = {_value(name)}"] + [f"{k} = {_value(v)}" for k, v in top.items()]
    for wid, pts in walls.items():
        lines += ["[[walls]]", f'id = "{wid}"', f"points_cm = {_value([list(p) for p in pts])}"]
    for r in runs:
        lines.append("[[runs]]")
        lines += [f"{k} = {v if k == 'switches' else _value(v)}" for k, v in r.items()]
    return "\n".join(lines) + "\n"


def straight_course(name: str, length_cm: float, time_limit_s: float, *, both_sides: bool = True,
                    **run_extra) -> str:
    """One straight wall of ``length_cm`` (a point every half), a right-wall run
    30 cm from it and, with ``both_sides``, a left-wall run on its other face."""
    runs = [run("Right Wall", "right", 30, **run_extra)]
    if both_sides:
        runs.append(run("Left Wall", "left", -30, **run_extra))
    return course_toml(name, {"A": [(0, 0), (length_cm / 2, 0), (length_cm, 0)]}, runs,
                       time_limit_s=time_limit_s)
