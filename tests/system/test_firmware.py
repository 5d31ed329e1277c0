"""The wall-following firmwares (firmware/wallfollow.asm, firmware/wallfollow_v2.asm)
and the small test firmwares (firmware/test/*.asm), on the 2011 board.

Two kinds of test:

* scenario tests on the ISS with the Python board (scomp.devices.Board, the
  FPGA's sonar and wheel controllers of scomp.robot_ctrl inside it): the test
  sets the board's inputs by hand -- the echo delays the sonar controller
  times (so a DIST register changes only when that sonar's ping ends: every
  k x 50.2 ms with k sonars enabled, in 17 mm steps) and the raw encoder
  counts (LVEL/RVEL are measured from them at the 10 Hz edges) -- and checks
  the commands and displays the firmware writes, state by state (no plant);
* end-to-end co-simulations on the ISS engine (tb.cosim.iss_engine) over short
  courses, scored by the plant's ground truth.
"""
from __future__ import annotations

import math
from pathlib import Path

import pytest

from scomp.asm import assemble_file
from scomp.devices import IO_NAMES, Board
from scomp.iss import Iss

ROOT = Path(__file__).resolve().parents[2]
FW1 = ROOT / "firmware" / "wallfollow.asm"
FW2 = ROOT / "firmware" / "wallfollow_v2.asm"
TEST_FW = sorted((ROOT / "firmware" / "test").glob("*.asm"))
NO_ECHO = 0xFFFF
SPEED = 24                              # the seed's demo speed, SW = 0x18
RIGHT, LEFT = 0x0018, 0x0418            # the demo's switch words (SW10 = left wall)
KEY1, KEY2, KEY3 = 1, 2, 3
COUNTS_PER_UNIT_S = 640                 # one velocity unit = 640 raw counts/s


def s16(v: int) -> int:
    v &= 0xFFFF
    return v - 0x10000 if v & 0x8000 else v


def s8(v: int) -> int:
    """A velocity command as the FPGA takes it: the low byte, signed."""
    v &= 0xFF
    return v - 0x100 if v & 0x80 else v


class Rig:
    """One firmware on the ISS with a Board whose inputs the test sets by hand.

    The board's controllers are advanced to the present edge after every
    `run`, so an input set between two runs acts from that moment on."""

    def __init__(self, path: Path, switches: int = RIGHT, clk_hz: int = 100_000,
                 profile: str = "seed-fixed") -> None:
        self.prog = assemble_file(path)
        self.board = Board(clk_hz, profile=profile, phase=0, switches=switches)
        self.board.echo_ticks = [NO_ECHO] * 8
        self.board.lcount = self.board.rcount = 0
        self.cpu = Iss(self.prog.words, self.board)
        self.clk = clk_hz
        self.lcount = 0                  # spliced encoder counts of forward travel
        self.rcount = 0

    @property
    def edge(self) -> int:
        return self.cpu.cycles + self.board.epoch - 1

    # time and keys
    def run(self, seconds: float) -> None:
        self.cpu.run_until(self.cpu.cycles + round(seconds * self.clk))
        self.board.advance(self.edge)

    def press(self, key: int, hold: float = 0.2) -> None:
        self.board.keys = self.board.keys & ~(1 << key)
        self.run(hold)
        self.board.keys = self.board.keys | (1 << key)

    def start(self, settle: float = 0.5) -> None:
        """KEY3, then KEY2 once every enabled sonar has pinged (the DIST
        registers read 0 until their first ping)."""
        self.run(0.2)
        self.press(KEY3)
        self.run(settle)
        self.press(KEY2, hold=0.02)

    # sensors
    def sonar(self, **readings: int) -> None:
        """dN=mm: the echo delay that makes DISTN read mm (17 x raw - 50)."""
        for k, mm in readings.items():
            if mm == NO_ECHO:
                raw = NO_ECHO
            else:
                raw, rem = divmod(mm + 50, 17)
                assert rem == 0 and 9 <= raw <= 399, f"{mm} mm is not a reading (17 x raw - 50)"
            self.board.echo_ticks[int(k[1:])] = raw

    def travel(self, left: int, right: int) -> None:
        """Both wheels forward by so many spliced counts (1 count = 256 raw
        counts; the right count falls going forward)."""
        self.lcount += left
        self.rcount += right
        self.board.lcount = self.lcount * 256
        self.board.rcount = -self.rcount * 256

    def drive(self, vl: float, vr: float, seconds: float, dt: float = 0.005) -> None:
        """The wheels turning at vl, vr velocity units for `seconds` (so the
        board's LVEL/RVEL measure them), in steps of dt."""
        for _ in range(round(seconds / dt)):
            self._fl = getattr(self, "_fl", 0.0) + vl * COUNTS_PER_UNIT_S * dt
            self._fr = getattr(self, "_fr", 0.0) + vr * COUNTS_PER_UNIT_S * dt
            self.board.lcount = self.lcount * 256 + round(self._fl)
            self.board.rcount = -(self.rcount * 256 + round(self._fr))
            self.run(dt)

    # outputs
    @property
    def cmds(self) -> tuple[int, int]:
        return s8(self.board.lvelcmd), s8(self.board.rvelcmd)

    @property
    def lcd(self) -> str:
        """The four characters at columns 8-11 of line 1."""
        return self.board.lcd_lines(self.edge)[0][7:11]

    def var(self, name: str) -> int:
        return s16(self.cpu.mem[self.prog.value(name)])

    def tu(self, name: str) -> int:
        return self.prog.value(name)


# ====================================================================== both
@pytest.mark.parametrize("path", [FW1, FW2, *TEST_FW], ids=lambda p: p.name)
def test_assembles_and_uses_the_io_map_names(path):
    prog = assemble_file(path)
    assert 20 < len(prog.used) <= 1024
    names = {k.upper(): v for k, v in prog.symbols.items()}
    used_io = [n for n in IO_NAMES if n in names]
    assert used_io, "the IO addresses come from the EQU table"
    for n in used_io:
        assert names[n] == IO_NAMES[n], f"{path.name}: {n} = {names[n]:#x}, the IO map says {IO_NAMES[n]:#x}"


@pytest.mark.parametrize("path", [FW1, FW2], ids=lambda p: p.name)
def test_the_full_io_table_is_there(path):
    names = {k.upper() for k in assemble_file(path).symbols}
    assert set(IO_NAMES) <= names


@pytest.mark.parametrize("path,sonars_r,sonars_l,moving", [
    (FW1, 0b00111100, 0b00001111, ("RGHT", "LEFT")),
    (FW2, 0b00101100, 0b00001101, ("FRWD", "FRWD")),
], ids=["v1", "v2"])
@pytest.mark.parametrize("side", ["right", "left"])
def test_start_up_keys(path, sonars_r, sonars_l, moving, side):
    """The LCD words as the team meant them (the seed-fixed board latches the
    code written to LCD); on the seed board see test_v1_seed_lcd_shows_the_live_bus."""
    rig = Rig(path, RIGHT if side == "right" else LEFT)
    rig.sonar(d0=205, d5=205)
    rig.run(0.3)
    assert rig.lcd == "RDY!" and rig.cmds == (0, 0) and rig.board.sonaren == 0
    rig.press(KEY2)                          # KEY2 before KEY3: nothing happens
    rig.press(KEY1)
    rig.run(0.3)
    assert rig.lcd == "RDY!" and rig.cmds == (0, 0) and rig.board.sonaren == 0
    rig.press(KEY3)                          # KEY3 initialises
    rig.run(0.4)
    assert rig.lcd == "KEY2" and rig.cmds == (0, 0)
    assert rig.board.sonaren == (sonars_r if side == "right" else sonars_l)
    rig.press(KEY2, hold=0.05)               # KEY2 starts
    assert rig.cmds == (SPEED, SPEED)
    assert rig.lcd == (moving[0] if side == "right" else moving[1])


def test_v1_seed_lcd_shows_the_live_bus():
    """On the seed board (wallfollow.asm's declared board) the LCD shows the
    word of the live bus's low nibble: RDY! nearly always, even while running
    (the team's LCD trouble, report 3.7, kept)."""
    assert assemble_file(FW1).board == "seed" and assemble_file(FW2).board == "seed-fixed"
    rig = Rig(FW1, profile="seed")
    rig.sonar(d2=NO_ECHO, d3=NO_ECHO, d4=NO_ECHO, d5=205)
    rig.start()
    seen = []
    for _ in range(40):
        rig.run(0.01)
        seen.append(rig.lcd)
    assert rig.cmds == (SPEED, SPEED)
    assert seen.count("RDY!") >= 30


# ====================================================================== v1
def v1_law(w: int, err_cm: int, sign: int, k: int, lo: int, hi: int) -> int:
    """The documented law in 1/64 command units: w +- k err, clamped."""
    return max(lo, min(hi, w + sign * k * err_cm))


def cmd_of(w: int) -> int:
    return (w + 32) >> 6


@pytest.mark.parametrize("reading,err", [(256, 5), (154, -5), (NO_ECHO, 12), (596, 12), (222, 2)])
def test_v1_adjusts_cumulatively_every_100_ms(reading, err):
    rig = Rig(FW1)
    k1, k2, sw = rig.tu("TU_K1"), rig.tu("TU_K2"), rig.tu("TU_SWING")
    rig.sonar(d2=NO_ECHO, d3=NO_ECHO, d4=NO_ECHO, d5=205)
    rig.start()
    assert rig.cmds == (SPEED, SPEED) and rig.var("State") == 0
    rig.sonar(d5=reading)                   # no echo counts as the 0x0140 cap
    lo, hi = SPEED * 64 - SPEED * sw, SPEED * 64 + SPEED * sw
    steps, times = [], []
    for i in range(260):                     # 1.3 s in 5 ms looks
        rig.run(0.005)
        w = (rig.var("WL"), rig.var("WR"))
        if w != (SPEED * 64, SPEED * 64) and (not steps or w != steps[-1][0]):
            rig.run(0.002)                   # both states and the commands, a few
            w = (rig.var("WL"), rig.var("WR"))   # instructions later
            steps.append((w, rig.cmds))
            times.append(i * 0.005)
    wl = wr = SPEED * 64
    expect = []
    while len(expect) < 12:
        wr = v1_law(wr, err, -1, k1, lo, hi)     # right wall: the right wheel is inside
        wl = v1_law(wl, err, +1, k2, lo, hi)
        if expect and expect[-1][0] == (wl, wr):
            break                            # at the wheels' limits: no more change
        expect.append(((wl, wr), (cmd_of(wl), cmd_of(wr))))
    assert steps == expect[:len(steps)] and len(steps) >= min(len(expect), 8)
    assert len(expect) == -(-SPEED * sw // (k1 * abs(err))) or len(steps) < len(expect)
    gaps = [b - a for a, b in zip(times, times[1:])]
    # TIMER-paced: the first wait ends at the first 10 Hz edge (0-100 ms), then every 100 ms
    # (looked at every 5 ms, so +-5 ms)
    assert all(g <= 0.105 for g in gaps[:1]) and all(0.09 <= g <= 0.11 for g in gaps[1:]), gaps
    assert rig.var("State") == (2 if err > 0 else 1)
    left, right = rig.cmds
    assert (left > right) == (err > 0)       # too far: turn toward the wall (right)


def test_v1_left_wall_mirrors_the_law():
    rig = Rig(FW1, LEFT)
    k1, k2 = rig.tu("TU_K1"), rig.tu("TU_K2")
    rig.sonar(d0=205, d1=NO_ECHO, d2=NO_ECHO, d3=NO_ECHO)
    rig.start()
    rig.sonar(d0=256)                        # 5 cm too far from the left wall
    for _ in range(60):                      # the first step once sonar 0 has pinged
        rig.run(0.005)
        if rig.var("State"):
            break
    rig.run(0.005)
    assert rig.cmds == (cmd_of(SPEED * 64 - k1 * 5), cmd_of(SPEED * 64 + k2 * 5))


def test_v1_back_in_the_band_goes_straight():
    rig = Rig(FW1)
    rig.sonar(d2=NO_ECHO, d3=NO_ECHO, d4=NO_ECHO, d5=239)
    rig.start()
    rig.run(0.5)
    assert rig.cmds[0] > rig.cmds[1]
    rig.sonar(d5=205)                        # within 20 +- 1 cm
    rig.run(0.4)                             # the next ping of sonar 5 (4 enabled: 200 ms)
    assert rig.cmds == (SPEED, SPEED) and rig.var("State") == 0


def test_v1_lateral_is_the_min_of_two_sonars():
    rig = Rig(FW1)
    rig.sonar(d2=NO_ECHO, d3=NO_ECHO, d4=188, d5=NO_ECHO)    # 4 near, 5 nothing
    rig.start()
    rig.run(0.02)
    assert rig.var("R1") == 188 and rig.var("State") == 1     # adjust outward


@pytest.mark.parametrize("side", ["right", "left"])
def test_v1_inside_turn_ends_at_turn90(side):
    rig = Rig(FW1, RIGHT if side == "right" else LEFT)
    t90, thr = rig.tu("TU_TURN90"), rig.tu("TU_IT_THR")
    near = max(17 * r - 50 for r in range(9, 40) if 17 * r - 50 < thr)
    far = min(17 * r - 50 for r in range(9, 40) if 17 * r - 50 >= thr)
    rig.sonar(d0=205, d1=NO_ECHO, d2=NO_ECHO, d3=NO_ECHO, d4=NO_ECHO, d5=205)
    rig.start()
    rig.sonar(d3=far)
    rig.run(0.5)
    assert rig.cmds == (SPEED, SPEED)        # not yet nearer than IT_THR
    rig.sonar(d3=near)
    rig.run(0.3)
    # the inside wheel of the turn stopped, the other one driven
    assert rig.cmds == ((0, SPEED) if side == "right" else (SPEED, 0)) and rig.var("State") == 3

    def turn(counts):                        # the driven wheel's travel so far
        if side == "right":
            rig.travel(0, counts - rig.rcount)
        else:
            rig.travel(counts - rig.lcount, 0)
        rig.run(0.02)

    turn(t90 // 2)
    assert rig.board.gled == (0xFF >> (8 - 8 * (t90 // 2) // t90))   # the completion bar
    turn(t90 - 1)
    assert rig.cmds == ((0, SPEED) if side == "right" else (SPEED, 0))
    assert rig.board.gled == 0b0111_1111
    rig.sonar(d3=NO_ECHO)                    # the front wall gone (the next ping of 3) ...
    rig.run(0.3)
    assert rig.var("State") == 3             # ... does not end the turn, the encoders do
    turn(t90)                                # C1 - C2 = TURN90: the turn is done
    assert rig.cmds == (SPEED, SPEED) and rig.var("State") == 0 and rig.board.gled == 0


def test_v1_turn_bar_counts_the_difference_not_the_travel():
    rig = Rig(FW1)
    t90 = rig.tu("TU_TURN90")
    rig.sonar(d2=NO_ECHO, d3=256, d4=NO_ECHO, d5=205)     # nearer than IT_THR
    rig.start()
    rig.run(0.02)
    rig.travel(100, 100 + t90 - 1)           # both wheels moved: C1 - C2 = TURN90 - 1
    rig.run(0.02)
    assert rig.var("State") == 3
    rig.sonar(d3=NO_ECHO)
    rig.run(0.3)
    rig.travel(0, 1)
    rig.run(0.02)
    assert rig.var("State") == 0


def test_v1_displays():
    rig = Rig(FW1)
    rig.sonar(d2=NO_ECHO, d3=NO_ECHO, d4=NO_ECHO, d5=307)     # 10 cm too far
    rig.start()
    rig.run(0.35)                            # a few steps
    vl, vr = rig.cmds
    b = rig.board
    assert vl > vr
    assert b.sevenseg == (vl << 8) | vr
    assert b.sevenseg2 == (vl + vr) * 129 // 50                 # mm/s, 5.16 mm/s a unit
    diff = vr - vl                           # turning right: the LEDs go right
    assert b.leds == (0x0180 >> min(7, -diff // 4))
    rig.sonar(d5=103)                        # too close: back toward the left
    rig.run(1.5)
    vl, vr = rig.cmds
    assert vr > vl and b.leds == ((0x0180 << min(7, (vr - vl) // 4)) & 0xFFFF)


def step_times(rig: Rig, seconds: float) -> list[float]:
    """When the v1 wheel states change, looking every 5 ms."""
    out, last = [], None
    for i in range(round(seconds / 0.005)):
        rig.run(0.005)
        w = (rig.var("WL"), rig.var("WR"))
        if w != last:
            out.append(i * 0.005)
            last = w
    return out


@pytest.mark.parametrize("clk", [100_000, 400_000])
def test_v1_waits_on_the_timer_not_on_instructions(clk):
    """The adjustment steps come every 100 ms of TIMER whatever the clock."""
    rig = Rig(FW1, clk_hz=clk)
    rig.sonar(d2=NO_ECHO, d3=NO_ECHO, d4=NO_ECHO, d5=205)
    rig.start()
    rig.sonar(d5=222)                        # 2 cm too far: small steps, far from the limits
    t = step_times(rig, 1.0)[2:]             # (the first: when sonar 5's ping ends; the
    gaps = [b - a for a, b in zip(t, t[1:])]  # second: at the first 10 Hz edge after it)
    assert len(gaps) >= 3 and all(0.09 <= g <= 0.11 for g in gaps), gaps


# ====================================================================== v2
def drive(rig: Rig, seconds: float, counts_per_50ms: int = 5) -> None:
    """Both wheels forward (the observer updates per distance travelled, so a
    robot standing still learns nothing from its side sonar)."""
    for _ in range(round(seconds / 0.05)):
        rig.travel(counts_per_50ms, counts_per_50ms)
        rig.run(0.05)


def mhir(p: int) -> int:
    """The firmware's MHIr: a product / 65536, rounded (LO bit 15 rounds up)."""
    return (p >> 16) + (1 if p & 0x8000 else 0)


def v2_law(rig: Rig) -> tuple[int, int]:
    """The PD law of wallfollow_v2 (Ctl) in Python, on the firmware's own state:
    U = Ke e16 + Kp P16 (clamped), half = speed x U / 1024, W = speed - half."""
    v = rig.var
    clamp = lambda x, m: max(-m, min(m, x))     # noqa: E731
    u = mhir(clamp(v("D16") - 3200, v("EMax")) * v("Ke")) + mhir(clamp(v("P16"), v("PMax")) * v("Kp"))
    u = clamp(u, v("UMax"))
    half = mhir(SPEED * 64 * u)
    w, f = max(0, min(127, SPEED - half)), max(0, min(127, SPEED + half))
    return (f, w) if rig.board.switches & 0x400 == 0 else (w, f)


def test_v2_pd_steers_without_accumulating():
    rig = Rig(FW2)
    rig.sonar(d2=NO_ECHO, d3=NO_ECHO, d5=205)
    rig.start()
    drive(rig, 0.5)
    assert rig.cmds == (SPEED, SPEED) and rig.lcd == "FRWD"
    rig.sonar(d5=256)                        # 6 cm too far
    drive(rig, 0.5)
    vl, vr = rig.cmds
    assert vl > SPEED > vr and rig.lcd == "ADJI" and rig.cmds == v2_law(rig)
    drive(rig, 4.0)
    # settled: the observer has D = 260 mm and no angle (the encoders say straight)
    assert abs(rig.var("D16") - 256 * 16) <= 16 and abs(rig.var("P16")) <= 16
    settled = rig.cmds
    assert settled == v2_law(rig) and settled[0] - settled[1] >= 6   # 2 x (0.2441 x 896 x 24 / 1024) = 10
    for _ in range(10):                      # a proportional law: nothing builds up over time
        drive(rig, 0.2)
        assert rig.cmds == v2_law(rig) and abs(rig.cmds[0] - settled[0]) <= 1
    rig.sonar(d5=137)                        # 6 cm too close
    drive(rig, 4.0)
    assert rig.cmds == v2_law(rig) and rig.cmds[1] - rig.cmds[0] >= 6 and rig.lcd == "ADJO"


def test_v2_left_wall_is_the_mirror_image():
    rig = Rig(FW2, LEFT)
    rig.sonar(d0=205, d2=NO_ECHO, d3=NO_ECHO)
    rig.start()
    drive(rig, 0.5)
    rig.sonar(d0=256)
    drive(rig, 4.0)
    vl, vr = rig.cmds
    assert (vl, vr) == v2_law(rig) and vr - vl >= 6 and vl + vr == 2 * SPEED
    assert rig.lcd == "ADJI"


def test_v2_angle_comes_from_the_encoders():
    """Turning away from the wall by dh counts raises the angle estimate by
    16 dh (P16) and the side distance estimate by 10 dh / 16 mm (the sonar
    is 76 mm ahead of the axle); the PD then steers back."""
    rig = Rig(FW2)
    rig.sonar(d2=NO_ECHO, d3=NO_ECHO, d5=205)
    rig.start()
    rig.run(0.3)
    p0, d0 = rig.var("P16"), rig.var("D16")
    rig.travel(0, 10)                        # the right (wall-side) wheel 10 counts ahead
    rig.run(0.015)                           # (a pass or two: before a side reading comes)
    assert rig.var("P16") - p0 == 160
    assert rig.var("D16") - d0 == 100 + round(10 * 581 * 160 / 65536)
    vl, vr = rig.cmds
    assert vl > vr                           # heading away: turn back toward the wall


def test_v2_inside_turn_ends_on_the_predicted_heading():
    rig = Rig(FW2)
    t90, kos = rig.tu("TU_TURN90"), rig.tu("TU_KOSI")
    rig.sonar(d2=NO_ECHO, d3=NO_ECHO, d5=205)
    rig.start()
    rig.run(0.3)
    rig.sonar(d3=307)                        # ItThr = 270 + speed = 294 mm
    rig.run(0.4)
    assert rig.cmds == (SPEED, SPEED)
    rig.sonar(d3=273)                        # averaged with 307: 290
    rig.run(0.3)
    assert rig.lcd == "ITRN" and rig.cmds == (0, SPEED)
    rig.sonar(d3=NO_ECHO)
    # the wheels as they pivot (measured by the board at its 10 Hz edges), until
    # the firmware releases the far wheel
    for _ in range(1000):                    # 183 counts at 60 counts/s: 3 s
        rig.drive(0, SPEED, 0.005)
        if rig.cmds != (0, SPEED):
            break
    turned = rig.var("Turned")
    assert turned, (turned, rig.cmds, rig.board.lvel, rig.board.rvel, rig.lcd)
    dv = s16(rig.board.lvel) + s16(rig.board.rvel)           # vL - vR = -24
    ahead = (dv * dv * kos + 0x8000) >> 16                   # 24^2 x 821 / 65536 = 7
    assert dv == -SPEED and ahead == 7
    assert t90 - ahead <= turned <= t90 - ahead + 2, (turned, rig.cmds, rig.board.lvel, rig.board.rvel, rig.lcd)
    assert rig.cmds == (SPEED, SPEED)        # Settle: both wheels at the speed ...
    rig.drive(0, SPEED, 0.3)
    assert rig.lcd == "ITRN"                 # ... until they really are level
    rig.drive(SPEED, SPEED, 0.4)
    assert rig.lcd != "ITRN"


def _v2_losing_the_wall(rig: Rig) -> None:
    rig.sonar(d2=NO_ECHO, d3=NO_ECHO, d5=205)
    rig.start()
    for _ in range(5):
        rig.travel(10, 10)
        rig.run(0.1)
    rig.sonar(d5=NO_ECHO)                    # the wall ends (the next ping of 5)
    rig.run(0.2)
    assert rig.var("Lost") == 1
    rig.travel(7, 7)                         # ds = 14 < OcX = 30: not yet
    rig.run(0.05)
    assert rig.lcd == "FRWD"
    rig.travel(8, 8)                         # ds = 30: an outside turn
    rig.run(0.05)
    assert rig.lcd == "ADJI"
    assert rig.cmds == (ARC_F, ARC_W)        # arc: F = 1.4 x, W = 0.6 x speed


ARC_F, ARC_W = SPEED * 90 // 64, SPEED * 38 // 64   # the arc: F = 1.4 x, W = 0.6 x speed


def _arc_until(rig: Rig, vl: int, vr: int, seconds: float = 8.0) -> None:
    """Drive the wheels at the firmware's commands (vl, vr) until they change."""
    for _ in range(round(seconds / 0.005)):
        rig.drive(vl, vr, 0.005)
        if rig.cmds != (vl, vr):
            return
    raise AssertionError("the commands never changed")


def test_v2_outside_turn_round_a_corner():
    """The arc ends on the predicted heading: the turn so far plus what the
    wheels add while they level out (dv = 19: 19^2 x 287 / 65536 = 2 counts)."""
    rig = Rig(FW2)
    t90, p90, kos = rig.tu("TU_TURN90"), rig.tu("TU_P90"), rig.tu("TU_KOSA")
    _v2_losing_the_wall(rig)
    rig.sonar(d5=239)                        # the new wall (counted beyond 20 degrees)
    _arc_until(rig, ARC_F, ARC_W)
    assert rig.var("Seen") == 1
    tw = -rig.var("Turned")
    dv = s16(rig.board.lvel) + s16(rig.board.rvel)
    ahead = (dv * dv * kos + 0x8000) >> 16
    assert dv == ARC_F - ARC_W and ahead == 2
    assert t90 - ahead <= tw <= t90 - ahead + 2
    assert rig.cmds == (SPEED, SPEED)        # Settle, until the wheels are level
    rig.drive(SPEED, SPEED, 0.5)
    assert rig.var("Fresh") == 0 and rig.var("D16") // 16 in range(225, 255)  # re-seeded: 239
    assert rig.lcd == "ADJI"                 # 4 cm too far: steering in


def test_v2_doorway_backs_out_of_the_arc():
    rig = Rig(FW2)
    gap = rig.tu("TU_GAPTH")
    _v2_losing_the_wall(rig)                 # and no echo comes back
    _arc_until(rig, ARC_F, ARC_W)
    assert rig.lcd == "ADJO" and gap <= -rig.var("Turned") <= gap + 3   # 80 degrees round
    assert rig.cmds == (-ARC_F, -ARC_W)      # the arc in reverse
    _arc_until(rig, -ARC_F, -ARC_W)          # back within RevEnd of the old heading
    assert rig.cmds[0] >= 0 and rig.cmds[1] >= 0
    assert abs(rig.var("Turned")) <= rig.tu("TU_REVEND") + 2
    assert rig.var("Fresh") == 1             # straight on until a wall turns up
    rig.drive(SPEED, SPEED, 1.0)
    assert abs(rig.cmds[0] - rig.cmds[1]) <= 2, "no search curve inside a doorway"


def test_v2_fresh_readings_by_change_or_timer_age():
    """An unchanged DIST value is a new reading again after StaleT TIMER ticks
    (the ideal sonar repeats values exactly)."""
    rig = Rig(FW2)
    rig.sonar(d2=NO_ECHO, d3=NO_ECHO, d5=205)
    rig.start()
    rig.run(0.05)
    rig.sonar(d3=596)
    rig.run(0.2)                             # sonar 3's next ping (3 enabled: 150 ms)
    assert rig.var("Fhat") == 596
    rig.travel(100, 100)                     # 200 ds of travel: Fhat moves on with it
    rig.run(0.02)
    assert rig.var("Fhat") == 396
    rig.run(0.8)                             # the same 596 again and again, stale: believed
    assert rig.var("Fhat") == 596


def test_v2_shows_travel_on_the_green_leds():
    rig = Rig(FW2)
    rig.sonar(d2=NO_ECHO, d3=NO_ECHO, d5=205)
    rig.start()
    seen = set()
    for _ in range(16):
        rig.travel(8, 8)
        rig.run(0.05)
        seen.add(rig.board.gled)
    assert seen == {1 << i for i in range(8)}


# ====================================================================== end to end
def _course(tmp_path: Path, name: str, points, runs) -> Path:
    lines = [f'name = "{name}"', "time_limit_s = 200", "[[walls]]", 'id = "W"',
             f"points_cm = {points}"]
    for r in runs:
        lines += ["[[runs]]", f'name = "{r[0]}"', f'side = "{r[1]}"', 'follow = "W"',
                  f"start = {{ x_cm = {r[2]}, y_cm = {r[3]}, heading_deg = {r[4]} }}",
                  f"switches = {r[5]:#06x}"]
    p = tmp_path / f"{name}.toml"
    p.write_text("\n".join(lines) + "\n")
    return p


def _cosim(tmp_path: Path, fw: Path, course, run: str, preset: str | None = None,
           clk_hz: int = 100_000, seed: int = 1) -> dict:
    from tb.cosim.session import CosimSession
    from tb.cosim.iss_engine import run_session_iss
    words = list(assemble_file(fw).words)
    s = CosimSession(course, run, firmware=fw.name, sonar_preset=preset, seed=seed, clk_hz=clk_hz,
                     out_dir=tmp_path / f"{fw.stem}-{run}-{preset}-{clk_hz}".replace(" ", "_"),
                     progress=False)
    r = run_session_iss(s, words)
    r["out_dir"] = str(s.out_dir)
    return r


@pytest.fixture(scope="module")
def corner_course(tmp_path_factory) -> Path:
    """Three 122 cm sections: the right run sees an outside then an inside
    corner, the left run (the other face) an inside then an outside one."""
    d = tmp_path_factory.mktemp("courses")
    return _course(d, "corners", [[0, 0], [122, 0], [122, -122], [244, -122]],
                   [("Right", "right", 15, 30, 0, RIGHT), ("Left", "left", 15, -30, 0, LEFT)])


@pytest.mark.parametrize("fw", [FW1, FW2], ids=["v1", "v2"])
@pytest.mark.parametrize("run", ["Right Wall", "Left Wall"])
def test_e2e_straight_wall(tmp_path, fw, run):
    r = _cosim(tmp_path, fw, "straight", run)
    assert r["outcome"] == "finished" and r["collisions"] == 0
    assert r["completeness_pct"] == 100 and r["time_s"] < 35
    if fw == FW2:
        assert r["accuracy_pct"] == 100
        assert all(s["max_error_cm"] < 2.0 for s in r["sections"])
    else:
        # the seed's band, in 17 mm sonar steps: a limit cycle of about 2 cm
        # (the last section, where the wall ends, is not pinned: docs/firmware.md)
        assert all(s["max_error_cm"] < 2.6 for s in r["sections"][:2])


@pytest.mark.parametrize("preset", ["ideal", "realistic"])
@pytest.mark.parametrize("run", ["Right", "Left"])
def test_e2e_v2_corners_accurate(tmp_path, corner_course, run, preset):
    r = _cosim(tmp_path, FW2, corner_course, run, preset)
    assert r["outcome"] == "finished" and r["collisions"] == 0
    assert r["completeness_pct"] == 100 and r["accuracy_pct"] == 100
    assert r["time_s"] < 45


@pytest.mark.parametrize("run", ["Right", "Left"])
def test_e2e_v1_corners_without_collision(tmp_path, corner_course, run):
    r = _cosim(tmp_path, FW1, corner_course, run)
    assert r["outcome"] == "finished" and r["collisions"] == 0 and r["completeness_pct"] == 100


def test_e2e_v2_does_not_depend_on_the_clock(tmp_path, corner_course):
    """No instruction-counted delays: at four times the clock the path is
    essentially the same (only the loop's latency changes)."""
    a = _cosim(tmp_path, FW2, corner_course, "Right", "realistic", clk_hz=100_000)
    b = _cosim(tmp_path, FW2, corner_course, "Right", "realistic", clk_hz=400_000)
    assert b["outcome"] == "finished" and b["accuracy_pct"] == 100
    assert abs(a["time_s"] - b["time_s"]) < 1.0
    for sa, sb in zip(a["sections"], b["sections"]):
        assert abs(sa["mean_cm"] - sb["mean_cm"]) < 1.0


def _trajectory(r: dict) -> list[dict]:
    import csv
    with open(Path(r["out_dir"]) / "trajectory.csv") as f:
        return [{k: float(v) if v else None for k, v in row.items()} for row in csv.DictReader(f)]


def test_e2e_test_firmware_straight(tmp_path):
    """Both wheels at the same command do not run at the same speed on the
    2011 board: LVEL/RVEL are floor(V / 64), which reads the left wheel (count
    rising) up to a unit slow and the right one (count falling) up to a unit
    fast, so the loops run the left wheel faster: the robot veers right,
    about a unit of difference (5 mm/s over 240 mm: some 1.2 degrees/s)."""
    r = _cosim(tmp_path, ROOT / "firmware/test/straight.asm", "straight", "Left Wall", "ideal")
    rows = _trajectory(r)
    late = [x for x in rows if x["t_s"] >= 6.0]
    dv = sum(x["vl_640cps"] - x["vr_640cps"] for x in late) / len(late)
    assert 0.3 < dv < 1.5, dv                # units: the left wheel the faster one
    t, h = late[-1]["t_s"] - 1.5, late[-1]["heading_deg"]
    assert -2.0 < h / t < -0.3, (h, t)       # veering right (clockwise) all along
    assert r["collisions"] == 0 and r["sections"][0]["completed"]


def test_e2e_test_firmware_turn90(tmp_path):
    r = _cosim(tmp_path, ROOT / "firmware/test/turn90.asm", "straight", "Right Wall", "ideal")
    rows = _trajectory(r)
    peak = max(rows, key=lambda x: x["heading_deg"])
    # 183 counts = 90.0 degrees, plus the right wheel's run-on while its loop stops it
    assert r["outcome"] == "stalled" and r["collisions"] == 0
    assert 90.0 < peak["heading_deg"] < 96.0, peak["heading_deg"]   # measured 94.0
    # a pivot about the left wheel: the centre ends about 12 cm ahead and 12 cm to the left
    assert math.hypot(peak["x_cm"] - 27.0, peak["y_cm"] - 42.0) < 1.5
    # then, with RVELCMD = 0, the right wheel creeps backward below one unit:
    # its count rises, floor(V / 64) reads 0, and the integral left from the
    # stop keeps a small drive (the 2011 loop's dead zone, docs/firmware.md)
    assert 0 < peak["heading_deg"] - r["end"]["heading_deg"] < 40
    assert r["end"]["heading_deg"] < peak["heading_deg"] - 5


def test_e2e_test_firmware_into_a_wall(tmp_path):
    c = _course(tmp_path, "wall_ahead", [[100, -50], [100, 50]], [("Ahead", "right", 0, 0, 0, 0)])
    r = _cosim(tmp_path, ROOT / "firmware/test/into_wall.asm", c, "Ahead")
    assert r["outcome"] == "collision" and r["collisions"] == 1
    # the front face (16 cm ahead of the axle) meets the wall at x = 100 cm
    assert abs(r["end"]["x_cm"] - 84.0) < 1.0
