"""cocotb bench: rtl/lpm_mult16.vhd (signed 16 x 16 -> 32) against plain Python
(tb/benches/lpm_ref.py). Run by tests/hdl/test_benches.py (``-k lpm_mult16``).
"""
from __future__ import annotations

import random

import cocotb

from tb.benches.lpm_ref import EDGES, N_RANDOM, SEED, random_words, ref_mult, s16, settle

BENCH = {"top": "lpm_mult16", "sources": ["lpm_mult16.vhd"], "stop_time": "1sec"}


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
    cocotb.log.info("lpm_mult16: %d operand pairs OK (LPM_SEED=%d)", len(pairs), SEED)
