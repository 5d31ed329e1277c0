"""Keys, switches, XIO (keys and the robot's DI bits), LEDS, LEDR16/17, GLED (rtl/board_regs.vhd)."""
from __future__ import annotations

import pytest

from tb.simulators import ghdl


@pytest.mark.simulator_required
def test_board_regs_runner():
    ghdl.build("board_regs", "board_regs", ghdl.rtl("board_regs.vhd"), quiet=True)
    ghdl.run("board_regs", "board_regs", "tb.benches.board_regs", stop_time="100ms", quiet=True)
