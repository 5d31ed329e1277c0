"""The ``scomp`` command: asm, run, sim, live, batch, compare, bench, gen-vhdl, gen-docs, waves.

Each subcommand's work lives in its own module, imported only when used, so
``scomp asm`` never imports cocotb or numpy.  The shared flags and checkers are
tb/tools/args.py's; docs/cli.md is this parser's help (tests/system/test_cli_help.py).
"""
from __future__ import annotations

import argparse
import sys
from typing import Callable

from tb.tools import args as A

#: kept for the tests and tools that import them from here
MAX_CYCLES, CLK_HZ, SEED_MAX, JOBS_MAX, KEYS_MAX_S = A.MAX_CYCLES, A.CLK_HZ, A.SEED_MAX, A.JOBS_MAX, A.KEYS_MAX_S

EPILOG = "Run 'scomp COMMAND --help' for a command's options; docs/cli.md has them all."


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version("scomp-amigobot")
    except PackageNotFoundError:                    # a checkout that was never pip-installed
        return "unknown (not installed: pip install -e .)"


def _sub(sub, name: str, help_text: str, description: str | None = None) -> argparse.ArgumentParser:
    p = sub.add_parser(name, help=help_text, description=description or help_text[0].upper() + help_text[1:] + ".")
    A.add_verbosity(p, top=False)
    return p


def _asm(sub) -> None:
    a = _sub(sub, "asm", "assemble SCASM-style source into a Quartus .mif")
    a.add_argument("source", type=A.name, help="the .asm source; - reads it from stdin")
    a.add_argument("-o", "--output", type=A.name, metavar="FILE",
                   help="the .mif to write, - for stdout (default: beside the source; stdout for a source on stdin)")
    a.add_argument("--listing", type=A.name, metavar="FILE",
                   help="the listing file, - for stdout (default: <output>.lst; none when the .mif goes to stdout)")
    a.add_argument("--symbols", type=A.name, metavar="FILE",
                   help="the symbol table, - for stdout (default: <output>.sym; none when the .mif goes to stdout)")
    a.add_argument("--working-encoding", action="store_true",
                   help="emit LOADX..LOADI as opcode<<10|operand instead of SCASM 2011's words 0x0014..0x001A")


def _run(sub) -> None:
    r = _sub(sub, "run", "run a bare program from reset until it halts (JUMP to itself)")
    r.add_argument("program", type=A.name, help="a .asm source or a .mif image")
    A.add_engine(r, "iss")
    r.add_argument("--max-cycles", type=A.int_in(0, A.MAX_CYCLES), default=10_000_000, metavar="N",
                   help="stop after this many clocks")
    A.add_clk_hz(r)
    r.add_argument("--switches", type=A.int_in(0, 0xFFFF, " (16 bits)"), default=0, metavar="WORD",
                   help="raw switch word SW15..SW0")
    A.add_board(r, "the program's")
    A.add_seed(r, "run seed: the phase of the free-running 10 Hz/10 kHz divider")
    r.add_argument("--json", action="store_true", help="print one JSON line")
    r.add_argument("--trace", type=A.name, metavar="FILE",
                   help="(iss) one line per instruction to this file (default: none)")
    r.add_argument("--waves", type=A.name, metavar="FILE",
                   help="(rtl) dump the run's signals to this file: FST (.fst) or VCD (.vcd) by its name, "
                   "and a GTKWave save file beside it, <file>.gtkw (default: none)")


def _sim(sub) -> None:
    s = _sub(sub, "sim", "co-simulate firmware driving the AmigoBot around a course")
    s.add_argument("--course", required=True, type=A.name, metavar="COURSE", help="a name in courses/ or a path to a .toml (required)")
    s.add_argument("--run", dest="run_name", metavar="NAME", help="only the run with this name (default: every run)")
    A.add_firmware(s)
    s.add_argument("--switches", type=A.switch_schedule, metavar="WORD[,WORD@AT...]",
                   help="raw switch word SW17..SW0, or a schedule: the first word from 0 s, each "
                   "WORD@AT from AT simulated seconds on, e.g. 0x0018,0x0418@3.2 (default: each run's, "
                   "from the course)")
    A.add_board(s)
    A.add_seed(s, "run seed: sonar noise and the phase of the 10 Hz/10 kHz divider")
    A.add_clk_hz(s)
    A.add_engine(s, "rtl")
    s.add_argument("--sonar", metavar="PRESET", help="sonar preset of the robot file, e.g. ideal or realistic "
                   "(default: the robot file's, realistic)")
    s.add_argument("--robot", type=A.name, metavar="FILE",
                   help="robot description TOML (default: robot_model/amigobot.toml)")
    s.add_argument("--keys", type=A.key_schedule, metavar="SCHEDULE",
                   help="the operator's key presses, 'KEYk@AT[:HOLD],...' in simulated seconds "
                   "or 'none' (default: 'KEY3@0.5:0.2,KEY2@1.0:0.2'; KEY0 resets SCOMP)")
    s.add_argument("--waves", nargs="?", const="fst", choices=A.WAVE_FORMATS, metavar="{fst,vcd}",
                   help="(rtl) also dump the board's and the plant's signals in this format, with "
                   "waves.gtkw for GTKWave (fst when given bare; default: no waves)")
    A.add_out(s, "build/sim", "output folder: each run's files in <out>/<course>/<run>/, in "
              "<out>/<course>@<firmware>/<run>/ for another firmware than the default")
    s.add_argument("--jobs", type=A.int_in(0, A.JOBS_MAX), default=0, metavar="N",
                   help="(rtl, verilator) runs at once, each its own simulator process: 0 = one per core, "
                   "at most the course's runs; 1 = one after the other (the iss always runs them one "
                   "after the other; results, --json lines and the table in the course's order either way; "
                   "default: 0)")
    s.add_argument("--json", action="store_true", help="print each run's result.json line (the table goes to stderr)")
    s.add_argument("--strict", action="store_true",
                   help="exit 1 unless every run finished (for scripts and graders; default: exit 0 "
                   "whatever the outcomes)")


def _live(sub) -> None:
    v = _sub(sub, "live", "run a course live in the browser: the board's switches and keys clickable",
             "Run one course run in real time behind a local web page: the robot on its course and the "
             "DE2 board,\nwhose switches and keys you click; pause, restart, load firmware, place the robot. "
             "Ctrl-C ends\nit with the run's files written (docs/live.md).")
    v.add_argument("--course", required=True, type=A.name, metavar="COURSE", help="a name in courses/ or a path to a .toml (required)")
    v.add_argument("--run", dest="run_name", metavar="NAME", help="the run (default: the course's first)")
    A.add_firmware(v)
    A.add_engine(v, "iss")
    v.add_argument("--port", type=A.int_in(0, 65535), default=8020, metavar="N", help="the web server's port (0: any free one)")
    v.add_argument("--host", default="127.0.0.1", metavar="ADDR",
                   help="the address to listen on (another than 127.0.0.1 lets other machines drive the run)")
    v.add_argument("--no-browser", action="store_true", help="do not open the page in a browser")
    v.add_argument("--speed", type=A.finite_float(0.25, 100.0), default=1.0, metavar="X",
                   help="simulated seconds per wall second (the page offers x0.25..x4)")
    v.add_argument("--paused", action="store_true", help="start paused")
    v.add_argument("--no-hold", action="store_true",
                   help="do not hold the clock at 1 s until the first key or switch (or resume) from the page")
    v.add_argument("--switches", type=A.int_in(0, 0x3FFFF, " (SW17..SW0)"), metavar="WORD",
                   help="the switches at the start (default: the run's, from the course)")
    A.add_board(v)
    A.add_seed(v, "run seed: sonar noise and the phase of the 10 Hz/10 kHz divider")
    A.add_clk_hz(v)
    v.add_argument("--sonar", metavar="PRESET", help="sonar preset of the robot file (default: the robot file's)")
    A.add_out(v, "build/live")


def _batch(sub) -> None:
    b = _sub(sub, "batch", "many runs in parallel, one ranked summary")
    b.add_argument("spec", nargs="?", type=A.name, metavar="BATCH.toml",
                   help="a batch file (docs/cli.md; default: none, the flags alone)")
    A.add_firmware(b, many=True)
    b.add_argument("--course", nargs="*", type=A.name, default=[], metavar="COURSE",
                   help="course names or files (default: the batch file's, else demo)")
    A.add_seed(b, "run seeds", many=True)
    b.add_argument("--switches", nargs="*", type=A.int_in(0, 0x3FFFF, " (SW17..SW0)"), default=[],
                   metavar="WORD", help="raw switch words (default: the batch file's, else each run's own)")
    b.add_argument("--engine", choices=A.MANY_RUN_ENGINES,
                   help="iss or rtl (default: the batch file's engine, else rtl)")
    A.add_board(b, "each firmware's")
    A.add_clk_hz(b)
    b.add_argument("--jobs", type=A.int_in(0, A.JOBS_MAX), default=0, metavar="N",
                   help="worker processes (0 = the batch file's jobs, else one per core)")
    b.add_argument("--dask", metavar="ADDRESS",
                   help="run on a Dask scheduler at ADDRESS, or 'local' for a local cluster "
                   "(pip install '.[cluster]'; default: a local pool)")
    A.add_out(b, "build/batch")


def _compare(sub) -> None:
    import os
    c = _sub(sub, "compare", "both firmwares x every course x sonar presets, one table")
    A.add_out(c, "build/compare")
    A.add_engine(c, "iss", A.MANY_RUN_ENGINES)
    A.add_board(c, "each firmware's")
    A.add_seed(c, "run seed of every run")
    A.add_clk_hz(c)
    c.add_argument("--jobs", type=A.int_in(0, A.JOBS_MAX), default=os.environ.get("COMPARE_JOBS", "0") or "0",
                   metavar="N",
                   help="worker processes, 0 = one per core (default: $COMPARE_JOBS, else 0)")
    c.add_argument("--variants", type=str, default=os.environ.get("COMPARE_VARIANTS", ""), metavar="N|A-B",
                   help="also generated courses of seeds 1..N or A..B (default: $COMPARE_VARIANTS, else none)")


def _bench(sub) -> None:
    from tb.perf.figures import add_arguments
    add_arguments(_sub(sub, "bench", "every performance figure, measured side by side (make bench)"))


def _gen_vhdl(sub) -> None:
    g = _sub(sub, "gen-vhdl", "write rtl/scomp_pkg.vhd (the opcode constants) from scomp/isa.py")
    g.add_argument("--out", type=A.name, default="rtl/scomp_pkg.vhd", metavar="PATH",
                   help="the package file (relative paths: to the repository)")
    g.add_argument("--check", action="store_true", help="only check that the file is current (exit 1 if not)")


def _gen_docs(sub) -> None:
    g = _sub(sub, "gen-docs", "write docs/isa.md, docs/io-map.md's tables and firmware/io_equ.asm from the "
             "opcode and IO tables")
    g.add_argument("--check", action="store_true", help="only check that they are current (exit 1 if not)")


def _waves(sub) -> None:
    w = _sub(sub, "waves", "open a run's waves in GTKWave with its save file (make waves)")
    w.add_argument("run_dir", nargs="?", type=A.name, metavar="RUN_DIR",
                   help="a run's folder holding waves.gtkw (default: the newest under --out)")
    A.add_out(w, "build/sim", "the folder searched for the newest run with waves")
    w.add_argument("--print", dest="print_only", action="store_true",
                   help="only print the GTKWave command, do not start it")


def _parser() -> argparse.ArgumentParser:
    p = A.Parser(prog="scomp", description="The SCOMP / DE2 / AmigoBot co-simulation: assemble, run, "
                 "co-simulate, compare, measure.", epilog=EPILOG)
    p.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    A.add_verbosity(p, top=True)
    sub = p.add_subparsers(dest="cmd", required=True, metavar="COMMAND", parser_class=A.Parser)
    for add in (_asm, _run, _sim, _live, _batch, _compare, _bench, _gen_vhdl, _gen_docs, _waves):
        add(sub)
    return p


def _gen_vhdl_cmd(args) -> int:
    from pathlib import Path

    from scomp.toolchain import gen_vhdl
    from scomp.util.resources import data_root
    from tb.tools.progress import get_logger
    out = Path(args.out)
    out = out if out.is_absolute() else data_root() / out
    log = get_logger("gen-vhdl")
    if args.check:
        current = out.exists() and out.read_text() == gen_vhdl.render()
        if not current:
            log.warning(f"{args.out}: stale; run `scomp gen-vhdl`")
        return 0 if current else 1
    log.info(f"{args.out}: {'written' if gen_vhdl.write(out) else 'already current'}")
    return 0


def _commands() -> dict[str, Callable[[argparse.Namespace], int]]:
    def lazy(module: str, func: str) -> Callable[[argparse.Namespace], int]:
        def call(args: argparse.Namespace) -> int:
            import importlib
            return getattr(importlib.import_module(module), func)(args)
        return call
    return {"asm": lazy("tb.tools.asm_cmd", "cli_asm"), "run": lazy("tb.tools.run", "cli_run"),
            "sim": lazy("tb.tools.sim", "cli_sim"), "live": lazy("tb.live.server", "cli_live"), "batch": lazy("tb.tools.batch", "cli_batch"),
            "compare": lazy("tb.tools.compare", "cli_compare"), "bench": lazy("tb.perf.figures", "run"),
            "gen-vhdl": _gen_vhdl_cmd, "gen-docs": lazy("tb.tools.gen_docs", "cli_gen_docs"),
            "waves": lazy("tb.tools.waves_cmd", "cli_waves")}


DOC_MARKER = "<!-- generated by tools/cli_doc.py from tb/cli.py: do not edit below -->"


def help_markdown() -> str:
    """``scomp --help`` and every subcommand's ``--help``, as docs/cli.md ends."""
    p = _parser()
    sub = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction))
    parts = [DOC_MARKER, "", "## scomp --help", "", "```text", p.format_help().rstrip(), "```"]
    for name, sp in sub.choices.items():
        parts += ["", f"## scomp {name} --help", "", "```text", sp.format_help().rstrip(), "```"]
    return "\n".join(parts) + "\n"


def main(argv: list[str] | None = None) -> int:
    """The command; every way it ends maps to one exit status (scomp.util.signals, docs/promises.md)."""
    from scomp.util.signals import guarded
    from tb.tools.progress import QUIET, configure_logging
    args = _parser().parse_args(argv)
    configure_logging(QUIET if args.quiet else min(args.verbose or 0, 1))
    return guarded(f"scomp {args.cmd}", lambda: _commands()[args.cmd](args))


if __name__ == "__main__":
    sys.exit(main())
