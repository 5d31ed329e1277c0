"""cocotb bench: TIMER (rtl/timer.vhd) on the free-running 10 Hz (tb/hdl/timer_bench.vhd).

The count increments at each fall_10hz clock end (edge e with (e + DIVIDER_PHASE)
mod P = P/2), an OUT clears it at the end of its strobe clock (the clear wins over a
10 Hz edge in the same clock), KEY0 clears it, and neither touches the divider: the
first increment after an OUT comes 0-100 ms later (never 0, at most 100 ms), then
one every 100 ms on the same grid as before. Run by tests/hdl/test_timer.py.
"""
from __future__ import annotations

import os
import random

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import First, ReadOnly, RisingEdge, Timer, ValueChange

CLK_HZ = int(os.environ["CLK_HZ"])
PHASE = int(os.environ["DIVIDER_PHASE"])
P = CLK_HZ // 10
PERIOD_PS = 10**12 // CLK_HZ


class TB:
    def __init__(self, dut) -> None:
        self.dut = dut
        self.edge = -1          # the index of the last rising edge passed

    async def start(self) -> None:
        d = self.dut
        d.clear_i.value = 0
        d.rstn_i.value = 0
        Clock(d.clk_i, PERIOD_PS, unit="ps").start(start_high=False)
        await self.to_edge(2)
        d.rstn_i.value = 1

    async def to_edge(self, e: int) -> None:
        """Pass edges until edge e has happened (then we are in the clock ending at e + 1)."""
        assert e > self.edge
        if e - self.edge > 2:
            await Timer((e - self.edge - 2) * PERIOD_PS, unit="ps")
            self.edge = e - 2
        while self.edge < e:
            await RisingEdge(self.dut.clk_i)
            self.edge += 1

    async def count(self) -> int:
        await ReadOnly()
        v = self.dut.count_o.value.to_unsigned()
        await Timer(1, unit="ps")
        return v

    async def strobe(self, port: str, level: int) -> int:
        """`port` at `level` for the clock ending at the next edge; returns that edge's index."""
        getattr(self.dut, port).value = level
        await self.to_edge(self.edge + 1)
        getattr(self.dut, port).value = 1 - level
        return self.edge

    async def next_increment(self, limit: int) -> int:
        """The index of the next edge at which the count moved."""
        await ReadOnly()
        await Timer(1, unit="ps")
        fired = await First(ValueChange(self.dut.count_o), Timer(limit * PERIOD_PS, unit="ps"))
        assert isinstance(fired, ValueChange), f"no increment within {limit} clocks"
        # the count moved just after an edge (edge e at (e + 0.5) periods)
        self.edge = int(cocotb.utils.get_sim_time("ps") // PERIOD_PS - 0.5 + 0.5)
        await Timer(1, unit="ps")
        return self.edge


def is_fall(e: int) -> bool:
    return (e + PHASE) % P == P // 2


@cocotb.test()
async def timer(dut):
    """One clock from time 0 (edge indices from the start), the three parts in turn."""
    tb = TB(dut)
    await tb.start()
    await counts_falling_edges(tb)
    await out_clears_and_first_tick_within_100_ms(tb, dut)
    await key0_clears_but_not_the_divider(tb)
    await Timer(1, unit="ns")


async def counts_falling_edges(tb: TB) -> None:
    assert await tb.count() == 0
    for k in range(3):
        e = await tb.next_increment(P + 2)
        assert is_fall(e), f"increment {k + 1} at edge {e}: not a 10 Hz falling edge"
        assert await tb.count() == k + 1


async def out_clears_and_first_tick_within_100_ms(tb: TB, dut) -> None:
    rng = random.Random(PHASE)
    waits_ms = []
    for _ in range(4):
        await tb.to_edge(tb.edge + rng.randrange(1, 2 * P))
        e_out = await tb.strobe("clear_i", 1)
        assert await tb.count() == 0
        e1 = await tb.next_increment(P + 2)
        wait_ms = (e1 - e_out) * 1000 / CLK_HZ
        waits_ms.append(wait_ms)
        assert 0 < wait_ms <= 100, f"first increment {wait_ms} ms after the OUT"
        assert is_fall(e1)
        assert await tb.count() == 1
        e2 = await tb.next_increment(P + 2)
        assert e2 - e1 == P, "then one every 100 ms"
    # an OUT in the very clock of a 10 Hz edge: the clear wins, the next count is 100 ms later
    while not is_fall(tb.edge + 1):
        await tb.to_edge(tb.edge + 1)
    e_out = await tb.strobe("clear_i", 1)
    assert is_fall(e_out) and await tb.count() == 0
    assert await tb.next_increment(P + 2) - e_out == P
    dut._log.info("phase %d: first increments %s ms after the OUTs", PHASE, [round(w, 3) for w in waits_ms])


async def key0_clears_but_not_the_divider(tb: TB) -> None:
    c0 = await tb.count()
    e1 = await tb.next_increment(P + 2)
    await tb.next_increment(P + 2)
    assert await tb.count() == c0 + 2
    await tb.to_edge(tb.edge + P // 3)
    await tb.strobe("rstn_i", 0)
    assert await tb.count() == 0
    e = await tb.next_increment(P + 2)
    assert (e - e1) % P == 0, "KEY0 moved the divider's phase"
    assert await tb.count() == 1
