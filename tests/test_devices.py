"""The Board's IO registers, as docs/architecture.md "Board IO behaviour" says."""
from __future__ import annotations

import pytest

from scomp import devices as d
from scomp import isa
from scomp.devices import Board
from scomp.errors import UserError
from scomp.iss import Iss


def I(name: str, operand: int = 0) -> int:  # noqa: E743
    return isa.encode(isa.BY_NAME[name].code, operand)


# ------------------------------------------------------------ addresses (de2-io-map.md)
def test_io_addresses_match_the_io_map():
    assert (d.SWITCHES, d.LEDS, d.TIMER, d.XIO, d.SEVENSEG, d.SEVENSEG2, d.LCD, d.GLED) == tuple(range(8))
    assert d.LCDA == 0x08
    assert (d.LPOSLOW, d.LPOSHIGH, d.LVEL, d.LVELCMD) == (0x80, 0x81, 0x82, 0x83)
    assert (d.RPOSLOW, d.RPOSHIGH, d.RVEL, d.RVELCMD) == (0x88, 0x89, 0x8A, 0x8B)
    assert [d.IO_NAMES[f"DIST{i}"] for i in range(8)] == list(range(0xA8, 0xB0))
    assert d.SONAREN == 0xB2


# ------------------------------------------------------------ inputs
def test_switches():
    b = Board(switches=0xA5C3)
    assert b.io_read(d.SWITCHES, 0) == 0xA5C3
    b.switches = 0x0001
    assert b.io_read(d.SWITCHES, 10) == 0x0001


@pytest.mark.parametrize("keys, xio", [
    (0b1111, 0b111),     # all released (active low)
    (0b1101, 0b110),     # KEY1 pressed -> bit 0 low
    (0b1011, 0b101),     # KEY2 pressed -> bit 1 low
    (0b0111, 0b011),     # KEY3 pressed -> bit 2 low
    (0b1110, 0b111),     # KEY0 is reset, not in XIO
    (0b0000, 0b000),
])
def test_xio_keys_active_low(keys, xio):
    b = Board()
    b.keys = keys
    assert b.io_read(d.XIO, 0) == xio


def test_keys_released_after_construction():
    assert Board().io_read(d.XIO, 0) == 0b111


# ------------------------------------------------------------ TIMER
def test_timer_counts_clk_hz_over_10_clocks_per_tick():
    b = Board(clk_hz=1000)          # D = 100 clocks per tick
    assert b.io_read(d.TIMER, 0) == 0
    assert b.io_read(d.TIMER, 99) == 0
    assert b.io_read(d.TIMER, 100) == 1
    assert b.io_read(d.TIMER, 12345) == 123
    assert b.io_read(d.TIMER, 100 * 65536 + 250) == 2      # mod 65536


def test_timer_out_clears_from_the_next_clock():
    b = Board(clk_hz=1000)
    b.io_write(d.TIMER, 0xFFFF, 500)                        # value is irrelevant
    assert b.timer_c0 == 501
    assert b.io_read(d.TIMER, 501) == 0
    assert b.io_read(d.TIMER, 600) == 0
    assert b.io_read(d.TIMER, 601) == 1


def test_timer_through_the_iss_uses_the_strobe_cycle():
    # OUT TIMER strobes in clock 2 (so c0 = 3); the INs strobe at their start + 2
    clk = 100                                              # D = 10 clocks
    mem = [0] * 1024
    mem[0] = I("OUT", d.TIMER)                             # cycles 0..3, strobe 2 -> c0 = 3
    mem[1] = I("NOP")                                      # 4..5
    mem[2] = I("NOP")                                      # 6..7
    mem[3] = I("NOP")                                      # 8..9
    mem[4] = I("NOP")                                      # 10..11
    mem[5] = I("IN", d.TIMER)                              # starts 12, strobe 14: (14-3)//10 = 1
    mem[6] = I("STORE", 0x100)
    mem[7] = I("IN", d.TIMER)                              # starts 19, strobe 21: (21-3)//10 = 1
    mem[8] = I("STORE", 0x101)
    mem[9] = I("NOP")                                      # 26..27
    mem[10] = I("IN", d.TIMER)                             # starts 28, strobe 30: 27//10 = 2
    mem[11] = I("JUMP", 11)
    cpu = Iss(mem, Board(clk_hz=clk))
    cpu.run(1000)
    assert (cpu.mem[0x100], cpu.mem[0x101], cpu.ac) == (1, 1, 2)
    # the tick boundary: with c0 = 3 and D = 10, clock 12 still reads 0 and clock 13 reads 1
    b = Board(clk_hz=clk)
    b.io_write(d.TIMER, 0, 2)
    assert b.io_read(d.TIMER, 12) == 0 and b.io_read(d.TIMER, 13) == 1


@pytest.mark.parametrize("clk", [0, -10, 15, 100_001])
def test_clk_hz_must_be_a_positive_multiple_of_10(clk):
    with pytest.raises(UserError, match="multiple of 10"):
        Board(clk_hz=clk)


# ------------------------------------------------------------ displays
def test_display_registers_and_view():
    b = Board()
    b.io_write(d.LEDS, 0x1_8001, 0)       # masked to 16 bits
    b.io_write(d.GLED, 0x1FF, 0)          # bits 7..0
    b.io_write(d.SEVENSEG, 0xABCD, 0)
    b.io_write(d.SEVENSEG2, 0x1234, 0)
    assert (b.leds, b.gled, b.sevenseg, b.sevenseg2) == (0x8001, 0xFF, 0xABCD, 0x1234)
    v = b.view()
    assert v["hex"] == "1234ABCD"          # HEX7..HEX4 = SEVENSEG2, HEX3..HEX0 = SEVENSEG
    assert v["ledr"] == 0x8001 and v["ledg"] == 0xFF


def test_lcd_hex_mode_layout():
    b = Board()
    b.io_write(d.LCD, 0x00AF, 0)
    assert b.view()["lcd"] == ["00AF" + " " * 12, " " * 16]
    assert b.lcd == 0x00AF and b.lcd_mode == "hex"


@pytest.mark.parametrize("code, word", [
    (0, "RDY!"), (1, "KEY2"), (2, "LEFT"), (3, "RGHT"), (4, "FRWD"), (5, "ITRN"),
    (6, "ADJO"), (7, "ADJI"), (8, "DONE"), (9, "STOP"), (10, "?00A"), (0x1234, "?234"), (0xFFFF, "?FFF"),
])
def test_lcda_ascii_mode_words(code, word):
    b = Board()
    b.io_write(d.LCDA, code, 0)
    assert b.lcd_mode == "ascii"
    assert b.view()["lcd"] == [word + " " * 12, " " * 16]


def test_plain_lcd_out_returns_to_hex_mode():
    b = Board()
    b.io_write(d.LCDA, 2, 0)
    b.io_write(d.LCD, 2, 0)
    assert b.view()["lcd"][0] == "0002" + " " * 12


def test_layout_helpers_are_importable_for_the_hdl_side():
    assert d.lcd_lines(0xBEEF) == ["BEEF" + " " * 12, " " * 16]
    assert d.lcd_lines(3, ascii_mode=True)[0].startswith("RGHT")
    assert d.hex_digits(0x000F, 0xF000) == "F000000F"
    assert len(d.LCDA_WORDS) == 10 and all(len(w) == 4 for w in d.LCDA_WORDS)


def test_view_after_reset_is_all_zero():
    assert Board().view() == {"lcd": ["0000" + " " * 12, " " * 16], "hex": "00000000", "ledr": 0, "ledg": 0}


def test_reset_clears_outputs_keeps_inputs():
    b = Board(switches=0x55)
    for addr in (d.LEDS, d.GLED, d.SEVENSEG, d.SEVENSEG2, d.LCDA, d.LVELCMD, d.RVELCMD, d.SONAREN):
        b.io_write(addr, 0x0042, 0)
    b.io_write(d.TIMER, 0, 1000)
    b.lpos = 0x10000
    b.io_read(d.LPOSLOW, 0)        # latch
    b.reset()
    assert (b.leds, b.gled, b.sevenseg, b.sevenseg2, b.lcd, b.lcd_mode) == (0, 0, 0, 0, 0, "hex")
    assert (b.lvelcmd, b.rvelcmd, b.sonaren, b.timer_c0) == (0, 0, 0, 0)
    assert b.switches == 0x55 and b.lpos == 0x10000
    b.lpos = 0x30000
    assert b.io_read(d.LPOSHIGH, 0) == 3, "the latch was cleared by reset"


# ------------------------------------------------------------ encoders
@pytest.mark.parametrize("low, high, pos", [
    (d.LPOSLOW, d.LPOSHIGH, "lpos"),
    (d.RPOSLOW, d.RPOSHIGH, "rpos"),
])
def test_pos_low_latches_high(low, high, pos):
    b = Board()
    setattr(b, pos, 0x0001_FFFF)
    assert b.io_read(low, 0) == 0xFFFF
    setattr(b, pos, 0x0002_0000)               # the wheel moved on (carry into the high half)
    assert b.io_read(high, 0) == 0x0001, "HIGH after LOW is the latched half: one coherent value"
    assert b.io_read(high, 0) == 0x0002, "a second HIGH read is live"
    setattr(b, pos, 0x0007_0000)
    assert b.io_read(high, 0) == 0x0007, "a lone HIGH read is current"


def test_left_and_right_latches_are_independent():
    b = Board()
    b.lpos, b.rpos = 0x0001_0000, 0x0005_0000
    b.io_read(d.LPOSLOW, 0)
    b.lpos, b.rpos = 0x0002_0000, 0x0006_0000
    assert b.io_read(d.RPOSHIGH, 0) == 0x0006    # no RPOSLOW read: live
    assert b.io_read(d.LPOSHIGH, 0) == 0x0001    # latched


def test_negative_counts_are_32_bit_twos_complement():
    b = Board()
    b.rpos = -2                                   # the right count decreases going forward
    assert b.io_read(d.RPOSLOW, 0) == 0xFFFE
    assert b.io_read(d.RPOSHIGH, 0) == 0xFFFF


def test_velocities_read_as_16_bit():
    b = Board()
    b.lvel, b.rvel = -5, 300
    assert b.io_read(d.LVEL, 0) == 0xFFFB
    assert b.io_read(d.RVEL, 0) == 300


# ------------------------------------------------------------ wheel commands
@pytest.mark.parametrize("word, want", [
    (0, 0), (50, 50), (127, 127), (128, 127), (0x7FFF, 127),
    (0xFFCE, -50), (0xFF81, -127), (0xFF80, -127), (0x8000, -127),
])
def test_velcmd_clamped_signed(word, want):
    b = Board()
    b.io_write(d.LVELCMD, word, 0)
    b.io_write(d.RVELCMD, word, 0)
    assert b.lvelcmd == want and b.rvelcmd == want


def test_velcmd_zero_after_reset_and_independent():
    b = Board()
    assert (b.lvelcmd, b.rvelcmd) == (0, 0)
    b.io_write(d.LVELCMD, 10, 0)
    assert (b.lvelcmd, b.rvelcmd) == (10, 0)


# ------------------------------------------------------------ sonars
def test_dist_reads_ffff_while_its_sonar_is_disabled():
    b = Board()
    b.dist = [100 + i for i in range(8)]
    assert [b.io_read(d.DIST0 + i, 0) for i in range(8)] == [0xFFFF] * 8   # SONAREN 0 after reset
    b.io_write(d.SONAREN, 0b0010_0001, 0)
    got = [b.io_read(d.DIST0 + i, 0) for i in range(8)]
    assert got == [100, 0xFFFF, 0xFFFF, 0xFFFF, 0xFFFF, 105, 0xFFFF, 0xFFFF]
    b.dist[5] = 0xFFFF                                                   # no echo
    assert b.io_read(d.DIST0 + 5, 0) == 0xFFFF


def test_sonaren_is_8_bits():
    b = Board()
    b.io_write(d.SONAREN, 0xFF0F, 0)
    assert b.sonaren == 0x0F


# ------------------------------------------------------------ pull-down
@pytest.mark.parametrize("addr", [d.LEDS, d.SEVENSEG, d.SEVENSEG2, d.LCD, d.GLED, d.LCDA, d.LVELCMD, d.RVELCMD,
                                  d.SONAREN, 0x09, 0x55, 0xFF])
def test_output_only_and_unmapped_reads_are_0(addr):
    b = Board()
    b.io_write(addr, 0x1234, 0)
    assert b.io_read(addr, 0) == 0


def test_writes_to_input_registers_change_nothing():
    b = Board(switches=7)
    b.dist = [9] * 8
    for addr in (d.SWITCHES, d.XIO, d.LPOSLOW, d.LPOSHIGH, d.LVEL, d.DIST0, 0x55):
        b.io_write(addr, 0xFFFF, 0)
    assert b.switches == 7 and b.dist == [9] * 8 and b.view() == Board().view()


def test_board_through_the_iss_end_to_end():
    # IN SWITCHES -> OUT LEDS; a velocity command beyond the limit; LCDA state word
    mem = [I("IN", d.SWITCHES), I("OUT", d.LEDS), I("LOADI", 200), I("OUT", d.LVELCMD),
           I("LOADI", 3), I("OUT", d.LCDA), I("JUMP", 6)]
    b = Board(switches=0x0F0F)
    cpu = Iss(mem, b)
    cpu.run(1000)
    assert cpu.halted
    assert b.leds == 0x0F0F and b.lvelcmd == 127
    assert b.view()["lcd"][0] == "RGHT" + " " * 12
