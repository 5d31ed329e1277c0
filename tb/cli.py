"""The ``scomp`` command: asm, run, sim, batch, compare.

Each subcommand's work lives in its own module, imported only when used, so
``scomp asm`` never imports cocotb or numpy.
"""
from __future__ import annotations

import argparse
import math
import re
import sys
from typing import Callable, NoReturn

from scomp.errors import UserError


class _Parser(argparse.ArgumentParser):
    """argparse, but a bad flag ends in ONE line on stderr (exit 2), naming the
    flag, with a pointer to ``--help`` instead of the whole usage text."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: {message} (see {self.prog} --help)\n")


def _shown(text: str) -> str:
    """A flag's value as an error message shows it: at most 40 characters."""
    return repr(text) if len(text) <= 40 else repr(text[:37] + "...") + f" ({len(text)} characters)"


def _parse_int(text: str) -> int:
    t = text.strip().replace("_", "")
    if len(t) > 100:                 # Python would parse 4300 decimal digits (or any number of hex ones)
        raise argparse.ArgumentTypeError(f"{_shown(text)} is not a number of a sensible size")
    try:
        return int(t, 0)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {_shown(text)}") from None


def _int(text: str) -> int:
    """An integer flag: decimal, 0x.. hex or 0b.. binary."""
    return _parse_int(text)


def _int_in(lo: int, hi: int, hint: str = "") -> Callable[[str], int]:
    """An integer flag in lo..hi (decimal, 0x.. hex or 0b.. binary)."""
    def parse(text: str) -> int:
        v = _parse_int(text)
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"{_shown(text)} is out of range: give {lo}..{hi}{hint}")
        return v
    parse.__name__ = "integer"
    return parse


def _finite_float(text: str) -> float:
    """A finite number (no nan, inf, or thousands of digits)."""
    if len(text) > 100:
        raise argparse.ArgumentTypeError(f"{_shown(text)} is not a number of a sensible size")
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {_shown(text)}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{_shown(text)}: give a finite number")
    return v


#: The longest key schedule a run accepts (seconds after reset).
KEYS_MAX_S = 3600.0


def _key_schedule(text: str) -> str:
    """``--keys KEYk@AT[:HOLD],...``: checked here (keys 0..3, finite times,
    AT 0..3600 s, HOLD > 0 s and at most 3600 s); returned unchanged."""
    if len(text) > 10_000:
        raise argparse.ArgumentTypeError(f"{_shown(text)}: too long for a key schedule")
    items = [t.strip() for t in text.split(",") if t.strip()]
    if not items:
        raise argparse.ArgumentTypeError("no key press given (e.g. KEY3@0.5,KEY2@1.0)")
    for item in items:
        m = re.fullmatch(r"(?i:KEY)?\s*([0-9]+)\s*@\s*([^:]+?)\s*(?::\s*(.+?))?\s*", item)
        bad = f"{_shown(item)} is not KEYk@AT[:HOLD] (e.g. KEY3@0.5:0.2)"
        if not m:
            raise argparse.ArgumentTypeError(bad)
        key, at, hold = m.groups()
        if not (len(key) <= 2 and 0 <= int(key) <= 3):
            raise argparse.ArgumentTypeError(f"{_shown(item)}: the keys are KEY0..KEY3")
        for name, val, lo_open in (("AT", at, False), ("HOLD", hold, True)):
            if val is None:
                continue
            try:
                v = float(val) if len(val) <= 40 else math.nan
            except ValueError:
                raise argparse.ArgumentTypeError(bad) from None
            if not math.isfinite(v) or v > KEYS_MAX_S or v < 0 or (lo_open and v == 0):
                rng = f"more than 0 and at most {KEYS_MAX_S:g}" if lo_open else f"0..{KEYS_MAX_S:g}"
                raise argparse.ArgumentTypeError(f"{_shown(item)}: {name} must be {rng} seconds")
    return text


def _name(text: str) -> str:
    """A name or path flag: not empty, no NUL byte."""
    if not text or "\x00" in text:
        raise argparse.ArgumentTypeError(f"{_shown(text)}: give a non-empty name or path")
    return text


#: Bounds that keep a run finite and the numbers meaningful (docs/promises.md).
MAX_CYCLES = 1_000_000_000           # a bare program's run: bounded in time
CLK_HZ = (10_000, 50_000_000)        # the 10 kHz tick divides it; the DE2's oscillator is 50 MHz
SEED_MAX = 2**32 - 1
JOBS_MAX = 256


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="scomp", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)

    a = sub.add_parser("asm", help="assemble SCASM-style source into a Quartus .mif")
    a.add_argument("source", type=_name)
    a.add_argument("-o", "--output", type=_name, help="the .mif to write (default: beside the source)")
    a.add_argument("--listing", type=_name, help="listing file (default: <output>.lst)")
    a.add_argument("--symbols", type=_name, help="symbol table file (default: <output>.sym)")
    a.add_argument("--working-encoding", action="store_true",
                   help="emit LOADX..LOADI as opcode<<10|operand instead of SCASM 2011's words 0x0014..0x001A")

    r = sub.add_parser("run", help="run a bare program from reset until it halts (JUMP to itself)")
    r.add_argument("program", type=_name, help=".asm or .mif")
    r.add_argument("--engine", choices=("iss", "rtl", "verilator"), default="iss")
    r.add_argument("--max-cycles", type=_int_in(0, MAX_CYCLES), default=10_000_000)
    r.add_argument("--clk-hz", type=_int_in(*CLK_HZ), default=100_000)
    r.add_argument("--switches", type=_int_in(0, 0xFFFF, " (16 bits)"), default=0, help="raw switch word SW15..SW0")
    r.add_argument("--board", choices=("course", "seed", "seed-fixed"),
                   help="board profile (default: the program's '; board:' line, else seed)")
    r.add_argument("--seed", type=_int_in(0, SEED_MAX), default=1,
                   help="run seed: the phase of the free-running 10 Hz/10 kHz divider (default 1)")
    r.add_argument("--json", action="store_true", help="print one JSON line")
    r.add_argument("--trace", type=_name, help="write one line per instruction to this file")
    r.add_argument("--waves", type=_name, help="(rtl) write a VCD of the run to this file")

    s = sub.add_parser("sim", help="co-simulate firmware driving the AmigoBot around a course")
    s.add_argument("--course", required=True, type=_name, help="a name in courses/ or a path to a .toml")
    s.add_argument("--run", dest="run_name", help="only the run with this name")
    s.add_argument("--firmware", type=_name, help="SCOMP assembly or .mif (default firmware/wallfollow.asm)")
    s.add_argument("--switches", type=_int_in(0, 0x3FFFF, " (SW17..SW0)"), help="raw switch word, overrides the course's")
    s.add_argument("--board", choices=("course", "seed", "seed-fixed"),
                   help="board profile (default: the firmware's '; board:' line, else seed)")
    s.add_argument("--seed", type=_int_in(0, SEED_MAX), default=1,
                   help="run seed: sonar noise and the phase of the 10 Hz/10 kHz divider (default 1)")
    s.add_argument("--clk-hz", type=_int_in(*CLK_HZ))
    s.add_argument("--engine", choices=("rtl", "iss", "verilator"), default="rtl")
    s.add_argument("--sonar", help="sonar preset (ideal|realistic), default realistic")
    s.add_argument("--robot", type=_name, help="robot description TOML (default robot_model/amigobot.toml)")
    s.add_argument("--keys", type=_key_schedule, help="the operator's key presses, 'KEYk@AT[:HOLD],...' in simulated "
                   "seconds (default 'KEY3@0.5:0.2,KEY2@1.0:0.2'; KEY0 resets SCOMP)")
    s.add_argument("--waves", action="store_true", help="also write VCD dumps")
    s.add_argument("--out", type=_name, help="output folder (default build/sim)")
    s.add_argument("--json", action="store_true", help="print each result.json line")
    s.add_argument("--quiet", action="store_true", help="no progress bar")

    b = sub.add_parser("batch", help="many runs in parallel, one ranked summary")
    b.add_argument("spec", nargs="?", type=_name, help="a batch TOML file")
    b.add_argument("--firmware", nargs="*", type=_name, default=[])
    b.add_argument("--course", nargs="*", type=_name, default=[])
    b.add_argument("--seed", nargs="*", type=_int_in(0, SEED_MAX), default=[])
    b.add_argument("--switches", nargs="*", type=_int_in(0, 0x3FFFF, " (SW17..SW0)"), default=[])
    b.add_argument("--engine", choices=("rtl", "iss"), default="rtl")
    b.add_argument("--board", choices=("course", "seed", "seed-fixed"),
                   help="board profile of every job (default: each firmware's declared profile, else seed)")
    b.add_argument("--jobs", type=_int_in(0, JOBS_MAX), default=0, help="worker processes (0 = one per core)")
    b.add_argument("--dask", help="a Dask scheduler address, or 'local' for a local cluster")
    b.add_argument("--out", type=_name, help="output folder (default build/batch)")

    c = sub.add_parser("compare", help="both firmwares x every course x sonar presets, one table")
    c.add_argument("--out", type=_name, default="build/compare")
    c.add_argument("--engine", choices=("rtl", "iss"), default="iss")
    c.add_argument("--board", choices=("course", "seed", "seed-fixed"),
                   help="board profile of every run (default: each firmware's declared profile, else seed)")
    return p


def _dispatch(args: argparse.Namespace) -> int:
    if args.cmd == "asm":
        from scomp.asm import cli_asm
        return cli_asm(args)
    if args.cmd == "run":
        from tb.tools.run import cli_run
        return cli_run(args)
    if args.cmd == "sim":
        from tb.tools.sim import cli_sim
        return cli_sim(args)
    if args.cmd == "batch":
        from tb.tools.batch import cli_batch
        return cli_batch(args)
    if args.cmd == "compare":
        from tb.tools.compare import cli_compare
        return cli_compare(args)
    return 1


def main(argv: list[str] | None = None) -> int:
    """The command; every way it ends maps to one exit status (scomp.signals, docs/promises.md)."""
    from scomp.signals import guarded
    args = _parser().parse_args(argv)
    return guarded(f"scomp {args.cmd}", lambda: _dispatch(args))


if __name__ == "__main__":
    sys.exit(main())
