"""cocotb tests of the LPM stand-ins (rtl/lpm_*.vhd), each against plain Python.

Run by ``tests/hdl/test_lpm.py`` (pytest never imports this module). Each
unit gets the edge values exhaustively (0, 1, -1, 0x7FFF, 0x8000 in all pairs;
for the shifter every amount and direction) and seeded random operands.
``$LPM_SEED`` (default 2031) and ``$LPM_RANDOM`` (default 3000 operand sets
per unit) set the random part; a failure names the seed.

The Python references here are written from the spec table, independently
of the ISS.
"""
from __future__ import annotations

import os
import random

import cocotb
from cocotb.triggers import Timer

EDGES = (0x0000, 0x0001, 0xFFFF, 0x7FFF, 0x8000)
SEED = int(os.environ.get("LPM_SEED", "2031"))
N_RANDOM = int(os.environ.get("LPM_RANDOM", "3000"))


def s16(v: int) -> int:
    v &= 0xFFFF
    return v - 0x10000 if v & 0x8000 else v


def ref_mult(a: int, b: int) -> int:
    return (s16(a) * s16(b)) & 0xFFFFFFFF


def ref_divide(n: int, d: int) -> tuple[int, int]:
    """(quotient, remainder) of LPM_DIVIDE with the remainder positive (the
    spec): n = q*d + r with 0 <= r < |d|; /0 -> (0xFFFF, n); -32768/-1 ->
    (0x8000, 0)."""
    if d & 0xFFFF == 0:
        return 0xFFFF, n & 0xFFFF
    a, b = s16(n), s16(d)
    r = a % abs(b)                      # Python: 0 <= r < |b|
    q = (a - r) // b
    assert a == q * b + r and 0 <= r < abs(b)
    return q & 0xFFFF, r & 0xFFFF


def ref_shift(data: int, distance: int, right: bool, kind: str) -> int:
    data &= 0xFFFF
    if kind == "ROTATE":
        n = distance if not right else (16 - distance) % 16
        return ((data << n) | (data >> (16 - n))) & 0xFFFF
    if kind == "ARITHMETIC" and right:
        return (s16(data) >> distance) & 0xFFFF
    return data >> distance if right else (data << distance) & 0xFFFF


def random_words(rng: random.Random, n: int) -> list[int]:
    """A mix: uniform 16-bit words, small signed values, and neighbours of the edges."""
    out = []
    for _ in range(n):
        pick = rng.random()
        if pick < 0.6:
            out.append(rng.getrandbits(16))
        elif pick < 0.85:
            out.append(rng.randint(-300, 300) & 0xFFFF)
        else:
            out.append((rng.choice(EDGES) + rng.randint(-3, 3)) & 0xFFFF)
    return out


async def settle() -> None:
    await Timer(1, unit="ns")


@cocotb.test()
async def mult_edges_and_random(dut) -> None:
    """lpm_mult16: signed 16 x 16 -> 32."""
    rng = random.Random(SEED)
    pairs = [(a, b) for a in EDGES for b in EDGES]
    pairs += list(zip(random_words(rng, N_RANDOM), random_words(rng, N_RANDOM)))
    for i, (a, b) in enumerate(pairs):
        dut.dataa_i.value = a
        dut.datab_i.value = b
        await settle()
        got = int(dut.result_o.value)
        want = ref_mult(a, b)
        assert got == want, (
            f"lpm_mult16 {s16(a)} * {s16(b)}: got 0x{got:08X}, want 0x{want:08X}"
            + ("" if i < 25 else f" (random pair {i - 25}, LPM_SEED={SEED})")
        )
    dut._log.info("lpm_mult16: %d operand pairs OK (LPM_SEED=%d)", len(pairs), SEED)


@cocotb.test()
async def divide_edges_and_random(dut) -> None:
    """lpm_divide16: signed, remainder never negative; the SCOMP's /0 and -32768/-1 cases."""
    rng = random.Random(SEED + 1)
    pairs = [(a, b) for a in EDGES for b in EDGES]
    pairs += [(a, 0) for a in random_words(rng, 50)]            # more division by zero
    pairs += list(zip(random_words(rng, N_RANDOM), random_words(rng, N_RANDOM)))
    n_edges = 25
    for i, (n, d) in enumerate(pairs):
        dut.numer_i.value = n
        dut.denom_i.value = d
        await settle()
        got = (int(dut.quotient_o.value), int(dut.remain_o.value))
        want = ref_divide(n, d)
        assert got == want, (
            f"lpm_divide16 {s16(n)} / {s16(d)}: got q=0x{got[0]:04X} r=0x{got[1]:04X}, "
            f"want q=0x{want[0]:04X} r=0x{want[1]:04X}"
            + ("" if i < n_edges else f" (LPM_SEED={SEED})")
        )
    # the spec's named cases, spelled out: -7/2 = -4 r 1; 7/-2 = -3 r 1; -7/-2 = 4 r 1; 7/2 = 3 r 1
    for n, d, q, r in ((0x8000, 0xFFFF, 0x8000, 0), (1234, 0, 0xFFFF, 1234), (0xFFF9, 2, 0xFFFC, 1),
                       (7, 0xFFFE, 0xFFFD, 1), (0xFFF9, 0xFFFE, 4, 1), (7, 2, 3, 1),
                       (0x8000, 0x7FFF, 0xFFFE, 0x7FFE), (0xFFFF, 0x8000, 1, 0x7FFF)):
        dut.numer_i.value = n
        dut.denom_i.value = d
        await settle()
        assert (int(dut.quotient_o.value), int(dut.remain_o.value)) == (q, r), (
            f"lpm_divide16 {s16(n)} / {s16(d)}: want q=0x{q:04X} r=0x{r:04X}")
    dut._log.info("lpm_divide16: %d operand pairs OK (LPM_SEED=%d)", len(pairs), SEED)


@cocotb.test()
async def clshift_every_amount_and_random(dut) -> None:
    """lpm_clshift16 of the SHIFTTYPE in $LPM_SHIFTTYPE: every amount, both
    directions, on edge and random data."""
    kind = os.environ["LPM_SHIFTTYPE"]
    rng = random.Random(SEED + 2)
    data = list(EDGES) + [0xA5C3, 0x1234, 0x8001] + random_words(rng, 20)
    cases = [(d, n, r) for d in data for n in range(16) for r in (False, True)]
    cases += [(rng.getrandbits(16), rng.randrange(16), rng.random() < 0.5) for _ in range(N_RANDOM)]
    for i, (d, n, right) in enumerate(cases):
        dut.data_i.value = d
        dut.distance_i.value = n
        dut.direction_i.value = int(right)
        await settle()
        got = int(dut.result_o.value)
        want = ref_shift(d, n, right, kind)
        assert got == want, (
            f"lpm_clshift16 {kind} 0x{d:04X} {'right' if right else 'left'} {n}: "
            f"got 0x{got:04X}, want 0x{want:04X} (LPM_SEED={SEED})"
        )
    dut._log.info("lpm_clshift16 %s: %d cases OK (LPM_SEED=%d)", kind, len(cases), SEED)
