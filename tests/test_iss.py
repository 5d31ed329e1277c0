"""The instruction-set simulator against the spec (shared/spec/scomp-isa.md).

Programs are built from the opcode table with isa.encode (not with the
assembler), so an assembler bug cannot hide an ISS bug.  Every behaviour is
checked on both execution paths: step() (reference) and run() (fast loop).
"""
from __future__ import annotations

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scomp import isa
from scomp.iss import Iss


def I(name: str, operand: int = 0) -> int:  # noqa: E743 - reads like the source
    return isa.encode(isa.BY_NAME[name].code, operand)


HALT_AT = 0x3F0


def image(*words: int, data: dict[int, int] | None = None) -> list[int]:
    """Words from address 0, then a JUMP-to-self halt; ``data`` at fixed addresses."""
    mem = [0] * 1024
    for a, w in enumerate(words):
        mem[a] = w & 0xFFFF
    mem[len(words)] = I("JUMP", len(words))
    for a, v in (data or {}).items():
        mem[a] = v & 0xFFFF
    return mem


class Recorder:
    """An IoBus that logs every access; reads answer f(addr, cycle)."""

    def __init__(self, answers: dict[int, int] | None = None) -> None:
        self.log: list[tuple] = []
        self.answers = answers or {}

    def io_read(self, addr: int, cycle: int) -> int:
        v = self.answers.get(addr, (addr * 7 + cycle) & 0xFFFF)
        self.log.append(("r", addr, cycle, v))
        return v

    def io_write(self, addr: int, value: int, cycle: int) -> None:
        self.log.append(("w", addr, value, cycle))


def state(cpu: Iss) -> tuple:
    return (cpu.pc, cpu.ac, cpu.ir, cpu.lo, cpu.hi, cpu.remai, tuple(cpu.stack),
            cpu.cycles, cpu.instructions, cpu.halted, tuple(cpu.mem))


def both(mem: list[int], io_answers: dict[int, int] | None = None, max_cycles: int = 10_000) -> Iss:
    """Run ``mem`` to its halt on both paths; assert they agree; return the fast one."""
    ref = Iss(mem, Recorder(io_answers))
    while not ref.halted and ref.cycles < max_cycles:
        ref.step()
    fast = Iss(mem, Recorder(io_answers))
    fast.run(max_cycles)
    assert state(fast) == state(ref)
    assert fast.io.log == ref.io.log
    assert fast.halted, "program did not reach its halt"
    return fast


def ac_after(*words: int, data: dict[int, int] | None = None) -> int:
    return both(image(*words, data=data)).ac


# ------------------------------------------------------------ data moves
def test_load_store():
    cpu = both(image(I("LOAD", 0x100), I("STORE", 0x101), data={0x100: 0xBEEF}))
    assert cpu.ac == 0xBEEF and cpu.mem[0x101] == 0xBEEF


@pytest.mark.parametrize("a, b, want", [
    (0x7FFF, 1, 0x8000),   # signed overflow wraps
    (0xFFFF, 1, 0x0000),   # carry out is lost
    (0x8000, 0x8000, 0),
    (1234, 4321, 5555),
])
def test_add_wraps(a, b, want):
    assert ac_after(I("LOAD", 0x100), I("ADD", 0x101), data={0x100: a, 0x101: b}) == want


@pytest.mark.parametrize("a, b, want", [
    (0, 1, 0xFFFF),
    (0x8000, 1, 0x7FFF),   # -32768 - 1 wraps to +32767
    (5, 7, 0xFFFE),
])
def test_sub_wraps(a, b, want):
    assert ac_after(I("LOAD", 0x100), I("SUB", 0x101), data={0x100: a, 0x101: b}) == want


@pytest.mark.parametrize("name, a, b, want", [
    ("AND", 0xF0F0, 0xFF00, 0xF000),
    ("OR", 0xF0F0, 0x0F01, 0xFFF1),
    ("XOR", 0xFFFF, 0x8001, 0x7FFE),
])
def test_logic(name, a, b, want):
    assert ac_after(I("LOAD", 0x100), I(name, 0x101), data={0x100: a, 0x101: b}) == want


@pytest.mark.parametrize("imm, start, want", [
    (511, 0, 511), (-512, 0, 0xFE00), (-1, 0, 0xFFFF), (1, 0xFFFF, 0), (-1, 0x8000, 0x7FFF),
])
def test_addi_sign_extends_and_wraps(imm, start, want):
    assert ac_after(I("LOAD", 0x100), I("ADDI", imm & 0x3FF), data={0x100: start}) == want


@pytest.mark.parametrize("imm, want", [(511, 0x01FF), (-512, 0xFE00), (-1, 0xFFFF), (0, 0)])
def test_loadi(imm, want):
    assert ac_after(I("LOADI", imm & 0x3FF)) == want


def test_iload_istore_use_low_10_bits_of_pointer():
    cpu = both(image(
        I("ILOAD", 0x100),      # pointer 0x0605 -> address 0x205
        I("ISTORE", 0x101),     # pointer 0xFE10 -> address 0x210
        data={0x100: 0x0605, 0x101: 0xFE10, 0x205: 0x1234},
    ))
    assert cpu.ac == 0x1234
    assert cpu.mem[0x210] == 0x1234


# ------------------------------------------------------------ branches
@pytest.mark.parametrize("name, ac, taken", [
    ("JNEG", 0x8000, True), ("JNEG", 0xFFFF, True), ("JNEG", 0, False), ("JNEG", 0x7FFF, False),
    ("JPOS", 1, True), ("JPOS", 0x7FFF, True), ("JPOS", 0, False), ("JPOS", 0x8000, False), ("JPOS", 0xFFFF, False),
    ("JZERO", 0, True), ("JZERO", 1, False), ("JZERO", 0x8000, False),
])
def test_conditional_jumps(name, ac, taken):
    # 0 LOAD v; 1 Jcc 4; 2 LOADI 1; 3 JUMP 3; 4 LOADI 2; 5 JUMP 5
    mem = image(I("LOAD", 0x100), I(name, 4), I("LOADI", 1), I("JUMP", 3), I("LOADI", 2), data={0x100: ac})
    cpu = both(mem)
    assert cpu.ac == (2 if taken else 1)
    assert cpu.pc == (5 if taken else 3)


def test_jump():
    cpu = both(image(I("JUMP", 3), I("LOADI", 1), I("JUMP", 2), I("LOADI", 9), I("JUMP", 4)))
    assert cpu.ac == 9 and cpu.pc == 4


def test_conditional_jump_to_itself_is_not_a_halt():
    cpu = Iss(image(I("LOADI", 1), I("JPOS", 1)))
    cpu.run(300)
    assert not cpu.halted and cpu.cycles >= 300


# ------------------------------------------------------------ shifts
@pytest.mark.parametrize("ac, field, want", [
    (0x1234, 0, 0x1234),            # left by 0
    (0x0001, 15, 0x8000),           # left by 15
    (0x8001, 1, 0x0002),            # bits leave at the top
    (0x1234, 0x10, 0x1234),         # right by 0
    (0x8000, 0x10 | 15, 0x0001),    # right by 15: logical, no sign copy
    (0xFFFF, 0x10 | 8, 0x00FF),
    (0xABCD, 0x3E0 | 4, 0xBCD0),    # operand bits 9..5 are ignored
])
def test_shift(ac, field, want):
    assert ac_after(I("LOAD", 0x100), I("SHIFT", field), data={0x100: ac}) == want


@pytest.mark.parametrize("ac, amount, want", [
    (0x1234, 0x00, 0x1234),   # bit 4 = 0: RIGHT, by 0
    (0x8000, 0x0F, 0x0001),   # right 15, logical
    (0x00F0, 0x04, 0x000F),
    (0x1234, 0x10, 0x1234),   # bit 4 = 1: LEFT, by 0
    (0x0001, 0x1F, 0x8000),   # left 15
    (0x00F0, 0x14, 0x0F00),
    (0x00F0, 0xFFE4, 0x000F), # only M[x][4:0] counts
])
def test_shift2_direction_is_inverse_of_shift(ac, amount, want):
    assert ac_after(I("LOAD", 0x100), I("SHIFT2", 0x101), data={0x100: ac, 0x101: amount}) == want


@pytest.mark.parametrize("ac, amount, want", [
    (0x8001, 0x01, 0xC000),   # rotate right 1
    (0x8001, 0x11, 0x0003),   # rotate left 1
    (0x1234, 0x00, 0x1234),
    (0x1234, 0x10, 0x1234),
    (0x1234, 0x04, 0x4123),
    (0x1234, 0x14, 0x2341),
    (0x0001, 0x0F, 0x0002),   # right 15 = left 1
    (0x0001, 0x1F, 0x8000),   # left 15 = right 1
])
def test_shift3_rotates(ac, amount, want):
    assert ac_after(I("LOAD", 0x100), I("SHIFT3", 0x101), data={0x100: ac, 0x101: amount}) == want


# ------------------------------------------------------------ MULT / DIV
@pytest.mark.parametrize("a, b, hi, lo", [
    (3, 4, 0x0000, 0x000C),
    (0xFFFE, 3, 0xFFFF, 0xFFFA),            # -2 * 3 = -6
    (0x8000, 0x8000, 0x4000, 0x0000),       # -32768 * -32768 = 2^30
    (0x7FFF, 0x7FFF, 0x3FFF, 0x0001),
    (0x8000, 0x7FFF, 0xC000, 0x8000),
    (0xFFFF, 0xFFFF, 0x0000, 0x0001),
])
def test_mult_signed_into_hi_lo(a, b, hi, lo):
    cpu = both(image(I("LOAD", 0x100), I("MULT", 0x101), I("STORE", 0x102), I("MLO"), I("STORE", 0x103), I("MHI"),
                     data={0x100: a, 0x101: b}))
    assert cpu.mem[0x102] == a, "MULT leaves AC unchanged"
    assert cpu.mem[0x103] == lo and cpu.ac == hi
    assert (cpu.lo, cpu.hi) == (lo, hi)


@pytest.mark.parametrize("a, b, q, r", [
    (7, 2, 3, 1),
    (0xFFF9, 2, 0xFFFD, 0xFFFF),        # -7 / 2 = -3 rem -1 (truncation, sign of dividend)
    (7, 0xFFFE, 0xFFFD, 1),             # 7 / -2 = -3 rem 1
    (0xFFF9, 0xFFFE, 3, 0xFFFF),        # -7 / -2 = 3 rem -1
    (1234, 0, 0xFFFF, 1234),            # divide by zero: AC 0xFFFF, REMAI old AC
    (0x8000, 0xFFFF, 0x8000, 0),        # -32768 / -1
    (0x8000, 1, 0x8000, 0),
    (0, 5, 0, 0),
])
def test_div_and_rem(a, b, q, r):
    cpu = both(image(I("LOAD", 0x100), I("DIV", 0x101), I("STORE", 0x102), I("REM"), data={0x100: a, 0x101: b}))
    assert cpu.mem[0x102] == q
    assert cpu.ac == r == cpu.remai


# ------------------------------------------------------------ stack
def test_call_return():
    # 0 CALL 4; 1 ADDI 1; 2 JUMP 2;  4 LOADI 5; 5 RETURN
    mem = image(I("CALL", 4), I("ADDI", 1), I("JUMP", 2), 0, I("LOADI", 5), I("RETURN"))
    cpu = both(mem)
    assert cpu.ac == 6 and cpu.stack == []


def test_stack_ninth_push_drops_oldest_and_empty_pop_gives_0():
    # Nine nested CALLs (addresses 0..8, each to the next), then RETURNs.
    mem = [0] * 1024
    for a in range(9):
        mem[a] = I("CALL", a + 1)
    # at 9: RETURN x 9 recorded by storing AC markers along the way
    mem[9] = I("RETURN")      # -> 9 (return address of the CALL at 8)
    cpu = Iss(mem)
    for _ in range(9):
        cpu.step()
    assert cpu.stack == [2, 3, 4, 5, 6, 7, 8, 9], "the return address 1 was dropped"
    ref = Iss(mem)
    ref.run_until(cpu.cycles)
    assert state(ref) == state(cpu)
    # pop all eight, then an empty pop gives PC 0
    cpu.mem[9] = I("RETURN")
    for want in (9, 8, 7, 6, 5, 4, 3, 2):
        cpu.pc = 9
        cpu.step()
        assert cpu.pc == want
    cpu.pc = 9
    cpu.step()
    assert cpu.pc == 0 and cpu.stack == []


def test_return_on_empty_stack_goes_to_0_fast_path():
    mem = [0] * 1024
    mem[0] = I("LOADI", 7)
    mem[1] = I("JZERO", 5)       # not taken the first time
    mem[2] = I("LOADI", 0)
    mem[3] = I("RETURN")          # empty: back to 0
    mem[5] = I("JUMP", 5)
    ref = Iss(mem)
    while ref.cycles < 60:
        ref.step()
    fast = Iss(mem)
    fast.run_until(ref.cycles)
    assert state(fast) == state(ref)
    assert ref.instructions > 8


# ------------------------------------------------------------ IO
def test_in_out_strobe_cycle_and_ir_7_0():
    mem = image(I("LOADI", 3), I("OUT", 0x183), I("IN", 0x2A8), I("OUT", 0x01))
    cpu = both(mem, io_answers={0xA8: 0x4321})
    # LOADI at 0 (3 clocks), OUT starts at 3 -> strobe 5 (4 clocks), IN starts at 7 -> strobe 9, OUT at 10 -> 12
    assert cpu.io.log == [("w", 0x83, 3, 5), ("r", 0xA8, 9, 0x4321), ("w", 0x01, 0x4321, 12)]


def test_in_without_io_reads_0_and_out_is_ignored():
    cpu = Iss(image(I("LOADI", 5), I("IN", 0x10), I("OUT", 0x01)))
    cpu.run(100)
    assert cpu.halted and cpu.ac == 0


def test_in_masks_device_value_to_16_bits():
    cpu = both(image(I("IN", 0x00)), io_answers={0x00: 0x12345})
    assert cpu.ac == 0x2345


# ------------------------------------------------------------ reserved, clocks
RESERVED = [c for c in range(64) if c not in isa.BY_CODE]


def test_reserved_codes_are_the_specs():
    assert RESERVED == [0x14, 0x15, 0x16, 0x1F] + list(range(0x20, 0x40))


@pytest.mark.parametrize("code", RESERVED)
def test_reserved_opcode_is_a_2_clock_nop(code):
    cpu = both(image(I("LOADI", 9), isa.encode(code, 0x3FF), I("ADDI", 1)))
    assert cpu.ac == 10
    assert cpu.cycles == 3 + 2 + 3 + 3


# The spec's table, written out here by hand (not read from isa.py).
SPEC_CLOCKS = {
    "NOP": 2, "LOAD": 3, "STORE": 4, "ADD": 3, "SUB": 3, "JUMP": 3, "JNEG": 3, "JPOS": 3, "JZERO": 3,
    "AND": 3, "OR": 3, "XOR": 3, "SHIFT": 3, "ADDI": 3, "ILOAD": 4, "ISTORE": 5, "CALL": 3, "RETURN": 3,
    "IN": 3, "OUT": 4, "LOADI": 3, "MULT": 3, "MLO": 3, "MHI": 3, "DIV": 3, "REM": 3, "SHIFT2": 3, "SHIFT3": 3,
}


def test_clock_table_covers_every_instruction():
    assert set(SPEC_CLOCKS) == set(isa.BY_NAME)


@pytest.mark.parametrize("name", sorted(SPEC_CLOCKS))
def test_clocks_per_instruction(name):
    op = isa.BY_NAME[name]
    # operand 0x10 keeps jumps/calls out of the way of the measurement: we measure one step
    operand = 0 if op.operand is isa.Operand.NONE else 0x10
    for path in ("step", "run"):
        cpu = Iss(image(isa.encode(op.code, operand)), Recorder())
        if path == "step":
            cpu.step()
        else:
            cpu.run_until(1)
        assert cpu.cycles == SPEC_CLOCKS[name], path
        assert cpu.instructions == 1


# ------------------------------------------------------------ halt, run, reset
def test_halt_jump_to_itself_is_executed_once_and_counted():
    cpu = Iss(image(I("LOADI", 1), I("ADDI", 1)))     # JUMP 2 at address 2
    cpu.run(1_000_000)
    assert cpu.halted
    assert (cpu.pc, cpu.ac, cpu.instructions, cpu.cycles) == (2, 2, 3, 9)
    assert cpu.ir == I("JUMP", 2)
    cpu.run(2_000_000)                                   # halted: nothing more
    assert cpu.cycles == 9


def test_run_stops_at_max_cycles_boundary():
    cpu = Iss([I("JUMP", 1), I("JUMP", 0)])
    cpu.run(10)
    assert not cpu.halted
    assert cpu.cycles == 12 and cpu.instructions == 4    # first boundary >= 10


def test_run_until_keeps_executing_after_halt_with_exact_counts():
    cpu = Iss(image(I("LOADI", 1)))                     # halt at 1
    cpu.run_until(4)
    assert cpu.halted and cpu.cycles == 6 and cpu.instructions == 2
    cpu.run_until(100)
    assert cpu.cycles == 102 and cpu.instructions == 34   # 3 clocks per JUMP, as the loop would
    ref = Iss(image(I("LOADI", 1)))
    while ref.cycles < 100:
        ref.step()
    assert state(ref) == state(cpu)


def test_pc_wraps_from_1023_to_0():
    mem = [0] * 1024
    mem[0] = I("JUMP", 1022)
    mem[1022] = I("LOADI", 4)
    mem[1023] = I("STORE", 0)      # address 0 becomes 0x0004, a NOP, so the wrap is seen once
    mem[1] = I("ADDI", 1)
    mem[2] = I("JUMP", 2)
    cpu = both(mem)
    assert cpu.ac == 5 and cpu.pc == 2 and cpu.instructions == 6


def test_call_at_1023_pushes_0():
    mem = [0] * 1024
    mem[0] = I("JUMP", 1023)
    mem[1023] = I("CALL", 5)
    mem[5] = I("JUMP", 5)
    cpu = both(mem)
    assert cpu.stack == [0]


def test_reset_clears_registers_keeps_memory():
    cpu = Iss(image(I("LOADI", 3), I("STORE", 0x100), I("MULT", 0x100), I("DIV", 0x101), I("CALL", 5)))
    cpu.run(1000)
    assert cpu.mem[0x100] == 3 and cpu.stack
    cpu.reset()
    assert (cpu.pc, cpu.ac, cpu.ir, cpu.lo, cpu.hi, cpu.remai, cpu.stack) == (0, 0, 0, 0, 0, 0, [])
    assert (cpu.cycles, cpu.instructions, cpu.halted) == (0, 0, False)
    assert cpu.mem[0x100] == 3


def test_memory_image_padding_and_limit():
    assert Iss([1, 2]).mem == [1, 2] + [0] * 1022
    with pytest.raises(ValueError):
        Iss([0] * 1025)


# ------------------------------------------------------------ self-modifying code
def test_store_over_an_instruction_is_executed_fast_path():
    # 0 LOAD New; 1 STORE 3; 2 NOP; 3 NOP (becomes LOADI 7); 4 halt
    mem = image(I("LOAD", 0x100), I("STORE", 3), I("NOP"), I("NOP"), data={0x100: I("LOADI", 7)})
    cpu = both(mem)
    assert cpu.ac == 7


def test_istore_over_the_halt_and_a_loop_body():
    # a loop body rewritten each pass: ADDI 1 becomes ADDI 2 after the first pass
    mem = [0] * 1024
    mem[0] = I("LOAD", 0x101)
    mem[1] = I("ADDI", 1)            # rewritten to ADDI 2 by the ISTORE below
    mem[2] = I("STORE", 0x101)
    mem[3] = I("LOAD", 0x100)
    mem[4] = I("ISTORE", 0x102)      # M[M[0x102]] = M[1] <- ADDI 2
    mem[5] = I("LOAD", 0x101)
    mem[6] = I("SUB", 0x103)
    mem[7] = I("JNEG", 0)
    mem[8] = I("JUMP", 8)
    mem[0x100] = I("ADDI", 2)
    mem[0x102] = 1
    mem[0x103] = 9
    cpu = both(mem)
    assert cpu.mem[0x101] == 9        # 1, then +2 a pass: 3, 5, 7, 9
    assert cpu.mem[1] == I("ADDI", 2)


def test_store_over_the_running_instruction_keeps_ir():
    mem = image(I("LOADI", 0), I("STORE", 1))      # STORE 1 overwrites itself with 0 (NOP)
    cpu = Iss(mem)
    cpu.run_until(4)
    assert cpu.ir == I("STORE", 1) and cpu.mem[1] == 0
    ref = Iss(mem)
    ref.step()
    ref.step()
    assert state(ref) == state(cpu)


def test_poke_updates_the_decoded_program():
    cpu = Iss(image(I("LOADI", 1)))
    cpu.poke(0, I("LOADI", 9))
    cpu.run(100)
    assert cpu.ac == 9


def test_external_write_with_invalidate():
    cpu = Iss(image(I("LOADI", 1)))
    cpu.mem[0] = I("LOADI", 8)
    cpu.invalidate(0)
    cpu.run(100)
    assert cpu.ac == 8


# ------------------------------------------------------------ step() vs run() on random programs
_COMMON = [op.code for op in isa.OPS]


def _random_memory(rng: random.Random) -> list[int]:
    mem = []
    for _ in range(1024):
        r = rng.random()
        if r < 0.75:
            code = rng.choice(_COMMON)
        elif r < 0.80:
            code = rng.choice(RESERVED)
        else:
            mem.append(rng.getrandbits(16))
            continue
        # small addresses so data and code mix and self-modification happens
        field = rng.getrandbits(6) if rng.random() < 0.7 else rng.getrandbits(10)
        mem.append(isa.encode(code, field))
    return mem


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), budget=st.integers(1, 3000))
def test_run_and_step_agree_on_random_programs(seed, budget):
    mem = _random_memory(random.Random(seed))
    ref = Iss(mem, Recorder())
    while ref.cycles < budget:
        ref.step()
    fast = Iss(mem, Recorder())
    fast.run_until(budget)
    assert state(fast) == state(ref)
    assert fast.io.log == ref.io.log
    # run() in slices lands on the same state as one run()
    sliced = Iss(mem, Recorder())
    while sliced.cycles < budget:
        sliced.run_until(min(budget, sliced.cycles + 7))
    assert state(sliced) == state(ref)


def test_bench_program_runs_and_reports():
    """The bench's program assembles and runs; no speed is asserted here."""
    from scomp.bench_iss import measure
    res = measure(0.05)
    assert res["iss_instructions_per_s"] > 0 and res["iss_bench_instructions"] > 1000
    assert res["iss_cycles_per_s"] > res["iss_instructions_per_s"]
