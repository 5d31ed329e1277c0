"""cocotb bench: rtl/lpm_divide16.vhd (signed, the remainder never negative) against plain Python
(tb/benches/lpm_ref.py). Run by tests/hdl/test_benches.py (``-k lpm_divide16``).
"""
from __future__ import annotations

import random

import cocotb

from tb.benches.lpm_ref import EDGES, N_RANDOM, SEED, random_words, ref_divide, s16, settle

BENCH = {"top": "lpm_divide16", "sources": ["lpm_divide16.vhd"], "stop_time": "1sec"}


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
    cocotb.log.info("lpm_divide16: %d operand pairs OK (LPM_SEED=%d)", len(pairs), SEED)
