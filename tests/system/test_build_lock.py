"""The build race of ``scomp compare``/``batch`` fixed at its root: the stamp is
checked inside the build lock (tb/simulators/ghdl.py ``build(stamp=...)``, used
by tb/cosim/run_rtl.py ``build_board``), so two processes that find one design
stale at once both succeed and only one of them compiles it."""
from __future__ import annotations

import multiprocessing as mp
from pathlib import Path

import pytest

TINY = """\
-- a one-register design for the build-lock test
library ieee;
use ieee.std_logic_1164.all;
entity tiny is
  port (clk_i : in std_logic; d_i : in std_logic; q_o : out std_logic);
end entity tiny;
architecture rtl of tiny is
begin
  q_o <= d_i when rising_edge(clk_i);
end architecture rtl;
"""


def _build(build_root: str, src: str, stamp: str, log: str, barrier) -> None:
    """A worker: ghdl.build of the tiny design, each compile noted in ``log``."""
    import os

    import cocotb_tools.runner as runner_mod
    from tb.simulators import ghdl
    ghdl.BUILD = Path(build_root)
    real = runner_mod.get_runner

    def counting(name):
        r = real(name)
        build = r.build

        def noted(*a, **kw):
            with open(log, "a") as fh:
                fh.write(f"{os.getpid()}\n")
            return build(*a, **kw)
        r.build = noted
        return r
    runner_mod.get_runner = counting
    if barrier is not None:
        barrier.wait(30)
    ghdl.build("tiny", "tiny", [Path(src)], quiet=True, stamp=stamp)


def _run_both(tmp_path: Path, stamp: str) -> list[int]:
    ctx = mp.get_context("fork")
    barrier = ctx.Barrier(2)
    src, log = tmp_path / "tiny.vhd", tmp_path / "compiles.txt"
    procs = [ctx.Process(target=_build, args=(str(tmp_path / "build"), str(src), stamp, str(log), barrier))
             for _ in range(2)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(120)
    return [p.exitcode for p in procs]


@pytest.mark.simulator_required
def test_two_concurrent_builds_of_one_design_compile_it_once(tmp_path):
    (tmp_path / "tiny.vhd").write_text(TINY)
    log = tmp_path / "compiles.txt"
    assert _run_both(tmp_path, "sources-1") == [0, 0]           # both succeed
    assert len(log.read_text().split()) == 1                    # one of them compiled
    from tb.simulators import ghdl
    folder = tmp_path / "build" / ghdl.backend() / "tiny"
    assert (folder / ".stamp").read_text() == "sources-1" and any(folder.glob("*.cf"))
    assert _run_both(tmp_path, "sources-1") == [0, 0]           # up to date: nobody compiles
    assert len(log.read_text().split()) == 1
    assert _run_both(tmp_path, "sources-2") == [0, 0]           # the sources changed: one compile
    assert len(log.read_text().split()) == 2
