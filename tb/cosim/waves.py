"""The plant's VCD dump and a GTKWave save file for it.

``plant.vcd`` holds the pose, the wheel speeds, the eight sonar readings and
the firmware's commands as VCD ``real`` signals (scope ``plant``), with the
time base of the RTL: GHDL's VCD is in femtoseconds, and so is this one, so
both line up in simulated (= physical) seconds.

GTKWave opens one dump file per save file.  When the RTL engine also left an
``rtl.vcd`` beside it, :func:`finalize_waves` merges the two by time into
``cosim.vcd`` (the plant's signals under their own scope, its identifiers
renamed where they clash) and ``waves.gtkw`` opens that; otherwise it opens
``plant.vcd``.
"""
from __future__ import annotations

import heapq
import itertools
import os
import re
from pathlib import Path
from typing import IO, Iterator, Sequence

from tb.cosim.outputs import atomic_write

FS_PER_NS = 1_000_000
_ID_CHARS = [chr(c) for c in range(33, 127)]

# GTKWave trace flags (gtkwave analyzer.h): TR_RJUSTIFY 0x20, TR_BLANK 0x200,
# TR_ANALOG_STEP 0x8000, TR_REAL 0x40000, TR_GRP_BEGIN 0x800000, TR_GRP_END 0x1000000
_FLAG_HEX = "@22"
_FLAG_ANALOG = "@48020"
_FLAG_REAL = "@40020"
_GROUP_BEGIN = "@800200"
_GROUP_END = "@1000200"


def _ids() -> Iterator[str]:
    for n in itertools.count(1):
        for t in itertools.product(_ID_CHARS, repeat=n):
            yield "".join(t)


class PlantVcd:
    """Streams value changes to ``<path>.tmp``; :meth:`close` renames it into place."""

    def __init__(self, path: Path, signals: Sequence[tuple[str, str, int]], *,
                 scope: str = "plant", comment: str = "") -> None:
        """``signals``: ``(name, kind, width)`` with kind ``"real"`` or ``"wire"``."""
        self.path = Path(path)
        self.tmp = self.path.with_name(f".{self.path.name}.tmp")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.f: IO[str] = open(self.tmp, "w", encoding="ascii")
        gen = _ids()
        self.signals = [(n, k, w, next(gen)) for n, k, w in signals]
        self.last: list[object] = [None] * len(self.signals)
        self.f.write(f"$date\n  (co-simulation plant)\n$end\n$comment\n  {comment}\n$end\n"
                     "$timescale 1 fs $end\n")
        self.f.write(f"$scope module {scope} $end\n")
        for n, k, w, i in self.signals:
            if k == "real":
                self.f.write(f"$var real 64 {i} {n} $end\n")
            else:
                rng = f" [{w - 1}:0]" if w > 1 else ""
                self.f.write(f"$var wire {w} {i} {n}{rng} $end\n")
        self.f.write("$upscope $end\n$enddefinitions $end\n")
        self.t_last = -1

    def sample(self, t_ns: int, values: Sequence[object]) -> None:
        out = []
        for j, ((n, k, w, i), v) in enumerate(zip(self.signals, values)):
            if v == self.last[j]:
                continue
            self.last[j] = v
            if k == "real":
                out.append(f"r{float(v):.10g} {i}\n")
            elif w == 1:
                out.append(f"{int(v) & 1}{i}\n")
            else:
                out.append(f"b{int(v) & ((1 << w) - 1):b} {i}\n")
        if out:
            t = t_ns * FS_PER_NS
            if t != self.t_last:
                self.f.write(f"#{t}\n")
                self.t_last = t
            self.f.write("".join(out))

    def close(self, t_end_ns: int | None = None) -> None:
        if self.f.closed:
            return
        if t_end_ns is not None and t_end_ns * FS_PER_NS > self.t_last:
            self.f.write(f"#{t_end_ns * FS_PER_NS}\n")
        self.f.close()
        os.replace(self.tmp, self.path)

    def discard(self) -> None:
        if not self.f.closed:
            self.f.close()
        try:
            os.unlink(self.tmp)
        except OSError:
            pass


# --------------------------------------------------------------- VCD merge
_TS_UNITS = {"s": 10**15, "ms": 10**12, "us": 10**9, "ns": 10**6, "ps": 10**3, "fs": 1}


def _read_header(f: IO[str]) -> tuple[list[str], str]:
    """Lines up to and including ``$enddefinitions $end``, and the whole header text."""
    lines = []
    for line in f:
        lines.append(line)
        if "$enddefinitions" in line:
            break
    return lines, "".join(lines)


def _timescale_fs(header: str) -> int:
    m = re.search(r"\$timescale\s+(\d+)\s*(s|ms|us|ns|ps|fs)\s+\$end", header)
    if not m:
        return 1
    return int(m.group(1)) * _TS_UNITS[m.group(2)]


def _vars(header: str) -> list[tuple[list[str], str, str, int, str]]:
    """``(scope path, id, name, width, type)`` of every ``$var`` in a header."""
    out, scope = [], []
    for tok in re.finditer(r"\$(scope|upscope|var)\b(.*?)\$end", header, re.S):
        kind, body = tok.group(1), tok.group(2).split()
        if kind == "scope":
            scope.append(body[1] if len(body) > 1 else "?")
        elif kind == "upscope":
            if scope:
                scope.pop()
        else:
            typ, width, ident, name = body[0], int(body[1]), body[2], body[3]
            if len(body) > 4 and body[4].startswith("["):
                name += body[4]
            out.append((list(scope), ident, name, width, typ))
    return out


def _blocks(f: IO[str], scale: int, rename: dict[str, str] | None) -> Iterator[tuple[int, str]]:
    """``(time_fs, text)`` for each timestamp block of a VCD body."""
    t, buf = 0, []
    for line in f:
        if line.startswith("#"):
            if buf:
                yield t, "".join(buf)
                buf = []
            t = int(line[1:]) * scale
            continue
        if rename and line.strip() and not line.startswith("$"):
            s = line.rstrip("\n")
            if s[0] in "rbRB":
                val, _, ident = s.partition(" ")
                s = f"{val} {rename.get(ident, ident)}"
            else:
                s = s[0] + rename.get(s[1:], s[1:])
            line = s + "\n"
        buf.append(line)
    if buf:
        yield t, "".join(buf)


def merge_vcd(rtl: Path, plant: Path, out: Path) -> list[tuple[list[str], str, int, str]]:
    """Merge two VCDs by time into ``out`` (in fs).  Returns the merged file's
    variables ``(scope, name, width, type)`` for the save file."""
    tmp = out.with_name(f".{out.name}.tmp")
    with open(rtl, encoding="ascii", errors="replace") as fr, \
            open(plant, encoding="ascii", errors="replace") as fp, \
            open(tmp, "w", encoding="ascii") as fo:
        hr_lines, hr = _read_header(fr)
        hp_lines, hp = _read_header(fp)
        r_vars, p_vars = _vars(hr), _vars(hp)
        used = {v[1] for v in r_vars}
        gen = (i for i in _ids() if i not in used)
        rename = {v[1]: next(gen) for v in p_vars}
        r_scale, p_scale = _timescale_fs(hr), _timescale_fs(hp)
        # header: the RTL's, timescale forced to fs, the plant's scope appended
        head = re.sub(r"\$timescale.*?\$end", "$timescale 1 fs $end", hr, count=1, flags=re.S)
        head = head.replace("$enddefinitions", "", 1).rsplit("$end", 1)[0]
        fo.write(head.rstrip() + "\n")
        fo.write("$scope module plant $end\n")
        for _, ident, name, width, typ in p_vars:
            fo.write(f"$var {typ} {width} {rename[ident]} {name} $end\n")
        fo.write("$upscope $end\n$enddefinitions $end\n")
        last = None
        for t, text in heapq.merge(_blocks(fr, r_scale, None), _blocks(fp, p_scale, rename),
                                   key=lambda b: b[0]):
            if t != last:
                fo.write(f"#{t}\n")
                last = t
            fo.write(text)
    os.replace(tmp, out)
    return [(s, n, w, ty) for s, _, n, w, ty in r_vars] + [(["plant"], n, w, ty) for _, _, n, w, ty in p_vars]


# --------------------------------------------------------------- save file
PLANT_GROUPS = (
    ("Robot pose", ("x_cm", "y_cm", "heading_deg")),
    ("Wheels (velocity units of 640 counts/s; drives of 4096)",
     ("vl_640cps", "vr_640cps", "lvelcmd_u", "rvelcmd_u", "lpwm_drive", "rpwm_drive")),
    ("Sonar (the board's DISTi in mm, 65535 = no echo)", tuple(f"dist{i}_mm" for i in range(8)) + ("sonaren",)),
    ("Scoring", ("section", "side_cm")),
)
# RTL signals worth a first look, matched by name (case-insensitive) in the dump
RTL_GROUPS = (
    ("CPU", ("pc_o", "ac_o", "ir_o", "io_addr_o", "io_cycle_o", "io_write_o", "halt_o")),
    ("Robot IO", ("lvelcmd_o", "rvelcmd_o", "lvel_o", "rvel_o", "lpwm_duty_o", "lpwm_dir_o",
                  "rpwm_duty_o", "rpwm_dir_o", "lcount_i", "rcount_i")),
    ("Sonar", ("sonaren_o", "sonar_sel_o", "sonar_phase_o", "sonar_active_o", "sonar_pings_o",
               *(f"echo{i}_ticks_i" for i in range(8)))),
    ("Board", ("key_i", "sw_i", "ledr_o", "ledg_o")),
)


def _trace_name(scope: list[str], name: str) -> str:
    return ".".join(scope + [name])


def write_gtkw(path: Path, dumpfile: str, plant_scope: list[str],
               rtl_vars: list[tuple[list[str], str, int, str]] | None = None) -> None:
    lines = ["[*]", "[*] co-simulation waves: the plant (and the RTL when merged)", "[*]",
             f'[dumpfile] "{dumpfile}"', "[timestart] 0", "[size] 1400 900", "[pos] -1 -1",
             "[sst_width] 260", "[signals_width] 240", "[sst_expanded] 1"]
    for title, names in PLANT_GROUPS:
        lines += [_GROUP_BEGIN, f"-{title}"]
        for n in names:
            flag = _FLAG_HEX if n == "sonaren" else _FLAG_ANALOG
            lines += [flag, _trace_name(plant_scope, n + ("[7:0]" if n == "sonaren" else ""))]
        lines += [_GROUP_END, f"-{title}"]
    if rtl_vars:
        for title, wanted in RTL_GROUPS:
            picks = []
            for w in wanted:
                # the shallowest match: the top-level port of the board
                cands = [v for v in rtl_vars if v[0] != ["plant"]
                         and re.sub(r"\[.*\]$", "", v[1]).lower() == w]
                if cands:
                    picks.append(min(cands, key=lambda v: len(v[0])))
            if not picks:
                continue
            lines += [_GROUP_BEGIN, f"-RTL {title}"]
            for scope, name, width, typ in picks:
                lines += ["@28" if width == 1 else _FLAG_HEX, _trace_name(scope, name)]
            lines += [_GROUP_END, f"-RTL {title}"]
    lines += ["[pattern_trace] 1", "[pattern_trace] 0", ""]
    atomic_write(path, "\n".join(lines))


def finalize_waves(out_dir: Path, *, since: float = 0.0, merge_rtl: bool = True) -> Path | None:
    """Write ``waves.gtkw`` for what is in ``out_dir``: the merged ``cosim.vcd``
    when an ``rtl.vcd`` newer than ``since`` (a time.time()) sits beside
    ``plant.vcd``, else ``plant.vcd`` alone.  Returns the dump it opens."""
    out_dir = Path(out_dir)
    plant = out_dir / "plant.vcd"
    rtl = out_dir / "rtl.vcd"
    if not plant.is_file():
        return None
    if merge_rtl and rtl.is_file() and rtl.stat().st_mtime >= since and rtl.stat().st_size > 0:
        merged = out_dir / "cosim.vcd"
        vars_ = merge_vcd(rtl, plant, merged)
        write_gtkw(out_dir / "waves.gtkw", merged.name, ["plant"], vars_)
        return merged
    write_gtkw(out_dir / "waves.gtkw", plant.name, ["plant"])
    return plant
