"""``scomp sim --jobs``: a course's runs at once on the RTL engine (GHDL, 100 kHz, a few
simulated seconds): the same files as one after the other, the course's order in the
table and the ``--json`` lines, waves per run; an interruption or a run's error ends
every run (each an aborted result, no simulator left)."""
from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from scomp import ROOT
from tests.system.cases import course_toml, run
from tests.system.robust_support import LONG_FW, _descendants, _wait_for

pytestmark = pytest.mark.simulator_required

#: result.json's wall-clock figures: this computer's time, never the same twice
WALL_KEYS = ("wall_s", "rtf")
#: the simulator's own files: its log (CPU and wall seconds) and cocotb's results (a time stamp)
SIMULATOR_FILES = ("ghdl.log", ".results.xml", "verilator.log")


def _engines():
    from tb.simulators import verilator
    why = verilator.unavailable()
    return ["rtl", pytest.param("verilator", marks=pytest.mark.skipif(
        why is not None, reason=f"Verilator engine unavailable: {why}"))]


def _course(tmp_path: Path, name: str, limits: tuple[float, float], length_cm: float = 366) -> Path:
    """Two runs on both faces of one straight wall, the first with the longer time limit
    (so at once the second ends first)."""
    f = tmp_path / f"{name}.toml"
    f.write_text(course_toml(name, {"A": [(0, 0), (60, 0), (length_cm, 0)]},
                             [run("Right Wall", "right", 30, time_limit_s=limits[0], wall_distance_cm=20,
                                  tolerance_cm=5),
                              run("Left Wall", "left", -30, time_limit_s=limits[1], wall_distance_cm=20,
                                  tolerance_cm=5)]))
    return f


def _sim(course: Path, out: Path, *extra: str, engine: str = "rtl", timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "tb.cli", "sim", "--course", str(course), "--engine", engine,
                           "--out", str(out), *extra], cwd=ROOT, capture_output=True, text=True, timeout=timeout)


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


def _table_rows(text: str) -> list[str]:
    """The results table's run rows, in their order."""
    table = text[text.index("Results of wall following"):]
    return [line.split("  ")[0] for line in table.splitlines() if line.startswith(("Right Wall", "Left Wall"))]


@pytest.mark.parametrize("engine", _engines())
def test_runs_at_once_write_what_one_after_the_other_writes(tmp_path, engine):
    """Two runs, the first twice as long: --jobs 2 and --jobs 1 write the same files, byte
    for byte (result.json but its wall-clock figures), the table and the --json lines in
    the course's order; at once the short one ends first. (The Verilator engine: its
    ``link`` build, made on the first use, a few minutes, shared with the other tests.)"""
    course = _course(tmp_path, "two", (4.0, 2.0))
    par = _sim(course, tmp_path / "par", "--jobs", "2", "--json", engine=engine)
    seq = _sim(course, tmp_path / "seq", "--jobs", "1", engine=engine)
    assert par.returncode == 0, par.stderr[-3000:]
    assert seq.returncode == 0, seq.stderr[-3000:]
    assert "scomp sim: 2 runs, 2 at a time" in par.stderr
    assert "at a time" not in seq.stderr
    # the Left Wall (2 s) ended before the Right Wall (4 s): they ran at once ...
    ends = [line.split(":")[0] for line in par.stderr.splitlines() if "s wall time); its files:" in line]
    assert ends == ["Left Wall", "Right Wall"], par.stderr[-3000:]
    # ... and the --json lines and the table are in the course's order all the same
    lines = [json.loads(line) for line in par.stdout.splitlines()]
    assert [r["run"] for r in lines] == ["Right Wall", "Left Wall"]
    assert _table_rows(par.stderr) == _table_rows(seq.stdout) == ["Right Wall", "Left Wall"]
    table = seq.stdout[seq.stdout.index("Results of wall following"):]
    assert table in par.stderr                            # the same table, word for word
    for name in ("Right_Wall", "Left_Wall"):
        a, b = _files(tmp_path / "par" / "two" / name), _files(tmp_path / "seq" / "two" / name)
        assert sorted(a) == sorted(b)
        assert {"result.json", "trajectory.csv", "board.log", "path.png", "replay.html"} <= set(a)
        for f in a:
            if f in SIMULATOR_FILES:
                continue
            if f == "result.json":
                ra, rb = json.loads(a[f]), json.loads(b[f])
                assert all(ra.pop(k) is not None and rb.pop(k) is not None for k in WALL_KEYS)
                assert ra == rb, name
                # and the text is the same but for those two lines
                strip = lambda t: [l for l in t.decode().splitlines()           # noqa: E731
                                   if not l.lstrip().startswith(tuple(f'"{k}"' for k in WALL_KEYS))]
                assert strip(a[f]) == strip(b[f]), name
            else:
                assert a[f] == b[f], f"{name}/{f} differs between --jobs 2 and --jobs 1"
    right = json.loads((tmp_path / "par" / "two" / "Right_Wall" / "result.json").read_text())
    left = json.loads((tmp_path / "par" / "two" / "Left_Wall" / "result.json").read_text())
    assert (right["sim_time_s"], left["sim_time_s"]) == (4.0, 2.0) and lines == [right, left]


def test_waves_at_once_each_run_its_own(tmp_path):
    course = _course(tmp_path, "wv", (1.5, 1.0))
    p = _sim(course, tmp_path / "o", "--jobs", "2", "--waves")
    assert p.returncode == 0, p.stderr[-3000:]
    assert "2 at a time" in p.stderr
    for name in ("Right_Wall", "Left_Wall"):
        d = tmp_path / "o" / "wv" / name
        assert (d / "rtl.fst").stat().st_size > 1000, name
        gtkw = (d / "waves.gtkw").read_text()
        assert "rtl.fst" in gtkw and str(tmp_path / "o" / "wv" / ("Left_Wall" if name == "Right_Wall" else "Right_Wall")) not in gtkw
    assert (tmp_path / "o" / "wv" / "Right_Wall" / "rtl.fst").read_bytes() != \
        (tmp_path / "o" / "wv" / "Left_Wall" / "rtl.fst").read_bytes()


def _alive(pid: int) -> bool:
    import psutil
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def _long(tmp_path: Path) -> Path:
    """Two runs of 300 s along a 60 m wall: LONG_FW follows it until the time limit (minutes)."""
    return _course(tmp_path, "long", (300.0, 300.0), length_cm=6000)


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_stops_every_run(tmp_path, sig, code):
    """SIGINT/SIGTERM to the Python process alone while both runs simulate: exit 130/143, each
    run an aborted result.json, no simulator left, no temporary folder."""
    out = tmp_path / "out"
    tmp = Path(tempfile.mkdtemp(prefix="rj-"))            # its own TMPDIR (short: the link sockets live there)
    cmd = [sys.executable, "-m", "tb.cli", "sim", "--course", str(_long(tmp_path)), "--engine", "rtl",
           "--firmware", LONG_FW, "--jobs", "2", "--out", str(out)]
    p = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=dict(os.environ, TMPDIR=str(tmp)))
    try:
        links = lambda: [x for x in tmp.iterdir() if x.name.startswith("scomp-cosim-")]    # noqa: E731
        assert _wait_for(lambda: len(links()) == 2 and len(_descendants(p.pid)) >= 2, 300), \
            "the two runs never started"
        assert _wait_for(lambda: all((out / "long" / n / "ghdl.log").exists() for n in ("Right_Wall", "Left_Wall")), 60)
        tree = _descendants(p.pid)
        os.kill(p.pid, sig)
        _, err = p.communicate(timeout=90)
    finally:
        if p.poll() is None:
            p.kill()
        left = sorted(x.name for x in tmp.iterdir())
        shutil.rmtree(tmp, ignore_errors=True)
    assert p.returncode == code, err[-3000:]
    assert "Traceback" not in err, err[-3000:]
    assert tree and _wait_for(lambda: not any(_alive(c) for c in tree), 10.0), "a simulator outlived the command"
    assert not left, f"temporary files left: {left}"
    for name in ("Right_Wall", "Left_Wall"):
        res = json.loads((out / "long" / name / "result.json").read_text())
        assert res["outcome"] == "aborted" and res["sim_time_s"] < 300, (name, res["sim_time_s"])
        assert (out / "long" / name / "trajectory.csv").is_file()
    assert not list(out.rglob("*.tmp")) and not list(out.rglob(".lock"))


FAILING = """\
import sys, time
from scomp.util.errors import UserError
import tb.tools.sim as sim
real = sim._run_one
def failing(engine, session, *args, **kw):
    if session.run.name == "Left Wall":           # fails while the Right Wall simulates
        time.sleep(3.0)
        raise UserError("Left Wall: an injected failure")
    return real(engine, session, *args, **kw)
sim._run_one = failing
from tb.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_a_failing_run_stops_the_other(tmp_path):
    """One run's error while the other simulates (300 s, minutes): the error is the
    command's (one line, exit 2, as a run alone), the other run is stopped (its aborted
    result), the failed run has no result, no simulator is left."""
    out = tmp_path / "out"
    p = subprocess.Popen([sys.executable, "-c", FAILING, "sim", "--course", str(_long(tmp_path)), "--engine", "rtl",
                          "--firmware", LONG_FW, "--jobs", "2", "--out", str(out)],
                         cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    tree: set[int] = set()
    try:
        t0 = time.monotonic()
        while p.poll() is None and time.monotonic() - t0 < 300:     # every simulator it started
            tree.update(_descendants(p.pid))
            time.sleep(0.1)
        _, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 2, err[-3000:]
    assert "scomp sim: Left Wall: an injected failure" in err and "Traceback" not in err, err[-3000:]
    res = json.loads((out / "long" / "Right_Wall" / "result.json").read_text())
    assert res["outcome"] == "aborted" and res["sim_time_s"] < 300
    assert not (out / "long" / "Left_Wall" / "result.json").exists()
    assert _wait_for(lambda: not any(_alive(c) for c in tree), 10.0), "a simulator outlived the command"
