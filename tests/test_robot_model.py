"""The AmigoBot plant against closed-form answers: drive, encoders, collisions, step size."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from robot_model.amigobot import AmigoBot, Pose
from robot_model.config import DEFAULT_ROBOT_FILE, load_robot
from robot_model.course import load_course
from robot_model.drive import wheel_pieces
from scomp.errors import UserError

CFG = load_robot()
STEP = 5_000_000          # 5 ms in ns
MASK32 = 0xFFFFFFFF


def bot(pose=(0.0, 0.0, 0.0), walls=None, cfg=CFG, seed=1) -> AmigoBot:
    w = np.zeros((0, 4)) if walls is None else np.asarray(walls, dtype=float)
    return AmigoBot(cfg, cfg.preset("ideal"), w, Pose(*pose), np.random.default_rng(seed))


def drive(b: AmigoBot, seconds: float, lcmd: int, rcmd: int, step_ns: int = STEP) -> None:
    for _ in range(round(seconds * 1e9 / step_ns)):
        b.step(step_ns, lcmd, rcmd, 0)


# ----------------------------------------------------------------- the file
def test_defaults_match_the_spec():
    assert (CFG.body.length_cm, CFG.body.width_cm, CFG.body.front_cm, CFG.body.rear_cm) == (33.0, 27.9, 16.0, 17.0)
    d = CFG.drive
    assert (d.wheel_diameter_cm, d.counts_per_rev, d.track_cm) == (10.0, 39000, 24.0)
    assert d.counts_per_mm * 10 == pytest.approx(1241.41, abs=0.01)     # the seed's 1241.41 per cm
    assert (d.command_max, d.speed_max_mm_s, d.accel_mm_s2, d.decel_mm_s2) == (127, 500.0, 300.0, 750.0)
    s = CFG.sonar
    assert [(t.x_mm, t.y_mm, t.heading_deg) for t in s.transducers] == [
        (76, 100, 90), (125, 75, 41), (150, 30, 15), (150, -30, -15),
        (125, -75, -41), (76, -100, -90), (-140, -58, -145), (-140, 58, 145)]
    assert (s.max_range_mm, s.min_range_mm, s.ping_s, s.preset) == (5000, 100, 0.040, "realistic")
    r = s.presets["realistic"]
    assert (r.cone_deg, r.specular_cutoff_deg) == (30.0, 22.5) and r.rays > 1 and r.noise_mm > 0
    i = s.presets["ideal"]
    assert (i.rays, i.noise_mm, i.noise_frac) == (1, 0.0, 0.0)
    assert CFG.step_s == 0.005


def test_outline_is_the_octagon_and_holds_the_transducers():
    from robot_model.geometry import points_in_convex
    poly = np.array(CFG.body.outline_mm())
    assert len(poly) == 8
    assert poly[:, 0].max() == 160 and poly[:, 0].min() == -170
    assert poly[:, 1].max() == pytest.approx(139.5) and poly[:, 1].min() == pytest.approx(-139.5)
    tx = np.array([[t.x_mm, t.y_mm] for t in CFG.sonar.transducers])
    assert points_in_convex(poly, tx).all()
    # a rectangle corner is cut off
    assert not points_in_convex(poly, np.array([[155.0, 135.0]]))[0]


def _edited(tmp_path: Path, old: str, new: str) -> Path:
    text = DEFAULT_ROBOT_FILE.read_text()
    assert old in text
    p = tmp_path / "robot.toml"
    p.write_text(text.replace(old, new, 1))
    return p


@pytest.mark.parametrize("old,new,key", [
    ("accel_mm_s2 = 300.0", "acel_mm_s2 = 300.0", "acel_mm_s2"),                # unknown (misspelt)
    ("accel_mm_s2 = 300.0", "accel_mm_s2 = \"fast\"", "accel_mm_s2"),           # wrong type
    ("track_cm = 24.0", "track_cm = -1.0", "track_cm"),                         # out of range
    ("counts_per_rev = 39000", "counts_per_rev = 39000.5", "counts_per_rev"),   # not an integer
    ("step_s = 0.005", "step_s = 0.01", "step_s"),                              # above 5 ms
    ("chamfer_cm = 8.0\n", "", "chamfer_cm"),                                    # missing
    ("preset = \"realistic\"", "preset = \"perfect\"", "preset"),               # unknown preset
    ("rays = 7", "rays = 7\nwobble = 1", "wobble"),                             # unknown key in a preset
    ("[sim]", "[simulation]", "simulation"),                                    # unknown table
    ("{ x_mm = 76.0,   y_mm = 100.0,  heading_deg = 90.0 },", "{ x_mm = 76.0, y_mm = 100.0 },",
     "transducers[0] heading_deg"),
])
def test_robot_file_errors_name_file_and_key(tmp_path, old, new, key):
    p = _edited(tmp_path, old, new)
    with pytest.raises(UserError) as e:
        load_robot(p)
    assert str(p) in str(e.value) and key in str(e.value)


def test_robot_file_not_toml_and_missing(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[body\nlength_cm = 1\n")
    with pytest.raises(UserError, match="bad.toml: not valid TOML"):
        load_robot(p)
    with pytest.raises(UserError, match="no such robot description file"):
        load_robot(tmp_path / "nope.toml")


def test_unknown_preset_names_the_file():
    with pytest.raises(UserError) as e:
        CFG.preset("perfect")
    assert "amigobot.toml" in str(e.value) and "ideal" in str(e.value) and "realistic" in str(e.value)


def test_a_copied_file_changes_the_plant(tmp_path):
    p = _edited(tmp_path, "track_cm = 24.0", "track_cm = 30.0")
    cfg = load_robot(p)
    assert cfg.drive.track_cm == 30.0 and cfg.path == p


# ----------------------------------------------------------------- drive
def _dist_from_rest(v: float, t: float, a: float = 300.0) -> float:
    """Closed form: accelerate at a to v, then cruise."""
    ta = v / a
    return 0.5 * a * t * t if t <= ta else v * v / (2 * a) + v * (t - ta)


@pytest.mark.parametrize("cmd,seconds", [(127, 5.0), (64, 3.0), (32, 7.5), (-50, 2.0)])
def test_straight_line_distance_and_counts_exact(cmd, seconds):
    b = bot()
    drive(b, seconds, cmd, cmd)
    v = abs(cmd) * 500 / 127
    d = math.copysign(_dist_from_rest(v, seconds), cmd)
    assert b.pose.x_mm == pytest.approx(d, abs=1e-6)
    assert b.pose.y_mm == pytest.approx(0.0, abs=1e-9) and b.pose.theta == 0.0
    cpm = 39000 / (math.pi * 100)
    assert b.lpos == math.floor(d * cpm) & MASK32                  # left counts up going forward
    assert b.rpos == math.floor(-d * cpm) & MASK32                 # right counts DOWN going forward
    assert b.lvel == b.rvel == cmd


def test_encoders_accumulate_sub_count_steps():
    """0.02 counts a step: rounding per step would never move; the count is
    derived from the continuous travel."""
    b = bot()
    for _ in range(20_000):                        # 1 s in 50 us steps at 1 unit (3.94 mm/s)
        b.step(50_000, 1, 1, 0)
    assert b.sl == pytest.approx(_dist_from_rest(500 / 127, 1.0), rel=1e-9)
    assert b.lpos == math.floor(b.sl * CFG.drive.counts_per_mm) > 400
    assert b.rpos == (-math.ceil(b.sr * CFG.drive.counts_per_mm)) & MASK32


def test_encoders_wrap_at_32_bits(tmp_path):
    p = _edited(tmp_path, "initial_lpos = 0", f"initial_lpos = {2**32 - 100}")
    cfg = load_robot(p)
    b = bot(cfg=cfg)
    assert b.lpos == 2**32 - 100 and b.rpos == 0
    drive(b, 1.0, 127, 127)                        # 150 mm = 186k counts
    assert b.lpos == (2**32 - 100 + math.floor(150.0 * cfg.drive.counts_per_mm)) - 2**32
    assert b.rpos > 2**31                          # 0 minus 186k, wrapped


def test_in_place_turn_matches_the_seeds_equation():
    """Inside wheel stopped, outside wheel driven (the seed's inside turn) until
    90 degrees: C1 - C2 = theta R = 0.5 pi 24 cm = 37.7 cm, and the spliced
    encoder words (bits 23..8) differ by the seed's 'about 181' counts."""
    b = bot()
    while b.pose.theta < math.pi / 2:
        b.step(STEP, 0, 32, 0)
    th = b.pose.theta
    c1_minus_c2 = (b.sr - b.sl) / 10.0                       # cm
    assert c1_minus_c2 == pytest.approx(th * 24.0, abs=1e-9)   # exactly theta R
    assert c1_minus_c2 == pytest.approx(37.7, abs=0.05)        # one 5 ms step overshoots < 0.02 cm
    # what the firmware computes from the registers: right counts down when it drives forward
    counts = ((0 - b.rpos) & MASK32) - b.lpos
    assert abs(counts / CFG.drive.counts_per_mm / 10 - c1_minus_c2) < 1e-3
    spliced = ((0 - b.rpos) & MASK32) >> 8 & 0xFFFF
    assert 181 <= spliced <= 184            # exact 37.70 cm x 4.849 counts/cm = 182.8; the seed rounds to 181


def test_accel_and_decel_limits():
    b = bot()
    drive(b, 1.0, 127, 127)
    assert b.vl == pytest.approx(300.0)                       # 300 mm/s^2 speeding up
    drive(b, 1.0, 127, 127)
    assert b.vl == 500.0                                      # capped at the command
    drive(b, 0.4, 0, 0)
    assert b.vl == pytest.approx(500 - 750 * 0.4)             # 750 mm/s^2 slowing down
    drive(b, 0.4, 0, 0)
    assert b.vl == 0.0 and not b.moving


def test_reversal_slows_at_decel_then_speeds_at_accel():
    """+500 -> -500: 2/3 s down to 0 at 750 mm/s^2, then 300 mm/s^2 the other way;
    the switch falls inside a step and is split exactly."""
    b = bot()
    b.vl = b.vr = 500.0
    drive(b, 1.0, -127, -127)
    assert b.vl == pytest.approx(-300 * (1.0 - 500 / 750), abs=1e-9)
    # and the travel is the exact integral of that profile
    expect = 500 ** 2 / (2 * 750) - 0.5 * 300 * (1.0 - 500 / 750) ** 2
    assert b.pose.x_mm == pytest.approx(expect, abs=1e-9)


def test_slowing_down_to_a_smaller_speed_of_the_same_sign_uses_decel():
    pieces, v = wheel_pieces(400.0, 100.0, 1.0, 300.0, 750.0)
    assert v == 100.0 and pieces[0][2] == -750.0 and pieces[0][0] == pytest.approx(0.4)
    pieces, v = wheel_pieces(-400.0, -100.0, 1.0, 300.0, 750.0)
    assert pieces[0][2] == 750.0
    pieces, v = wheel_pieces(100.0, 400.0, 0.5, 300.0, 750.0)
    assert pieces[0][2] == 300.0 and v == pytest.approx(250.0)


def test_lvel_reports_the_actual_speed_in_command_units():
    b = bot()
    drive(b, 0.5, 127, -127)                       # 150 mm/s = 38.1 units
    assert (b.lvel, b.rvel) == (38, -38)


def test_constant_arc_is_exact_and_step_independent():
    lcmd, rcmd = 25, 75
    vl, vr = lcmd * 500 / 127, rcmd * 500 / 127      # already at speed: a pure circle
    w = CFG.drive.track_cm * 10
    R = w / 2 * (vr + vl) / (vr - vl)
    omega = (vr - vl) / w
    ends = []
    for step in (5_000_000, 1_000_000):
        b = bot()
        b.vl, b.vr = vl, vr
        drive(b, 3.0, lcmd, rcmd, step_ns=step)
        ends.append((b.pose.x_mm, b.pose.y_mm))
    th = omega * 3.0
    for x, y in ends:
        assert x == pytest.approx(R * math.sin(th), abs=1e-6)
        assert y == pytest.approx(R * (1 - math.cos(th)), abs=1e-6)


# Commands of a scripted drive round the start of the demo course: speed-ups,
# a reversal, an in-place turn, arcs (seconds, left, right).
SCRIPT = [(1.0, 0, 0), (4.0, 32, 32), (2.3, 0, 40), (3.7, 60, 45), (1.1, -20, 20),
          (2.0, 127, 90), (0.9, -127, -127), (3.3, 25, 70), (2.0, 0, 0)]


def _scripted_path(step_ns: int) -> np.ndarray:
    course = load_course("demo")
    st = course.runs[0].start
    b = AmigoBot(CFG, CFG.preset("realistic"), course.segments_mm(),
                 Pose(st.x_cm * 10, st.y_cm * 10, math.radians(st.heading_deg)), np.random.default_rng(3))
    out = []
    per_5ms = 5_000_000 // step_ns
    for seconds, l, r in SCRIPT:
        for i in range(round(seconds * 1e9 / step_ns)):
            b.step(step_ns, l, r, 0xFF)
            if (i + 1) % per_5ms == 0:
                out.append((b.pose.x_mm, b.pose.y_mm))
    return np.array(out)


def test_halving_the_step_moves_the_path_less_than_1cm():
    a = _scripted_path(5_000_000)
    b = _scripted_path(2_500_000)
    assert a.shape == b.shape and len(a) > 3000
    travel = np.hypot(*np.diff(a, axis=0).T).sum()
    assert travel > 2000                              # it did go somewhere (mm)
    dev = np.hypot(*(a - b).T).max()
    assert dev < 10.0                                 # mm: the spec's 1 cm
    assert dev < 0.1                                  # and in fact far below it


# ----------------------------------------------------------------- collisions
def test_collision_when_the_body_reaches_a_wall_and_not_before():
    wall = [[300.0, -500.0, 300.0, 500.0]]           # front face at x = 160 reaches x = 300 after 140 mm
    b = bot(walls=wall)
    assert not b.collided
    while b.pose.x_mm < 139.0:
        b.step(STEP, 20, 20, 0)
    assert not b.collided                            # a near miss: < 1 mm from the wall
    while b.pose.x_mm < 141.0:
        b.step(STEP, 20, 20, 0)
    assert b.collided and b.hit_walls == [0]


def test_near_miss_past_a_cut_corner():
    """A wall stub pointing at the front-left corner of the bounding rectangle
    but stopping outside the chamfer: no collision (the body is an octagon)."""
    b = bot(walls=[[155.0, 135.0, 300.0, 300.0]])
    assert not b.collided
    b = bot(walls=[[110.0, 100.0, 300.0, 300.0]])   # reaches inside the chamfer line (x + y < 219.5)
    assert b.collided


def test_a_wall_wholly_inside_the_body_collides():
    b = bot(walls=[[-50.0, 0.0, 50.0, 0.0]])
    assert b.collided


def test_collision_while_turning_near_a_wall():
    # the rear corner sweeps out as the robot turns in place beside a wall
    b = bot(walls=[[-1000.0, -160.0, 1000.0, -160.0]])
    assert not b.collided
    for _ in range(400):
        b.step(STEP, -30, 30, 0)
        if b.collided:
            break
    assert b.collided
