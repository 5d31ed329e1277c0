"""The LCD controller (rtl/slcd.vhd) as built, per board profile, watched by the Python and the VHDL HD44780."""
from __future__ import annotations

import pytest

from tb.simulators import ghdl


@pytest.mark.simulator_required
@pytest.mark.parametrize("profile", [0, 1, 2])
@pytest.mark.parametrize("clk_hz,phase", [(100_000, 0), (100_000, 7_777), (1_000_000, 54_321)])
def test_slcd_runner(profile, clk_hz, phase):
    _run(profile, clk_hz, phase)


@pytest.mark.simulator_required
@pytest.mark.parametrize("profile", [2])
def test_slcd_at_the_de2_clock_runner(profile):
    """The DE2's 12.5 MHz (1250 clocks a tick): the same schedule, the same text."""
    _run(profile, 12_500_000, 1_234_567)


def _run(profile: int, clk_hz: int, phase: int) -> None:
    sources = ghdl.rtl("timebase.vhd", "slcd.vhd", "tb/hd44780_model.vhd", "tb/lcd_bench.vhd")
    ghdl.build("board_lcd", "lcd_bench", sources, quiet=True)
    ghdl.run("board_lcd", "lcd_bench", "tb.benches.slcd",
             parameters={"CLK_HZ": clk_hz, "BOARD_PROFILE": profile, "DIVIDER_PHASE": phase},
             extra_env={"CLK_HZ": str(clk_hz), "BOARD_PROFILE": str(profile)},
             stop_time="5sec", quiet=True)
