"""scomp.devices.Board: the Fall-2011 DE2 board for the ISS, per de2-io-map.md
and docs/contract-2011.md, driven through the ISS with small programs."""
from __future__ import annotations

import subprocess
import sys

import pytest

from scomp import devices as d
from scomp.asm import assemble
from scomp.devices import Board, divider_phase
from scomp.errors import UserError
from scomp.iss import Iss
from tests.unit.board_reference import RefBoard, Recorder


EQUS = "".join(f"{name}: EQU {addr}\n" for name, addr in d.IO_NAMES.items())


def prog(src: str) -> list[int]:
    """The 1024 words of ``src`` (the IO names of the 2011 EQU tables defined)."""
    return assemble(EQUS + "        ORG 0\n" + src).words


def run(src: str, cycles: int, **kw) -> tuple[Iss, Board]:
    b = Board(**kw)
    cpu = Iss(prog(src), b)
    cpu.run(cycles)
    return cpu, b


def end_edge(cpu: Iss, b: Board) -> int:
    """The edge that ends the run's last clock."""
    return cpu.cycles - 1 + b.epoch


# ------------------------------------------------------------ construction, time base
def test_io_addresses():
    assert (d.SWITCHES, d.LEDS, d.TIMER, d.XIO, d.SEVENSEG, d.SEVENSEG2, d.LCD, d.GLED) == (0, 1, 2, 3, 4, 5, 6, 8)
    assert [d.IO_NAMES[f"DIST{i}"] for i in range(8)] == list(range(0xA8, 0xB0))
    assert d.IO_NAMES["SONAREN"] == 0xB2 and d.IO_NAMES["LVELCMD"] == 0x83 and d.IO_NAMES["RVELCMD"] == 0x8B


@pytest.mark.parametrize("clk", [0, 5_000, 15_000, 100_001, 12_500_001])
def test_clock_must_be_a_multiple_of_10khz(clk):
    with pytest.raises(UserError, match="10000"):
        Board(clk_hz=clk)
    with pytest.raises(UserError):
        divider_phase(1, clk)


def test_bad_profile_and_phase_are_user_errors():
    with pytest.raises(UserError, match="profile"):
        Board(profile="fancy")
    with pytest.raises(UserError, match="phase"):
        Board(clk_hz=100_000, phase=10_000)


@pytest.mark.parametrize("clk", [10_000, 20_000, 100_000, 12_500_000])
def test_divider_phase_range_and_spread(clk):
    phases = [divider_phase(s, clk) for s in range(200)]
    assert all(0 <= p < clk // 10 for p in phases)
    assert len(set(phases)) > 150                     # seeds give different phases
    assert phases == [divider_phase(s, clk) for s in range(200)]


def test_divider_phase_is_the_same_in_another_process():
    code = "from scomp.devices import divider_phase; print([divider_phase(s, 100000) for s in (0, 1, 7, 12345)])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={"PYTHONHASHSEED": "123", "PATH": ""}, cwd=str(__import__("pathlib").Path(__file__).parents[2]))
    assert out.stdout.strip() == str([divider_phase(s, 100_000) for s in (0, 1, 7, 12345)])
    # a documented, fixed function of (seed, clk_hz): these values never change
    import hashlib
    h = hashlib.sha256(b"de2bot-divider-phase:7:100000").digest()
    assert divider_phase(7, 100_000) == int.from_bytes(h[:8], "big") % 10_000


@pytest.mark.parametrize("clk, phase", [(10_000, 0), (10_000, 517), (20_000, 1999), (30_000, 7)])
def test_edge_counting_matches_the_timebase(clk, phase):
    b = Board(clk_hz=clk, phase=phase)
    T, P = clk // 10_000, clk // 10
    ticks = rises = falls = 0
    for e in range(0, 3 * P + 5):
        ticks += (e + phase) % T == 0
        rises += (e + phase) % P == 0
        falls += (e + phase) % P == P // 2
        assert b.ticks_between(-1, e) == ticks
        assert b.rises_between(-1, e) == rises
        assert b.falls_between(-1, e) == falls


# ------------------------------------------------------------ TIMER
TIMER_WATCH = """
        OUT     TIMER
Wait:   IN      TIMER
        JZERO   Wait
Wait2:  IN      TIMER
        ADDI    -2
        JNEG    Wait2
        STORE   Done
Halt:   JUMP    Halt
Done:   DW      0
"""


class _Log:
    """IoBus wrapper keeping (kind, addr, value, cycle)."""

    def __init__(self, board: Board) -> None:
        self.board = board
        self.log: list[tuple[str, int, int, int]] = []

    def io_read(self, addr, cycle):
        v = self.board.io_read(addr, cycle)
        self.log.append(("in", addr, v, cycle))
        return v

    def io_write(self, addr, value, cycle):
        self.board.io_write(addr, value, cycle)
        self.log.append(("out", addr, value, cycle))


@pytest.mark.parametrize("seed", range(8))
def test_timer_first_tick_0_to_100ms_after_an_out_then_every_100ms(seed):
    clk = 20_000
    b = Board(clk_hz=clk, phase=divider_phase(seed, clk))
    bus = _Log(b)
    cpu = Iss(prog(TIMER_WATCH), bus)
    cpu.run(20_000)
    assert cpu.halted
    out_cycle = next(c for k, a, v, c in bus.log if k == "out")
    reads = [(c, v) for k, a, v, c in bus.log if k == "in"]
    first1 = next(c for c, v in reads if v == 1)
    first2 = next(c for c, v in reads if v == 2)
    # the first increment comes 0..100 ms after the OUT's strobe (polling adds < 6 clocks)
    assert 0 < first1 - out_cycle <= clk // 10 + 6
    assert abs((first2 - first1) - clk // 10) <= 6
    # exact: the count is the number of 10 Hz falling edges after the OUT's edge, before the IN's clock
    P = clk // 10
    for c, v in reads:
        e_in, e_out = c + b.epoch, out_cycle + b.epoch
        falls = sum(1 for f in range(e_out + 1, e_in) if (f + b.phase) % P == P // 2)
        assert v == falls


@pytest.mark.parametrize("seed", range(4))
def test_timer_wait_loop_lasts_n_minus_1_to_n_tenths(seed):
    n = 3
    src = f"""
        OUT     TIMER
Wait:   IN      TIMER
        SUB     N
        JNEG    Wait
Halt:   JUMP    Halt
N:      DW      {n}
"""
    clk = 10_000
    cpu, b = run(src, 10 * clk, clk_hz=clk, phase=divider_phase(seed, clk))
    assert cpu.halted
    secs = cpu.cycles / clk
    assert (n - 1) * 0.1 <= secs <= n * 0.1 + 0.002


def test_timer_wraps_and_key0_clears_it():
    b = Board(clk_hz=10_000, phase=0)
    e = 3 + 1000 * 65537              # 65537 x 100 ms: wrapped once
    assert b.io_read(d.TIMER, e - b.epoch) == b.falls_between(b._reset_edge, e - 1) % 65536
    assert b.io_read(d.TIMER, e - b.epoch) == 65537 % 65536
    b.advance(e + 10)
    b.reset()
    b.epoch = e + 20
    assert b.io_read(d.TIMER, 0) == 0
    assert b.io_read(d.TIMER, 2000) == 2   # two falls in 200 ms


# ------------------------------------------------------------ the LCD: profiles and the live bus
LCD_ONCE = """
        LOAD    Two
        OUT     LCD
Poll:   IN      XIO
        JUMP    Poll
Two:    DW      2
"""


@pytest.mark.parametrize("profile, text", [("seed", "RDY!"), ("seed-fixed", "RGHT"), ("course", "0002")])
@pytest.mark.parametrize("seed", [0, 1, 5])
def test_lcd_word_of_each_profile(profile, text, seed):
    clk = 100_000
    cpu, b = run(LCD_ONCE, 30_000, clk_hz=clk, profile=profile, phase=divider_phase(seed, clk))
    lines = b.view(end_edge(cpu, b))["lcd"]
    assert lines == [" " * 7 + text + " " * 5, " " * 16]       # columns 8..11 (1-based) of line 1


def test_lcd_is_blank_until_the_init_has_run_and_shows_the_word_after():
    b = Board(clk_hz=10_000, phase=0)          # a tick every clock: tick k at edge R + k
    R = b.epoch - d.RESET_TO_FETCH
    b.io_write(d.LCD, 2, 10)
    assert b.lcd_lines(R + d.LCD_DISPLAY_ON_TICK) == [" " * 16] * 2
    first_c0 = R + d.lcd_char_fall(0, 0)       # 1811 ticks = 181.1 ms after the reset
    assert d.lcd_char_fall(0, 0) == 1811 and d.lcd_char_fall(0, 3) == 1817
    assert b.lcd_lines(first_c0 - 1)[0] == " " * 16
    assert b.lcd_lines(first_c0)[0] == " " * 10 + "!" + " " * 5       # c0 = the word's last letter
    assert b.lcd_lines(R + 1817)[0] == " " * 7 + "RDY!" + " " * 5


def _compare_with_reference(src: str, clk: int, phase: int, profile: str, cycles: int,
                            keys: int = 0b1111, di: int = 0, key0_at: int | None = None,
                            key0_edges: int = 5) -> int:
    """Run ``src`` on the ISS + Board and on the clock-by-clock reference;
    the LCD must agree after every edge.  ``key0_at``: hold KEY0 for
    ``key0_edges`` edges once the ISS has reached that cycle (the engine's
    protocol: advance, reset, new epoch).  Returns how many edges showed text."""
    b = Board(clk_hz=clk, profile=profile, phase=phase)
    b.keys = keys
    b.di = di
    rec = Recorder(b)
    cpu = Iss(prog(src), rec)
    ref = RefBoard(clk, phase, d.profile_code(profile))
    R = b.epoch - d.RESET_TO_FETCH
    shown = 0
    chunk = 37
    held: tuple[int, int] | None = None
    while cpu.cycles < cycles:
        if key0_at is not None and held is None and cpu.cycles >= key0_at:
            e0 = cpu.cycles - 1 + b.epoch           # the last edge before KEY0 takes hold
            while ref.edge < e0:
                ref.clock(ref.edge + 1 > R, rec.ev)
            b.advance(e0)
            b.reset()
            cpu.reset()
            b.epoch = e0 + key0_edges + d.RESET_TO_FETCH
            held = (e0 + 1, e0 + key0_edges)
            cycles += e0
        cpu.run_until(cpu.cycles + chunk)
        last = cpu.cycles - 1 + b.epoch             # every event up to this edge is recorded
        while ref.edge < last:
            e = ref.edge + 1
            ref.clock(e > R and not (held and held[0] <= e <= held[1]), rec.ev)
            got = b.lcd_lines(ref.edge)
            assert got == ref.lines(), f"edge {ref.edge}: {got!r} != {ref.lines()!r}"
            shown += got[0].strip() != ""
    return shown


@pytest.mark.parametrize("profile", ["seed", "seed-fixed", "course"])
def test_lcd_equals_the_clock_level_reference_while_a_program_writes(profile):
    src = """
Loop:   LOAD    Val
        OUT     LCD
        ADDI    1
        STORE   Val
        OUT     LEDS
        JUMP    Loop
Val:    DW      0
"""
    assert _compare_with_reference(src, 20_000, 1234, profile, 4_400) > 0


@pytest.mark.parametrize("phase", [0, 1, 2, 3, 777])
def test_seed_lcd_samples_the_live_bus_like_the_rtl(phase):
    # OUT of 2 on every 7th clock pair: some ticks see RGHT on the bus, most see 0
    src = """
        LOAD    Two
Loop:   OUT     LEDS
        JUMP    Loop
Two:    DW      2
"""
    assert _compare_with_reference(src, 30_000, phase, "seed", 6_000) > 0


@pytest.mark.parametrize("profile", ["seed-fixed", "course"])
@pytest.mark.parametrize("key0_at", [3_700, 3_701, 3_702, 3_703, 1_300, 1_550, 1_620])
def test_key0_lcd_equals_the_reference(profile, key0_at):
    # KEY0 in the refresh (E high or low), or during the init: the HD44780 keeps, completes
    # or loses what it shows exactly as the clock-level model says
    src = """
        LOAD    Val
        OUT     LCD
Loop:   JUMP    Loop
Val:    DW      &H1234
"""
    assert _compare_with_reference(src, 10_000, 4, profile, 7_500, key0_at=key0_at, key0_edges=3) > 0


def test_seed_lcd_reads_an_in_answer_on_the_bus():
    # KEY2 and KEY3 held: XIO reads 1 -> the word KEY2 when an IN's clock is a tick
    src = """
Poll:   IN      XIO
        ADDI    0
        JUMP    Poll
"""
    b = Board(clk_hz=10_000, phase=0, profile="seed")
    b.keys = 0b0011
    cpu = Iss(prog(src), b)
    texts = set()
    while cpu.cycles < 2_400:
        cpu.run(cpu.cycles + 5)
        texts.add(b.lcd_lines(end_edge(cpu, b))[0][7:11])
    assert "RDY!" in texts and any(set(t) & set("KE2") for t in texts)
    assert _compare_with_reference(src, 10_000, 3, "seed", 2_400, keys=0b0011) > 0


# ------------------------------------------------------------ displays and inputs
SHOW = """
        LOAD    A
        OUT     SEVENSEG
        LOAD    B
        OUT     SEVENSEG2
        LOAD    C
        OUT     GLED
        OUT     &H07
        LOAD    L
        OUT     LEDS
Halt:   JUMP    Halt
A:      DW      &H0123
B:      DW      &H4567
C:      DW      &HFFFF
L:      DW      &HBEEF
"""


def test_seven_segments_gled_ledr():
    cpu, b = run(SHOW, 1000)
    v = b.view(end_edge(cpu, b))
    assert v["hex"] == "01234567"                     # SEVENSEG -> HEX7..4, SEVENSEG2 -> HEX3..0
    assert v["seg"] == [0x40, 0x79, 0x24, 0x30, 0x19, 0x12, 0x02, 0x78]
    assert v["ledg"] == 0x1FF                         # GLED at 0x08, bits 8..0
    assert v["ledr"] == (1 << 17) | 0xBEEF            # LEDR17 alive, LEDR16 power-fail 0


def test_seg_font_all_digits():
    b = Board()
    for val, digits in ((0x89AB, "89AB"), (0xCDEF, "CDEF")):
        b.io_write(d.SEVENSEG, val, 10)
        v = b.view(20)
        assert v["hex"][:4] == digits
        assert v["seg"][:4] == [d.SEG_FONT[int(c, 16)] for c in digits]
    assert d.SEG_FONT == (0x40, 0x79, 0x24, 0x30, 0x19, 0x12, 0x02, 0x78,
                          0x00, 0x10, 0x08, 0x03, 0x46, 0x21, 0x06, 0x0E)


def test_0x07_is_nothing_and_course_has_no_sevenseg2_nor_gled():
    b = Board()
    b.io_write(0x07, 0xFFFF, 10)
    assert b.view(20)["ledg"] == 0
    cpu, b = run(SHOW, 1000, profile="course")
    v = b.view(end_edge(cpu, b))
    assert v["hex"] == "01230000" and v["ledg"] == 0 and v["ledr"] == (1 << 17) | 0xBEEF


def test_xio_keys_active_low_and_di():
    b = Board()
    b.keys = 0b1011            # KEY2 pressed
    b.di = 0x7FF
    assert b.io_read(d.XIO, 100) == (0x7FF << 3) | 0b101
    b.di = 0b101
    b.keys = 0b1111
    assert b.io_read(d.XIO, 200) == (0b101 << 3) | 0b111
    assert b.io_read(d.XIO, 200) & 0xC000 == 0


def test_inputs_pass_a_two_flip_flop_synchroniser():
    b = Board(switches=0x1234)
    b.advance(100)              # the board stands after edge 100
    b.switches = 0xABCD
    e0 = 103 - b.epoch          # an IN whose clock ends at edge 103 is the first to see it
    assert b.io_read(d.SWITCHES, e0 - 1) == 0x1234
    assert b.io_read(d.SWITCHES, e0) == 0xABCD


def test_write_only_and_unmapped_read_zero():
    b = Board()
    for a in (d.LEDS, d.SEVENSEG, d.SEVENSEG2, d.LCD, 0x07, d.GLED, 0x10, 0x7F, 0xFF):
        assert b.io_read(a, 50) == 0


# ------------------------------------------------------------ KEY0
def test_key0_clears_the_latches_not_the_phase_nor_the_hd44780_text():
    clk = 10_000
    b = Board(clk_hz=clk, profile="seed-fixed", phase=321)
    cpu = Iss(prog(SHOW.replace("Halt:   JUMP    Halt", "        LOAD    Two\n        OUT     LCD\nHalt:   JUMP    Halt")
                   + "Two:    DW      2\n"), b)
    cpu.run_until(2_000)
    e = end_edge(cpu, b)
    before = b.view(e)
    assert before["lcd"][0][7:11] == "RGHT"
    b.advance(e)
    b.reset()
    cpu.reset()
    b.epoch = e + 10
    R = b.epoch - d.RESET_TO_FETCH
    after = b.view(R + 1)
    assert after["hex"] == "00000000" and after["ledg"] == 0 and after["ledr"] == 1 << 17
    assert after["lcd"] == before["lcd"]               # the HD44780 keeps its text ...
    assert b.lcd_lines(R + d.LCD_DISPLAY_OFF_TICK)[0] == " " * 16   # ... until the new init turns it off
    assert b.lcd_lines(R + 1817)[0][7:11] == "RDY!"     # the LCD's latch is 0 again
    assert b.phase == 321 and b.io_read(d.TIMER, 0) == 0


def test_key0_keeps_the_sonar_distances():
    b = Board(clk_hz=10_000)
    b.echo_ticks = [40] * 8
    b.io_write(d.SONAREN, 0x01, 10)
    b.advance(2000)
    dist = b.io_read(d.DIST0, 2000 - b.epoch)
    assert dist == 17 * 40 - 50
    b.reset()
    b.epoch = 2010
    assert b.sonaren == 0
    assert b.io_read(d.DIST0, 5) == dist               # SONAREN = 0: DIST keeps its value


def test_key0_clears_the_velocity_commands_and_encoder_counts():
    b = Board(clk_hz=10_000)
    b.io_write(d.LVELCMD, 0x40, 10)
    b.lcount = 12345
    assert b.io_read(d.LPOSLOW, 20) == 12345
    b.advance(100)
    b.reset()
    b.epoch = 110
    assert b.lvelcmd == 0 and b.io_read(d.LPOSLOW, 5) == 0


# ------------------------------------------------------------ scomp run (ISS): --board, --seed
def _write(tmp_path, text: str, name: str = "p.asm"):
    p = tmp_path / name
    p.write_text(EQUS + text)
    return p


DECLARED = """; board: course
        ORG 0
        LOAD    Two
        OUT     LCD
        LOAD    Two
        OUT     SEVENSEG2
Poll:   IN      XIO
        JUMP    Poll
Two:    DW      2
"""


def _cli_json(args, capsys) -> dict:
    import json

    from tb.cli import main
    assert main(args) == 0
    return json.loads(capsys.readouterr().out)


def test_run_board_defaults_to_the_declared_profile_and_board_overrides(tmp_path, capsys):
    src = _write(tmp_path, DECLARED)
    res = _cli_json(["run", str(src), "--max-cycles", "30000", "--json"], capsys)
    assert res["profile"] == "course"
    assert res["board"]["lcd"][0][7:11] == "0002" and res["board"]["hex"] == "00000000"
    res = _cli_json(["run", str(src), "--max-cycles", "30000", "--json", "--board", "seed-fixed"], capsys)
    assert res["profile"] == "seed-fixed"
    assert res["board"]["lcd"][0][7:11] == "RGHT" and res["board"]["hex"] == "00000002"
    undeclared = _write(tmp_path, DECLARED.replace("; board: course\n", ""), "q.asm")
    res = _cli_json(["run", str(undeclared), "--max-cycles", "30000", "--json"], capsys)
    assert res["profile"] == "seed" and res["board"]["lcd"][0][7:11] == "RDY!"


def test_run_seed_sets_the_divider_phase(tmp_path, capsys):
    src = _write(tmp_path, DECLARED)
    a = _cli_json(["run", str(src), "--max-cycles", "100", "--json", "--seed", "4"], capsys)
    b = _cli_json(["run", str(src), "--max-cycles", "100", "--json"], capsys)
    assert a["phase"] == divider_phase(4, 100_000) and b["phase"] == divider_phase(1, 100_000)


def test_run_rejects_a_clock_that_is_no_multiple_of_10khz(tmp_path, capsys):
    from tb.cli import main
    src = _write(tmp_path, DECLARED)
    assert main(["run", str(src), "--clk-hz", "12345"]) == 2
    assert "10000" in capsys.readouterr().err


@pytest.mark.parametrize("profile, text", [("seed-fixed", "KEY2"), ("course", "0001")])
def test_lcd_word_at_12_5_mhz_with_frequent_writes(profile, text):
    # an LCD write every 10 clocks: hundreds of writes per 10 kHz tick at 12.5 MHz
    src = """
        LOAD    One
Loop:   OUT     LCD
        JUMP    Loop
One:    DW      1
"""
    clk = 12_500_000
    b = Board(clk_hz=clk, profile=profile, phase=divider_phase(2, clk))
    cpu = Iss(prog(src), b)
    cpu.run(int(0.185 * clk))
    assert b.view(end_edge(cpu, b))["lcd"][0][7:11] == text


def test_lcd_frame_edge_is_the_end_of_c3s_write():
    b = Board(clk_hz=10_000, phase=0)
    R = b.epoch - d.RESET_TO_FETCH
    assert b.lcd_frame_edge(0) == R + 1817 and b.lcd_frame_edge(0, 2) == R + 1827
    assert b.lcd_frame_edge(R + 1817) == R + 1827 and b.lcd_frame_edge(R + 1816) == R + 1817


def test_run_iss_after_a_halt_shows_the_lcd_two_frames_later():
    from tb.tools.run import run_iss
    words = prog("""
        LOAD    Two
        OUT     LCD
Halt:   JUMP    Halt
Two:    DW      2
""")
    res = run_iss(words, 100_000, 100_000, board="seed-fixed")
    assert res["halted"] and res["cycles"] == 10
    assert res["board"]["lcd"][0][7:11] == "RGHT"     # the RTL waits for two LCD frames after the halt


def test_run_iss_views_at_instruction_boundaries():
    from tb.tools.run import run_iss
    words = prog("""
        LOAD    Two
        OUT     LCD
Poll:   IN      XIO
        JUMP    Poll
Two:    DW      2
""")
    res = run_iss(words, 20_000, 10_000, board="course", views_at=[1_000, 1_818, 19_000])
    # LOAD 3 + OUT 4 clocks, then IN and JUMP of 3: boundaries at 7 + 3k
    assert [v["cycle"] for v in res["views"]] == [c + (7 - c) % 3 for c in (1_000, 1_818, 19_000)]
    assert res["views"][0]["view"]["lcd"][0].strip() == ""
    assert res["views"][2]["view"]["lcd"][0][7:11] == "0002"
