"""The whole board in board_sim: keys, switches and LEDs through SCOMP; the run controls."""
from __future__ import annotations

import pytest

from scomp.asm import assemble
from scomp.mif import write_mif
from tb import ghdl

PROGRAM = """\
Loop:   IN    3        ; XIO
        OUT   1        ; LEDS
        IN    0        ; SWITCHES
        OUT   7        ; GLED
        JUMP  Loop
"""


@pytest.mark.simulator_required
def test_board_sim_runner(tmp_path):
    from tb.run_rtl import BOARD_BUILD, BOARD_TOP, build_board

    mif = tmp_path / "loop.mif"
    write_mif(mif, assemble(PROGRAM).words)
    build_board()
    clk_hz = 100_000
    ghdl.run(BOARD_BUILD, BOARD_TOP, "tb.cocotb_board_sim",
             parameters={"CLK_HZ": clk_hz, "MEM_INIT_FILE": str(mif)},
             extra_env={"CLK_HZ": str(clk_hz)}, stop_time="2sec",
             results_xml=tmp_path / "results.xml", quiet=True)
