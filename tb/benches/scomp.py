"""cocotb benches of rtl/scomp.vhd on tb/hdl/scomp_tb.vhd (pytest never imports this).

``ScompTB`` is the lock-step harness shared with :mod:`tb.benches.scomp_lockstep`: the
clock runs in VHDL; Python wakes once per instruction (on ``fetch_o`` rising,
when the previous instruction has completed), reads ``obs_o`` (halt, pc, ir,
ac in one read) and the simulation time, and compares with the ISS.

Tests here, each driven by ``tests/hdl/test_scomp.py`` with a JSON case file
named in ``$SCOMP_CASE`` (the program image, expectations from the spec):

* ``run_case``: the program in lock-step with :class:`scomp.iss.Iss`; at
  every instruction pc/ir/ac/halt and the clock count (measured in the RTL)
  against the ISS, the opcode table and the case's expectations; resets on
  halt as the case asks; at the end all memory (dbg port) against the ISS
  and the expected words.
* ``io_bus_timing``: samples the bus every clock: IN: IO_CYCLE in its 3rd
  clock only, IO_WRITE low; OUT: AC on io_data_o in its 3rd and 4th clocks,
  IO_CYCLE and IO_WRITE in the 4th only; io_data_o x"0000" and the live bus
  idle (0x0000) otherwise; an unanswered IN reads 0; IO_ADDR; fetch_o.
* ``reset_timing``: KEY0 held in the middle of instructions: PC and AC 0,
  no strobes, no FETCH while held; the first FETCH one clock after release;
  IR kept.
* ``memory_image``: only dumps memory and compares with the case's words
  (the .mif reader).
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass

import cocotb
from cocotb.triggers import FallingEdge, RisingEdge, Timer
from cocotb.utils import get_sim_steps, get_sim_time

from scomp import isa
from scomp.disasm import disassemble
from scomp.iss import Iss
from tb.models.programs import TestDevice

PERIOD_NS = int(os.environ.get("SCOMP_TB_PERIOD_NS", "10"))


@dataclass(frozen=True)
class Retired:
    """The RTL's view when an instruction has completed."""

    next_cycle: int   # the cycle at which the next FETCH starts = clocks since reset
    halt: int
    pc: int
    ir: int
    ac: int


class ScompTB:
    def __init__(self, dut) -> None:
        self.dut = dut
        self.period = get_sim_steps(PERIOD_NS, "ns")
        self.t0 = 0                       # time of the first rising edge after reset (cycle 0's end)
        # Never ReadOnly here: with GHDL 2.0, a ReadOnly phase followed by more
        # triggers made the VHDL clock toggle twice per time step (double-rate
        # edges). fetch_obs_o is fetch_o delayed to obs_o's delta instead.
        self._fetch_rise = RisingEdge(dut.fetch_obs_o)
        self._clk_rise = RisingEdge(dut.clk_o)
        self._clk_fall = FallingEdge(dut.clk_o)
        dut.dbg_addr_i.value = 0
        dut.dbg_clk_i.value = 0
        dut.rstn_i.value = 0

    async def reset(self, clocks: int = 1) -> None:
        """From the next falling edge, hold rstn_i low for ``clocks`` rising
        edges, then :meth:`release`."""
        await self._clk_fall
        self.dut.rstn_i.value = 0
        for _ in range(clocks):
            await self._clk_rise
        await self._clk_fall
        await self.release()

    async def release(self) -> None:
        """Release rstn_i now (mid-clock, the CPU held in RESET). That clock is
        the RESET clock: no FETCH in it; the first FETCH (cycle 0, ended by the
        edge at t0) starts at the next rising edge. Returns as it starts."""
        dut = self.dut
        assert (int(dut.fetch_o.value), int(dut.pc_o.value), int(dut.ac_o.value)) == (0, 0, 0), \
            "held in reset: fetch_o, PC and AC must be 0"
        dut.rstn_i.value = 1
        released = int(get_sim_time())
        await self._fetch_rise
        assert int(get_sim_time()) == released + self.period // 2, (
            "the first FETCH must start at the first rising edge after the release (one RESET clock)")
        assert int(dut.fetch_o.value) == 1
        self.t0 = int(get_sim_time()) + self.period

    async def hold_reset(self) -> None:
        """Put the CPU in reset (and leave it there), e.g. to read memory."""
        await self._clk_fall
        self.dut.rstn_i.value = 0
        await self._clk_rise
        await self._clk_fall

    def cycle_of_edge(self, t: int) -> int:
        """k for the rising edge e_k at time ``t`` (e_0 ends cycle 0)."""
        k, rem = divmod(t - self.t0, self.period)
        assert rem == 0, f"an edge at {t} is off the clock grid (t0 {self.t0}, period {self.period})"
        return k

    async def retire(self) -> Retired:
        """Wait for the current instruction to complete."""
        await self._fetch_rise               # fetch_obs_o: the same delta as obs_o
        k = self.cycle_of_edge(int(get_sim_time()))
        obs = int(self.dut.obs_o.value)
        return Retired(k + 1, obs >> 42, (obs >> 32) & 0x3FF, (obs >> 16) & 0xFFFF, obs & 0xFFFF)

    async def read_memory(self) -> list[int]:
        """All 1024 words through the RAM's port B, clocking dbg_clk_i from
        here (hold the CPU in reset first, or it keeps writing)."""
        out = []
        dut = self.dut
        await self._clk_rise
        for a in range(isa.MEM_WORDS):
            dut.dbg_addr_i.value = a
            await Timer(1, unit="ns")
            dut.dbg_clk_i.value = 1             # port B registers M[a] at this edge
            await Timer(1, unit="ns")
            out.append(int(dut.dbg_data_o.value))
            dut.dbg_clk_i.value = 0
        await Timer(1, unit="ns")
        return out


def iss_view(iss: Iss) -> dict[str, int]:
    """The ISS registers a case's ``; expect`` keys name."""
    return {"ac": iss.ac, "pc": iss.pc, "lo": iss.lo, "hi": iss.hi, "remai": iss.remai,
            "halt": int(iss.halted), "x": iss.xreg, "y": iss.yreg,
            "top": iss.stack[0], "bottom": iss.stack[-1]}


def describe(pc: int, word: int) -> str:
    return f"0x{pc:03X}: 0x{word:04X} {disassemble(word)}"


def compare(iss: Iss, got: Retired, pc_before: int, word: int, where: str) -> None:
    """Raise AssertionError naming the instruction when the RTL and the ISS differ."""
    want = Retired(iss.cycles, int(iss.halted), iss.pc, iss.ir, iss.ac)
    if got != want:
        fields = [f"{name} rtl=0x{g:X} iss=0x{w:X}"
                  for name, g, w in zip(("cycles", "halt", "pc", "ir", "ac"),
                                        (got.next_cycle, got.halt, got.pc, got.ir, got.ac),
                                        (want.next_cycle, want.halt, want.pc, want.ir, want.ac))
                  if g != w]
        raise AssertionError(f"RTL and ISS differ after {describe(pc_before, word)} ({where}): "
                             + ", ".join(fields))


async def finish_with_timer(body, dut) -> None:
    """Run a test body and end with a short Timer even when it fails: a cocotb
    test that ends right after an edge of the VHDL clock can leave GHDL
    running to --stop-time."""
    try:
        await body(dut)
    finally:
        await Timer(1, unit="ns")


def load_case() -> dict:
    with open(os.environ["SCOMP_CASE"]) as fh:
        return json.load(fh)


# ------------------------------------------------------------------ run_case
async def _run_case(dut) -> None:
    """A directed program in lock-step with the ISS, checked against the spec."""
    case = load_case()
    words: list[int] = case["words"]
    expect: dict[str, list[dict[str, int]]] = case["expect"]     # address -> per-execution checks
    final: dict[str, int] = case["final"]
    resets_left = int(case.get("reset_on_halt", 0))
    halt_repeats = int(case.get("halt_repeats", 2))
    max_instr = int(case.get("max_instructions", 2000))

    tb = ScompTB(dut)
    dev = TestDevice()
    iss = Iss(words, dev)
    await tb.reset(clocks=2)
    assert (int(dut.pc_o.value), int(dut.ac_o.value), int(dut.halt_o.value)) == (0, 0, 0)

    executed: dict[int, int] = {}
    clocks_seen: dict[int, set[int]] = {}
    after_halt = 0
    n = 0
    while n < max_instr:
        pc_before, word, start = iss.pc, iss.mem[iss.pc], iss.cycles
        got = await tb.retire()
        iss.step()
        n += 1
        where = f"instruction {n} of case {case['name']}"
        compare(iss, got, pc_before, word, where)
        clocks = got.next_cycle - start
        code = isa.decode(word)[0]
        assert clocks == isa.clocks_of(code), (
            f"{describe(pc_before, word)} took {clocks} clocks in the RTL; the spec says {isa.clocks_of(code)}")
        clocks_seen.setdefault(code, set()).add(clocks)
        # the spec's expectations written in the program
        k = executed.get(pc_before, 0)
        executed[pc_before] = k + 1
        checks = expect.get(str(pc_before))
        if checks is not None:
            assert k < len(checks), f"{describe(pc_before, word)} ran {k + 1} times; the case expects {len(checks)}"
            for key, value in checks[k].items():
                have = {**iss_view(iss), "clocks": clocks}[key]
                assert have == value, (
                    f"{describe(pc_before, word)} (run {k + 1}): {key} = 0x{have:X}, the spec says 0x{value:X}")
        if iss.halted:
            after_halt += 1
            if after_halt > halt_repeats:      # halted and stays halted: reset or stop
                if resets_left == 0:
                    break
                resets_left -= 1
                after_halt = 0
                for _ in range(int(case.get("reset_mid", 0))):   # into the next instruction
                    await RisingEdge(dut.clk_o)
                ir_before = int(dut.ir_o.value)
                await tb.reset(clocks=int(case.get("reset_clocks", 1)))
                # the first FETCH after the RESET clock: PC, AC cleared, IR kept
                assert (int(dut.pc_o.value), int(dut.ac_o.value), int(dut.halt_o.value)) == (0, 0, 0), \
                    "PC/AC/halt not cleared by reset"
                assert int(dut.ir_o.value) == ir_before, "IR changed by reset"
                iss.reset()
    else:
        raise AssertionError(f"case {case['name']} did not halt within {max_instr} instructions")
    for a, checks in expect.items():
        assert executed.get(int(a), 0) == len(checks), (
            f"{describe(int(a), words[int(a)])} ran {executed.get(int(a), 0)} times; "
            f"the case expects {len(checks)}")

    await tb.hold_reset()
    mem = await tb.read_memory()
    for a in range(isa.MEM_WORDS):
        assert mem[a] == iss.mem[a], f"memory 0x{a:03X}: rtl 0x{mem[a]:04X}, iss 0x{iss.mem[a]:04X}"
    for a, value in final.items():
        assert mem[int(a)] == value, f"memory 0x{int(a):03X} = 0x{mem[int(a)]:04X}, the spec says 0x{value:04X}"
    dut._log.info("case %s: %d instructions in lock-step; clocks %s", case["name"], n,
                  {isa.BY_CODE[c].mnemonic if c in isa.BY_CODE else f"rsv{c:02X}": sorted(v)
                   for c, v in sorted(clocks_seen.items())})
    await Timer(1, unit="ns")


# -------------------------------------------------------------- io_bus_timing
async def _io_bus_timing(dut) -> None:
    """Every clock of a program with IN/OUT, against each instruction's start
    cycle s (the spec): IN: IO_CYCLE in clock 3 (cycle s + 2) only, IO_WRITE
    low, AC <- the bus; OUT: io_data_o = AC in clocks 3 and 4, IO_CYCLE and
    IO_WRITE in clock 4 (s + 3) only; otherwise io_data_o, the strobes and the
    live bus are 0; an unanswered IN reads 0x0000; fetch_o in each FETCH."""
    case = load_case()
    words = case["words"]
    n_cycles = int(case.get("cycles", 200))
    tb = ScompTB(dut)
    await tb.reset(clocks=2)

    fall = FallingEdge(dut.clk_o)                      # reset() returns as cycle 0 starts
    samples = []                                       # mid-cycle values of cycles 0 .. n-1
    for _ in range(n_cycles):
        await fall
        samples.append(_sample(dut))
    await Timer(1, unit="ns")

    dev = TestDevice(log=[])
    iss = Iss(words, dev)
    code_in, code_out = isa.BY_NAME["IN"].code, isa.BY_NAME["OUT"].code
    ins: dict[int, tuple[int, int]] = {}               # strobe cycle -> (port, start)
    out_data: dict[int, tuple[int, int, int]] = {}     # cycle of clocks 3, 4 -> (port, AC, start)
    out_strobe: set[int] = set()
    fetch_cycles = set()
    while iss.cycles < n_cycles - 5:
        fetch_cycles.add(iss.cycles)
        start, word, ac = iss.cycles, iss.mem[iss.pc], iss.ac
        code, field = isa.decode(word)
        iss.step()
        if code == code_in:
            ins[start + 2] = (field & 0xFF, start)
        elif code == code_out:
            out_data[start + 2] = out_data[start + 3] = (field & 0xFF, ac, start)
            out_strobe.add(start + 3)
    answered = {*range(0xF0, 0xF8), 0xE0}
    checked = {"in": 0, "out": 0, "unanswered": 0}
    for c in range(iss.cycles):
        io_cycle, io_write, io_addr, io_data, io_rdata, io_bus, fetch = samples[c]
        where = f"cycle {c}"
        assert fetch == int(c in fetch_cycles), f"{where}: fetch_o = {fetch}"
        assert io_cycle == int(c in ins or c in out_strobe), f"{where}: IO_CYCLE = {io_cycle}"
        assert io_write == int(c in out_strobe), f"{where}: IO_WRITE = {io_write}"
        if c in out_data:
            port, ac, start = out_data[c]
            assert io_data == ac, f"{where} (OUT at {start}): io_data_o 0x{io_data:04X}, AC 0x{ac:04X}"
            assert io_addr == port, f"{where}: IO_ADDR 0x{io_addr:02X}, want 0x{port:02X}"
            assert io_bus == ac, f"{where}: live bus 0x{io_bus:04X} during OUT"
            checked["out"] += c in out_strobe
        else:
            assert io_data == 0, f"{where}: io_data_o 0x{io_data:04X} outside an OUT's 3rd/4th clock"
        if c in ins:
            port, start = ins[c]
            assert io_addr == port, f"{where}: IO_ADDR 0x{io_addr:02X}, want 0x{port:02X}"
            assert io_bus == io_rdata
            checked["in"] += 1
            if port not in answered:
                assert io_rdata == 0, f"{where}: unanswered IN sees 0x{io_rdata:04X}"
                checked["unanswered"] += 1
        elif c not in out_data:
            assert io_bus == 0 and io_rdata == 0, f"{where}: the idle bus reads 0x{io_bus:04X}"
    assert checked["in"] == len(ins) and checked["out"] == len(out_strobe)
    assert checked["in"] + checked["out"] >= int(case.get("min_io", 1)) and checked["unanswered"] >= 1
    # the ISS reports each IO transaction with the cycle of its strobe (docs/contract-2011.md)
    assert [c for kind, _, _, c in dev.log if kind == "in"] == sorted(ins)
    assert [c for kind, _, _, c in dev.log if kind == "out"] == sorted(out_strobe)
    dut._log.info("io_bus_timing: %d cycles; %s", iss.cycles, checked)


def _sample(dut) -> tuple[int, int, int, int, int, int, int]:
    return (int(dut.io_cycle_o.value), int(dut.io_write_o.value), int(dut.io_addr_o.value),
            int(dut.io_data_o.value), int(dut.io_rdata_o.value), int(dut.io_bus_o.value),
            int(dut.fetch_o.value))


# -------------------------------------------------------------- reset_timing
async def _reset_timing(dut) -> None:
    """KEY0 in the middle of instructions (after the case's ``reset_after``
    instruction counts, ``reset_mid`` clocks into the next one, held
    ``reset_clocks`` clocks): while held, PC = AC = 0, no FETCH, no strobes, IR
    kept; after release one RESET clock, then FETCH; the ISS (reset at the
    same instruction) stays in lock-step, memory at the end equal."""
    case = load_case()
    words = case["words"]
    tb = ScompTB(dut)
    iss = Iss(words, TestDevice())
    await tb.reset(clocks=2)
    plan = list(case["reset_after"])                   # instructions to run before each reset
    hold = int(case.get("reset_clocks", 3))
    mid = int(case.get("reset_mid", 1))                # clocks into the next instruction
    fall = FallingEdge(dut.clk_o)
    for n_instr in plan:
        for _ in range(n_instr):
            pc_before, word = iss.pc, iss.mem[iss.pc]
            got = await tb.retire()
            iss.step()
            compare(iss, got, pc_before, word, f"reset_timing before a reset")
        for _ in range(mid):
            await RisingEdge(dut.clk_o)
        await fall
        ir_kept = int(dut.ir_o.value)
        dut.rstn_i.value = 0
        for k in range(hold):
            await fall                                 # mid-clock, k + 1 edges with rstn_i low
            assert (int(dut.pc_o.value), int(dut.ac_o.value), int(dut.fetch_o.value),
                    int(dut.io_cycle_o.value), int(dut.io_write_o.value), int(dut.io_data_o.value)) \
                == (0, 0, 0, 0, 0, 0), f"held in reset, clock {k}: registers or strobes not cleared"
        await tb.release()                             # checks the RESET clock
        assert int(dut.ir_o.value) == ir_kept, "IR changed by reset"
        iss.reset()
    for _ in range(int(case.get("after", 50))):
        pc_before, word = iss.pc, iss.mem[iss.pc]
        got = await tb.retire()
        iss.step()
        compare(iss, got, pc_before, word, "reset_timing after the last reset")
    await tb.hold_reset()
    mem = await tb.read_memory()
    bad = [a for a in range(isa.MEM_WORDS) if mem[a] != iss.mem[a]]
    assert not bad, f"memory differs at {[hex(a) for a in bad[:8]]}"


# -------------------------------------------------------------- memory_image
async def _memory_image(dut) -> None:
    """The memory as loaded from MEM_INIT_FILE equals the case's words."""
    case = load_case()
    tb = ScompTB(dut)
    await tb.hold_reset()
    mem = await tb.read_memory()
    bad = [a for a in range(isa.MEM_WORDS) if mem[a] != case["words"][a]]
    assert not bad, "memory differs from the .mif at " + ", ".join(
        f"0x{a:03X} (0x{mem[a]:04X}, want 0x{case['words'][a]:04X})" for a in bad[:8])
    await Timer(1, unit="ns")


@cocotb.test()
async def run_case(dut) -> None:
    """A directed program in lock-step with the ISS, checked against the spec."""
    await finish_with_timer(_run_case, dut)


@cocotb.test()
async def io_bus_timing(dut) -> None:
    """The IO bus clock by clock."""
    await finish_with_timer(_io_bus_timing, dut)


@cocotb.test()
async def reset_timing(dut) -> None:
    """KEY0 held mid-instruction; the RESET clock."""
    await finish_with_timer(_reset_timing, dut)


@cocotb.test()
async def memory_image(dut) -> None:
    """The memory as loaded from MEM_INIT_FILE."""
    await finish_with_timer(_memory_image, dut)
