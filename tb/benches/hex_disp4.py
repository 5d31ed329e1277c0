"""cocotb bench: a 4-digit 7-segment group (rtl/hex_disp4.vhd, built from rtl/hex_disp.vhd).

Each digit shows the right segments for all 16 values (checked against the
spec's 16 patterns and the font in :mod:`tb.models.sevenseg` and decoded back to the character), the word is
latched only on the clock that ends an OUT's strobe clock (wr_i), and reset shows "0000".
Run by tests/hdl/test_hex_disp4.py.
"""
from __future__ import annotations

import random

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import ReadOnly, RisingEdge, Timer

from tb.models.sevenseg import decode, pattern_of

DIGITS = ("hex3_o", "hex2_o", "hex1_o", "hex0_o")   # most significant first
#: the spec's patterns of 0..F (hex of the pins, bit 6 = g .. bit 0 = a, active low)
SPEC_PATTERNS = [0x40, 0x79, 0x24, 0x30, 0x19, 0x12, 0x02, 0x78, 0x00, 0x10, 0x08, 0x03, 0x46, 0x21, 0x06, 0x0E]


def shown(dut) -> str:
    return "".join(decode(str(getattr(dut, d).value)) for d in DIGITS)


async def write(dut, word: int) -> None:
    """One OUT: data and chip select for exactly one clock."""
    await RisingEdge(dut.clk_i)
    dut.data_i.value = word
    dut.wr_i.value = 1
    await RisingEdge(dut.clk_i)
    dut.wr_i.value = 0
    dut.data_i.value = word ^ 0xFFFF        # the bus moves on; the digits must not follow
    await ReadOnly()


async def start(dut) -> None:
    Clock(dut.clk_i, 10, unit="ns").start()
    dut.wr_i.value = 0
    dut.data_i.value = 0
    dut.rstn_i.value = 0
    await RisingEdge(dut.clk_i)
    await RisingEdge(dut.clk_i)
    dut.rstn_i.value = 1
    await ReadOnly()


@cocotb.test()
async def all_values_on_every_digit(dut):
    await start(dut)
    assert shown(dut) == "0000", f"after reset: {shown(dut)!r}"
    for k in range(16):
        # digit i (0 = HEX0) shows (k + 5 i) mod 16: over the 16 words every digit sees every value
        nibbles = [(k + 5 * i) % 16 for i in range(4)]
        word = sum(n << (4 * i) for i, n in enumerate(nibbles))
        await write(dut, word)
        for i, n in enumerate(nibbles):
            pins = getattr(dut, f"hex{i}_o").value.to_unsigned()
            assert pins == SPEC_PATTERNS[n] == pattern_of(f"{n:X}"), f"word {word:04X}: HEX{i} pins {pins:07b}, want {pattern_of(f'{n:X}'):07b}"
        assert shown(dut) == f"{word:04X}"
    await Timer(1, unit="ns")


@cocotb.test()
async def latch_only_on_chip_select(dut):
    await start(dut)
    await write(dut, 0xA5C3)
    await Timer(1, unit="ns")
    # data moving without a chip select changes nothing, for many clocks
    for v in (0x1234, 0xFFFF, 0x0000):
        dut.data_i.value = v
        for _ in range(3):
            await RisingEdge(dut.clk_i)
    await ReadOnly()
    assert shown(dut) == "A5C3"
    await Timer(1, unit="ns")
    # the value is taken at the edge that ends the chip-select clock, not before
    await RisingEdge(dut.clk_i)
    dut.data_i.value = 0x0F0F
    dut.wr_i.value = 1
    await ReadOnly()
    assert shown(dut) == "A5C3", "the digits changed before the clock edge"
    await RisingEdge(dut.clk_i)
    dut.wr_i.value = 0
    await ReadOnly()
    assert shown(dut) == "0F0F"
    # random words
    rng = random.Random(2011)
    for _ in range(50):
        w = rng.randrange(0x10000)
        await write(dut, w)
        assert shown(dut) == f"{w:04X}"
    # reset: back to 0000
    await RisingEdge(dut.clk_i)
    dut.rstn_i.value = 0
    await RisingEdge(dut.clk_i)
    dut.rstn_i.value = 1
    await ReadOnly()
    assert shown(dut) == "0000"
    await Timer(1, unit="ns")
