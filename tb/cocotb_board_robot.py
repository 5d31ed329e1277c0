"""cocotb bench: the AmigoBot's IO registers (rtl/robot_io.vhd).

* LPOSLOW/RPOSLOW latch the high half: a LOW-then-HIGH pair is one coherent
  32-bit count even when the count carries across bit 16 between the reads;
  a lone HIGH read is the live value.
* DISTi reads 0xFFFF while SONAREN bit i is 0, otherwise the plant's value.
* LVELCMD/RVELCMD are clamped to -127..127 when written; 0 after reset.
* Output-only addresses answer nothing (the bus pull-down reads 0).

The reference is the ISS's :class:`scomp.devices.Board`, fed the same inputs.
Run by tests/test_board_robot.py.
"""
from __future__ import annotations

import random

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import ReadOnly, RisingEdge, Timer

from scomp import devices as io

CS = {
    io.LPOSLOW: "cs_lposlow_i", io.LPOSHIGH: "cs_lposhigh_i", io.LVEL: "cs_lvel_i", io.LVELCMD: "cs_lvelcmd_i",
    io.RPOSLOW: "cs_rposlow_i", io.RPOSHIGH: "cs_rposhigh_i", io.RVEL: "cs_rvel_i", io.RVELCMD: "cs_rvelcmd_i",
    io.SONAREN: "cs_sonaren_i",
}


class TB:
    def __init__(self, dut) -> None:
        self.dut = dut
        self.ref = io.Board()
        self.cycle = 0

    async def start(self) -> None:
        d = self.dut
        for name in CS.values():
            getattr(d, name).value = 0
        d.cs_dist_i.value = 0
        d.io_write_i.value = 0
        d.io_data_i.value = 0
        for i in range(8):
            getattr(d, f"dist{i}_i").value = 0xFFFF
        self.set_inputs(lpos=0, rpos=0, lvel=0, rvel=0)
        Clock(d.clk_i, 10, unit="ns").start()
        d.rstn_i.value = 0
        await RisingEdge(d.clk_i)
        await RisingEdge(d.clk_i)
        d.rstn_i.value = 1
        self.ref.reset()

    def set_inputs(self, **kw: int) -> None:
        """The plant side: lpos, rpos (32 bits), lvel, rvel (16 bits)."""
        for name, value in kw.items():
            bits = 32 if name.endswith("pos") else 16
            getattr(self.dut, f"{name}_i").value = value & ((1 << bits) - 1)
            setattr(self.ref, name, value)

    def set_dist(self, i: int, mm: int) -> None:
        getattr(self.dut, f"dist{i}_i").value = mm
        self.ref.dist[i] = mm

    def _select(self, addr: int, on: int) -> None:
        if io.DIST0 <= addr <= io.DIST0 + 7:
            self.dut.cs_dist_i.value = (1 << (addr - io.DIST0)) if on else 0
        elif addr in CS:
            getattr(self.dut, CS[addr]).value = on

    async def read(self, addr: int) -> int:
        """An IN: the bus value during the strobe clock (0 when nobody answers), checked against the ISS."""
        await RisingEdge(self.dut.clk_i)
        self.cycle += 1
        self.dut.io_write_i.value = 0
        self._select(addr, 1)
        await ReadOnly()
        valid = int(self.dut.rvalid_o.value)
        data = self.dut.rdata_o.value.to_unsigned()
        value = data if valid else 0
        if not valid:
            assert data == 0, f"IN {addr:#04x}: rdata {data:#06x} while not answering"
        want = self.ref.io_read(addr, self.cycle)
        assert value == want, f"IN {addr:#04x}: {value:#06x}, the ISS reads {want:#06x}"
        await RisingEdge(self.dut.clk_i)
        self.cycle += 1
        self._select(addr, 0)
        return value

    async def write(self, addr: int, word: int) -> None:
        await RisingEdge(self.dut.clk_i)
        self.cycle += 1
        self.dut.io_write_i.value = 1
        self.dut.io_data_i.value = word & 0xFFFF
        self._select(addr, 1)
        self.ref.io_write(addr, word, self.cycle)
        await ReadOnly()
        assert self.dut.rvalid_o.value == 0, f"OUT {addr:#04x}: a register answered"
        await RisingEdge(self.dut.clk_i)
        self.cycle += 1
        self._select(addr, 0)
        self.dut.io_write_i.value = 0

    def velcmds(self) -> tuple[int, int]:
        return self.dut.lvelcmd_o.value.to_signed(), self.dut.rvelcmd_o.value.to_signed()


@cocotb.test()
async def encoder_low_then_high_is_coherent(dut):
    tb = TB(dut)
    await tb.start()
    for side, low, high in (("lpos", io.LPOSLOW, io.LPOSHIGH), ("rpos", io.RPOSLOW, io.RPOSHIGH)):
        # counting up across bit 16 between the two reads
        tb.set_inputs(**{side: 0x0001_FFFE})
        lo = await tb.read(low)
        tb.set_inputs(**{side: 0x0002_0003})         # the wheel turned on: carry into bit 16
        hi = await tb.read(high)
        assert (hi << 16 | lo) == 0x0001_FFFE, f"{side}: LOW then HIGH gave {hi << 16 | lo:#010x}"
        # a lone HIGH read is live
        assert await tb.read(high) == 0x0002
        # counting down across bit 16 (the right wheel driving forward), negative counts
        tb.set_inputs(**{side: 0x0000_0001})
        lo = await tb.read(low)
        tb.set_inputs(**{side: -2})                   # 0xFFFF_FFFE: borrow through every bit
        hi = await tb.read(high)
        assert (hi << 16 | lo) == 0x0000_0001
        assert await tb.read(high) == 0xFFFF
        # LOW, LOW, HIGH: the second LOW's latch counts
        tb.set_inputs(**{side: 0x1234_5678})
        await tb.read(low)
        tb.set_inputs(**{side: 0x4321_8765})
        lo = await tb.read(low)
        tb.set_inputs(**{side: 0x7777_0000})
        hi = await tb.read(high)
        assert (hi << 16 | lo) == 0x4321_8765
    # the two wheels latch independently: L LOW, R LOW, carry both, L HIGH, R HIGH
    tb.set_inputs(lpos=0x0005_FFFF, rpos=0x0009_FFFF)
    l_lo = await tb.read(io.LPOSLOW)
    r_lo = await tb.read(io.RPOSLOW)
    tb.set_inputs(lpos=0x0006_0000, rpos=0x0008_0000)
    assert (await tb.read(io.LPOSHIGH)) << 16 | l_lo == 0x0005_FFFF
    assert (await tb.read(io.RPOSHIGH)) << 16 | r_lo == 0x0009_FFFF
    # measured velocities pass straight through
    tb.set_inputs(lvel=-100, rvel=0x7F)
    assert await tb.read(io.LVEL) == (-100) & 0xFFFF
    assert await tb.read(io.RVEL) == 0x7F
    await Timer(1, unit="ns")


@cocotb.test()
async def sonar_masking(dut):
    tb = TB(dut)
    await tb.start()
    for i in range(8):
        tb.set_dist(i, 300 + 11 * i)
    assert int(dut.sonaren_o.value) == 0
    for i in range(8):                                # all off after reset: no echo
        assert await tb.read(io.DIST0 + i) == io.NO_ECHO
    rng = random.Random(5)
    for mask in [0x01, 0x80, 0x21, 0xFF, 0x00] + [rng.randrange(256) for _ in range(6)]:
        await tb.write(io.SONAREN, 0xFF00 | mask)     # bits 15..8 are not sonars
        await ReadOnly()
        assert dut.sonaren_o.value.to_unsigned() == mask
        for i in range(8):
            want = 300 + 11 * i if mask >> i & 1 else io.NO_ECHO
            assert await tb.read(io.DIST0 + i) == want, f"SONAREN {mask:#04x}: DIST{i}"
    # a new ping result shows at once on an enabled sensor only
    await tb.write(io.SONAREN, 0b0000_0100)
    tb.set_dist(2, 1234)
    tb.set_dist(3, 999)
    assert await tb.read(io.DIST0 + 2) == 1234
    assert await tb.read(io.DIST0 + 3) == io.NO_ECHO
    assert await tb.read(io.SONAREN) == 0             # output-only
    await Timer(1, unit="ns")


@cocotb.test()
async def velocity_commands_clamped(dut):
    tb = TB(dut)
    await tb.start()
    assert tb.velcmds() == (0, 0)
    for word in (0, 1, -1, 126, 127, 128, 300, 0x7FFF, -126, -127, -128, -300, -0x8000, 0x0100, 0x00FF):
        await tb.write(io.LVELCMD, word)
        await tb.write(io.RVELCMD, -word)
        await ReadOnly()
        l, r = tb.velcmds()
        assert l == io.clamp_velcmd(word) == max(-127, min(127, io._signed16(word))), f"LVELCMD {word}: {l}"
        assert r == io.clamp_velcmd(-word), f"RVELCMD {-word}: {r}"
        assert (l, r) == (tb.ref.lvelcmd, tb.ref.rvelcmd)
    assert await tb.read(io.LVELCMD) == 0             # output-only
    assert await tb.read(io.RVELCMD) == 0
    # reset: commands and sonars back to 0
    await tb.write(io.LVELCMD, 50)
    await tb.write(io.SONAREN, 0xFF)
    await RisingEdge(dut.clk_i)
    dut.rstn_i.value = 0
    await RisingEdge(dut.clk_i)
    dut.rstn_i.value = 1
    await ReadOnly()
    assert tb.velcmds() == (0, 0)
    assert dut.sonaren_o.value.to_unsigned() == 0
    await Timer(1, unit="ns")
