"""cocotb bench: the LCD controller (rtl/slcd.vhd) on tb/hdl/lcd_bench.vhd.

A Python HD44780 (:mod:`tb.hd44780`) watches the same pins as the VHDL
model (woken per pin change, a few per LCD write; the clock is VHDL's). For
each word written through LCD (hex) or LCDA (ASCII_EN) both models must show
the ISS's text (:func:`scomp.devices.lcd_lines`), the Python model must find
the init sequence and, with the faithful timing, every datasheet rule kept,
and the VHDL model must count no violation. $CLK_HZ and $LCD_FAST_SIM are
the bench's generics. Run by tests/test_board_lcd.py.
"""
from __future__ import annotations

import os

import cocotb
from cocotb.triggers import First, ReadOnly, RisingEdge, Timer, ValueChange
from cocotb.utils import get_sim_time

from scomp.devices import LCDA_WORDS, lcd_lines
from tb.hd44780 import HD44780, text_of_bits

CLK_HZ = int(os.environ["CLK_HZ"])
FAST = os.environ.get("LCD_FAST_SIM", "false") == "true"
QUICK = os.environ.get("LCD_QUICK", "0") == "1"     # fewer words (the slow clock rates)


def now_ns() -> int:
    return int(round(get_sim_time("ns")))


async def monitor(dut, model: HD44780) -> None:
    """Feed every pin change to the Python model."""
    pins = (dut.lcd_on_o, dut.lcd_rs_o, dut.lcd_rw_o, dut.lcd_en_o, dut.lcd_data_o)
    while True:
        await ReadOnly()
        t = now_ns()
        model.power(dut.lcd_on_o.value == 1, t)
        data = dut.lcd_data_o.value
        model.pins(t, int(dut.lcd_rs_o.value), int(dut.lcd_rw_o.value), int(dut.lcd_en_o.value),
                   data.to_unsigned() if data.is_resolvable else 0)
        await First(*(ValueChange(p) for p in pins))


def vhdl_lines(dut) -> list[str]:
    return [text_of_bits(dut.line1_o.value.to_unsigned()), text_of_bits(dut.line2_o.value.to_unsigned())]


async def frames(dut, n: int) -> None:
    for _ in range(n):
        await RisingEdge(dut.frame_o)


async def write(dut, word: int, ascii_mode: bool) -> None:
    await RisingEdge(dut.clk_o)
    dut.data_i.value = word
    dut.ascii_i.value = int(ascii_mode)
    dut.wr_i.value = 1
    await RisingEdge(dut.clk_o)
    dut.wr_i.value = 0
    dut.data_i.value = 0xDEAD          # the bus moves on


def check(dut, model: HD44780, want: list[str], what: str) -> None:
    assert model.lines == want, f"{what}: the Python HD44780 shows {model.lines}, want {want}"
    assert vhdl_lines(dut) == want, f"{what}: the VHDL HD44780 shows {vhdl_lines(dut)}, want {want}"
    assert not model.errors, f"{what}: HD44780 rules broken:\n" + "\n".join(model.errors[:10])
    assert dut.violations_o.value.to_unsigned() == 0, f"{what}: the VHDL model counted timing violations"


@cocotb.test()
async def shows_words(dut):
    model = HD44780(check_timing=not FAST)
    dut.wr_i.value = 0
    dut.rstn_i.value = 0
    cocotb.start_soon(monitor(dut, model))
    await RisingEdge(dut.clk_o)
    await RisingEdge(dut.clk_o)
    dut.rstn_i.value = 1
    t_reset = now_ns()

    await frames(dut, 1)
    await ReadOnly()
    t_first_frame = now_ns()
    check(dut, model, lcd_lines(0), "after reset")
    assert model.initialised
    cmds = [w.data for w in model.writes[:8]]
    assert cmds == [0x38, 0x38, 0x38, 0x38, 0x08, 0x01, 0x0C, 0x06], f"init sequence {[hex(c) for c in cmds]}"
    first_write_ms = (model.writes[0].t_ns - t_reset) / 1e6
    dut._log.info("CLK_HZ %d fast=%s: first write %.3f ms after reset, first full text %.3f ms",
                  CLK_HZ, FAST, first_write_ms, (t_first_frame - t_reset) / 1e6)
    if not FAST:
        assert first_write_ms >= 15.0
    await frames(dut, 1)
    await ReadOnly()
    frame_ms = (now_ns() - t_first_frame) / 1e6
    dut._log.info("one full rewrite (34 writes) takes %.3f ms", frame_ms)
    await Timer(1, unit="ns")

    cases: list[tuple[int, bool]] = [(0xBEEF, False), (0x1234, False), (0xA5F0, False)]
    cases += [(code, True) for code in range(len(LCDA_WORDS))]
    cases += [(10, True), (0x0ABC, True), (0xFFFF, True), (0x00FF, False)]
    if QUICK:
        cases = [(0xBEEF, False), (2, True), (0xFFFF, True), (0x00FF, False)]
    for word, ascii_mode in cases:
        await write(dut, word, ascii_mode)
        await frames(dut, 2)          # the text trails the register by at most one rewrite
        await ReadOnly()
        check(dut, model, lcd_lines(word, ascii_mode), f"{'LCDA' if ascii_mode else 'LCD'} {word:#06x}")
        await Timer(1, unit="ns")
    # every write was checked against the rules; the models saw the same number of writes
    assert dut.writes_o.value.to_unsigned() == len(model.writes)
    dut._log.info("%d LCD writes checked, %d rule violations", len(model.writes), len(model.errors))

    # KEY0 reset: the module is powered off and on again, re-initialised, "0000" again
    await RisingEdge(dut.clk_o)
    dut.rstn_i.value = 0
    await RisingEdge(dut.clk_o)
    await RisingEdge(dut.clk_o)
    await ReadOnly()
    assert model.lines == [" " * 16] * 2 == vhdl_lines(dut), "display not dark while the LCD is off"
    await Timer(1, unit="ns")
    dut.rstn_i.value = 1
    await frames(dut, 1)
    await ReadOnly()
    check(dut, model, lcd_lines(0), "after a second reset")
    await Timer(1, unit="ns")
