"""tb/simulators/ghdl.py: what it relies on in cocotb's runner, checked so that a cocotb
upgrade that changes it fails here, loudly, and not as a wrong bench somewhere else."""
from __future__ import annotations

import gzip
import os
from pathlib import Path

import pytest

from tb.simulators import ghdl

from tests.hdl.results import outcomes


def test_cocotb_is_the_tested_minor() -> None:
    """pyproject.toml pins cocotb to 2.1.x; ghdl.py is written against that runner."""
    import cocotb

    assert cocotb.__version__.startswith("2.1."), (
        f"cocotb {cocotb.__version__}: tb/simulators/ghdl.py (runner_test, test_args, plusargs) "
        "was tested on 2.1; re-run tests/hdl/ and move the pin in pyproject.toml")


def test_runner_test_is_public_api() -> None:
    """runner.test takes every keyword ghdl.run passes (a rename in cocotb fails here)."""
    import inspect

    from cocotb_tools.runner import get_runner

    names = set(inspect.signature(get_runner("ghdl").test).parameters)
    assert {"hdl_toplevel", "hdl_toplevel_lang", "test_module", "testcase", "test_filter", "test_args",
            "plusargs", "parameters", "extra_env", "build_dir", "test_dir", "results_xml", "log_file"} <= names


def test_bench_variables_leave_os_environ_only_during_the_run(monkeypatch) -> None:
    monkeypatch.setenv("BOARD_PROFILE", "0")
    seen = {}

    class Runner:
        def test(self, **kwargs):
            seen["during"] = os.environ.get("BOARD_PROFILE")
            seen["extra_env"] = kwargs["extra_env"]
            return Path("results.xml")

    assert ghdl.runner_test(Runner(), {"BOARD_PROFILE": "1"}, extra_env={"BOARD_PROFILE": "1"}) == Path("results.xml")
    assert seen == {"during": None, "extra_env": {"BOARD_PROFILE": "1"}}
    assert os.environ["BOARD_PROFILE"] == "0"



def test_bench_variables_stay_out_while_runs_overlap_in_threads(monkeypatch) -> None:
    """Two runs at once (scomp sim --jobs: a thread each), the first ending first: the
    caller's value stays out of os.environ until the last run ends (no run sees it put
    back under it), then it is back."""
    import threading

    monkeypatch.setenv("BOARD_PROFILE", "0")
    inside = {k: threading.Event() for k in "ab"}
    go = {k: threading.Event() for k in "ab"}
    seen = []

    class Runner:
        def __init__(self, k: str) -> None:
            self.k = k

        def test(self, **kwargs):
            seen.append(os.environ.get("BOARD_PROFILE"))
            inside[self.k].set()
            assert go[self.k].wait(10)
            return Path("results.xml")

    threads = {k: threading.Thread(target=ghdl.runner_test, args=(Runner(k), {"BOARD_PROFILE": "1"}),
                                   kwargs={"extra_env": {"BOARD_PROFILE": "1"}}) for k in "ab"}
    for k in "ab":
        threads[k].start()
        assert inside[k].wait(10)
    go["a"].set()
    threads["a"].join(10)
    assert os.environ.get("BOARD_PROFILE") is None        # b still runs
    go["b"].set()
    threads["b"].join(10)
    assert seen == [None, None]
    assert os.environ["BOARD_PROFILE"] == "0" and not ghdl._HELD


def test_wave_plusargs_by_suffix(tmp_path) -> None:
    assert ghdl.wave_plusargs(tmp_path / "a.fst") == [f"--fst={tmp_path / 'a.fst'}"]
    assert ghdl.wave_plusargs(tmp_path / "a.vcd", tmp_path / "w.opt") == [
        f"--vcd={tmp_path / 'a.vcd'}", f"--read-wave-opt={tmp_path / 'w.opt'}"]
    assert ghdl.wave_plusargs(tmp_path / "a.ghw") == [f"--wave={tmp_path / 'a.ghw'}"]


@pytest.mark.simulator_required
def test_the_bench_env_beats_the_callers(monkeypatch) -> None:
    """BOARD_PROFILE=0 in the caller's environment, profile 1 for this run (generic and the
    bench's variable): the bench must see 1, or its IO map (0x05 answers only off profile 0)
    disagrees with the decoder. cocotb's runner alone lets the caller's value win."""
    monkeypatch.setenv("BOARD_PROFILE", "0")
    ghdl.build("io_decoder", "io_decoder", ghdl.rtl("io_decoder.vhd"), quiet=True)
    xml = ghdl.run("io_decoder", "io_decoder", "tb.benches.io_decoder", parameters={"BOARD_PROFILE": 1},
                   extra_env={"BOARD_PROFILE": "1"}, stop_time="1ms", quiet=True)
    assert outcomes(xml) and set(outcomes(xml).values()) == {"passed"}
    assert os.environ["BOARD_PROFILE"] == "0"


@pytest.mark.simulator_required
def test_waves_fst(tmp_path) -> None:
    """``waves=x.fst`` dumps FST (GHDL's --fst), the format by the file's suffix."""
    ghdl.build("io_decoder", "io_decoder", ghdl.rtl("io_decoder.vhd"), quiet=True)
    fst = tmp_path / "decoder.fst"
    xml = ghdl.run("io_decoder", "io_decoder", "tb.benches.io_decoder", parameters={"BOARD_PROFILE": 2},
                   extra_env={"BOARD_PROFILE": "2"}, stop_time="1ms", waves=fst, quiet=True)
    assert outcomes(xml) and set(outcomes(xml).values()) == {"passed"}
    data = fst.read_bytes()
    # GHDL writes a gzip-wrapped FST (block 254: its length, the inner length, gzip) whose
    # inner file starts with FST's header block (type 0)
    assert data[0] == 254 and int.from_bytes(data[1:9], "big") == len(data) - 1
    inner = gzip.decompress(data[17:])
    assert len(inner) == int.from_bytes(data[9:17], "big") and inner[0] == 0
