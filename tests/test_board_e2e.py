"""End to end: `scomp run --engine rtl --json` of a program that uses the whole board,
checked against what it wrote and against `scomp run --engine iss --json`."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

SCOMP = [sys.executable, "-m", "scomp.cli"]

PROGRAM = """\
; every board device: displays, LEDs, LCD (hex or ASCII_EN), TIMER, XIO, SWITCHES
SWITCHES:  EQU &H00
LEDS:      EQU &H01
TIMER:     EQU &H02
XIO:       EQU &H03
SEVENSEG:  EQU &H04
SEVENSEG2: EQU &H05
LCD:       EQU &H06
GLED:      EQU &H07
LCDA:      EQU &H08

        LOAD  Hex1
        OUT   SEVENSEG
        LOAD  Hex2
        OUT   SEVENSEG2
        LOAD  Red
        OUT   LEDS
        LOAD  Green
        OUT   GLED
        LOAD  LcdWord
        OUT   {lcd_port}
        OUT   TIMER          ; TIMER := 0
Wait:   IN    TIMER          ; wait for 2 ticks (0.2 s)
        ADDI  -2
        JNEG  Wait
        IN    TIMER
        STORE Ticks
        IN    XIO
        STORE Keys
        IN    SWITCHES
        STORE Sw
        IN    &H10           ; unmapped: the pull-down reads 0
        ADDI  5
        STORE Nobody
        IN    LEDS           ; output-only: 0 too
        STORE LedsRead
Done:   JUMP  Done

Hex1:     DW &HC0DE
Hex2:     DW &H2011
Red:      DW &HA5A5
Green:    DW &H01FF      ; GLED keeps bits 7..0
LcdWord:  DW {lcd_word}
Ticks:    DW -1
Keys:     DW -1
Sw:       DW -1
Nobody:   DW -1
LedsRead: DW -1
"""


def scomp_run(source: Path, engine: str, *extra: str) -> dict:
    proc = subprocess.run([*SCOMP, "run", str(source), "--engine", engine, "--json", *extra],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 1, f"--json must print one line, got:\n{proc.stdout}"
    return json.loads(lines[0])


@pytest.mark.simulator_required
@pytest.mark.parametrize("lcd_port, lcd_word, lcd_text, clk_hz", [
    ("LCD", "&H1234", "1234", 100_000),
    ("LCDA", "3", "RGHT", 100_000),
    ("LCDA", "&H0ABC", "?ABC", 1_000_000),
])
def test_scomp_run_rtl_board(tmp_path, lcd_port, lcd_word, lcd_text, clk_hz):
    src = tmp_path / "board.asm"
    src.write_text(PROGRAM.format(lcd_port=lcd_port, lcd_word=lcd_word))
    args = ("--switches", "0x0420", "--clk-hz", str(clk_hz), "--max-cycles", "2000000")
    rtl = scomp_run(src, "rtl", *args)
    iss = scomp_run(src, "iss", *args)

    assert rtl["halted"] is True
    assert rtl["board"] == {
        "lcd": [lcd_text.ljust(16), " " * 16],
        "hex": "2011C0DE",           # HEX7..HEX4 = SEVENSEG2, HEX3..HEX0 = SEVENSEG
        "ledr": 0xA5A5,
        "ledg": 0xFF,
    }
    mem = rtl["memory"]
    assert len(mem) == 1024
    assert mem == iss["memory"], "memory differs from the ISS's"
    for key in ("pc", "ac", "cycles", "instructions", "halted", "board"):
        assert rtl[key] == iss[key], f"{key}: rtl {rtl[key]!r}, iss {iss[key]!r}"
    # the values the program stored: 2 ticks, keys released, the switches, pull-down reads
    stored = _stored(src, mem)
    assert stored["Ticks"] == 2
    assert stored["Keys"] == 0b111
    assert stored["Sw"] == 0x0420
    assert stored["Nobody"] == 5
    assert stored["LedsRead"] == 0
    # 2 ticks of 0.1 s passed: the run took at least 0.2 s of simulated clocks
    assert rtl["cycles"] >= 2 * clk_hz // 10


def _stored(src: Path, mem: list[int]) -> dict[str, int]:
    from scomp.asm import assemble_file

    prog = assemble_file(src)
    return {name: mem[prog.value(name)] for name in ("Ticks", "Keys", "Sw", "Nobody", "LedsRead")}
