"""The ``scomp`` command line itself (tb/cli.py, tb/tools/args.py): help with
defaults, --version, choices, one spelling per flag, -q/-v, docs/cli.md,
progress (tb/tools/progress.py) and the optional Dask extra."""
from __future__ import annotations

import argparse
import io
import subprocess
import sys
import time

import pytest

from scomp import ROOT
from tb import cli
from tb.tools import args as A
from tb.tools import progress as P

SWITCHES = (argparse._StoreTrueAction, argparse._CountAction, argparse._HelpAction, argparse._VersionAction)


def _subparsers() -> dict[str, argparse.ArgumentParser]:
    p = cli._parser()
    return next(a for a in p._actions if isinstance(a, argparse._SubParsersAction)).choices


def _scomp(*argv: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "tb.cli", *argv], capture_output=True, text=True,
                          cwd=kw.pop("cwd", ROOT), timeout=120, **kw)


def test_docs_cli_md_is_the_live_help():
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "cli_doc.py"), "--check"], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr + " (run tools/cli_doc.py)"
    doc = (ROOT / "docs" / "cli.md").read_text()
    for name in _subparsers():
        assert f"## scomp {name} --help" in doc


def test_every_option_has_help_showing_its_default():
    for name, sp in _subparsers().items():
        for act in sp._actions:
            if not act.option_strings or isinstance(act, SWITCHES) or act.required:
                continue
            assert act.help, f"scomp {name} {act.option_strings[0]}: no help"
            shown = A.HelpFormatter(f"scomp {name}")._get_help_string(act)
            assert "default" in shown, f"scomp {name} {act.option_strings[0]}: the help names no default"


def test_the_same_flag_is_spelled_and_checked_the_same_everywhere():
    seen: dict[str, tuple] = {}
    for name, sp in _subparsers().items():
        for act in sp._actions:
            for flag in act.option_strings:
                if flag in ("-h", "--help", "-o", "--output", "--switches", "--out", "--waves"):
                    continue                  # --out: a folder or a file; --switches: 16 or 18 bits;
                                              # run --waves FILE, sim --waves FORMAT (docs/cli.md)
                key = (act.dest, act.metavar, getattr(act.type, "__name__", act.type),
                       tuple(act.choices or ()) if flag != "--engine" else None)
                seen.setdefault(flag, key)
                assert seen[flag] == key, f"{flag} differs in scomp {name}: {key} vs {seen[flag]}"
    for flag in ("--seed", "--board", "--clk-hz", "--engine", "--jobs", "--firmware", "-q", "-v"):
        assert flag in seen
    assert A.BOARDS == __import__("scomp.iss.devices", fromlist=["PROFILES"]).PROFILES


def test_version_and_a_bad_choice():
    r = _scomp("--version")
    from importlib.metadata import version
    assert r.returncode == 0 and r.stdout.strip() == f"scomp {version('scomp-amigobot')}"
    r = _scomp("sim", "--course", "demo", "--board", "de2")
    assert r.returncode == 2 and "choose from 'course', 'seed', 'seed-fixed'" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_quiet_and_verbose_before_or_after_the_subcommand():
    p = cli._parser()
    assert p.parse_args(["-q", "gen-vhdl"]).quiet and p.parse_args(["gen-vhdl", "-q"]).quiet
    assert not p.parse_args(["gen-vhdl"]).quiet and p.parse_args(["gen-vhdl"]).verbose == 0
    assert p.parse_args(["-v", "gen-vhdl"]).verbose == 1 and p.parse_args(["gen-vhdl", "-v"]).verbose == 1
    r = _scomp("gen-vhdl", "--check")
    assert r.returncode == 0 and r.stdout == "" and r.stderr == ""
    r = _scomp("-q", "run", str(ROOT / "firmware" / "wallfollow.asm"), "--max-cycles", "10")
    assert r.returncode == 0 and r.stderr == "", r.stderr


def test_bench_is_a_subcommand_with_its_flags():
    flags = {f for a in _subparsers()["bench"]._actions for f in a.option_strings}
    assert {"--out", "--clk-hz", "--firmware", "--bare-s", "--skip-iss-sim", "--repeats",
            "--skip-verilator", "--skip-12m5"} <= flags
    make = (ROOT / "Makefile").read_text()
    assert "$(SCOMP) bench" in make


def test_dask_missing_is_one_clear_line(monkeypatch):
    from scomp.util.errors import UserError
    from tb.tools import batch_jobs
    monkeypatch.setitem(sys.modules, "dask.distributed", None)       # as if not installed
    monkeypatch.setitem(sys.modules, "dask", None)
    with pytest.raises(UserError, match=r"\.\[cluster\]"):
        batch_jobs._dask_client("local", 1)


# ------------------------------------------------------------------ progress
def test_plain_progress_lines_when_not_a_terminal():
    out = io.StringIO()
    n = [0.0]
    with P.Progress("sim Right Wall", 240, "s robot time", decimals=1, poll=lambda: n[0], stream=out,
                    enabled=True, plain_every_s=0.3) as bar:
        for _ in range(10):
            n[0] += 12.0
            time.sleep(0.1)
        assert bar._bar is None                      # no tqdm bar on a StringIO
    lines = out.getvalue().splitlines()
    assert 2 <= len(lines) <= 5, lines
    first = lines[0]
    assert first.startswith("sim Right Wall: ") and "/240 s robot time, 0:0" in first
    assert " elapsed, ETA " in first


def test_no_progress_when_quiet():
    out = io.StringIO()
    P.configure_logging(P.QUIET)
    try:
        with P.Progress("batch", 3, "jobs", stream=out, plain_every_s=0.01) as bar:
            bar.advance()
            time.sleep(0.1)
    finally:
        P.configure_logging(P.NORMAL)
    assert out.getvalue() == ""


def test_hms():
    assert (P.hms(0), P.hms(61.4), P.hms(3725), P.hms(None)) == ("0:00", "1:01", "1:02:05", "?")


def _make_sim_line(*args: str, env: dict[str, str] | None = None) -> list[str]:
    """What `make sim ARGS` runs (the scomp command replaced by echo: nothing simulated)."""
    import os
    import shutil
    if not shutil.which("make") or not (ROOT / ".venv" / "bin" / "python").exists():
        pytest.skip("no make or no .venv (make setup)")
    proc = subprocess.run(["make", "-s", "sim", "SCOMP=echo scomp", "COURSE=demo", *args], cwd=ROOT,
                          capture_output=True, text=True, env={**os.environ, **(env or {})}, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.strip().splitlines()


def test_make_sim_defaults_to_verilator_at_the_des_clock_else_says_why():
    from tb.simulators import verilator
    if verilator.unavailable() is None:
        assert _make_sim_line()[-1] == "scomp sim --course demo --clk-hz 12500000 --engine verilator"
        assert _make_sim_line("CLK_HZ=1000000")[-1] == "scomp sim --course demo --clk-hz 1000000 --engine verilator"
    lines = _make_sim_line(env={"SCOMP_NO_VERILATOR": "1"})
    assert lines == ["make sim: GHDL at 100000 Hz, not Verilator at 12.5 MHz: disabled by SCOMP_NO_VERILATOR",
                     "scomp sim --course demo"]
    # an engine or waves asked for: as given, no notice
    assert _make_sim_line("ENGINE=rtl") == ["scomp sim --course demo --engine rtl"]
    assert _make_sim_line("WAVES=1") == ["scomp sim --course demo --waves"]


def test_make_sim_passes_jobs_only_when_given():
    """JOBS= (make test's pytest workers, auto by default) is make sim's --jobs when a number."""
    assert _make_sim_line("ENGINE=rtl") == ["scomp sim --course demo --engine rtl"]
    assert _make_sim_line("ENGINE=rtl", "JOBS=1") == ["scomp sim --course demo --engine rtl --jobs 1"]
    assert _make_sim_line("ENGINE=rtl", "JOBS=auto") == ["scomp sim --course demo --engine rtl"]
