"""cocotb bench: the DE2's keys, switches, LEDs and the robot's DI lines (rtl/board_regs.vhd).

SWITCHES reads SW15..SW0; XIO reads KEY1..KEY3 (0 = pressed) in bits 0..2, DI0..DI10
in bits 3..13, 0 in bits 15..14; all through a 2-flip-flop synchroniser. KEY0
synchronised is the board reset (and the power-on reset). LEDS -> LEDR15..0, LEDR16 = 0
(power-fail), LEDR17 = 1 (alive); GLED is a 16-bit latch showing bits 8..0 on LEDG8..0.
A write-only device and an unanswered read give 0. Run by tests/hdl/test_board_regs.py.
"""
from __future__ import annotations

import random

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import ReadOnly, RisingEdge, Timer

KEYS_UP = 0b1111
CS = ("cs_switches_i", "cs_leds_i", "cs_xio_i", "cs_gled_i")


async def clocks(dut, n: int) -> None:
    for _ in range(n):
        await RisingEdge(dut.clk_i)


async def bus_read(dut, cs: str | None) -> int:
    """An IN strobe clock with `cs` selected: rdata_o during it."""
    await RisingEdge(dut.clk_i)
    dut.io_write_i.value = 0
    if cs:
        getattr(dut, cs).value = 1
    await ReadOnly()
    got = dut.rdata_o.value.to_unsigned()
    await RisingEdge(dut.clk_i)
    if cs:
        getattr(dut, cs).value = 0
    return got


async def bus_write(dut, cs: str, word: int) -> None:
    """An OUT strobe clock: the device takes the data at its end."""
    await RisingEdge(dut.clk_i)
    dut.io_write_i.value = 1
    dut.io_data_i.value = word
    getattr(dut, cs).value = 1
    await ReadOnly()
    assert dut.rdata_o.value.to_unsigned() == 0, "a device drove the read mux during an OUT"
    await RisingEdge(dut.clk_i)
    getattr(dut, cs).value = 0
    dut.io_write_i.value = 0
    dut.io_data_i.value = 0


async def start(dut, *, power_on: bool = False) -> None:
    for cs in CS:
        getattr(dut, cs).value = 0
    dut.io_write_i.value = 0
    dut.io_data_i.value = 0
    dut.sw_i.value = 0
    dut.di_i.value = 0
    dut.key_i.value = KEYS_UP
    Clock(dut.clk_i, 10, unit="us").start()
    if power_on:
        return
    dut.key_i.value = 0b1110
    await clocks(dut, 3)
    dut.key_i.value = KEYS_UP
    await clocks(dut, 3)
    await ReadOnly()
    assert dut.rstn_o.value == 1
    await Timer(1, unit="ns")


@cocotb.test()
async def power_on_reset(dut):
    """The synchronised KEY0 starts low: a reset for the first clocks, LEDs dark, LEDR17 lit."""
    await start(dut, power_on=True)
    await RisingEdge(dut.clk_i)
    await ReadOnly()
    assert dut.rstn_o.value == 0
    assert dut.ledr_o.value.to_unsigned() == 1 << 17
    assert dut.ledg_o.value.to_unsigned() == 0
    await clocks(dut, 2)
    await ReadOnly()
    assert dut.rstn_o.value == 1
    await Timer(1, unit="ns")


@cocotb.test()
async def switches_and_xio(dut):
    await start(dut)
    rng = random.Random(5)
    for _ in range(20):
        sw = rng.getrandbits(16)
        dut.sw_i.value = sw
        await clocks(dut, 1)
        # one clock after the pins moved the synchroniser still holds the old word
        await clocks(dut, 2)
        assert await bus_read(dut, "cs_switches_i") == sw & 0xFFFF
    for keys in (0b1111, 0b1101, 0b1011, 0b0111, 0b0001):
        for di in (0, 0x7FF, 0x555, 0x001, 0x400):
            dut.key_i.value = keys | 1            # KEY0 stays up
            dut.di_i.value = di
            await clocks(dut, 3)
            want = (keys >> 1) | di << 3
            got = await bus_read(dut, "cs_xio_i")
            assert got == want, f"XIO keys {keys:04b} di {di:#x}: {got:#06x}, want {want:#06x}"
            assert got >> 14 == 0
    # the synchroniser's latency: 2 clocks from the pin to the bus
    dut.sw_i.value = 0
    await clocks(dut, 3)
    await RisingEdge(dut.clk_i)
    dut.sw_i.value = 0xABCD
    await RisingEdge(dut.clk_i)                   # sw_meta takes it
    dut.cs_switches_i.value = 1
    await ReadOnly()
    assert dut.rdata_o.value.to_unsigned() == 0   # sw_sync not yet
    await RisingEdge(dut.clk_i)                   # sw_sync takes it
    await ReadOnly()
    assert dut.rdata_o.value.to_unsigned() == 0xABCD
    await RisingEdge(dut.clk_i)
    dut.cs_switches_i.value = 0


@cocotb.test()
async def leds_gled_and_write_only(dut):
    await start(dut)
    for word in (0xFFFF, 0x1234, 0x8001, 0):
        await bus_write(dut, "cs_leds_i", word)
        await ReadOnly()
        assert dut.ledr_o.value.to_unsigned() == word | 1 << 17, f"LEDS {word:#06x}: {dut.ledr_o.value}"
        await Timer(1, unit="ns")
    for word in (0xFFFF, 0x0100, 0xFE00, 0x00FF, 0x1ABC):
        await bus_write(dut, "cs_gled_i", word)
        await ReadOnly()
        assert dut.ledg_o.value.to_unsigned() == word & 0x1FF, f"GLED {word:#06x}: {dut.ledg_o.value}"
        await Timer(1, unit="ns")
    # write-only devices and no device at all read 0, with the latches full of ones
    await bus_write(dut, "cs_leds_i", 0xFFFF)
    await bus_write(dut, "cs_gled_i", 0xFFFF)
    dut.sw_i.value = 0xFFFF
    await clocks(dut, 3)
    assert await bus_read(dut, "cs_leds_i") == 0
    assert await bus_read(dut, "cs_gled_i") == 0
    assert await bus_read(dut, None) == 0
    await ReadOnly()
    assert dut.rdata_o.value.to_unsigned() == 0
    await Timer(1, unit="ns")


@cocotb.test()
async def key0_resets_the_latches(dut):
    await start(dut)
    await bus_write(dut, "cs_leds_i", 0xBEEF)
    await bus_write(dut, "cs_gled_i", 0x01FF)
    await RisingEdge(dut.clk_i)
    dut.key_i.value = 0b1110
    await RisingEdge(dut.clk_i)                   # key_meta
    await ReadOnly()
    assert dut.rstn_o.value == 1
    await RisingEdge(dut.clk_i)                   # key_sync: rstn_o low from here
    await ReadOnly()
    assert dut.rstn_o.value == 0
    await RisingEdge(dut.clk_i)                   # the latches clear at the first edge in reset
    await ReadOnly()
    assert dut.ledr_o.value.to_unsigned() == 1 << 17
    assert dut.ledg_o.value.to_unsigned() == 0
    await Timer(1, unit="ns")
    dut.key_i.value = KEYS_UP
    await clocks(dut, 3)
    await ReadOnly()
    assert dut.rstn_o.value == 1
    await Timer(1, unit="ns")
