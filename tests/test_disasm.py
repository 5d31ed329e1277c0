"""The disassembler: readable forms, and every word re-assembles to itself."""
from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scomp.asm import assemble
from scomp.disasm import disassemble, disassemble_program


@pytest.mark.parametrize("word, text", [
    (0x0000, "NOP"),
    (0x0464, "LOAD &H064"),
    (0x0BFF, "STORE &H3FF"),
    (0x1407, "JUMP &H007"),
    (0x3008, "SHIFT 8"),
    (0x3018, "SHIFT -8"),
    (0x3000, "SHIFT 0"),
    (0x3010, "SHIFT &B10000"),      # right by 0: no signed form
    (0x301F, "SHIFT -15"),
    (0x37FF, "ADDI -1"),
    (0x3600, "ADDI -512"),
    (0x35FF, "ADDI 511"),
    (0x5C05, "LOADI 5"),
    (0x48A8, "IN &HA8"),
    (0x4C83, "OUT &H83"),
    (0x4400, "RETURN"),
    (0x6400, "MLO"),
    (0x7000, "REM"),
    (0x7500, "SHIFT2 &H100"),
])
def test_forms(word, text):
    assert disassemble(word) == text


@pytest.mark.parametrize("word", [
    0x5000,   # reserved opcode 0x14
    0x5BFF,   # reserved 0x16
    0x7C00,   # reserved 0x1F
    0xFFFF,   # reserved 0x3F
    0x0001,   # NOP with a non-zero operand field
    0x4401,   # RETURN with an operand field
    0x6403, 0x6801, 0x7200,
    0x49A8,   # IN with IR[9:8] set (the ISS ignores them; the assembler cannot write them)
    0x4E00,   # OUT likewise
    0x3020,   # SHIFT with IR[9:5] set
])
def test_unexpressible_words_become_dw(word):
    assert disassemble(word) == f"DW &H{word:04X}"


def test_every_16_bit_word_round_trips():
    words = list(range(0x10000))
    for start in range(0, 0x10000, 1024):
        chunk = words[start:start + 1024]
        prog = assemble("\n".join(disassemble(w) for w in chunk), "all.asm")
        assert prog.words == chunk, f"chunk at {start:04X}"


@settings(max_examples=150, deadline=None)
@given(st.dictionaries(st.integers(0, 1023), st.integers(0, 0xFFFF), max_size=200))
def test_disassemble_then_assemble_gives_the_program_back(image):
    words = [0] * 1024
    for a, w in image.items():
        words[a] = w
    src = disassemble_program(words, set(image))
    prog = assemble(src, "prop.asm")
    assert prog.words == words
    assert prog.used == set(image)
