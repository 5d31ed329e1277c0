"""The tools' promises (docs/promises.md) under fuzzing, faults and the known cases.

Three parts:

* **fuzzing** (Hypothesis): random argument lists for every subcommand, and
  mutated assembly sources, course files, robot files and batch files, run
  through ``tb.cli.main`` in this process.  Every case must end with exit
  status 0, 1 or 2 (never 70, an internal error, never an exception), within
  ``HANG_S`` seconds, with no traceback on stderr and with every input file
  byte for byte as it was.
* **faults**: signals at random moments of a run (ISS; the RTL engine in the
  ``simulator_required`` tests), two runs into one folder at once, a full
  disk (``RLIMIT_FSIZE``) and a read-only folder.
* **regressions**: each case of issue #12 as a named test.

The budget: ``ROBUSTNESS_EXAMPLES`` (environment) scales every fuzz test
(default 1 = the make-test share, about 200 cases;
``ROBUSTNESS_EXAMPLES=20 make test`` or
``ROBUSTNESS_EXAMPLES=20 .venv/bin/python -m pytest -p no:xdist tests/system/test_robustness.py``
for a longer run).  ``ROBUSTNESS_HANG_S`` is the bound on one case (default
60 s).  The counts of every fuzz run (cases, refusals, tracebacks, hangs,
inputs changed) are written to ``build/robustness/counts-<pid>.json``.
"""
from __future__ import annotations

import contextlib
import errno
import hashlib
import io
import json
import math
import os
import re
import resource
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from scomp import ROOT

SCALE = max(1, int(os.environ.get("ROBUSTNESS_EXAMPLES", "1") or 1))
HANG_S = float(os.environ.get("ROBUSTNESS_HANG_S", "60") or 60)
COUNTS: Counter = Counter()

_FUZZ = settings(deadline=None, database=None, print_blob=True,
                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                        HealthCheck.data_too_large, HealthCheck.filter_too_much])


def fuzz(n: int) -> settings:
    """Hypothesis settings for ``n`` x ROBUSTNESS_EXAMPLES cases."""
    return settings(_FUZZ, max_examples=n * SCALE)

# Drives straight at speed 40 (enables sonar 5), never halts.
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

# Halts after a few instructions (a bare program for scomp run).
HALTS = """\
        ORG     0
        LOAD    Five
        ADD     Five
        STORE   Sum
Done:   JUMP    Done
Five:   DW      5
Sum:    DW      0
"""

TINY_COURSE = """\
# robustness suite: one short wall, one run, one simulated second
name = "tiny"
description = "one short wall"
time_limit_s = 1

[[walls]]
id = "A"
points_cm = [[0, 0], [60, 0], [120, 0]]

[[runs]]
name = "Right Wall"
side = "right"
follow = "A"
start = { x_cm = 15, y_cm = 30, heading_deg = 0 }
switches = 0x0020
wall_distance_cm = 20
tolerance_cm = 5
"""

BATCH = """\
firmware = ["drive.asm"]
courses = ["tiny.toml"]
seeds = [1, 2]
switches = [0x20]
engine = "iss"
timeout_s = 60
jobs = 1
"""


# ------------------------------------------------------------------ harness
class Hang(BaseException):
    """A case ran past HANG_S."""


def _on_alarm(signum, frame):
    raise Hang()


def call_cli(argv: list[str], timeout: float = HANG_S) -> tuple[int, str, str]:
    """``tb.cli.main(argv)`` in this process: (exit status, stdout, stderr).
    An exception escaping main is returned as status -1 with its traceback
    as stderr; a case past ``timeout`` raises Hang."""
    import traceback

    from tb.cli import main
    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM, signal.SIGALRM)}
    out, err = io.StringIO(), io.StringIO()
    signal.signal(signal.SIGALRM, _on_alarm)
    signal.setitimer(signal.ITIMER_REAL, timeout)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                rc = main(argv)
            except SystemExit as e:            # argparse: --help, a bad flag
                rc = e.code if isinstance(e.code, int) else (0 if e.code is None else 2)
            except Hang:
                raise
            except BaseException:               # what main must never let out
                rc = -1
                err.write(traceback.format_exc())
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        for s, h in saved.items():
            signal.signal(s, h)
    return rc, out.getvalue(), err.getvalue()


def digest(folder: Path) -> dict[str, str]:
    """Every file under ``folder`` and its SHA-256."""
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


OUTPUT_FLAGS = ("-o", "--output", "--listing", "--symbols", "--trace", "--waves")
INPUT_FLAGS = ("--course", "--firmware", "--robot")


def named(argv: list[str], flags: tuple[str, ...]) -> set[str]:
    return {os.path.realpath(argv[i + 1]) for i, a in enumerate(argv[:-1]) if a in flags}


def command_inputs(argv: list[str]) -> set[str]:
    """The files a command reads: the positional source/program/batch file, --course, --firmware, --robot."""
    got = named(argv, INPUT_FLAGS)
    if argv and argv[0] in ("asm", "run", "batch") and len(argv) > 1:
        got.add(os.path.realpath(argv[1]))
    return got


def check_case(kind: str, argv: list[str], inputs: Path, timeout: float = HANG_S) -> tuple[int, str]:
    """Run one fuzz case and assert the promises; count it.  No file under
    ``inputs`` may change except one the command was told to write (an
    output flag) that is not one of its inputs."""
    before = digest(inputs)
    originals = {k: (inputs / k).read_bytes() for k in before}
    COUNTS["cases"] += 1
    COUNTS[f"cases_{kind}"] += 1
    try:
        rc, out, err = call_cli(argv, timeout)
    except Hang:
        COUNTS["hangs"] += 1
        _save_counts()
        pytest.fail(f"hang: scomp {' '.join(argv)[:300]} ran past {timeout:g} s")
    after = digest(inputs)
    may_write = named(argv, OUTPUT_FLAGS)
    if argv[0] == "asm":                     # the default outputs: beside the source or the -o file
        for base in {argv[1]} | named(argv, ("-o",)):
            may_write |= {os.path.realpath(Path(base).with_suffix(x)) for x in (".mif", ".lst", ".sym")}
    may_write -= command_inputs(argv)
    changed = {k for k in before if after.get(k) != before[k]
               and os.path.realpath(inputs / k) not in may_write}
    if changed:
        COUNTS["inputs_changed"] += 1
    for k, data in originals.items():          # what a case was told to overwrite, back for the next case
        if after.get(k) != before[k]:
            (inputs / k).write_bytes(data)
    if rc in (-1, 70) or "Traceback" in err:
        COUNTS["tracebacks"] += 1
    elif rc == 2:
        COUNTS["refusals"] += 1
    else:
        COUNTS[f"exit_{rc}"] += 1
    _save_counts()
    assert not changed, f"input changed ({sorted(changed)}): scomp {argv}"
    assert rc in (0, 1, 2), f"scomp {' '.join(argv)[:300]}: exit {rc}\n{err[-3000:]}"
    assert "Traceback" not in err, err[-3000:]
    if rc == 2:
        assert err.strip(), f"a refusal says why: {argv}"
    return rc, err


def _save_counts() -> None:
    d = ROOT / "build" / "robustness"
    with contextlib.suppress(OSError):
        d.mkdir(parents=True, exist_ok=True)
        (d / f"counts-{os.getpid()}.json").write_text(json.dumps(dict(COUNTS), indent=1, sort_keys=True))


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> Path:
    """The input files every case may name; none of them may ever change."""
    d = tmp_path_factory.mktemp("inputs")
    (d / "drive.asm").write_text(DRIVE)
    (d / "halts.asm").write_text(HALTS)
    (d / "bom.asm").write_bytes(b"\xef\xbb\xbf" + HALTS.encode())
    (d / "tiny.toml").write_text(TINY_COURSE)
    (d / "robot.toml").write_bytes((ROOT / "robot_model" / "amigobot.toml").read_bytes())
    (d / "batch.toml").write_text(BATCH)
    (d / "folder").mkdir()
    from scomp.asm import assemble
    (d / "mif").mkdir()
    (d / "mif" / "halts.mif").write_text(assemble(HALTS, "halts.asm").mif_text())
    return d


@pytest.fixture(autouse=True)
def _crash_logs(tmp_path, monkeypatch):
    """Internal errors of a case log into the test's folder, not build/logs."""
    monkeypatch.setenv("SCOMP_LOG_DIR", str(tmp_path / "logs"))


@contextlib.contextmanager
def fresh_out():
    d = Path(tempfile.mkdtemp(prefix="scomp-rb-out-"))
    try:
        yield d
    finally:
        shutil.rmtree(d, ignore_errors=True)


# ------------------------------------------------------------------ argument fuzzing
NASTY_INTS = ["0", "1", "-1", "10", "0x10", "0b101", "1_000", " 7", "1e3", "", "nan", "inf", "-0",
              "9" * 5000, "0x" + "f" * 400, "65535", "65536", "0xFFFF", "4294967296", "-99999999999",
              "x", "\x00", "١٢"]
NASTY_TEXT = st.text(st.characters(blacklist_categories=("Cs",)), max_size=12)


def _int_arg(valid: st.SearchStrategy) -> st.SearchStrategy:
    return st.one_of(valid.map(str), st.sampled_from(NASTY_INTS), NASTY_TEXT)


def _path_arg(inputs: Path, out: str) -> st.SearchStrategy:
    """A path a user might give: an input, a new file, a folder, a file used
    as a folder, a very long name, a missing or unwritable folder."""
    return st.sampled_from([
        str(inputs / "halts.asm"), str(inputs / "drive.asm"), str(inputs / "tiny.toml"),
        str(inputs / "mif" / "halts.mif"), str(inputs / "robot.toml"), str(inputs / "folder"),
        f"{out}/a.mif", f"{out}/a.lst", f"{out}/a.txt", f"{out}/a.mif", out,
        str(inputs / "halts.asm") + "/x", f"{out}/" + "n" * 300, f"{out}/" + "n" * 300 + "/x",
        f"{out}/no/such/x", "/sys/scomp-rb.txt", "", "-", ".",
    ])


def _flags(draw, table: dict[str, st.SearchStrategy | None]) -> list[str]:
    """Some of ``table``'s flags (None = a switch without a value), shuffled,
    sometimes with junk."""
    names = draw(st.lists(st.sampled_from(sorted(table)), max_size=len(table), unique=True))
    argv: list[str] = []
    for n in names:
        argv.append(n)
        if table[n] is not None:
            argv.append(draw(table[n]))
    if draw(st.integers(0, 9)) == 0:
        argv.insert(draw(st.integers(0, len(argv))), draw(st.sampled_from(["--bogus", "-x", "--", "extra"])))
    return argv


@st.composite
def asm_argv(draw, inputs: Path, out: str) -> list[str]:
    path = _path_arg(inputs, out)
    src = draw(st.sampled_from([str(inputs / "halts.asm"), str(inputs / "bom.asm"),
                                str(inputs / "drive.asm"), str(inputs / "mif" / "halts.mif"),
                                str(inputs / "folder"), f"{out}/missing.asm", "n" * 300 + ".asm"]))
    return ["asm", src] + _flags(draw, {"-o": path, "--listing": path, "--symbols": path,
                                        "--working-encoding": None})


@st.composite
def run_argv(draw, inputs: Path, out: str) -> list[str]:
    prog = draw(st.sampled_from([str(inputs / "halts.asm"), str(inputs / "drive.asm"),
                                 str(inputs / "mif" / "halts.mif"), str(inputs / "bom.asm"),
                                 str(inputs / "tiny.toml"), str(inputs / "folder"), f"{out}/missing.mif"]))
    flags = _flags(draw, {
        "--max-cycles": _int_arg(st.integers(-5, 200_000)),
        "--clk-hz": _int_arg(st.sampled_from([10_000, 20_000, 100_000, 1000, 15, 0, -10])),
        "--switches": _int_arg(st.integers(-2, 0x10001)),
        "--json": None,
        "--trace": _path_arg(inputs, out),
        "--engine": st.sampled_from(["iss", "ISS", "gpu", ""]),
    })
    if "--max-cycles" not in flags:
        flags += ["--max-cycles", "200000"]          # drive.asm never halts: keep the case short
    return ["run", prog] + flags


KEYS = st.one_of(
    st.sampled_from(["KEY3@0.5:0.2,KEY2@1.0", "KEY2@0", "KEY3@nan", "KEY3@inf", "KEY3@-1",
                     "KEY9@1", "KEY3@0.5:0", "KEY3@1e400", "KEY3@" + "9" * 500, "", ",", "KEY@",
                     "KEY3@0.1:-1", "KEY0@0.2"]),
    NASTY_TEXT)


@st.composite
def sim_argv(draw, inputs: Path, out: str) -> list[str]:
    course = draw(st.sampled_from([str(inputs / "tiny.toml")] * 3 + [
        str(inputs / "robot.toml"), str(inputs / "halts.asm"), "no-such-course", f"{out}/none.toml",
        str(inputs / "folder")]))
    flags = _flags(draw, {
        "--firmware": st.sampled_from([str(inputs / "drive.asm"), str(inputs / "mif" / "halts.mif"),
                                       str(inputs / "bom.asm"), str(inputs / "tiny.toml"),
                                       f"{out}/none.asm", str(inputs / "folder")]),
        "--seed": _int_arg(st.integers(-3, 2**33)),
        "--switches": _int_arg(st.integers(-2, 0x40001)),
        "--clk-hz": _int_arg(st.sampled_from([10_000, 100_000, 200_000, 1000, 5, 0])),
        "--engine": st.sampled_from(["iss", "ISS", "x"]),
        "--sonar": st.sampled_from(["ideal", "realistic", "foggy", ""]),
        "--robot": st.sampled_from([str(inputs / "robot.toml"), str(inputs / "tiny.toml"),
                                    f"{out}/none.toml"]),
        "--keys": KEYS,
        "--run": st.sampled_from(["Right Wall", "Left Wall", ""]),
        "--out": st.sampled_from([f"{out}/sim", f"{out}/sim", str(inputs / "halts.asm"),
                                  f"{out}/" + "n" * 300, "/sys/scomp-rb", f"{out}/a/b/c"]),
        "--json": None,
    })
    if "--out" not in flags:
        flags += ["--out", f"{out}/sim"]
    return ["sim", "--course", course, "--engine", "iss", "--quiet"] + flags


@pytest.mark.parametrize("make, n", [(asm_argv, 40), (run_argv, 30), (sim_argv, 12)],
                         ids=["asm", "run", "sim"])
def test_fuzz_arguments(inputs, make, n):
    """Random flags and values: exit 0/1/2 only, no traceback, no hang, no input changed."""
    with fresh_out() as out:
        @fuzz(n)
        @given(data=st.data())
        def case(data):
            argv = data.draw(make(inputs, str(out)))
            rc, err = check_case(argv[0], argv, inputs)
            if rc == 2 and argv[0] in ("asm", "run"):
                # a refusal writes nothing: no file but the folders a case may make
                made = [p for p in out.rglob("*") if p.is_file() and p.name.startswith(".")]
                assert not made, f"temporary files left: {made}"
        case()


# ------------------------------------------------------------------ file fuzzing
NASTY_VALUES = ["nan", "inf", "-inf", "-1", "0", "1e308", "-1e308", "1e-300", "99999999999999999999999",
                '"x"', "true", "[]", "{}", "0.0001", "-0.0", "3"]


@st.composite
def mutated(draw, text: str) -> str:
    """``text`` with 1..3 mutations: a number replaced by a nasty value, a line
    deleted, duplicated or replaced by junk, a byte order mark, a cut."""
    lines = text.splitlines(keepends=True)
    for _ in range(draw(st.integers(1, 3))):
        op = draw(st.sampled_from(["number", "number", "number", "delete", "dup", "junk", "bom", "cut"]))
        i = draw(st.integers(0, max(0, len(lines) - 1)))
        if not lines:
            break
        if op == "number":
            nums = list(re.finditer(r"(?<![\w.])-?\d+(\.\d+)?(e-?\d+)?(?![\w.])", lines[i]))
            if nums:
                m = nums[draw(st.integers(0, len(nums) - 1))]
                lines[i] = lines[i][:m.start()] + draw(st.sampled_from(NASTY_VALUES)) + lines[i][m.end():]
        elif op == "delete":
            del lines[i]
        elif op == "dup":
            lines.insert(i, lines[i])
        elif op == "junk":
            lines[i] = draw(NASTY_TEXT) + "\n"
        elif op == "bom":
            lines[0] = "\ufeff" + lines[0].lstrip("\ufeff")
        elif op == "cut":
            lines = lines[:i]
    return "".join(lines)


def _mutation_case(kind: str, name: str, text: str, argv_of) -> None:
    with fresh_out() as out:
        f = out / "in" / name
        f.parent.mkdir()
        f.write_text(text, encoding="utf-8")
        check_case(kind, argv_of(f, out), f.parent)


@fuzz(25)
@given(data=st.data())
def test_fuzz_sources(inputs, data):
    """Mutated assembly: ``scomp asm`` and a short ``scomp run`` end 0/1/2."""
    text = data.draw(mutated(DRIVE if data.draw(st.booleans()) else HALTS))
    _mutation_case("source", "p.asm", text, lambda f, out: ["asm", str(f), "-o", str(out / "p.mif")])
    _mutation_case("source", "p.asm", text, lambda f, out: ["run", str(f), "--max-cycles", "50000", "--json"])


@fuzz(12)
@given(data=st.data())
def test_fuzz_courses(inputs, data):
    """Mutated course files run (ISS) or are refused naming the file."""
    text = data.draw(mutated(TINY_COURSE))
    _mutation_case("course", "c.toml", text, lambda f, out: [
        "sim", "--engine", "iss", "--quiet", "--course", str(f), "--firmware", str(inputs / "drive.asm"),
        "--out", str(out / "sim")])


ROBOT_TEXT = (ROOT / "robot_model" / "amigobot.toml").read_text()


@fuzz(12)
@given(data=st.data())
def test_fuzz_robot_files(inputs, data):
    """Mutated robot files (ping time, step time, ...) run bounded or are refused."""
    text = data.draw(mutated(ROBOT_TEXT))
    _mutation_case("robot", "r.toml", text, lambda f, out: [
        "sim", "--engine", "iss", "--quiet", "--course", str(inputs / "tiny.toml"),
        "--firmware", str(inputs / "drive.asm"), "--robot", str(f), "--out", str(out / "sim")])


@fuzz(40)
@given(data=st.data())
def test_fuzz_batch_files(inputs, data):
    """Mutated batch files: the plan (every check before the first job) is a
    list of jobs or one UserError naming the file, nothing else."""
    import argparse

    from scomp.errors import UserError
    from tb.tools import batch
    text = data.draw(mutated(BATCH))
    with fresh_out() as out:
        f = out / "b.toml"
        f.write_text(text, encoding="utf-8")
        COUNTS["cases"] += 1
        COUNTS["cases_batch"] += 1
        cwd = os.getcwd()
        os.chdir(inputs)                      # the file's relative names, from the caller's folder
        try:
            jobs, n = batch.plan(argparse.Namespace(spec=str(f), firmware=[], course=[], seed=[],
                                                    switches=[], engine="rtl", jobs=0, dask=None,
                                                    out=str(out / "o")))
            COUNTS["exit_0"] += 1
            assert n >= 1 and all(Path(j.firmware).is_absolute() for j in jobs)
            assert all(math.isfinite(j.timeout_s) and j.timeout_s > 0 for j in jobs)
        except UserError as e:
            COUNTS["refusals"] += 1
            assert str(e).startswith(str(f)) or "--" in str(e), str(e)
        except Exception:
            COUNTS["tracebacks"] += 1
            raise
        finally:
            os.chdir(cwd)
            _save_counts()


# ------------------------------------------------------------------ regressions (issue #12)
def _scomp(*argv: str, cwd: Path | str = ROOT, timeout: float = 120, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "tb.cli", *argv], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout, **kw)


@pytest.mark.parametrize("argv", [
    ["asm", "{src}", "-o", "{src}"],
    ["asm", "{src}", "--listing", "{src}"],
    ["asm", "{src}", "--symbols", "{src}"],
    ["run", "{src}", "--trace", "{src}"],
])
def test_output_never_replaces_the_source(tmp_path, argv):
    src = tmp_path / "p.asm"
    src.write_text(HALTS)
    rc, out, err = call_cli([a.format(src=src) for a in argv])
    assert rc == 2 and "refusing to overwrite an input" in err and err.count(str(src)) >= 2, err
    assert src.read_text() == HALTS
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.asm"]


def test_two_outputs_on_one_path_are_refused(tmp_path):
    src = tmp_path / "p.asm"
    src.write_text(HALTS)
    rc, _, err = call_cli(["asm", str(src), "-o", str(tmp_path / "x.mif"), "--listing", str(tmp_path / "x.mif")])
    assert rc == 2 and "-o and --listing are the same file" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.asm"]


def test_outputs_get_umask_permissions(tmp_path):
    src = tmp_path / "p.asm"
    src.write_text(HALTS)
    old = os.umask(0o022)
    try:
        assert call_cli(["asm", str(src)])[0] == 0
        assert call_cli(["run", str(src), "--trace", str(tmp_path / "t.txt")])[0] == 0
    finally:
        os.umask(old)
    for name in ("p.mif", "p.lst", "p.sym", "t.txt"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o644, name


def test_bom_in_a_source_is_not_a_label(tmp_path):
    src = tmp_path / "p.asm"
    src.write_bytes(b"\xef\xbb\xbf" + HALTS.encode())
    rc, _, err = call_cli(["asm", str(src)])
    assert rc == 0, err
    from scomp.asm import assemble
    assert (tmp_path / "p.mif").read_text() == assemble(HALTS, str(src)).mif_text()


def test_bom_in_toml_files(tmp_path):
    from scomp.fileio import read_toml
    f = tmp_path / "b.toml"
    f.write_bytes(b"\xef\xbb\xbf" + BATCH.encode())
    assert read_toml(f)["seeds"] == [1, 2]


def test_robot_file_with_a_tiny_ping_or_step_is_refused(tmp_path, inputs):
    """A robot file whose sonar window (the ping time) or plant step is (nearly)
    zero would never end a run; a huge number would overflow the plant."""
    for key, value in (("window_ms", "1e-300"), ("step_s", "1e-9"), ("step_s", "1e-300"),
                       ("motor_tau_s", "1e308"), ("speed_of_sound_m_s", "1e308")):
        f = tmp_path / f"{key}.toml"
        f.write_text(re.sub(rf"(?m)^{key} = \S+", f"{key} = {value}", ROBOT_TEXT))
        rc, _, err = call_cli(["sim", "--engine", "iss", "--quiet", "--course", str(inputs / "tiny.toml"),
                               "--firmware", str(inputs / "drive.asm"), "--robot", str(f),
                               "--out", str(tmp_path / "o")], timeout=30)
        assert rc == 2 and str(f) in err and key in err, err


def test_course_time_limit_is_bounded(tmp_path, inputs):
    f = tmp_path / "c.toml"
    f.write_text(TINY_COURSE.replace("time_limit_s = 1", "time_limit_s = 1e12"))
    rc, _, err = call_cli(["sim", "--engine", "iss", "--quiet", "--course", str(f),
                           "--firmware", str(inputs / "drive.asm"), "--out", str(tmp_path / "o")], timeout=30)
    assert rc == 2 and "time_limit_s" in err and str(f) in err, err


@pytest.mark.parametrize("argv, says", [
    (["sim", "--course", "demo", "--seed", "-1"], "argument --seed"),
    (["run", "x.asm", "--max-cycles", "9" * 5000], "argument --max-cycles"),
    (["run", "x.asm", "--switches", "0x" + "f" * 3000], "argument --switches"),
    (["sim", "--course", "demo", "--keys", "KEY3@nan"], "argument --keys"),
    (["sim", "--course", "demo", "--keys", "KEY3@inf:0.2"], "argument --keys"),
    (["sim", "--course", "demo", "--clk-hz", "0"], "argument --clk-hz"),
    (["batch", "--jobs", "-3"], "argument --jobs"),
    (["run", "x.asm", "--bogus"], "unrecognized arguments"),
])
def test_bad_flags_are_one_line(argv, says):
    rc, out, err = call_cli(argv)
    assert rc == 2 and says in err and len(err.strip().splitlines()) == 1 and len(err) < 300, err


def test_out_that_is_a_file(tmp_path, inputs):
    f = tmp_path / "file"
    f.write_text("keep")
    rc, _, err = call_cli(["sim", "--engine", "iss", "--quiet", "--course", str(inputs / "tiny.toml"),
                           "--firmware", str(inputs / "drive.asm"), "--out", str(f)])
    assert rc == 2 and str(f) in err and "Traceback" not in err, err
    assert f.read_text() == "keep"


def test_very_long_name(tmp_path):
    src = tmp_path / "p.asm"
    src.write_text(HALTS)
    rc, _, err = call_cli(["asm", str(src), "-o", str(tmp_path / ("n" * 300 + ".mif"))])
    assert rc == 2 and "file name too long" in err, err


def test_full_disk(tmp_path):
    """A file-size limit (as a full disk): exit 2 naming the file, no half
    file, the previous outputs intact."""
    src = tmp_path / "p.asm"
    src.write_text(HALTS + "".join(f"        DW {i}\n" for i in range(900)))
    (tmp_path / "p.mif").write_text("old\n")

    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))
    p = subprocess.run([sys.executable, "-m", "tb.cli", "asm", str(src)], cwd=ROOT, capture_output=True,
                       text=True, timeout=60, preexec_fn=limit)
    assert p.returncode == 2 and "p." in p.stderr and "Traceback" not in p.stderr, p.stderr
    assert (tmp_path / "p.mif").read_text() == "old\n"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["p.asm", "p.mif"]


def test_read_only_folder(tmp_path, monkeypatch):
    """A folder that refuses new files (EROFS injected: the tests may run as root)."""
    src = tmp_path / "p.asm"
    src.write_text(HALTS)
    real = tempfile.mkstemp

    def refuse(*a, **kw):
        raise OSError(errno.EROFS, "Read-only file system", kw.get("dir"))
    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    rc, _, err = call_cli(["asm", str(src), "-o", str(tmp_path / "x.mif")])
    rc2, _, err2 = call_cli(["run", str(src), "--trace", str(tmp_path / "t.txt")])
    monkeypatch.setattr(tempfile, "mkstemp", real)
    assert rc == 2 and "Read-only file system" in err and "x.mif" in err, err
    assert rc2 == 2 and "Read-only file system" in err2 and "t.txt" in err2, err2
    assert sorted(x.name for x in tmp_path.iterdir()) == ["p.asm"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root can write anywhere")
def test_read_only_folder_for_real(tmp_path):
    src = tmp_path / "p.asm"
    src.write_text(HALTS)
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        p = _scomp("asm", str(src), "-o", str(ro / "x.mif"))
        assert p.returncode == 2 and str(ro) in p.stderr, p.stderr
    finally:
        ro.chmod(0o755)


def test_closed_stdout_pipe(tmp_path):
    src = tmp_path / "p.asm"
    src.write_text(HALTS)
    p = subprocess.run(f"'{sys.executable}' -m tb.cli run '{src}' --json | head -c 10 >/dev/null; "
                       "echo ${{PIPESTATUS[0]}} >&2".replace("{{", "{").replace("}}", "}"),
                       shell=True, executable="/bin/bash", cwd=ROOT, capture_output=True, text=True,
                       timeout=60)
    assert "Traceback" not in p.stderr
    assert p.stderr.strip().splitlines()[-1] in ("0", "141"), p.stderr


def test_result_json_is_strict_json():
    from scomp.fileio import finite_json, json_text
    text = json_text({"a": math.nan, "b": [math.inf, -math.inf, 1.5], "c": {"d": (math.nan,)}})

    def no_constants(name):
        raise AssertionError(f"{name} in JSON")
    assert json.loads(text, parse_constant=no_constants) == {"a": None, "b": [None, None, 1.5],
                                                             "c": {"d": [None]}}
    assert finite_json(1.0) == 1.0


def _bad_batch(tmp_path, body: str) -> str:
    f = tmp_path / "b.toml"
    f.write_text(body)
    rc, _, err = call_cli(["batch", str(f), "--out", str(tmp_path / "o")])
    assert rc == 2 and str(f) in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "o").exists()             # refused before the first job
    return err


@pytest.mark.parametrize("body, key", [
    ("seeds = [-1]\n", "seeds"), ("seeds = [1.5]\n", "seeds"), ("switches = [300000]\n", "switches"),
    ("timeout_s = nan\n", "timeout_s"), ("timeout_s = inf\n", "timeout_s"), ("timeout_s = -1\n", "timeout_s"),
    ("jobs = -1\n", "jobs"), ("jobs = 1.5\n", "jobs"), ('engine = "gpu"\n', "engine"),
    ("firmware = [3]\n", "firmware"), ('firmware = ["nosuch.asm"]\n', "firmware"),
    ('courses = ["nosuch"]\n', "courses"), ("courses = 3\n", "courses"),
])
def test_bad_batch_values_are_refused_up_front(tmp_path, body, key):
    err = _bad_batch(tmp_path, body)
    assert key in err or "nosuch" in err, err


def test_batch_ranks_failed_firmware_last():
    from tb.tools.batch import rank
    rows = [{"firmware": "broken", "outcome": "error", "error": "did not assemble"},
            {"firmware": "ran", "outcome": "timeout", "completeness_pct": 0.0, "accuracy_pct": 0.0,
             "time_s": None}]
    assert [t["firmware"] for t in rank(rows)] == ["ran", "broken"]
    assert [t["firmware"] for t in rank(rows[::-1])] == ["ran", "broken"]


def test_batch_relative_paths_and_exit_status(tmp_path):
    """Relative names resolve against the caller's folder; every job failing is exit 1."""
    (tmp_path / "broken.asm").write_text("Start: LOAD Nowhere\n")
    (tmp_path / "tiny.toml").write_text(TINY_COURSE)
    p = _scomp("batch", "--engine", "iss", "--jobs", "2", "--firmware", "broken.asm",
               "--course", "tiny.toml", "--seed", "1", "2", "--out", "o", cwd=tmp_path, timeout=300)
    assert p.returncode == 1 and "2 of 2 jobs failed" in p.stderr, p.stderr
    assert "Traceback" not in p.stderr
    assert (tmp_path / "o" / "summary.csv").is_file()
    assert "Nowhere" in (tmp_path / "o" / "summary.md").read_text()


# ------------------------------------------------------------------ faults
#: the firmware of the long runs: it follows the wall (no stall, no collision) until the time limit
LONG_FW = str(ROOT / "firmware" / "wallfollow.asm")


def _sim_cmd(inputs: Path, out: Path, engine: str = "iss", course: str | None = None) -> list[str]:
    return [sys.executable, "-m", "tb.cli", "sim", "--engine", engine, "--quiet",
            "--course", course or str(inputs / "tiny.toml"),
            "--firmware", LONG_FW if course else str(inputs / "drive.asm"), "--out", str(out)]


def _long_course(inputs: Path, seconds: float) -> str:
    """The tiny course with a 60 m last section and a time limit of ``seconds``:
    LONG_FW follows it (progress: no stall) until the time limit."""
    f = inputs.parent / f"long{seconds:g}.toml"
    if not f.exists():
        f.write_text(TINY_COURSE.replace("time_limit_s = 1", f"time_limit_s = {seconds:g}")
                     .replace("[120, 0]]", "[6000, 0]]"))
    return str(f)


def _descendants(pid: int) -> list[int]:
    """Every process whose ancestry reaches ``pid`` (from /proc)."""
    parent: dict[int, int] = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                parent[int(d.name)] = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                pass
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        kids = [c for c, pp in parent.items() if pp == p]
        out += kids
        todo += kids
    return out


def _wait_for(pred, timeout: float) -> bool:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if pred():
            return True
        time.sleep(0.05)
    return False


def test_concurrent_runs_into_one_folder(inputs, tmp_path):
    """Two runs into one --out at once: the second is refused naming the
    folder, before it writes anything; the folder's files stay the first
    run's (here ended by SIGTERM: its aborted result, seed 7), 0644, no lock
    or temporary file left."""
    out = tmp_path / "out"
    cmd = _sim_cmd(inputs, out, course=_long_course(inputs, 300))
    a = subprocess.Popen(cmd + ["--seed", "7"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: os.umask(0o022))
    try:
        assert _wait_for(lambda: any(out.rglob(".lock")), 60), "the first run never took its folder"
        b = subprocess.run(cmd + ["--seed", "8"], cwd=ROOT, capture_output=True, text=True, timeout=120)
        a.send_signal(signal.SIGTERM)
        a_out, a_err = a.communicate(timeout=60)
    finally:
        if a.poll() is None:
            a.kill()
    assert b.returncode == 2 and "in use by another run" in b.stderr and str(out) in b.stderr, b.stderr
    assert a.returncode == 143, a_err
    res = json.loads((out / "tiny" / "Right_Wall" / "result.json").read_text())
    assert res["seed"] == 7 and res["outcome"] == "aborted"
    files = [f for f in (out / "tiny").rglob("*") if f.is_file()]
    assert files and all(stat.S_IMODE(f.stat().st_mode) == 0o644 for f in files), \
        {f.name: oct(f.stat().st_mode) for f in files}
    assert not list(out.rglob(".lock")) and not list(out.rglob("*.tmp"))


@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_signal_during_an_iss_run(inputs, tmp_path, sig, code):
    """A signal at a random moment of a run: the exit status, within 2 s, and an
    ``aborted`` result.json in place of the previous run's result."""
    import random
    out = tmp_path / "out"
    cmd = _sim_cmd(inputs, out, course=_long_course(inputs, 300))
    res = out / "tiny" / "Right_Wall" / "result.json"
    res.parent.mkdir(parents=True)
    res.write_text('{"outcome": "finished", "note": "the previous run"}')
    p = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert _wait_for(lambda: not res.exists() or "previous" not in res.read_text(), 60)
    time.sleep(random.uniform(0.0, 1.0))
    t0 = time.monotonic()
    p.send_signal(sig)
    _, err = p.communicate(timeout=30)
    assert p.returncode == code, err
    assert time.monotonic() - t0 < 2.5
    assert "Traceback" not in err
    assert json.loads(res.read_text())["outcome"] == "aborted"


@pytest.mark.simulator_required
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_during_an_rtl_run(inputs, tmp_path, sig, code):
    """SIGINT/SIGTERM to the Python process alone (as ``kill`` or a supervisor
    does) at a random moment while GHDL simulates: the whole tree ends within
    2 s, no simulator is left, no temporary folder, an aborted result."""
    import random
    out = tmp_path / "out"
    cmd = _sim_cmd(inputs, out, engine="rtl", course=_long_course(inputs, 300))
    tmp = Path(tempfile.mkdtemp(prefix="rb-"))            # its own TMPDIR (short: a socket path lives there)
    env = dict(os.environ, TMPDIR=str(tmp))
    p = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        assert _wait_for(lambda: len(_descendants(p.pid)) > 0 and (out / "tiny").exists(), 300)
        time.sleep(random.uniform(1.0, 4.0))
        tree = _descendants(p.pid)
        t0 = time.monotonic()
        os.kill(p.pid, sig)
        _, err = p.communicate(timeout=30)
        took = time.monotonic() - t0
    finally:
        if p.poll() is None:
            p.kill()
        left = sorted(x.name for x in tmp.iterdir())
        shutil.rmtree(tmp, ignore_errors=True)
    assert p.returncode == code, err[-2000:]
    assert took < 2.5, took
    assert "Traceback" not in err
    assert _wait_for(lambda: not any(Path(f"/proc/{c}").exists() for c in tree), 2.0), "a child outlived the run"
    assert not left, f"temporary files left: {left}"
    res = out / "tiny" / "Right_Wall" / "result.json"
    assert json.loads(res.read_text())["outcome"] == "aborted"


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130)])
def test_signal_during_a_batch(inputs, tmp_path, sig, code):
    """SIGINT to the batch's main process alone: every job's process group is
    ended, the summary is written with the unfinished jobs ``aborted``."""
    out = tmp_path / "o"
    p = subprocess.Popen([sys.executable, "-m", "tb.cli", "batch", "--engine", "iss", "--jobs", "2",
                          "--firmware", LONG_FW, "--course", _long_course(inputs, 300),
                          "--seed", "1", "2", "3", "--out", str(out)],
                         cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert _wait_for(lambda: len(_descendants(p.pid)) >= 2 and len(list(out.glob("job*/tiny"))) >= 2, 120)
        time.sleep(0.5)
        tree = _descendants(p.pid)
        t0 = time.monotonic()
        p.send_signal(sig)
        _, err = p.communicate(timeout=30)
        took = time.monotonic() - t0
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == code, err[-2000:]
    assert took < 4.0, took
    assert "Traceback" not in err
    assert _wait_for(lambda: not any(Path(f"/proc/{c}").exists() for c in tree), 2.0), "a job outlived the batch"
    text = (out / "summary.csv").read_text()
    assert text.count("aborted") == 3, text


@pytest.mark.parametrize("cmd", ["batch", "compare"])
def test_a_busy_out_folder_is_refused(inputs, tmp_path, cmd):
    """A batch's or a comparison's --out held by another run: refused at once, nothing run."""
    from scomp.fileio import FolderLock
    out = tmp_path / "o"
    argv = {"batch": ["batch", "--engine", "iss", "--firmware", str(inputs / "drive.asm"),
                      "--course", str(inputs / "tiny.toml"), "--out", str(out)],
            "compare": ["compare", "--engine", "iss", "--out", str(out)]}[cmd]
    with FolderLock(out):
        (out / "summary.md").write_text("the other run's\n")
        rc, _, err = call_cli(argv, timeout=30)
    assert rc == 2 and "in use by another run" in err and str(out) in err, err
    assert sorted(p.name for p in out.iterdir()) == ["summary.md"]


def test_signal_during_a_comparison(inputs, tmp_path):
    """SIGTERM to ``scomp compare``'s main process alone: its worker processes
    end with it (not after their runs), exit 143."""
    courses = tmp_path / "courses"
    courses.mkdir()
    shutil.copy(_long_course(inputs, 300), courses / "tiny.toml")
    out = tmp_path / "o"
    code = ("import argparse, sys\n"
            "from scomp.signals import guarded\n"
            "from tb.tools.compare import cli_compare\n"
            f"a = argparse.Namespace(out={str(out)!r}, engine='iss', courses_dir=__import__('pathlib').Path({str(courses)!r}))\n"
            "sys.exit(guarded('scomp compare', lambda: cli_compare(a)))\n")
    env = dict(os.environ, COMPARE_JOBS="2")
    p = subprocess.Popen([sys.executable, "-c", code], cwd=ROOT, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=env)
    try:
        assert _wait_for(lambda: len(list(out.glob("runs/*/*/tiny/*"))) >= 2, 120), "no run started"
        time.sleep(0.5)
        tree = _descendants(p.pid)
        t0 = time.monotonic()
        p.send_signal(signal.SIGTERM)
        _, err = p.communicate(timeout=30)
        took = time.monotonic() - t0
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 143, err[-2000:]
    assert took < 6.0, took                  # workers: SIGTERM, up to 2 s grace, SIGKILL (a loaded machine)
    assert "Traceback" not in err, err[-2000:]
    assert _wait_for(lambda: not any(Path(f"/proc/{c}").exists() for c in tree), 2.0), "a worker outlived it"


def test_a_batch_job_past_its_time_out_ends_with_its_tree(inputs, tmp_path):
    """A job still running at its time-out: SIGTERM to its process group (an
    aborted result), SIGKILL after the grace; nothing of it is left running."""
    from tb.tools import batch
    job = batch.Job(0, LONG_FW, _long_course(inputs, 300), 1, None, "iss",
                    str(tmp_path / "o"), timeout_s=8.0)
    before = set(_descendants(os.getpid()))      # what earlier tests of this worker left (not the job's)
    t0 = time.monotonic()
    rows = batch.run_job(job)
    took = time.monotonic() - t0
    assert len(rows) == 1 and rows[0]["outcome"] == "error" and "hung" in rows[0]["error"], rows
    assert took < 8.0 + batch.KILL_GRACE_S + 3.0, took
    left = lambda: set(_descendants(os.getpid())) - before          # noqa: E731
    assert _wait_for(lambda: not left(), 2.0), f"a process of the job outlived its time-out: {left()}"
    res = tmp_path / "o" / "tiny" / "Right_Wall" / "result.json"
    assert json.loads(res.read_text())["outcome"] == "aborted"
