"""The tools' promises (docs/promises.md) under fuzzing, faults and the known cases.

Three parts, three files (the harness: tests/system/robust_support.py):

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

import math
import os
import re
from pathlib import Path

import pytest
from hypothesis import given, strategies as st

from tests.system.robust_support import (BATCH, COUNTS, DRIVE, HALTS, ROBOT_TEXT, TINY_COURSE,  # noqa: F401
                                         _save_counts, check_case, fresh_out, fuzz)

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
        "--jobs": _int_arg(st.integers(-2, 300)),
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

    from scomp.util.errors import UserError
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


