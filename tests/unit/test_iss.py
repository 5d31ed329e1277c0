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
    return (cpu.pc, cpu.ac, cpu.ir, cpu.xreg, cpu.yreg, cpu.lo, cpu.hi, cpu.remai, tuple(cpu.stack),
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


@pytest.mark.parametrize("field", [0x100, 0x3FF, 0x000, 0x1FF])
def test_loadi_is_load_not_an_immediate(field):
    """The 2011 LOADI (0x1A) executes as LOAD: AC <- M[x], the field is an address."""
    data = {0x100: 0xBEEF, 0x3FF: 0x8001, 0x1FF: 0x1234}
    mem = image(I("LOADI", field), data=data)
    want = mem[field]            # field 0: the LOADI word itself
    assert ac_after(I("LOADI", field), data=data) == want
    assert isa.BY_NAME["LOADI"].code == 0x1A


def test_xreg_yreg_instructions():
    # AC <- 5; STOREX; INCX; INCX; AC <- 0x100 word; STOREY; INCY; LOADX -> 7; STORE; LOADY
    cpu = both(image(I("ADDI", 5), I("STOREX"), I("INCX"), I("INCX"), I("LOAD", 0x100), I("STOREY"),
                     I("INCY"), I("LOADX"), I("STORE", 0x101), I("LOADY"), data={0x100: 0xFFFF}))
    assert cpu.mem[0x101] == 7 and cpu.xreg == 7
    assert cpu.ac == 0x0000 == cpu.yreg, "INCY wraps 0xFFFF -> 0"


def test_scasm_2011_words_execute_as_nops():
    """0x0014..0x001A (what SCASM emitted for LOADX..LOADI) are NOPs: 2 clocks, nothing changes."""
    for w in range(0x0014, 0x001B):
        cpu = both(image(I("ADDI", 3), I("STOREX"), w, I("ADDI", 1)))
        assert cpu.ac == 4 and cpu.xreg == 3 and cpu.yreg == 0
        assert cpu.cycles == 3 + 3 + 2 + 3 + 3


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
    # 0 LOAD v; 1 Jcc 4; 2 LOAD one; 3 JUMP 3; 4 LOAD two; 5 JUMP 5
    mem = image(I("LOAD", 0x100), I(name, 4), I("LOAD", 0x101), I("JUMP", 3), I("LOAD", 0x102),
                data={0x100: ac, 0x101: 1, 0x102: 2})
    cpu = both(mem)
    assert cpu.ac == (2 if taken else 1)
    assert cpu.pc == (5 if taken else 3)


def test_jump():
    cpu = both(image(I("JUMP", 3), I("ADDI", 1), I("JUMP", 2), I("ADDI", 9), I("JUMP", 4)))
    assert cpu.ac == 9 and cpu.pc == 4


def test_conditional_jump_to_itself_is_not_a_halt():
    cpu = Iss(image(I("ADDI", 1), I("JPOS", 1)))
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
    (7, 2, 3, 1),                       # 7 / 2 = 3 r 1
    (0xFFF9, 2, 0xFFFC, 1),             # -7 / 2 = -4 r 1 (remainder never negative: LPM_DIVIDE)
    (7, 0xFFFE, 0xFFFD, 1),             # 7 / -2 = -3 r 1
    (0xFFF9, 0xFFFE, 4, 1),             # -7 / -2 = 4 r 1
    (0x8000, 0xFFFF, 0x8000, 0),        # -32768 / -1 = 0x8000 (wrapped) r 0
    (1234, 0, 0xFFFF, 1234),            # divide by zero: quotient 0xFFFF, REMAI = AC (docs/contract-2011.md)
    (0xFFF9, 0, 0xFFFF, 0xFFF9),
    (0x8000, 1, 0x8000, 0),
    (0xFFFF, 7, 0xFFFF, 6),             # -1 / 7 = -1 r 6
    (0x8000, 3, 0xD555, 1),             # -32768 / 3 = -10923 r 1
    (0, 5, 0, 0),
])
def test_div_and_drem(a, b, q, r):
    cpu = both(image(I("LOAD", 0x100), I("DIV", 0x101), I("STORE", 0x102), I("DREM"), data={0x100: a, 0x101: b}))
    assert cpu.mem[0x102] == q
    assert cpu.ac == r == cpu.remai


@given(a=st.integers(-32768, 32767), d=st.integers(-32768, 32767).filter(lambda v: v != 0))
@settings(max_examples=300, deadline=None)
def test_div_identity_with_positive_remainder(a, d):
    from scomp.iss import divide
    q, r = divide(a & 0xFFFF, d & 0xFFFF)
    assert 0 <= r < abs(d)
    qs = q - 0x10000 if q & 0x8000 else q
    assert (qs * d + r - a) % 0x10000 == 0      # a = q*d + r (q wrapped to 16 bits)


# ------------------------------------------------------------ stack
def test_call_return():
    # 0 CALL 4; 1 ADDI 1; 2 JUMP 2;  4 ADDI 5; 5 RETURN
    mem = image(I("CALL", 4), I("ADDI", 1), I("JUMP", 2), 0, I("ADDI", 5), I("RETURN"))
    cpu = both(mem)
    assert cpu.ac == 6
    assert cpu.stack == [0] * 8, "RETURN shifted the 1 out; the bottom 0 is kept"


def test_stack_is_8_zeros_at_configuration():
    assert Iss([]).stack == [0] * 8


def test_stack_overflow_nine_calls_drop_the_oldest():
    # Nine nested CALLs (addresses 0..8, each to the next).
    mem = [0] * 1024
    for a in range(9):
        mem[a] = I("CALL", a + 1)
    cpu = Iss(mem)
    for _ in range(9):
        cpu.step()
    assert cpu.stack == [9, 8, 7, 6, 5, 4, 3, 2], "the return address 1 fell off the bottom"
    fast = Iss(mem)
    fast.run_until(cpu.cycles)
    assert state(fast) == state(cpu)


def test_stack_underflow_extra_returns_repeat_the_bottom():
    # Nine CALLs at 0..8 (each to the next), a RETURN at 9; the test puts PC back on the
    # RETURN before each step and records where it goes.
    mem = [0] * 1024
    for a in range(9):
        mem[a] = I("CALL", a + 1)
    mem[9] = I("RETURN")
    cpu = Iss(mem)
    for _ in range(10):          # 9 CALLs and the first RETURN (to 9)
        cpu.step()
    assert cpu.pc == 9
    seen = []
    for _ in range(10):          # 7 more real returns, then the bottom (2) again and again
        cpu.pc = 9
        cpu.step()
        seen.append(cpu.pc)
    assert seen == [8, 7, 6, 5, 4, 3, 2, 2, 2, 2]
    assert cpu.stack == [2] * 8


def test_underflow_on_both_paths():
    # Eight nested CALLs at 0, 10, .., 70 (return addresses 1, 11, .., 71); each return address
    # jumps to a body that counts passes and RETURNs: 8 real returns, then the bottom entry (1)
    # again and again, until the count reaches 12.
    mem = [0] * 1024
    body = 0x200
    for k in range(8):
        mem[10 * k] = I("CALL", 10 * (k + 1) if k < 7 else body)
        mem[10 * k + 1] = I("JUMP", body)
    mem[body:body + 7] = [I("LOAD", 0x100), I("ADDI", 1), I("STORE", 0x100), I("SUB", 0x101),
                          I("JZERO", body + 6), I("RETURN"), I("JUMP", body + 6)]
    mem[0x101] = 12
    cpu = both(mem)
    assert cpu.mem[0x100] == 12 and cpu.stack == [1] * 8


def test_return_with_nothing_pushed_goes_to_0():
    mem = [0] * 1024
    mem[0] = I("LOAD", 0x100)
    mem[1] = I("ADDI", 1)
    mem[2] = I("STORE", 0x100)
    mem[3] = I("RETURN")          # the stack holds zeros: back to 0
    ref = Iss(mem)
    while ref.cycles < 60:
        ref.step()
    fast = Iss(mem)
    fast.run_until(ref.cycles)
    assert state(fast) == state(ref)
    assert ref.mem[0x100] >= 4 and ref.stack == [0] * 8


# ------------------------------------------------------------ IO
def test_in_out_strobe_cycle_and_ir_7_0():
    mem = image(I("ADDI", 3), I("OUT", 0x183), I("IN", 0x2A8), I("OUT", 0x01))
    cpu = both(mem, io_answers={0xA8: 0x4321})
    # ADDI at 0 (3 clocks); OUT starts at 3, its 4th clock (the strobe) is 6; IN starts at 7,
    # its 3rd clock is 9; OUT starts at 10 -> 13
    assert cpu.io.log == [("w", 0x83, 3, 6), ("r", 0xA8, 9, 0x4321), ("w", 0x01, 0x4321, 13)]


def test_in_without_io_reads_0_and_out_is_ignored():
    cpu = Iss(image(I("ADDI", 5), I("IN", 0x10), I("OUT", 0x01)))
    cpu.run(100)
    assert cpu.halted and cpu.ac == 0


def test_in_masks_device_value_to_16_bits():
    cpu = both(image(I("IN", 0x00)), io_answers={0x00: 0x12345})
    assert cpu.ac == 0x2345


# ------------------------------------------------------------ reserved, clocks
RESERVED = [c for c in range(64) if c not in isa.BY_CODE]


def test_reserved_codes_are_the_specs():
    assert RESERVED == list(range(0x22, 0x40))


@pytest.mark.parametrize("code", RESERVED)
def test_reserved_opcode_is_a_2_clock_nop(code):
    cpu = both(image(I("ADDI", 9), isa.encode(code, 0x3FF), I("ADDI", 1)))
    assert cpu.ac == 10
    assert cpu.cycles == 3 + 2 + 3 + 3


# The spec's table, written out here by hand (not read from isa.py).
SPEC_CLOCKS = {
    "NOP": 2, "LOAD": 3, "STORE": 4, "ADD": 3, "SUB": 3, "JUMP": 3, "JNEG": 3, "JPOS": 3, "JZERO": 3,
    "AND": 3, "OR": 3, "XOR": 3, "SHIFT": 3, "ADDI": 3, "ILOAD": 4, "ISTORE": 5, "CALL": 3, "RETURN": 3,
    "IN": 3, "OUT": 4, "LOADX": 3, "LOADY": 3, "STOREX": 3, "STOREY": 3, "INCX": 3, "INCY": 3, "LOADI": 3,
    "MULT": 3, "MLO": 3, "MHI": 3, "SHIFT2": 3, "DIV": 3, "DREM": 3, "SHIFT3": 3,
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
    cpu = Iss(image(I("ADDI", 1), I("ADDI", 1)))     # JUMP 2 at address 2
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
    cpu = Iss(image(I("ADDI", 1)))                     # halt at 1
    cpu.run_until(4)
    assert cpu.halted and cpu.cycles == 6 and cpu.instructions == 2
    cpu.run_until(100)
    assert cpu.cycles == 102 and cpu.instructions == 34   # 3 clocks per JUMP, as the loop would
    ref = Iss(image(I("ADDI", 1)))
    while ref.cycles < 100:
        ref.step()
    assert state(ref) == state(cpu)


def test_pc_wraps_from_1023_to_0():
    mem = [0] * 1024
    mem[0] = I("JUMP", 1022)
    mem[1022] = I("ADDI", 4)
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
    assert cpu.stack == [0] * 8 and cpu.pc == 5
    mem[5] = I("RETURN")
    mem[0] = I("JUMP", 0)
    cpu = Iss(mem)
    cpu.stack[:] = [0x3FF] * 8
    cpu.pc = 1023
    cpu.step()
    assert cpu.stack[0] == 0, "the address after 1023 is 0"


def test_reset_clears_pc_ac_keeps_everything_else():
    """KEY0: PC, AC (and the counters) cleared; IR, XREG, YREG, LO, HI, REMAI, the stack
    and memory kept (memory is not reloaded)."""
    cpu = Iss(image(I("ADDI", 3), I("STORE", 0x100), I("STOREX"), I("INCY"), I("MULT", 0x100),
                    I("DIV", 0x101), I("CALL", 8), 0, I("ADDI", 1), data={0x101: 2}))
    cpu.run(1000)
    assert cpu.halted
    before = (cpu.ir, cpu.xreg, cpu.yreg, cpu.lo, cpu.hi, cpu.remai, list(cpu.stack))
    assert before == (I("JUMP", 9), 3, 1, 9, 0, 1, [7, 0, 0, 0, 0, 0, 0, 0])
    cpu.reset()
    assert (cpu.pc, cpu.ac, cpu.cycles, cpu.instructions, cpu.halted) == (0, 0, 0, 0, False)
    assert (cpu.ir, cpu.xreg, cpu.yreg, cpu.lo, cpu.hi, cpu.remai, list(cpu.stack)) == before
    assert cpu.mem[0x100] == 3
    # and it runs again from 0 on the kept memory, on both paths
    ref = Iss(cpu.mem)
    ref.xreg, ref.yreg, ref.lo, ref.hi, ref.remai, ref.ir = cpu.xreg, cpu.yreg, cpu.lo, cpu.hi, cpu.remai, cpu.ir
    ref.stack[:] = cpu.stack
    cpu.run(1000)
    while not ref.halted:
        ref.step()
    assert state(ref) == state(cpu)


def test_memory_image_padding_and_limit():
    assert Iss([1, 2]).mem == [1, 2] + [0] * 1022
    with pytest.raises(ValueError):
        Iss([0] * 1025)


# ------------------------------------------------------------ self-modifying code
def test_store_over_an_instruction_is_executed_fast_path():
    # 0 LOAD New; 1 STORE 3; 2 NOP; 3 NOP (becomes LOAD 0x101); 4 halt
    mem = image(I("LOAD", 0x100), I("STORE", 3), I("NOP"), I("NOP"), data={0x100: I("LOAD", 0x101), 0x101: 7})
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
    mem = image(I("ADDI", 0), I("STORE", 1))      # STORE 1 overwrites itself with 0 (NOP)
    cpu = Iss(mem)
    cpu.run_until(4)
    assert cpu.ir == I("STORE", 1) and cpu.mem[1] == 0
    ref = Iss(mem)
    ref.step()
    ref.step()
    assert state(ref) == state(cpu)


def test_poke_updates_the_decoded_program():
    cpu = Iss(image(I("ADDI", 1)))
    cpu.poke(0, I("ADDI", 9))
    cpu.run(100)
    assert cpu.ac == 9


def test_external_write_with_invalidate():
    cpu = Iss(image(I("ADDI", 1)))
    cpu.mem[0] = I("ADDI", 8)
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
    from tb.tools.bench_iss import measure
    res = measure(0.05)
    assert res["iss_instructions_per_s"] > 0 and res["iss_bench_instructions"] > 1000
    assert res["iss_cycles_per_s"] > res["iss_instructions_per_s"]
