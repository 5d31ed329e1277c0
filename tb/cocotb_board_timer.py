"""cocotb bench: TIMER (rtl/timer.vhd) at the CLK_HZ given as a generic ($CLK_HZ here).

With D = CLK_HZ / 10, cycle 0 the first clock after reset and an OUT strobed
in cycle c_out, an IN strobed in cycle c reads ((c - c0) // D) mod 65536, c0 = 0
after reset and c_out + 1 after the OUT (docs/architecture.md; the ISS's
``scomp.devices.Board.timer_value`` is the reference). Run by tests/test_board_timer.py.
"""
from __future__ import annotations

import os

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import ReadOnly, RisingEdge, Timer

from scomp.devices import Board

CLK_HZ = int(os.environ["CLK_HZ"])
D = CLK_HZ // 10
PERIOD_FS = 10**15 // CLK_HZ


class TB:
    """Clock, reset, and `now` = the number of the current cycle."""

    def __init__(self, dut) -> None:
        self.dut = dut
        self.cycle = 0            # the cycle we are in (after an edge)
        self.ref = Board(clk_hz=CLK_HZ)

    async def reset(self) -> None:
        d = self.dut
        Clock(d.clk_i, PERIOD_FS, unit="fs").start()
        d.clear_i.value = 0
        d.rstn_i.value = 0
        await RisingEdge(d.clk_i)
        await RisingEdge(d.clk_i)
        d.rstn_i.value = 1        # the next clock is cycle 0
        self.cycle = 0
        self.ref.reset()

    async def read_at(self, cycle: int) -> int:
        """count_o during clock `cycle` (what an IN strobed there reads)."""
        assert cycle >= self.cycle
        if cycle > self.cycle:
            await Timer((cycle - self.cycle) * PERIOD_FS - PERIOD_FS // 2, unit="fs")
            await RisingEdge(self.dut.clk_i)  # the edge that starts `cycle`
            self.cycle = cycle
        await ReadOnly()
        value = self.dut.count_o.value.to_unsigned()
        await Timer(1, unit="fs")
        return value

    async def out_at(self, cycle: int) -> None:
        """An OUT to TIMER strobed in clock `cycle`."""
        await self.read_at(cycle)
        self.dut.clear_i.value = 1
        await RisingEdge(self.dut.clk_i)
        self.cycle += 1
        self.dut.clear_i.value = 0
        self.ref.io_write(0x02, 0, cycle)


def sample_cycles(c0: int, ticks: int) -> list[int]:
    """Cycles around every tick boundary after c0: the last clock of a count and the first of the next."""
    out = [c0, c0 + 1]
    for k in range(1, ticks + 1):
        out += [c0 + k * D - 1, c0 + k * D]
    return sorted(set(out))


@cocotb.test()
async def counts_at_10_hz(dut):
    tb = TB(dut)
    await tb.reset()
    for c in sample_cycles(0, 3):
        got = await tb.read_at(c)
        assert got == tb.ref.timer_value(c) == c // D, f"cycle {c}: TIMER {got}, want {c // D}"
    # in physical time: 10 counts per simulated second
    t_s = tb.cycle / CLK_HZ
    assert abs(await tb.read_at(tb.cycle) - t_s * 10) < 1


@cocotb.test()
async def out_resets_it(dut):
    tb = TB(dut)
    await tb.reset()
    c_out = 2 * D + D // 3                       # mid-count, with the prescaler part-way
    assert await tb.read_at(c_out) == 2
    await tb.out_at(c_out)
    for c in sample_cycles(c_out + 1, 2):
        got = await tb.read_at(c)
        want = tb.ref.timer_value(c)
        assert want == (c - c_out - 1) // D
        assert got == want, f"cycle {c} after an OUT in {c_out}: TIMER {got}, want {want}"
    # a second OUT exactly on a tick boundary
    c_out2 = c_out + 1 + 2 * D
    await tb.out_at(c_out2)
    for c in (c_out2 + 1, c_out2 + D, c_out2 + D + 1):
        assert await tb.read_at(c) == tb.ref.timer_value(c) == (c - c_out2 - 1) // D


@cocotb.test(skip=D != 1)
async def wraps_at_65536(dut):
    """At CLK_HZ = 10 the count moves every clock: it wraps to 0 after 65535."""
    tb = TB(dut)
    await tb.reset()
    for c in (65534, 65535, 65536, 65537):
        assert await tb.read_at(c) == tb.ref.timer_value(c) == c % 65536
