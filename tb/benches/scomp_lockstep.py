"""The lock-step differential test: one random program (tb/models/programs.py)
on rtl/scomp.vhd and on scomp.iss.Iss side by side (pytest never imports this).

Driven by ``tests/hdl/test_scomp_lockstep.py``, which names in the environment:
``DIFF_SEED`` (this program's seed; the .mif it wrote is MEM_INIT_FILE),
``DIFF_BUDGET`` (instructions to run) and ``DIFF_SUMMARY`` (a JSON file this
test writes: counts, or the mismatch).

At every instruction the RTL's pc, ir, ac, halt and clock count are compared
with the ISS's. The CPU (and the ISS) is reset when it halts and every
RESET_MIN..RESET_MAX instructions (random, from the seed); the program ends
early once it has overwritten its prologue (``RunPolicy``). At the end all
1024 words of memory are compared through the dbg port. A mismatch reports
the first differing instruction, disassembled, the instructions before it,
and the seed and budget that reproduce it.
"""
from __future__ import annotations

import json
import os
from collections import Counter, deque

import cocotb
from cocotb.triggers import Timer

from scomp import isa
from scomp.disasm import disassemble
from scomp.iss import Iss
from tb.benches.scomp import ScompTB
from tb.models.programs import RunPolicy, TestDevice, corner_programs, random_program


RETURN_CODE = isa.BY_NAME["RETURN"].code


def _reproduce(seed: int, budget: int) -> str:
    return (f"reproduce with: DIFF_SEED={seed} DIFF_INSTRUCTIONS={budget} "
            f".venv/bin/python -m pytest tests/hdl/test_scomp_lockstep.py")


@cocotb.test()
async def lockstep_random(dut) -> None:
    seed = int(os.environ["DIFF_SEED"])
    budget = int(os.environ["DIFF_BUDGET"])
    summary_path = os.environ["DIFF_SUMMARY"]
    words = random_program(seed)
    dev = TestDevice()
    iss = Iss(words, dev)
    policy = RunPolicy(seed)
    tb = ScompTB(dut)
    await tb.reset(clocks=2)

    ops: Counter[int] = Counter()
    recent: deque[str] = deque(maxlen=8)
    summary = {"seed": seed, "budget": budget, "instructions": 0, "cycles": 0, "resets": 0,
               "halts": 0, "in": 0, "out": 0, "ended_early": False, "mismatch": None}
    cycles_done = 0
    n = 0
    retire = tb.retire
    step = iss.step
    try:
        while n < budget:
            pc_before = iss.pc
            got = await retire()
            step()
            n += 1
            ir = iss.ir
            if (got.halt, got.pc, got.ir, got.ac, got.next_cycle) != (
                    int(iss.halted), iss.pc, ir, iss.ac, iss.cycles):
                want = (int(iss.halted), iss.pc, ir, iss.ac, iss.cycles)
                have = (got.halt, got.pc, got.ir, got.ac, got.next_cycle)
                diffs = ", ".join(f"{k} rtl=0x{h:X} iss=0x{w:X}" for k, h, w in
                                  zip(("halt", "pc", "ir", "ac", "cycles"), have, want) if h != w)
                msg = (f"RTL and ISS differ at random instruction {n} (seed {seed}, {policy.life + 1} since "
                       f"the last reset): 0x{pc_before:03X}: 0x{ir:04X} {disassemble(ir)}: {diffs}\n"
                       f"  before it:\n    " + "\n    ".join(recent) + "\n  " + _reproduce(seed, budget))
                summary["mismatch"] = msg
                raise AssertionError(msg)
            code = ir >> 10
            ops[code] += 1
            recent.append(f"0x{pc_before:03X}: 0x{ir:04X} {disassemble(ir):16} -> pc 0x{iss.pc:03X} "
                          f"ac 0x{iss.ac:04X}")
            action = policy.after_step(iss.halted, iss.mem, code == RETURN_CODE and iss.pc == pc_before)
            if action is not None:
                summary["halts"] += int(iss.halted)
                if action == "end":                  # the prologue is gone: next program
                    summary["ended_early"] = True
                    break
                summary["resets"] += 1
                cycles_done += iss.cycles
                await tb.reset(clocks=1)
                iss.reset()
                recent.append("-- reset --")
        # all memory, through the dbg port, with the CPU held in reset
        cycles_done += iss.cycles
        await tb.hold_reset()
        mem = await tb.read_memory()
        bad = [a for a in range(isa.MEM_WORDS) if mem[a] != iss.mem[a]]
        if bad:
            msg = (f"memory differs after {n} random instructions (seed {seed}) at "
                   + ", ".join(f"0x{a:03X} (rtl 0x{mem[a]:04X}, iss 0x{iss.mem[a]:04X})" for a in bad[:8])
                   + "\n  " + _reproduce(seed, budget))
            summary["mismatch"] = msg
            raise AssertionError(msg)
    finally:
        summary["instructions"] = n
        summary["cycles"] = cycles_done
        summary["in"] = ops[isa.BY_NAME["IN"].code]
        summary["out"] = ops[isa.BY_NAME["OUT"].code]
        summary["ops"] = {(isa.BY_CODE[c].mnemonic if c in isa.BY_CODE else "reserved"): 0 for c in range(64)}
        for c, k in ops.items():
            summary["ops"][isa.BY_CODE[c].mnemonic if c in isa.BY_CODE else "reserved"] += k
        with open(summary_path, "w") as fh:
            json.dump(summary, fh)
        await Timer(1, unit="ns")     # never end right after a VHDL clock edge (GHDL would run on)
    dut._log.info("seed %d: %d instructions, %d cycles, %d resets (%d halts): no mismatch",
                  seed, n, cycles_done, summary["resets"], summary["halts"])


@cocotb.test()
async def lockstep_corners(dut) -> None:
    """Corner program ``$DIFF_CORNER`` (tb.models.programs.corner_programs) to its
    halt on both sides: every instruction compared, then all memory."""
    index = int(os.environ["DIFF_CORNER"])
    summary_path = os.environ["DIFF_SUMMARY"]
    words = corner_programs()[index]
    iss = Iss(words, TestDevice())
    tb = ScompTB(dut)
    summary = {"program": index, "instructions": 0, "mismatch": None, "ops": []}
    ops: Counter[int] = Counter()
    recent: deque[str] = deque(maxlen=8)
    n = 0
    try:
        await tb.reset(clocks=2)
        while not iss.halted:
            pc_before = iss.pc
            got = await tb.retire()
            iss.step()
            n += 1
            ir = iss.ir
            want = (int(iss.halted), iss.pc, ir, iss.ac, iss.cycles)
            have = (got.halt, got.pc, got.ir, got.ac, got.next_cycle)
            if have != want:
                diffs = ", ".join(f"{k} rtl=0x{h:X} iss=0x{w:X}" for k, h, w in
                                  zip(("halt", "pc", "ir", "ac", "cycles"), have, want) if h != w)
                msg = (f"RTL and ISS differ in corner program {index}, instruction {n}: "
                       f"0x{pc_before:03X}: 0x{ir:04X} {disassemble(ir)}: {diffs}\n  before it:\n    "
                       + "\n    ".join(recent))
                summary["mismatch"] = msg
                raise AssertionError(msg)
            ops[ir >> 10] += 1
            recent.append(f"0x{pc_before:03X}: 0x{ir:04X} {disassemble(ir):16} -> pc 0x{iss.pc:03X} ac 0x{iss.ac:04X}")
            if n > 20000:
                raise AssertionError(f"corner program {index} did not halt")
        await tb.hold_reset()
        mem = await tb.read_memory()
        bad = [a for a in range(isa.MEM_WORDS) if mem[a] != iss.mem[a]]
        if bad:
            msg = (f"memory differs after corner program {index} at "
                   + ", ".join(f"0x{a:03X} (rtl 0x{mem[a]:04X}, iss 0x{iss.mem[a]:04X})" for a in bad[:8]))
            summary["mismatch"] = msg
            raise AssertionError(msg)
    finally:
        summary["instructions"] = n
        summary["ops"] = sorted(ops)
        with open(summary_path, "w") as fh:
            json.dump(summary, fh)
        await Timer(1, unit="ns")
