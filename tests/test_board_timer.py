"""TIMER (rtl/timer.vhd): 10 Hz from CLK_HZ, exactly the ISS's formula, cleared by OUT."""
from __future__ import annotations

import pytest

from tb import ghdl


@pytest.mark.simulator_required
@pytest.mark.parametrize("clk_hz", [10, 100_000, 12_500_000])
def test_timer_runner(clk_hz):
    ghdl.build("board_timer", "timer", ghdl.rtl("timer.vhd"), quiet=True)
    ghdl.run("board_timer", "timer", "tb.cocotb_board_timer",
             parameters={"CLK_HZ": clk_hz}, extra_env={"CLK_HZ": str(clk_hz)},
             stop_time=f"{max(2, 70_000 // clk_hz)}sec", quiet=True)
