"""cocotb bench: the DE2's keys, switches and LEDs (rtl/board_regs.vhd).

SWITCHES reads SW15..SW0 and XIO reads KEY1..KEY3 active low in bits 0..2
(bits 15..3 zero), both through a 2-clock synchroniser; KEY0 (synchronised)
is the board reset, also asserted at power-on; LEDS/GLED latch on OUT and
clear on reset; output-only and unselected reads answer nothing.
Run by tests/test_board_regs.py.
"""
from __future__ import annotations

import random

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import ReadOnly, RisingEdge, Timer
from cocotb.utils import get_sim_time

KEYS_UP = 0b1111


async def clocks(dut, n: int) -> None:
    for _ in range(n):
        await RisingEdge(dut.clk_i)


async def bus_read(dut, cs: str) -> tuple[int, int]:
    """An IN: (rvalid, rdata) during the strobe clock."""
    await RisingEdge(dut.clk_i)
    dut.io_write_i.value = 0
    getattr(dut, cs).value = 1
    await ReadOnly()
    got = (int(dut.rvalid_o.value), dut.rdata_o.value.to_unsigned())
    await RisingEdge(dut.clk_i)
    getattr(dut, cs).value = 0
    return got


async def bus_write(dut, cs: str, word: int) -> None:
    await RisingEdge(dut.clk_i)
    dut.io_write_i.value = 1
    dut.io_data_i.value = word
    getattr(dut, cs).value = 1
    await ReadOnly()
    assert dut.rvalid_o.value == 0, "a device answered an OUT"
    await RisingEdge(dut.clk_i)
    getattr(dut, cs).value = 0
    dut.io_write_i.value = 0
    dut.io_data_i.value = 0


def idle_inputs(dut) -> None:
    for cs in ("cs_switches_i", "cs_leds_i", "cs_xio_i", "cs_gled_i", "io_write_i"):
        getattr(dut, cs).value = 0
    dut.io_data_i.value = 0
    dut.sw_i.value = 0
    dut.key_i.value = KEYS_UP


async def start(dut) -> None:
    """Clock running (each test starts its own), KEY0 pressed for 3 clocks and released."""
    idle_inputs(dut)
    Clock(dut.clk_i, 10, unit="ns").start()
    dut.key_i.value = 0b1110
    await clocks(dut, 3)
    dut.key_i.value = KEYS_UP
    await clocks(dut, 2)
    await ReadOnly()
    assert dut.rstn_o.value == 1
    await Timer(1, unit="ns")


@cocotb.test()
async def power_on_reset(dut):
    """Before KEY0 was ever touched: in reset until the second clock edge, then running."""
    idle_inputs(dut)
    Clock(dut.clk_i, 10, unit="ns").start(start_high=False)   # rising edges at 5, 15, 25 .. ns
    for t_ns, want in ((1, 0), (6, 0), (16, 1), (26, 1), (36, 1)):
        await Timer(t_ns - get_sim_time("ns"), unit="ns")
        assert dut.rstn_o.value == want, f"rstn_o at {t_ns} ns: {dut.rstn_o.value}, want {want}"


@cocotb.test()
async def switches(dut):
    await start(dut)
    rng = random.Random(7)
    for sw in [0x0000, 0xFFFF, 0x0420, 0x8001] + [rng.randrange(0x10000) for _ in range(20)]:
        dut.sw_i.value = sw
        await clocks(dut, 2)                   # the synchroniser
        assert await bus_read(dut, "cs_switches_i") == (1, sw), f"switches {sw:#06x}"
    # the 2-clock latency: an input set after edge A shows after edge C (A, B, C)
    async def peek() -> int:
        dut.cs_switches_i.value = 1
        await Timer(1, unit="ns")
        value = dut.rdata_o.value.to_unsigned()
        dut.cs_switches_i.value = 0
        return value

    await RisingEdge(dut.clk_i)                # A
    await Timer(1, unit="ns")
    dut.sw_i.value = 0x4321
    await RisingEdge(dut.clk_i)                # B
    await Timer(1, unit="ns")
    assert await peek() == sw, "the switch change came through in one clock"
    await RisingEdge(dut.clk_i)                # C
    await Timer(1, unit="ns")
    assert await peek() == 0x4321
    await Timer(1, unit="ns")


@cocotb.test()
async def keys_active_low(dut):
    await start(dut)
    for pressed in range(8):                  # every combination of KEY1..KEY3
        keys = KEYS_UP & ~(pressed << 1)
        dut.key_i.value = keys
        await clocks(dut, 2)
        valid, data = await bus_read(dut, "cs_xio_i")
        assert valid == 1
        assert data == (keys >> 1) & 0b111, f"KEY3..1 pressed {pressed:03b}: XIO {data:#06x}"
        assert data >> 3 == 0, "XIO bits 15..3 are not 0"


@cocotb.test()
async def leds_and_key0_reset(dut):
    await start(dut)
    await bus_write(dut, "cs_leds_i", 0xBEEF)
    await bus_write(dut, "cs_gled_i", 0x1A5)   # GLED keeps bits 7..0
    await ReadOnly()
    assert dut.ledr_o.value.to_unsigned() == 0xBEEF
    assert dut.ledg_o.value.to_unsigned() == 0xA5
    await Timer(1, unit="ns")
    # an OUT to another device leaves the LEDs alone; reads of LEDS/GLED answer nothing
    await bus_write(dut, "cs_switches_i", 0x0000)
    assert await bus_read(dut, "cs_leds_i") == (0, 0)
    assert await bus_read(dut, "cs_gled_i") == (0, 0)
    await ReadOnly()
    assert dut.ledr_o.value.to_unsigned() == 0xBEEF
    await Timer(1, unit="ns")
    # KEY0: reset after the synchroniser, LEDs off; released: out of reset 2 clocks later
    dut.key_i.value = 0b1110
    await clocks(dut, 2)
    await ReadOnly()
    assert dut.rstn_o.value == 0
    await RisingEdge(dut.clk_i)
    await ReadOnly()
    assert dut.ledr_o.value.to_unsigned() == 0 and dut.ledg_o.value.to_unsigned() == 0
    await Timer(1, unit="ns")
    dut.key_i.value = KEYS_UP
    await clocks(dut, 2)
    await ReadOnly()
    assert dut.rstn_o.value == 1
    await Timer(1, unit="ns")
