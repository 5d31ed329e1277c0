"""tb.tools.engines: the one engine registry the commands pick from by name."""
from __future__ import annotations

import re

import pytest

from scomp import ROOT
from scomp.toolchain.asm import assemble
from scomp.util.errors import UserError
from tb.tools import engines
from tb.tools import args as A


def test_every_engine_has_the_interface() -> None:
    assert set(engines.ENGINES) == {"iss", "rtl", "verilator"} and A.ENGINES == engines.NAMES
    for name, e in engines.ENGINES.items():
        assert e.name == name and e.label
        for call in ("run_program", "run_session", "prepare"):
            assert callable(getattr(e, call)), (name, call)
    assert [e.traces for e in engines.ENGINES.values()] == [True, False, False]


def test_an_unknown_engine_names_the_known_ones() -> None:
    with pytest.raises(UserError, match="'gpu': give one of iss, rtl, verilator"):
        engines.get("gpu")


def test_the_iss_engine_is_run_iss() -> None:
    words = assemble("  LOAD One\n  ADD One\nHere: JUMP Here\nOne: DW 1\n").words
    got = engines.get("iss").run_program(words, max_cycles=10_000, clk_hz=100_000, switches=0,
                                         board="seed", phase=7)
    assert got == engines.run_iss(words, 10_000, 100_000, 0, None, board="seed", phase=7)
    assert got["ac"] == 2 and got["halted"]
    with pytest.raises(UserError, match="--waves"):
        engines.get("iss").run_program(words, max_cycles=10, clk_hz=100_000, switches=0, board="seed",
                                       phase=0, waves="x.vcd")


def test_no_command_branches_on_the_engine_name() -> None:
    """The commands ask the registry; none compares the engine's name or guesses keywords."""
    for rel in ("tb/tools/run.py", "tb/tools/sim.py", "tb/tools/compare.py"):
        text = (ROOT / rel).read_text()
        assert not re.search(r"engine\s*(==|!=|in \()", text), rel
        assert "inspect.signature" not in text, rel


def test_sim_runs_at_once_only_where_the_simulator_is_a_process(monkeypatch) -> None:
    """scomp sim --jobs: 0 = one per core, at most the runs; the ISS one at a time."""
    from tb.tools.sim import CONCURRENT_ENGINES, sim_jobs
    monkeypatch.setattr("os.cpu_count", lambda: 2)
    assert CONCURRENT_ENGINES == ("rtl", "verilator") and set(CONCURRENT_ENGINES) <= set(engines.NAMES)
    for e in CONCURRENT_ENGINES:
        assert [sim_jobs(0, e, 2), sim_jobs(0, e, 5), sim_jobs(0, e, 1), sim_jobs(1, e, 2)] == [2, 2, 1, 1]
        assert [sim_jobs(4, e, 3), sim_jobs(4, e, 9), sim_jobs(None, e, 2)] == [3, 4, 2]
    assert [sim_jobs(0, "iss", 2), sim_jobs(4, "iss", 5)] == [1, 1]
    monkeypatch.setattr("os.cpu_count", lambda: None)
    assert sim_jobs(0, "rtl", 2) == 1
