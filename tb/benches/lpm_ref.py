"""The references and operands of the LPM benches (tb/benches/lpm_mult16.py, lpm_divide16.py,
lpm_clshift16.py); not a bench itself.

Each unit gets the edge values exhaustively (0, 1, -1, 0x7FFF, 0x8000 in all pairs; for the
shifter every amount and direction) and seeded random operands. ``$LPM_SEED`` (default 2031)
and ``$LPM_RANDOM`` (default 3000 operand sets per unit) set the random part; a failure
names the seed. The Python references here are written from the spec table, independently
of the ISS.
"""
from __future__ import annotations

import os
import random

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
