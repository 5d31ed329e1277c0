"""The assembler against the spec's Assembler section (shared/spec/scomp-isa.md).

Expected words are written by hand from the spec's opcode table, never
produced by running the assembler.
"""
from __future__ import annotations

import argparse
import os
from pathlib import Path

import pytest

from scomp import asm
from scomp.asm import AsmErrors, assemble, cli_asm
from scomp.errors import UserError
from scomp.mif import parse_mif

GOLDEN = """\
; golden: every syntax rule of the spec
XIO:    EQU     &H03            ; EQU hex
LIMIT:  equ     -180            ; negative decimal, lower-case directive
Fwd:    EQU     Later           ; an EQU of a label defined further down
        ORG     &H010
Start:  IN      XIO
        in      xio             ; case-insensitive mnemonic and symbol
        OUT     LCDA            ; EQU used before its definition
rFORW:  LOAD    Var
        store   VAR
        Add     d20+L           ; a label, not an expression
        SUB     t22-18          ; a label, not an expression
        JUMP    rForw           ; rFORW: jumped to as rForw
        JNEG    Start
        JPOS    &h16            ; lower-case hex
        JZERO   &b10000         ; lower-case binary
        AND     Mask.1
        OR      Mask.1
        XOR     x$y
        SHIFT   8               ; left 8
        SHIFT   -8              ; right 8
        SHIFT   &B11000         ; the raw 5-bit field: right 8
        SHIFT   15
        SHIFT   -15
        SHIFT   0
        SHIFT   20              ; 16..31: raw field, right 4
        ADDI    -512
        ADDI    511
        LOADI   -1
        LOADI   LIMIT
        ILOAD   Ptr
        ISTORE  Ptr
        CALL    Sub1
        MULT    Var
        MLO
        MHI
        DIV     Var
        REM
        SHIFT2  Var
        SHIFT3  Var
        DREM
        LOADX                   ; SCASM 2011: the word 0x0014 (a NOP), warned
        LOADY
        STOREX
        STOREY
        INCX
        INCY
        NOP
        OUT     &HFF
        IN      0
        JUMP    Fwd
Sub1:                           ; a label alone labels the next word
; a comment line in between
        RETURN
Later:  JUMP    Later
        ORG     &H100
Var:    DW      1234
d20+L:  DW      -1
t22-18: DW      &HFFFF
Mask.1: DW      &b1010
x$y:    DW      -32768
Ptr:    DW      Var
        DW      65535
        DW      LIMIT
        DW      Start
LCDA:   EQU     8
"""

# Written by hand: opcode << 10 | operand, from the spec's table; SCASM 2011's
# constant words for LOADI (0x001A, operand dropped) and LOADX..INCY (0x0014..0x0019).
GOLDEN_WORDS = {
    0x010: 0x4803, 0x011: 0x4803, 0x012: 0x4C08, 0x013: 0x0500, 0x014: 0x0900, 0x015: 0x0D01,
    0x016: 0x1102, 0x017: 0x1413, 0x018: 0x1810, 0x019: 0x1C16, 0x01A: 0x2010, 0x01B: 0x2503,
    0x01C: 0x2903, 0x01D: 0x2D04, 0x01E: 0x3008, 0x01F: 0x3018, 0x020: 0x3018, 0x021: 0x300F,
    0x022: 0x301F, 0x023: 0x3000, 0x024: 0x3014, 0x025: 0x3600, 0x026: 0x35FF,
    0x027: 0x001A,  # LOADI -1 (SCASM 2011)
    0x028: 0x001A,  # LOADI LIMIT
    0x029: 0x3905, 0x02A: 0x3D05, 0x02B: 0x403E,
    0x02C: 0x6D00,  # MULT Var (0x1B)
    0x02D: 0x7000,  # MLO (0x1C)
    0x02E: 0x7400,  # MHI (0x1D)
    0x02F: 0x7D00,  # DIV Var (0x1F)
    0x030: 0x8000,  # REM = DREM (0x20)
    0x031: 0x7900,  # SHIFT2 Var (0x1E)
    0x032: 0x8500,  # SHIFT3 Var (0x21)
    0x033: 0x8000,  # DREM
    0x034: 0x0014, 0x035: 0x0015, 0x036: 0x0016, 0x037: 0x0017, 0x038: 0x0018, 0x039: 0x0019,
    0x03A: 0x0000, 0x03B: 0x4CFF, 0x03C: 0x4800, 0x03D: 0x143F, 0x03E: 0x4400, 0x03F: 0x143F,
    0x100: 0x04D2, 0x101: 0xFFFF, 0x102: 0xFFFF, 0x103: 0x000A, 0x104: 0x8000, 0x105: 0x0100,
    0x106: 0xFFFF, 0x107: 0xFF4C, 0x108: 0x0010,
}


def test_golden_program_words():
    prog = assemble(GOLDEN, "golden.asm")
    assert prog.used == set(GOLDEN_WORDS)
    for a in range(1024):
        assert prog.words[a] == GOLDEN_WORDS.get(a, 0), f"address {a:03X}"


def test_golden_symbols():
    prog = assemble(GOLDEN, "golden.asm")
    assert prog.symbols["Start"] == 0x010
    assert prog.symbols["rFORW"] == 0x013
    assert prog.symbols["Sub1"] == 0x03E
    assert prog.symbols["d20+L"] == 0x101 and prog.symbols["t22-18"] == 0x102
    assert prog.symbols["LIMIT"] == -180 and prog.symbols["Fwd"] == 0x03F and prog.symbols["LCDA"] == 8
    assert prog.value("rforw") == 0x013 and prog.value("XIO") == 3
    kinds = {s.name: s.kind for s in prog.symbol_table}
    assert kinds["Start"] == "label" and kinds["XIO"] == "equ"


def test_every_opcode_is_in_the_golden_program():
    from scomp import isa
    used = set()
    for line in GOLDEN.splitlines():
        code = line.split(";")[0]
        code = code.split(":", 1)[1] if ":" in code else code
        if code.split():
            used.add(code.split()[0].upper())
    assert set(isa.BY_NAME) <= used


# ------------------------------------------------------------ .mif output
def test_mif_text_exactly():
    """SCASM's layout (docs/assembler.md): blank lines between the header groups, the address
    right-aligned in 14 columns, the raw source line (tabs, comment) after `--`, `  END;`."""
    src = "Start:\tIN   XIO   ; read the keys\n        JUMP Start\nXIO: EQU 3\nLoop:\n  DW 5\n"
    text = assemble(src, "t.asm").mif_text()
    assert text == (
        "-- Altera Memory Initialization File (MIF)\n"
        "\n"
        "DEPTH = 1024;\n"
        "WIDTH = 16;\n"
        "\n"
        "ADDRESS_RADIX = HEX;\n"
        "DATA_RADIX = HEX;\n"
        "\n"
        "CONTENT\n"
        "  BEGIN\n"
        "    [000..3FF] : 0000;  -- Default to NOP\n"
        "\n"
        "           000 : 4803;  -- Start:\tIN   XIO   ; read the keys\n"
        "           001 : 1400;  --         JUMP Start\n"
        "           002 : 0005;  --   DW 5\n"
        "  END;\n"
    )


FIXTURES = Path(__file__).parent / "fixtures"


def test_mif_byte_for_byte_against_the_golden_file():
    """tests/unit/fixtures/golden_scasm.mif is written by hand in SCASM's layout."""
    src = (FIXTURES / "golden_scasm.asm").read_text()
    prog = assemble(src, "golden_scasm.asm")
    assert prog.mif_text().encode() == (FIXTURES / "golden_scasm.mif").read_bytes()


def test_mif_reads_back_to_the_same_words():
    prog = assemble(GOLDEN, "golden.asm")
    assert parse_mif(prog.mif_text(), "golden.mif") == prog.words


# ------------------------------------------------------------ syntax details
def test_label_alone_labels_next_word_even_across_org():
    prog = assemble("A:\nB: ; comment\n  ORG 7\n  NOP\nEnd:\n", "x.asm")
    assert prog.symbols["A"] == 7 and prog.symbols["B"] == 7
    assert prog.symbols["End"] == 8, "a label at the end labels the next free address"
    assert prog.labels[7] == ["A", "B"]
    assert prog.mif_comments()[7] == "  NOP", "the raw line of the word, as SCASM writes it"


def test_numbers_in_every_form():
    src = "DW 10\nDW -180\nDW &H1F\nDW &h1f\nDW &B101\nDW &b101\nDW +7\nDW -&H10\nDW 0\nDW &HFFFF\n"
    assert assemble(src, "n.asm").words[:10] == [10, 0xFF4C, 0x1F, 0x1F, 5, 5, 7, 0xFFF0, 0, 0xFFFF]


@pytest.mark.parametrize("amount, field", [
    (0, 0x00), (1, 0x01), (15, 0x0F), (-1, 0x11), (-15, 0x1F), (16, 0x10), (24, 0x18), (31, 0x1F), (20, 0x14),
])
def test_shift_operand(amount, field):
    assert assemble(f"SHIFT {amount}", "s.asm").words[0] == 0x3000 | field


def test_org_takes_an_equ_constant_defined_later():
    prog = assemble("ORG Base\nNOP\nBase: EQU &H200\n", "o.asm")
    assert prog.used == {0x200}


def test_equ_chain_and_negative_dw_of_equ():
    prog = assemble("A: EQU B\nB: EQU C\nC: EQU -2\nDW A\nADDI A\n", "e.asm")
    assert prog.words[:2] == [0xFFFE, 0x37FE]


def test_hex_pattern_for_imm_sign_extends():
    # &HFF00 is the 16-bit pattern of -256, which ADDI can add: accepted as -256
    prog = assemble("ADDI &HFF00\nADDI &HFE00\nADDI &HFFFF\n", "p.asm")
    assert prog.words[:3] == [0x3700, 0x3600, 0x37FF]
    with pytest.raises(AsmErrors, match="out of range"):
        assemble("ADDI &HFDFF\n", "p.asm")            # -513: not a 10-bit pattern
    with pytest.raises(AsmErrors, match="out of range"):
        assemble("ADDI 65280\n", "p.asm")             # decimal stays a number


def test_public_lab_program_style():
    """Constructs seen in public ECE 2031 programs (see docs/assembler.md)."""
    src = (
        "\tORG     &H000\t\t;Begin program at x000\r\n"   # CRLF line ends, tabs
        "Init:\r\n"
        "\tLOAD    Zero\r\n"
        "\tOUT     SONAREN     ; Disable sonar\r\n"
        "Main:\t\t\t\t\t; label with only a comment\r\n"
        "\tIN\t\tXIO\r\n"
        "\tJPOS\tmain\r\n"
        "\tCall    Wait1\r\n"
        "\tLoad   Zero\r\n"
        "\tLOADI  &HFF00\r\n"
        "N:\t\tNOP\r\n"
        "Forever:\r\n"
        "\tJUMP   Forever\r\n"
        "\tDEAD:  DW &HDEAD    ; an indented label\r\n"
        "Wait1:  RETURN\r\n"
        "10bits:         DW 1023\r\n"             # a label starting with a digit
        "Zero:     DW 0\r\n"
        "XIO:      EQU &H03\r\n"
        "SONAREN:  EQU &HB2\r\n"
        "UART_DAT: EQU &H98\r\n"
        "UART_RDY: EQU &H98"                        # no newline at the end
    )
    prog = assemble(src, "lab.asm")
    assert prog.words[:13] == [0x040C, 0x4CB2, 0x4803, 0x1C02, 0x400A, 0x040C, 0x001A, 0x0000,
                               0x1408, 0xDEAD, 0x4400, 0x03FF, 0x0000]
    assert len(prog.warnings) == 1 and prog.warnings[0].startswith("lab.asm:10: warning: LOADI")
    assert prog.symbols["10bits"] == 11 and prog.symbols["DEAD"] == 9


def test_listing_format():
    prog = assemble("; head\nStart:\tADDI 5\n  JUMP Start\nK: EQU 1\n", "l.asm")
    lines = asm.format_listing(prog).splitlines()
    assert lines[0] == "; SCOMP listing of l.asm"
    body = lines[2:]
    assert body == [
        "               1  ; head",
        "000  3405      2  Start:  ADDI 5",
        "001  1400      3    JUMP Start",
        "               4  K: EQU 1",
    ]


def test_symbol_table_format():
    prog = assemble("Start: NOP\nk: EQU -2\n", "s.asm")
    lines = asm.format_symbols(prog).splitlines()
    assert lines[0] == "; SCOMP symbol table of s.asm"
    assert lines[2:] == [
        "k                        FFFE      -2  equ       2",
        "Start                    0000       0  label     1",
    ]


def test_empty_source():
    prog = assemble("", "e.asm")
    assert prog.used == set() and prog.words == [0] * 1024


# ------------------------------------------------------------ errors
ERROR_CASES = [
    ("  LOAD Nope", "undefined symbol 'Nope'"),
    ("A: NOP\na: NOP", "duplicate symbol 'a' (first defined on line 1)"),
    ("X: EQU 1\nx: NOP", "duplicate symbol"),
    ("  FETCH 3", "unknown mnemonic 'FETCH'"),
    ("  LOAD", "missing operand"),
    ("  DW", "missing operand"),
    ("  ORG", "missing operand"),
    ("  LOAD 1 2", "extra operand '2'"),
    ("  NOP 3", "extra operand '3' (NOP takes no operand)"),
    ("  RETURN X", "extra operand"),
    ("  MLO 0", "extra operand"),
    ("  ADDI 512", "value out of range"),
    ("  ADDI -513", "value out of range"),
    ("  LOADX 3", "extra operand '3' (LOADX takes no operand)"),
    ("  LOADI 1 2", "extra operand '2'"),
    ("  DREM 1", "extra operand"),
    ("; board: mars", "unknown board profile 'mars' (one of seed, course, seed-fixed)"),
    ("  IN 256", "value out of range"),
    ("  OUT -1", "value out of range"),
    ("  JUMP 1024", "value out of range"),
    ("  LOAD -1", "value out of range"),
    ("  SHIFT 32", "value out of range"),
    ("  SHIFT -16", "value out of range"),
    ("  DW 65536", "out of range"),
    ("  DW -32769", "out of range"),
    ("  ORG 1024", "out of range"),
    ("Big: EQU 70000", "out of range"),
    ("  OUT Far\n  ORG 300\nFar: NOP", "value out of range: OUT Far (= 300)"),
    ("  NOP\n  ORG 0\n  NOP", "two words at one address"),
    ("  ORG 1023\n  NOP\n  NOP", "program past the end of memory"),
    ("  DW &HXYZ", "bad number '&HXYZ'"),
    ("  DW &B102", "bad number"),
    ("  DW 0x10", "bad number '0x10'"),
    ("  LOAD 12AB", "bad number '12AB'"),
    ("  LOAD -X", "bad operand"),
    ("A: EQU B\nB: EQU A", "circular EQU"),
    ("  EQU 5", "EQU needs a label"),
    ("L: ORG L2\nL2: NOP", "ORG needs a constant"),
    ("bad label: NOP", "bad label name 'bad label'"),
    ("10: NOP", "bad label name '10'"),
    ("a: b: NOP", "only one label per line"),
]


@pytest.mark.parametrize("src, fragment", ERROR_CASES)
def test_each_error_class(src, fragment):
    with pytest.raises(AsmErrors) as ei:
        assemble(src, "err.asm")
    msgs = ei.value.messages
    assert any(fragment in m for m in msgs), msgs
    last_line = len(src.splitlines())
    assert all(m.startswith("err.asm:") for m in msgs)
    lines = {int(m.split(":")[1]) for m in msgs if fragment in m}
    assert lines and all(1 <= n <= last_line for n in lines)
    assert isinstance(ei.value, UserError)


def test_error_line_numbers_exact():
    src = "  NOP\n\n; c\n  LOAD Missing\n  ADDI 9999\n  FOO\n"
    with pytest.raises(AsmErrors) as ei:
        assemble(src, "dir/prog.asm")
    assert ei.value.messages == [
        "dir/prog.asm:4: undefined symbol 'Missing'",
        "dir/prog.asm:5: value out of range: ADDI 9999; allowed -512..511",
        "dir/prog.asm:6: unknown mnemonic 'FOO'",
    ]
    assert str(ei.value).splitlines()[0] == "3 errors in dir/prog.asm, no output written"


def test_all_errors_in_one_run():
    # (the board declaration is only one before the first word: tested on its own)
    src = "\n".join(s for s, _ in ERROR_CASES if "\n" not in s and not s.startswith(("A:", "X:", ";")))
    with pytest.raises(AsmErrors) as ei:
        assemble(src, "all.asm")
    n_lines = len(src.splitlines())
    reported = {int(m.split(":")[1]) for m in ei.value.messages}
    # every line of this file is wrong in its own way; each is reported
    assert reported == set(range(1, n_lines + 1))


def test_error_after_a_collision_is_still_reported():
    with pytest.raises(AsmErrors) as ei:
        assemble("  NOP\n  ORG 0\n  LOAD Nowhere\n", "c.asm")
    assert any("undefined symbol 'Nowhere'" in m for m in ei.value.messages)


# ------------------------------------------------------------ cli_asm (files)
def _args(source, output=None, listing=None, symbols=None, working_encoding=False) -> argparse.Namespace:
    return argparse.Namespace(source=str(source), output=output, listing=listing, symbols=symbols,
                              working_encoding=working_encoding)


def test_cli_writes_three_files_beside_the_source(tmp_path, capsys):
    src = tmp_path / "prog.asm"
    src.write_text(GOLDEN)
    assert cli_asm(_args(src)) == 0
    mif_text = (tmp_path / "prog.mif").read_text()
    assert mif_text == assemble(GOLDEN, str(src)).mif_text()
    assert (tmp_path / "prog.lst").read_text().startswith("; SCOMP listing of")
    assert "Start" in (tmp_path / "prog.sym").read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["prog.asm", "prog.lst", "prog.mif", "prog.sym"]


def test_cli_output_names(tmp_path):
    src = tmp_path / "p.asm"
    src.write_text("NOP\n")
    out = tmp_path / "out"
    out.mkdir()
    cli_asm(_args(src, output=str(out / "x.mif")))
    assert sorted(p.name for p in out.iterdir()) == ["x.lst", "x.mif", "x.sym"]
    cli_asm(_args(src, output=str(out / "y.mif"), listing=str(out / "l.txt"), symbols=str(out / "s.txt")))
    assert {"y.mif", "l.txt", "s.txt"} <= {p.name for p in out.iterdir()}


def test_cli_errors_write_nothing(tmp_path):
    src = tmp_path / "bad.asm"
    src.write_text("  NOP\n  LOAD Nope\n  JUMP 5000\n")
    with pytest.raises(AsmErrors) as ei:
        cli_asm(_args(src))
    assert ei.value.messages[0] == f"{src}:2: undefined symbol 'Nope'"
    assert ei.value.messages[1].startswith(f"{src}:3: value out of range")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.asm"]


def test_cli_errors_leave_an_older_output_untouched(tmp_path):
    src = tmp_path / "p.asm"
    src.write_text("NOP\n")
    cli_asm(_args(src))
    before = (tmp_path / "p.mif").read_bytes()
    src.write_text("JUMP Nowhere\n")
    with pytest.raises(AsmErrors):
        cli_asm(_args(src))
    assert (tmp_path / "p.mif").read_bytes() == before


def test_cli_unreadable_source(tmp_path):
    with pytest.raises(UserError, match="cannot read"):
        cli_asm(_args(tmp_path / "missing.asm"))
    d = tmp_path / "adir.asm"
    d.mkdir()
    with pytest.raises(UserError, match="adir.asm: cannot read"):
        cli_asm(_args(d))


def test_cli_unwritable_output_leaves_no_partial_files(tmp_path):
    src = tmp_path / "p.asm"
    src.write_text("NOP\n")
    # the .mif folder exists, the symbol table's does not: nothing at all is written
    with pytest.raises(UserError, match="cannot write"):
        cli_asm(_args(src, symbols=str(tmp_path / "nodir" / "p.sym")))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.asm"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root can read anything")
def test_cli_permission_denied(tmp_path):
    src = tmp_path / "p.asm"
    src.write_text("NOP\n")
    src.chmod(0)
    try:
        with pytest.raises(UserError, match="cannot read"):
            cli_asm(_args(src))
    finally:
        src.chmod(0o644)


def test_latin1_source_is_read(tmp_path):
    src = tmp_path / "p.asm"
    src.write_bytes("; caf\xe9\nNOP\n".encode("latin-1"))
    cli_asm(_args(src))
    assert Path(tmp_path / "p.mif").exists()


# ------------------------------------------------------------ SCASM 2011 words
QUIRKS = """\
; line 1
        LOADX
        LOADY           ; line 3
        STOREX
        STOREY
        INCX
        INCY
        LOADI   Var     ; line 8: the operand is dropped
        LOADI   -90     ; an immediate as the report meant it: also dropped
        LOAD    Var
Var:    DW      7
"""


def test_scasm_2011_words_and_their_warnings():
    prog = assemble(QUIRKS, "q.asm")
    assert prog.words[:10] == [0x0014, 0x0015, 0x0016, 0x0017, 0x0018, 0x0019, 0x001A, 0x001A,
                               0x0409, 0x0007]
    lines = [int(w.split(":")[1]) for w in prog.warnings]
    assert lines == [2, 3, 4, 5, 6, 7, 8, 9]
    assert all(w.startswith(f"q.asm:{n}: warning: ") for w, n in zip(prog.warnings, lines))
    assert all("executes as a NOP" in w for w in prog.warnings)
    assert prog.warnings[0] == ("q.asm:2: warning: LOADX assembles to SCASM 2011's word 0x0014, which the CPU "
                                "executes as a NOP: AC is not loaded from XREG; use --working-encoding for "
                                "opcode 0x14 << 10 | operand")
    assert "malformed" in prog.warnings[3] and "STOREY" in prog.warnings[3]
    assert "'Var' is dropped" in prog.warnings[6]
    assert all("--working-encoding" in w for w in prog.warnings)


def test_working_encoding_option():
    prog = assemble(QUIRKS.replace("LOADI   -90", "LOADI   &H3FF"), "q.asm", working_encoding=True)
    # opcode << 10 | operand: LOADX 0x14 .. INCY 0x19, LOADI 0x1A with its address
    assert prog.words[:8] == [0x5000, 0x5400, 0x5800, 0x5C00, 0x6000, 0x6400, 0x6809, 0x6BFF]
    assert prog.warnings == [] and prog.working_encoding
    with pytest.raises(AsmErrors, match="LOADI -90; allowed 0..1023"):
        assemble(QUIRKS, "q.asm", working_encoding=True)


def test_no_warnings_for_ordinary_programs():
    assert assemble(GOLDEN.replace("LOADX", "NOP").replace("LOADY", "NOP").replace("STOREX", "NOP")
                    .replace("STOREY", "NOP").replace("INCX", "NOP").replace("INCY", "NOP")
                    .replace("LOADI   -1", "NOP").replace("LOADI   LIMIT", "NOP"), "g.asm").warnings == []


def test_rem_is_drem():
    prog = assemble("REM\nrem\nDREM\n", "r.asm")
    assert prog.words[:3] == [0x8000] * 3 and prog.warnings == []


def test_cli_prints_warnings_and_working_encoding(tmp_path, capsys):
    src = tmp_path / "q.asm"
    src.write_text(QUIRKS)
    assert cli_asm(_args(src)) == 0
    err = capsys.readouterr().err.splitlines()
    assert [e.split(": warning:")[0] for e in err] == [f"{src}:{n}" for n in range(2, 10)]
    assert parse_mif((tmp_path / "q.mif").read_text())[0] == 0x0014
    src.write_text(QUIRKS.replace("LOADI   -90", "LOADI   0"))
    assert cli_asm(_args(src, working_encoding=True)) == 0
    assert capsys.readouterr().err == ""
    assert parse_mif((tmp_path / "q.mif").read_text())[0] == 0x5000


def test_cli_parser_has_working_encoding():
    from tb.cli import _parser
    args = _parser().parse_args(["asm", "x.asm", "--working-encoding"])
    assert args.working_encoding is True
    assert _parser().parse_args(["asm", "x.asm"]).working_encoding is False


# ------------------------------------------------------------ board profile
@pytest.mark.parametrize("name", ["seed", "course", "seed-fixed"])
def test_board_declaration(name):
    prog = assemble(f"; a firmware\n;board:  {name}\nX: EQU 3\n  ORG 4\n  NOP\n", "b.asm")
    assert prog.board == name
    text = prog.mif_text()
    assert text.splitlines()[:2] == ["-- Altera Memory Initialization File (MIF)", f"-- board: {name}"]
    from scomp.mif import parse_mif_board
    assert parse_mif_board(text) == name
    assert parse_mif(text) == prog.words


def test_board_absent_is_none_and_the_mif_has_no_board_line():
    prog = assemble("NOP\n", "b.asm")
    assert prog.board is None and "board" not in prog.mif_text()


def test_board_errors_and_late_declaration():
    with pytest.raises(AsmErrors) as ei:
        assemble("; board: seed\n; board: course\nNOP\n", "b.asm")
    assert ei.value.messages == ["b.asm:2: board profile declared twice (first on line 1)"]
    with pytest.raises(AsmErrors) as ei:
        assemble("\n; board: Seedy\nNOP\n", "b.asm")
    assert ei.value.messages == ["b.asm:2: unknown board profile 'Seedy' (one of seed, course, seed-fixed)"]
    prog = assemble("NOP\n; board: course\n", "b.asm")
    assert prog.board is None
    assert prog.warnings and prog.warnings[0].startswith("b.asm:2: warning: '; board:' after the first instruction")
    # a mention inside a code line's comment is not a declaration
    assert assemble("NOP ; board: course\n", "b.asm").board is None
