"""The golden program of the assembler's tests: every syntax rule of the
spec's Assembler section, and its words written by hand from the opcode
table (never produced by running the assembler)."""
from __future__ import annotations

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

#: the words SCASM 2011 emitted as constants (LOADX..LOADI), one a line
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
