"""``scomp sim``: co-simulate firmware driving the AmigoBot round a course.

Resolves the course (a name in ``courses/`` or a path) and checks it, and the
robot file, before anything runs; assembles the firmware (default
``firmware/wallfollow.asm``; a ``.mif`` is taken as it is); runs every run of
the course (or the one named) with the chosen engine; prints a results table
in the shape of the seed's Table 1 and leaves each run's files in
``<out>/<course>/<run>/`` (result.json, trajectory.csv, path.png, board.log,
and with ``--waves`` plant.vcd, rtl.vcd, waves.gtkw).
"""
from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Sequence

from scomp import ROOT
from scomp.errors import UserError

DEFAULT_FIRMWARE = "firmware/wallfollow.asm"
DEFAULT_CLK_HZ = 100_000
DEFAULT_OUT = "build/sim"


def _firmware_path(name: str | None) -> Path:
    if not name:
        return ROOT / DEFAULT_FIRMWARE
    p = Path(name)
    if not p.is_file() and not p.is_absolute() and (ROOT / p).is_file():
        p = ROOT / p
    if not p.is_file():
        raise UserError(f"{name}: no such firmware file")
    return p


def _label(p: Path) -> str:
    """How result.json names the firmware: relative to the repository or the
    working directory when it is inside one of them."""
    for base in (ROOT, Path.cwd()):
        try:
            return str(p.resolve().relative_to(base.resolve()))
        except ValueError:
            pass
    return str(p)


def load_firmware(path: Path, mif_dir: Path) -> tuple[list[int], Path]:
    """The firmware's 1024 words and a .mif of it (written to ``mif_dir`` when
    the source is assembly; the .mif carries the declared board profile)."""
    from scomp import mif
    if path.suffix.lower() == ".mif":
        return list(mif.read_mif(path)), path
    from scomp.asm import assemble_file
    prog = assemble_file(path)
    out = mif_dir / (path.stem + ".mif")
    mif_dir.mkdir(parents=True, exist_ok=True)
    mif.write_files_atomically({out: prog.mif_text()})
    return list(prog.words), out


def firmware_board(mif_path: Path) -> str | None:
    """The board profile a firmware declares (from its .mif), None if none."""
    from scomp import mif
    return mif.read_mif_board(mif_path)


DEFAULT_BOARD = "seed"


def _mmss(t: float | None) -> str:
    if t is None:
        return "-"
    s = int(round(t))
    return f"{s // 60}:{s % 60:02d}"


def format_table(results: Sequence[dict], title: str | None = None) -> str:
    """A results table in the shape of the seed's Table 1: one row per run
    (completeness, accuracy, time m:ss), the outcome beside it, and the total
    time.  Rows are labelled by run, or by ``course / run`` when the results
    come from more than one course."""
    results = list(results)
    if not results:
        return "(no runs)\n"
    courses = {r.get("course") for r in results}
    many = len(courses) > 1
    labels = [f"{r.get('course')} / {r.get('run')}" if many else str(r.get("run")) for r in results]
    w = max([len("Total Time")] + [len(s) for s in labels]) + 2
    if title is None:
        first = results[0]
        title = (f"Results of wall following: {', '.join(sorted(map(str, courses)))}  "
                 f"({first.get('firmware')}, engine {first.get('engine', '?')}, seed {first.get('seed')}"
                 f", {first.get('clk_hz')} Hz)")
    head = (f"{'':<{w}}{'Completeness (%)':>18}{'Accuracy (%)':>14}{'Time (min:sec)':>16}"
            f"   Outcome")
    lines = [title, head, "-" * (len(head) + 12)]
    total = 0.0
    for lab, r in zip(labels, results):
        t = r.get("time_s")
        total += t or 0.0
        out = r.get("outcome", "?")
        extra = ""
        if out != "finished":
            done = sum(1 for s in r.get("sections", []) if s.get("completed"))
            extra = f" ({done}/{len(r.get('sections', []))} sections, at {r.get('sim_time_s', 0):.1f} s)"
        lines.append(f"{lab:<{w}}{r.get('completeness_pct', 0):>17.0f}%{r.get('accuracy_pct', 0):>13.0f}%"
                     f"{_mmss(t):>16}   {out}{extra}")
    lines.append(f"{'Total Time':<{w}}{'':>18}{'':>14}{_mmss(total):>16}")
    return "\n".join(lines) + "\n"


#: The 2011 report's Table 1 (its final demonstration): (completeness %, accuracy %, time s),
#: expected from lab test runs and actual at the demo. (The report's actual total, 6:15,
#: is misadded: 1:23 + 5:52 = 7:15, which is what the comparison prints.)
SEED_TABLE1 = {
    "Right Wall": {"exp": (100, 100, 75), "act": (100, 100, 83)},
    "Left Wall": {"exp": (100, 100, 75), "act": (100, 0, 352)},
}


def format_seed_comparison(results: Sequence[dict]) -> str:
    """Our demo results beside the seed's Table 1 (expected, actual, ours); empty
    when no result is a demo run the seed reported."""
    rows = [r for r in results if r.get("course") == "demo" and r.get("run") in SEED_TABLE1]
    if not rows:
        return ""
    w = max(len("Total Time"), *(len(r["run"]) for r in rows)) + 2
    sub = "  Exp.  Act.  Ours"
    lines = ["Beside the 2011 report's Table 1 (Exp. and Act. are the seed's; Ours is this run):",
             f"{'':<{w}}  {'Completeness (%)':<20}{'Accuracy (%)':<20}{'Time (min:sec)'}",
             f"{'':<{w}}{sub:<20}{sub:<20}{sub}"]
    tot = [0.0, 0.0, 0.0]
    for r in rows:
        seed = SEED_TABLE1[r["run"]]
        ours = (r.get("completeness_pct") or 0, r.get("accuracy_pct") or 0, r.get("time_s") or 0.0)
        cells = []
        for k in range(2):
            cells.append("".join(f"{v:>5.0f}%" for v in (seed["exp"][k], seed["act"][k], ours[k])) + "  ")
        times = (seed["exp"][2], seed["act"][2], ours[2])
        for i, t in enumerate(times):
            tot[i] += t
        cells.append("".join(f"{_mmss(t):>6}" for t in times))
        lines.append(f"{r['run']:<{w}}" + "".join(cells))
    lines.append(f"{'Total Time':<{w}}{'':<40}" + "".join(f"{_mmss(t):>6}" for t in tot))
    return "\n".join(lines) + "\n"


def cli_sim(args) -> int:
    from robot_model.config import load_robot
    from robot_model.course import load_course
    from tb.cosim.session import CosimSession, parse_keys, run_dir

    robot = load_robot(args.robot)
    robot.preset(args.sonar)                            # an unknown preset fails now
    course = load_course(args.course, robot)
    runs = [course.run(args.run_name)] if getattr(args, "run_name", None) else list(course.runs)
    fw = _firmware_path(args.firmware)
    out_root = Path(args.out or DEFAULT_OUT)
    clk_hz = args.clk_hz if args.clk_hz is not None else DEFAULT_CLK_HZ
    if clk_hz <= 0 or clk_hz % 10_000:
        raise UserError(f"--clk-hz {clk_hz}: must be a positive multiple of 10000 (the time base "
                        f"divides it down to 10 kHz)")
    if args.switches is not None and not 0 <= args.switches <= 0x3FFFF:
        raise UserError(f"--switches {args.switches:#x}: must be 0..0x3FFFF (SW17..SW0)")
    engine = getattr(args, "engine", None) or "rtl"
    keys = parse_keys(args.keys) if getattr(args, "keys", None) else None
    # docs/promises.md: each run folder is this run's alone (a lock, taken for
    # every run before anything is written), and never shows an old result
    from contextlib import ExitStack

    from scomp.fileio import FolderLock, ensure_folder, json_text
    from scomp.signals import Terminated
    ensure_folder(out_root, "--out folder")
    with ExitStack() as locks:
        for run in runs:
            locks.enter_context(FolderLock(run_dir(out_root, course, run)))
        words, mif_path = load_firmware(fw, out_root / course.safe_name)
        board = getattr(args, "board", None) or firmware_board(mif_path) or DEFAULT_BOARD
        results = []
        for run in runs:
            out_dir = run_dir(out_root, course, run)
            (out_dir / "result.json").unlink(missing_ok=True)     # the previous run's result goes first
            session = None
            try:
                session = CosimSession(course, run, firmware=_label(fw), robot_file=robot.path,
                                       sonar_preset=args.sonar, seed=args.seed, clk_hz=clk_hz,
                                       out_dir=out_dir, waves=args.waves,
                                       progress=False if args.quiet else None, switches=args.switches,
                                       key_schedule=keys, board=board)
                if engine == "iss":
                    from tb.cosim.iss_engine import run_session_iss
                    result = run_session_iss(session, words, profile=board)
                elif engine == "verilator":
                    from tb.cosim.verilator_engine import run_session_verilator
                    result = run_session_verilator(session, mif_path, profile=board)
                else:
                    from tb.cosim.rtl_engine import run_session_rtl
                    result = run_session_rtl(session, mif_path, profile=board)
                    if args.waves:
                        from tb.cosim.waves import finalize_waves
                        finalize_waves(out_dir, since=session.t_wall0)
            except (KeyboardInterrupt, Terminated):
                try:
                    if session is not None:
                        session.abort(engine)                 # result.json: "outcome": "aborted"
                    else:                                     # interrupted before the run began
                        from scomp.fileio import atomic_write
                        atomic_write(out_dir / "result.json", json_text(
                            {"course": course.name, "run": run.name, "firmware": _label(fw),
                             "outcome": "aborted", "seed": args.seed, "engine": engine,
                             "sim_time_s": 0.0}, indent=1) + "\n")
                except Exception:
                    pass
                raise
            results.append(result)
            if args.json:
                print(json_text(result), flush=True)
    table = format_table(results)
    seed = format_seed_comparison(results)
    if seed:
        table += "\n" + seed
    print(table, end="", file=sys.stderr if args.json else sys.stdout)
    if not args.json:
        where = out_root / course.safe_name
        print(f"outputs: {os.path.relpath(where) if not where.is_absolute() else where}/<run>/"
              f" (result.json, trajectory.csv, path.png, board.log, replay.html{', waves.gtkw' if args.waves else ''})")
    return 0
