"""cocotb bench: the sonar controller (rtl/sonar.vhd) with the echo model (tb/hdl/echo_model.vhd),
in tb/hdl/robot_bench.vhd. Expectations are written out here (not taken from the Python model):
ping order for several enable masks, tick-exact INIT / listening / capture, raw and 17 x raw - 50
at 103 and 6733 mm, no echo, the echo-delay contract end to end, disabling mid-ping, stale DIST,
disabled sonars, alarm flags (set at an OUT and at new readings), KEY0. Run by tests/hdl/test_benches.py (``-k sonar``), each test in
its own simulation (each starts from power-up).
"""
from __future__ import annotations

import os
import time

import cocotb

from tb.benches.robot_drv import Bench, with_bench

BENCH = {"top": "robot_bench", "sources": ["vel_control.vhd", "robot_io.vhd", "sonar.vhd", "tb/echo_model.vhd", "tb/robot_bench.vhd"],
         "stop_time": "200ms", "each_test_alone": True,
         "sweep": [("RISE_TICKS", [1000]), (("TICK_CLKS", "DIVIDER_PHASE"), [(4, 0), (3, 2)])]}

RAW0, DIST0, ALARM, ECHO, SONAREN = 0xA0, 0xA8, 0xB0, 0xB1, 0xB2
LVELCMD_ADDR = 0x83
NONE = 0xFFFF
PING = 502


def phase(b: Bench) -> int:
    return int(b.dut.phase_o.value)


def pings(b: Bench) -> int:
    return int(b.dut.pings_o.value)


async def to_phase(b: Bench, p: int) -> None:
    """Stand in the clock after the tick edge that made the phase ``p`` (same ping or the next)."""
    q = phase(b)
    await b.ticks((p - q) % PING)
    assert phase(b) == p


async def enable(b: Bench, mask: int) -> None:
    await b.out(SONAREN, mask)


async def ping_order(b: Bench, n: int) -> list[int]:
    """The transducers of the next n pings (each seen at its tick 0), checking 502 ticks apart."""
    order = []
    for k in range(n):
        if k == 0:
            start = pings(b)
            while pings(b) == start:
                await b.ticks(1)
        else:
            await b.ticks(PING)
        assert phase(b) == 0 and int(b.dut.active_o.value) == 1
        order.append(int(b.dut.sel_o.value))
    return order


async def idle(b: Bench) -> None:
    await enable(b, 0)
    await b.ticks(2)


@cocotb.test()
@with_bench(reset=False)
async def ping_order_masks(b: Bench):
    dut = b.dut
    # power-up: last selected = 0, so enabling 0x03 pings 1 first
    await enable(b, 0x03)
    assert await ping_order(b, 5) == [1, 0, 1, 0, 1]
    await idle(b)
    assert int(dut.sel_o.value) == 1 and int(dut.active_o.value) == 0
    # from sel 1: 0x2C = sonars 2, 3, 5
    await enable(b, 0x2C)
    assert await ping_order(b, 5) == [2, 3, 5, 2, 3]
    await idle(b)
    # from sel 3 the next of 0xFF is 4
    await enable(b, 0xFF)
    assert await ping_order(b, 10) == [4, 5, 6, 7, 0, 1, 2, 3, 4, 5]
    await idle(b)
    # a single sonar after itself is itself
    await enable(b, 0x20)
    assert await ping_order(b, 3) == [5, 5, 5]
    # mask change while active: the ping goes on, the next follows the new mask after 5
    await to_phase(b, 200)
    await enable(b, 0x81)
    assert phase(b) == 200 and int(dut.sel_o.value) == 5
    assert await ping_order(b, 3) == [7, 0, 7]
    await idle(b)
    # KEY0 sets the last selected back to 0
    await enable(b, 0x0C)
    assert await ping_order(b, 1) == [2]
    await b.reset()
    assert int(dut.sonaren_o.value) == 0 and int(dut.active_o.value) == 0 and int(dut.sel_o.value) == 0
    await enable(b, 0x03)
    assert await ping_order(b, 2) == [1, 0]


@cocotb.test()
@with_bench
async def tick_exact_ping(b: Bench):
    """The first ping starts at the first tick after the OUT; INIT at 101; capture raw = m - 101."""
    dut = b.dut
    b.set_echo(0, 50)
    # an OUT placed exactly on a tick edge: that tick still sees SONAREN = 0
    await b.to_edge(b.next_tick())
    p0 = pings(b)
    await enable(b, 0x01)
    assert int(dut.active_o.value) == 0 and pings(b) == p0
    await b.ticks(1)
    assert int(dut.active_o.value) == 1 and pings(b) == p0 + 1 and phase(b) == 0
    assert int(dut.init_o.value) == 0
    # phase advances one per tick, nothing between ticks
    for p in range(1, 5):
        await b.to_edge(b.next_tick())
        assert phase(b) == p - 1
        await b.edges(1)
        assert phase(b) == p
    await to_phase(b, 100)
    assert int(dut.init_o.value) == 0
    await b.ticks(1)
    assert phase(b) == 101 and int(dut.init_o.value) == 1
    # d = 50: seen at tick 151: raw 50 written at the edge that starts tick 151
    await to_phase(b, 150)
    assert await b.inp(RAW0) == NONE and await b.inp(ECHO) == 0
    await to_phase(b, 151)
    assert await b.inp(RAW0) == 50
    assert await b.inp(DIST0) == 17 * 50 - 50
    assert await b.inp(ECHO) == 1
    # init stays high to the ping's end, low from the next tick 0
    await to_phase(b, 501)
    assert int(dut.init_o.value) == 1
    await b.ticks(1)
    assert phase(b) == 0 and int(dut.init_o.value) == 0
    # blanking: an echo there from the start (d = 0) is first seen at tick 110 (raw 9)
    b.set_echo(0, 0)
    await to_phase(b, 109)
    assert await b.inp(RAW0) == 50                         # still the last ping's value
    await to_phase(b, 110)
    assert await b.inp(RAW0) == 9 and await b.inp(DIST0) == 103


@cocotb.test()
@with_bench
async def echo_delay_contract(b: Bench):
    """d ticks after INIT -> raw = max(d, 9) for d <= 399, no echo otherwise; DIST = 17 raw - 50."""
    rounds = [[0, 1, 8, 9, 10, 57, 398, 399], [400, 401, 1000, NONE, 200, 300, 12, 2]]
    await enable(b, 0xFF)
    await ping_order(b, 1)                                  # first ping: sonar 1 (after 0)
    for delays in rounds:
        for i, d in enumerate(delays):
            b.set_echo(i, d)
        await b.ticks(8 * PING)                             # every sonar pinged once with these
        for i, d in enumerate(delays):
            raw = max(d, 9) if d <= 399 else NONE
            dist = 17 * raw - 50 if raw != NONE else NONE
            assert await b.inp(RAW0 + i) == raw, (i, d)
            assert await b.inp(DIST0 + i) == dist, (i, d)
        flags = sum(1 << i for i, d in enumerate(delays) if d <= 399)
        assert await b.inp(ECHO) == flags
    # the extremes by name
    assert 17 * 9 - 50 == 103 and 17 * 399 - 50 == 6733


@cocotb.test()
@with_bench
async def no_echo_written_at_501(b: Bench):
    b.set_echo(2, 100)
    await enable(b, 0x04)
    await ping_order(b, 1)
    await to_phase(b, 300)
    assert await b.inp(RAW0 + 2) == 100
    b.set_echo(2, NONE)
    await b.ticks(PING)                                   # next ping of 2, no echo
    assert phase(b) == 300
    assert await b.inp(RAW0 + 2) == 100                  # not yet: a no-echo is written at 501
    await to_phase(b, 501)
    assert await b.inp(DIST0 + 2) == 17 * 100 - 50
    await b.ticks(1)
    assert phase(b) == 0
    assert await b.inp(RAW0 + 2) == NONE and await b.inp(DIST0 + 2) == NONE
    assert await b.inp(ECHO) == 0


@cocotb.test()
@with_bench
async def disable_mid_ping_and_stale(b: Bench):
    dut = b.dut
    for i in range(8):
        b.set_echo(i, 20 + 10 * i)
    await enable(b, 0x06)
    await ping_order(b, 2)                                # 1 then 2
    await b.ticks(PING)                                   # 1 again, results of 1 and 2 in
    assert await b.inp(DIST0 + 1) == 17 * 30 - 50 and await b.inp(DIST0 + 2) == 17 * 40 - 50
    # while any is enabled, a disabled sonar reads 0xFFFF with flags 0
    assert await b.inp(RAW0 + 0) == NONE and await b.inp(DIST0 + 0) == NONE
    await b.out(ALARM, 17 * 40)
    assert await b.inp(ALARM) == 0x06 and await b.inp(ECHO) == 0x06
    await b.out(ALARM, 17 * 40 - 1)
    assert await b.inp(ALARM) == 0x02
    # disabling mid-ping (sonar 2, before its echo at tick 141): aborted, nothing stored
    await to_phase(b, 0)
    assert int(dut.sel_o.value) == 2
    b.set_echo(2, 300)
    await to_phase(b, 150)
    p0 = pings(b)
    await enable(b, 0)
    assert int(dut.active_o.value) == 0 and int(dut.init_o.value) == 0 and phase(b) == 0
    await b.ticks(2 * PING)
    assert pings(b) == p0 and int(dut.active_o.value) == 0
    # SONAREN = 0: raw reads 0xFFFF, DIST keeps the last values (stale), flags 0
    for i in range(8):
        assert await b.inp(RAW0 + i) == NONE
    assert await b.inp(DIST0 + 1) == 17 * 30 - 50
    assert await b.inp(DIST0 + 2) == 17 * 40 - 50      # the aborted ping stored nothing
    assert await b.inp(DIST0 + 0) == 0                  # never pinged: 0 since power-up
    assert await b.inp(ECHO) == 0 and await b.inp(ALARM) == 0
    assert await b.inp(SONAREN) == 0 and await b.inp(0xB3) == 0 and await b.inp(0xB7) == 0
    # KEY0 clears SONAREN and the alarm distance, not the distance registers
    await enable(b, 0x02)
    await b.out(ALARM, 5000)
    await b.reset()
    assert int(dut.sonaren_o.value) == 0
    assert await b.inp(DIST0 + 1) == 17 * 30 - 50 and await b.inp(DIST0 + 2) == 17 * 40 - 50
    await enable(b, 0x02)                              # re-enabled: stored values show again
    assert await b.inp(RAW0 + 1) == 30 and await b.inp(ALARM) == 0   # alarm distance cleared


@cocotb.test()
@with_bench
async def alarm_flags_at_new_readings(b: Bench):
    """An alarm distance set before the readings: a capture sets its sonar's alarm flag from
    the new raw at its tick (17 x raw <= distance, the bound included), a no-echo end clears it."""
    b.set_echo(1, 40)                                     # 17 x 40 = 680: at the bound
    b.set_echo(2, 41)                                     # 697: beyond it
    await b.out(ALARM, 17 * 40)
    await enable(b, 0x06)
    assert await ping_order(b, 1) == [1]
    await to_phase(b, 140)
    assert await b.inp(ALARM) == 0                        # sonar 1's echo not in yet
    await to_phase(b, 141)
    assert await b.inp(ALARM) == 0x02                     # captured at the tick before: raw 40
    await to_phase(b, 0)
    assert int(b.dut.sel_o.value) == 2
    await to_phase(b, 142)
    assert await b.inp(ALARM) == 0x02 and await b.inp(ECHO) == 0x06
    b.set_echo(1, NONE)
    await to_phase(b, 0)                                  # sonar 1 again, no echo
    await to_phase(b, 501)
    assert await b.inp(ALARM) == 0x02                     # its no-echo is written at the next tick
    await b.ticks(1)
    assert await b.inp(ALARM) == 0 and await b.inp(ECHO) == 0x04
    await b.out(ALARM, 17 * 41)
    assert await b.inp(ALARM) == 0x04


@cocotb.test(skip=os.environ.get("RB_SPEED") is None)
async def speed(dut):
    """Wall time of RB_SPEED clocks with RB_SPEED_MASK enabled (a measurement, run by hand:
    docs/robot-io.md)."""
    b = Bench(dut)
    await b.start()
    for i in range(8):
        b.set_echo(i, 40 + 30 * i)
    await b.out(SONAREN, int(os.environ.get("RB_SPEED_MASK", "255")))
    await b.out(LVELCMD_ADDR, 0x40)
    n = int(os.environ["RB_SPEED"])
    t0 = time.perf_counter()
    await b.edges(n)
    wall = time.perf_counter() - t0
    cocotb.log.warning("speed: %d clocks in %.3f s = %.0f clocks/s (TICK_CLKS %d, mask 0x%02X)", n, wall, n / wall,
                     b.T, int(os.environ.get("RB_SPEED_MASK", "255")))
