"""cocotb bench: rtl/timebase.vhd against the contract's formula.

With T = CLK_HZ/10_000, P = CLK_HZ/10 and e the index of a rising clock edge
(edge e at (e + 0.5) periods): tick_10khz_o is high in the clock ending at edge e
iff (e + DIVIDER_PHASE) mod T = 0, rise_10hz_o iff ... mod P = 0, fall_10hz_o iff
... mod P = P/2. Checked over 2.5 periods of the 10 Hz, every clock's value read
as the set of edges at which each output is high. Run by tests/hdl/test_timer.py.
"""
from __future__ import annotations

import os

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import ReadOnly, RisingEdge, Timer, ValueChange

CLK_HZ = int(os.environ["CLK_HZ"])
PHASE = int(os.environ["DIVIDER_PHASE"])
T = CLK_HZ // 10_000
P = CLK_HZ // 10
PERIOD_PS = 10**12 // CLK_HZ


async def high_edges(dut, port: str, out: list[int]) -> None:
    """Edge indices e whose ending clock has `port` high (the output rises just after edge e-1)."""
    sig = getattr(dut, port)
    await ReadOnly()
    if sig.value == 1:
        out.append(0)
    while True:
        await ValueChange(sig)
        if sig.value == 1:
            t_ps = cocotb.utils.get_sim_time("ps")
            out.append(round(t_ps / PERIOD_PS + 0.5))


@cocotb.test()
async def formula(dut):
    Clock(dut.clk_i, PERIOD_PS, unit="ps").start(start_high=False)   # edge e at (e + 0.5) periods
    edges = {p: [] for p in ("tick_10khz_o", "rise_10hz_o", "fall_10hz_o")}
    for port, lst in edges.items():
        cocotb.start_soon(high_edges(dut, port, lst))
    n = 5 * P // 2
    await Timer(n * PERIOD_PS, unit="ps")
    last = n - 1   # edges 0 .. n-1 have happened (edge n-1 at (n - 0.5) periods)
    want_tick = [e for e in range(last + 1) if (e + PHASE) % T == 0]
    want_rise = [e for e in range(last + 1) if (e + PHASE) % P == 0]
    want_fall = [e for e in range(last + 1) if (e + PHASE) % P == P // 2]
    got = {p: [e for e in lst if e <= last] for p, lst in edges.items()}
    assert got["rise_10hz_o"] == want_rise, f"rise {got['rise_10hz_o']} want {want_rise}"
    assert got["fall_10hz_o"] == want_fall, f"fall {got['fall_10hz_o']} want {want_fall}"
    if T > 1:
        assert got["tick_10khz_o"] == want_tick, "tick edges differ from the formula"
    assert set(want_rise) <= set(want_tick) and set(want_fall) <= set(want_tick)
    assert len(want_rise) >= 2 and len(want_fall) >= 2
    await Timer(1, unit="ns")
