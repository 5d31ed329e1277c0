"""The sonar model: ranges against known walls, the specular cut-off, limits, noise, schedule."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from robot_model.amigobot import AmigoBot, Pose
from robot_model.config import load_robot
from robot_model.sonar import NO_ECHO, SonarModel, SonarSchedule

CFG = load_robot()
IDEAL = CFG.preset("ideal")
REAL = CFG.preset("realistic")
QUIET = dataclasses.replace(REAL, noise_mm=0.0, noise_frac=0.0)     # the cone and cut-off, no noise
PING = 40_000_000
STEP = 5_000_000

# a long wall along y = -400 mm: sensor 5 (right side, at y = -100) is 300 mm from it
RIGHT_WALL = np.array([[-5000.0, -400.0, 5000.0, -400.0]])


def model(preset, walls=RIGHT_WALL, seed=1) -> SonarModel:
    return SonarModel(CFG, preset, walls, np.random.default_rng(seed))


def test_ideal_reads_the_exact_distance_from_the_transducer():
    m = model(IDEAL)
    assert m.ping(5, 0.0, 0.0, 0.0) == 300
    assert m.ping(4, 0.0, 0.0, 0.0) == round((400 - 75) / math.sin(math.radians(41)))
    assert m.ping(0, 0.0, 0.0, 0.0) == NO_ECHO               # left side: nothing there


@pytest.mark.parametrize("deg", [-20.0, -10.0, 0.0, 5.0, 15.0, 21.0])
def test_ideal_at_known_angles(deg):
    """Robot turned by deg: the axis of sensor 5 meets the wall at incidence deg."""
    th = math.radians(deg)
    m = model(IDEAL)
    # transducer (76, -100) in the world
    py = 76 * math.sin(th) - 100 * math.cos(th)
    expect = (400 + py) / math.cos(th)
    assert m.ping(5, 0.0, 0.0, th) == round(expect)


@pytest.mark.parametrize("deg", [0.0, 8.0, 14.0])
def test_realistic_cone_reads_the_nearest_echo_within_noise(deg):
    """Within the cone's half-width the nearest ray is (nearly) the perpendicular."""
    th = math.radians(deg)
    py = 76 * math.sin(th) - 100 * math.cos(th)
    perp = 400 + py
    quiet = model(QUIET).ping(5, 0.0, 0.0, th)
    spacing = math.radians(REAL.cone_deg) / (REAL.rays - 1)
    assert perp - 0.5 <= quiet <= perp / math.cos(spacing / 2) + 0.5
    sigma = REAL.noise_mm + REAL.noise_frac * perp
    reads = [model(REAL, seed=s).ping(5, 0.0, 0.0, th) for s in range(200)]
    assert abs(np.mean(reads) - quiet) < 4 * sigma / math.sqrt(200) + 0.5
    assert np.std(reads) == pytest.approx(sigma, rel=0.25)
    assert max(abs(r - quiet) for r in reads) < 5 * sigma


def test_specular_cut_off():
    """Every ray of the fan meets the wall at more than 22.5 degrees: nothing
    comes back; turn the robot back so the cone's edge is inside the cut-off
    and the echo returns."""
    half = REAL.cone_deg / 2
    cut = REAL.specular_cutoff_deg
    far = math.radians(cut + half + 2.0)          # 39.5 deg: best ray at 24.5 deg incidence
    near = math.radians(cut + half - 2.0)         # 35.5 deg: best ray at 20.5 deg
    assert model(QUIET).ping(5, 0.0, 0.0, far) == NO_ECHO
    assert model(QUIET).ping(5, 0.0, 0.0, near) != NO_ECHO
    # the single ideal ray has no cut-off (90 degrees) but realistic's would drop it
    assert model(IDEAL).ping(5, 0.0, 0.0, math.radians(60)) != NO_ECHO
    assert model(dataclasses.replace(IDEAL, specular_cutoff_deg=cut)).ping(
        5, 0.0, 0.0, math.radians(cut + 1)) == NO_ECHO


def test_a_glancing_wall_hides_what_is_behind_it():
    """A ray reflected away by a wall does not see a wall behind it."""
    th = math.radians(50.0)                        # axis at 50 deg incidence on the near wall
    behind = np.array([[-5000.0, -900.0, 5000.0, -900.0]])
    both = np.vstack([RIGHT_WALL, behind])
    assert model(QUIET, both).ping(5, 0.0, 0.0, th) == NO_ECHO
    assert model(QUIET, behind).ping(5, 0.0, 0.0, th) == NO_ECHO  # also glancing: same angle
    head_on_behind = np.array([[-5000.0, -900.0, 5000.0, -900.0]])
    assert model(QUIET, head_on_behind).ping(5, 0.0, 0.0, 0.0) == 800


def test_max_and_min_range():
    far = np.array([[-5000.0, -5200.0, 5000.0, -5200.0]])     # 5.1 m from sensor 5
    edge = np.array([[-5000.0, -5050.0, 5000.0, -5050.0]])    # 4.95 m
    close = np.array([[-5000.0, -150.0, 5000.0, -150.0]])     # 5 cm from sensor 5 (the body is 139.5)
    assert model(IDEAL, far).ping(5, 0.0, 0.0, 0.0) == NO_ECHO
    assert model(IDEAL, edge).ping(5, 0.0, 0.0, 0.0) == 4950
    assert model(IDEAL, close).ping(5, 0.0, 0.0, 0.0) == 100   # the 10 cm minimum
    assert model(IDEAL, np.zeros((0, 4))).ping(5, 0.0, 0.0, 0.0) == NO_ECHO
    # noise never pushes a reading past the limits
    assert all(model(REAL, edge, s).ping(5, 0.0, 0.0, 0.0) <= 5000 for s in range(50))


def test_all_sensors_at_once_agree_with_one_at_a_time():
    box = np.array([[-600, -500, 700, -500], [700, -500, 700, 450], [700, 450, -600, 450],
                    [-600, 450, -600, -500]], dtype=float)
    m = model(QUIET, box)
    pose = (30.0, -20.0, math.radians(17))
    together = m.true_range(np.arange(8), *pose)
    alone = [float(m.true_range(np.array([i]), *pose)[0]) for i in range(8)]
    assert np.allclose(together, alone)
    assert np.isfinite(together).sum() >= 6


def test_noise_is_seeded():
    a = [model(REAL, seed=7).ping(5, 0, 0, 0) for _ in range(3)]
    b = [model(REAL, seed=7).ping(5, 0, 0, 0) for _ in range(3)]
    assert a == b
    m1, m2 = model(REAL, seed=7), model(REAL, seed=8)
    assert [m1.ping(5, 0, 0, 0) for _ in range(20)] != [m2.ping(5, 0, 0, 0) for _ in range(20)]


# ----------------------------------------------------------------- schedule
def _bot(walls=RIGHT_WALL, preset=IDEAL) -> AmigoBot:
    return AmigoBot(CFG, preset, walls, Pose(0.0, 0.0, 0.0), np.random.default_rng(1))


def test_round_robin_over_enabled_sensors_only():
    walls = np.vstack([RIGHT_WALL, [[-5000.0, 400.0, 5000.0, 400.0]]])   # a wall each side
    b = _bot(walls)
    mask = 0b0010_0001                                 # sensors 0 and 5
    seen = []
    prev = b.dist
    for k in range(8 * 4):                             # 4 pings
        b.step(STEP, 0, 0, mask)
        now = b.dist
        changed = [i for i in range(8) if now[i] != prev[i]]
        if changed:
            seen.append((b.t_ns, changed))
        prev = now
    # DIST0 changes when the first ping ends (40 ms), DIST5 at 80 ms; after that
    # the values repeat (the robot stands still), so only the first two change
    assert seen == [(40_000_000, [0]), (80_000_000, [5])]
    assert b.dist[0] == 300 and b.dist[5] == 300
    assert all(b.dist[i] == NO_ECHO for i in (1, 2, 3, 4, 6, 7))
    assert b.sonar.pings == 5                           # 4 done, the 5th running


def test_dist_changes_only_when_the_ping_ends():
    b = _bot()
    b.step(STEP, 0, 0, 1 << 5)                         # ping of sensor 5 starts at t = 0
    for _ in range(6):
        b.step(STEP, 0, 0, 1 << 5)
        assert b.dist[5] == NO_ECHO                    # 10..35 ms: not yet
    # the geometry is traced when a ping starts: move 10 cm away just before
    # the first ping ends (and the second starts) ...
    b.pose = Pose(0.0, 100.0, 0.0)
    b.step(STEP, 0, 0, 1 << 5)
    assert b.t_ns == PING and b.dist[5] == 300         # ... ping 1 still tells of t = 0
    b.pose = Pose(0.0, 200.0, 0.0)                     # and 10 cm more during ping 2
    for _ in range(7):
        b.step(STEP, 0, 0, 1 << 5)
        assert b.dist[5] == 300
    b.step(STEP, 0, 0, 1 << 5)
    assert b.t_ns == 2 * PING and b.dist[5] == 400     # ping 2 tells of t = 40 ms


def test_disabled_sensor_reads_no_echo_and_its_ping_is_dropped():
    b = _bot()
    for _ in range(8):
        b.step(STEP, 0, 0, 0b0011_0000)                # sensors 4 and 5; 4 pings first
    assert b.dist[4] != NO_ECHO and b.sonar.current == 5
    b.step(STEP, 0, 0, 0b0001_0000)                    # 5 disabled mid-ping
    assert b.dist[5] == NO_ECHO and b.sonar.current == 4
    assert b.sonar.end_ns == 40_000_000 + PING          # the next ping started at once
    b.step(STEP, 0, 0, 0)
    assert b.dist == [NO_ECHO] * 8 and b.sonar.current is None
    for _ in range(10):
        b.step(STEP, 0, 0, 0)
    assert b.sonar.current is None                     # idle with nothing enabled


def test_reenabled_sensor_waits_for_its_own_ping():
    b = _bot()
    for _ in range(8):
        b.step(STEP, 0, 0, 1 << 5)
    assert b.dist[5] == 300
    b.step(STEP, 0, 0, 0)
    b.step(STEP, 0, 0, 1 << 5)
    assert b.dist[5] == NO_ECHO                        # not the stale value
    for _ in range(7):
        b.step(STEP, 0, 0, 1 << 5)
    assert b.dist[5] == 300


def test_ping_time_comes_from_the_robot_file():
    m = model(IDEAL)
    sch = SonarSchedule(m, 60_000_000)
    sch.set_mask(1 << 5, 0, (0.0, 0.0, 0.0))
    sch.advance(55_000_000, (0.0, 0.0, 0.0))
    assert sch.dist[5] == NO_ECHO
    sch.advance(60_000_000, (0.0, 0.0, 0.0))
    assert sch.dist[5] == 300
