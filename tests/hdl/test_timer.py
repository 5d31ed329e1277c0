"""The time base (rtl/timebase.vhd) against the contract's formula, and TIMER (rtl/timer.vhd) on it."""
from __future__ import annotations

import pytest

from tb.simulators import ghdl


@pytest.mark.simulator_required
@pytest.mark.parametrize("clk_hz,phase", [(100_000, 0), (100_000, 9_999), (1_000_000, 0), (1_000_000, 54_321)])
def test_timebase_runner(clk_hz, phase):
    ghdl.build("board_timebase", "timebase", ghdl.rtl("timebase.vhd"), quiet=True)
    ghdl.run("board_timebase", "timebase", "tb.benches.timebase",
             parameters={"CLK_HZ": clk_hz, "DIVIDER_PHASE": phase},
             extra_env={"CLK_HZ": str(clk_hz), "DIVIDER_PHASE": str(phase)}, stop_time="2sec", quiet=True)


@pytest.mark.simulator_required
@pytest.mark.parametrize("phase", [0, 1, 4_999, 5_000, 7_321, 9_999])
def test_timer_runner(phase):
    """Several seeds' phases at 100 kHz: the first tick 0-100 ms after an OUT."""
    clk_hz = 100_000
    sources = ghdl.rtl("timebase.vhd", "timer.vhd", "tb/timer_bench.vhd")
    ghdl.build("board_timer", "timer_bench", sources, quiet=True)
    ghdl.run("board_timer", "timer_bench", "tb.benches.timer",
             parameters={"CLK_HZ": clk_hz, "DIVIDER_PHASE": phase},
             extra_env={"CLK_HZ": str(clk_hz), "DIVIDER_PHASE": str(phase)}, stop_time="20sec", quiet=True)
