"""cocotb bench: the whole board (tb/hdl/board_sim.vhd) with SCOMP running a program.

The program (tests/test_board_sim.py) copies XIO to LEDS and SWITCHES to GLED
forever. Python presses keys and moves switches as a person would (no Python
per clock: one Timer between looks) and checks the LEDs, then the wrapper's
run control: counters sampled on request, KEY0 restarting the program and the
counters, the clock stopping at an instruction boundary and resuming.
"""
from __future__ import annotations

import os

import cocotb
from cocotb.triggers import First, ReadOnly, RisingEdge, Timer

from tb.board_view import read_view

CLK_HZ = int(os.environ["CLK_HZ"])
PERIOD_NS = 1e9 / CLK_HZ


async def clocks(n: int) -> None:
    await Timer(round(n * PERIOD_NS), unit="ns")


async def counters(dut) -> tuple[int, int]:
    """Toggle sample_i and read the published counters one clock later."""
    dut.sample_i.value = 1 - int(dut.sample_i.value)
    await clocks(1)
    await ReadOnly()
    got = dut.cycles_o.value.to_unsigned(), dut.instructions_o.value.to_unsigned()
    await Timer(1, unit="ns")
    return got


@cocotb.test()
async def keys_switches_leds_and_run_control(dut):
    dut.key_i.value = 0b1111
    dut.sw_i.value = 0
    await clocks(50)
    # XIO -> LEDS: KEY1..KEY3 active low in bits 0..2
    for pressed in (0b000, 0b001, 0b010, 0b100, 0b111):
        dut.key_i.value = 0b1111 & ~(pressed << 1)
        await clocks(40)                  # synchroniser + a few loop turns
        view = read_view(dut)
        assert view["ledr"] == (~pressed) & 0b111, f"KEY3..1 pressed {pressed:03b}: LEDR {view['ledr']:#x}"
    dut.key_i.value = 0b1111
    # SWITCHES -> GLED (bits 7..0)
    for sw in (0x00A5, 0x3FF5A):          # SW17..16 are not on the bus
        dut.sw_i.value = sw
        await clocks(40)
        assert read_view(dut)["ledg"] == sw & 0xFF

    # counters on request: every clock since the first FETCH, 3 instructions = 14 clocks a loop
    c1, i1 = await counters(dut)
    await clocks(1400)
    c2, i2 = await counters(dut)
    assert 1401 <= c2 - c1 <= 1402, (c1, c2)      # the samples are 1401 clocks and 2 ns apart
    assert abs((i2 - i1) - 1400 * 5 / 17) <= 5     # IN, OUT, IN, OUT, JUMP: 3+4+3+4+3 clocks

    # KEY0: reset (LEDs off, counters cleared), released: the program runs again from 0
    dut.key_i.value = 0b1110
    await clocks(10)
    await ReadOnly()
    assert dut.rstn_o.value == 0
    assert dut.ledr_o.value.to_unsigned() == 0 and dut.ledg_o.value.to_unsigned() == 0
    assert dut.pc_o.value.to_unsigned() == 0
    await Timer(1, unit="ns")
    dut.key_i.value = 0b1111
    await clocks(2 + 100)
    c3, _ = await counters(dut)
    assert 95 <= c3 <= 103, c3            # counted from the first FETCH after the reset
    assert read_view(dut)["ledr"] == 0b111

    # stop at an instruction boundary, then resume
    limit = c3 + 500
    dut.stop_cycles_i.value = limit
    dut.stop_en_i.value = 1
    fired = await First(RisingEdge(dut.done_o), Timer(round(2000 * PERIOD_NS), unit="ns"))
    assert isinstance(fired, RisingEdge), "the clock did not stop"
    await ReadOnly()
    assert dut.stopped_o.value == 1 and dut.fetch_o.value == 1
    c4 = dut.cycles_o.value.to_unsigned()
    assert limit <= c4 < limit + 5, (limit, c4)
    pc = dut.pc_o.value.to_unsigned()
    await clocks(100)                     # time passes, the board does not
    await ReadOnly()
    assert dut.pc_o.value.to_unsigned() == pc and dut.cycles_o.value.to_unsigned() == c4
    await Timer(1, unit="ns")
    dut.stop_en_i.value = 0
    await clocks(100)
    c5, _ = await counters(dut)
    assert c5 > c4 + 90 and dut.done_o.value == 0
    await Timer(1, unit="ns")
