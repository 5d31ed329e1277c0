"""The LCD controller (rtl/slcd.vhd) watched by the Python and the VHDL HD44780 models."""
from __future__ import annotations

import pytest

from tb import ghdl


def _lcd(clk_hz: int, fast: bool, quick: bool) -> None:
    sources = ghdl.rtl("slcd.vhd", "tb/hd44780_model.vhd", "tb/lcd_bench.vhd")
    ghdl.build("board_lcd", "lcd_bench", sources, quiet=True)
    flag = "true" if fast else "false"
    ghdl.run("board_lcd", "lcd_bench", "tb.cocotb_board_lcd",
             parameters={"CLK_HZ": clk_hz, "LCD_FAST_SIM": flag},
             extra_env={"CLK_HZ": str(clk_hz), "LCD_FAST_SIM": flag, "LCD_QUICK": "1" if quick else "0"},
             stop_time="2sec", quiet=True)


@pytest.mark.simulator_required
@pytest.mark.parametrize("clk_hz,quick", [(100_000, False), (12_500_000, True), (1_000, True)])
def test_slcd_faithful_timing_runner(clk_hz, quick):
    """The datasheet timing, at the default, the DE2's and a slow clock (tick every clock)."""
    _lcd(clk_hz, fast=False, quick=quick)


@pytest.mark.simulator_required
@pytest.mark.parametrize("clk_hz", [100_000, 12_500_000])
def test_slcd_fast_sim_runner(clk_hz):
    """LCD_FAST_SIM: same text, same init sequence, no waits."""
    _lcd(clk_hz, fast=True, quick=False)
