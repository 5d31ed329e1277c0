"""The AmigoBot plant: drive, encoders, sonars and collisions in one object.

Units inside: mm, mm/s, radians, integer nanoseconds.  The plant knows
nothing of SCOMP or cocotb: give it wheel commands and a SONAREN mask, step
it, read the register values it reports.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot_model.config import RobotConfig, SonarPreset
from robot_model.drive import step_drive
from robot_model.geometry import (outline_array, point_segment_distance, polygon_hits_walls,
                                  transform)
from robot_model.sonar import SonarModel, SonarSchedule

MASK32 = 0xFFFFFFFF


@dataclass
class Pose:
    x_mm: float
    y_mm: float
    theta: float                         # radians, unwrapped (counter-clockwise positive)

    @property
    def heading_deg(self) -> float:
        """Heading in degrees, wrapped to (-180, 180]."""
        d = math.degrees(self.theta) % 360.0
        return d - 360.0 if d > 180.0 else d


def to_s16(v: int) -> int:
    """A signed integer as a 16-bit two's-complement word."""
    return v & 0xFFFF


class AmigoBot:
    """One simulated robot on one set of walls."""

    def __init__(self, cfg: RobotConfig, preset: SonarPreset, walls_mm: np.ndarray,
                 pose: Pose, rng: np.random.Generator) -> None:
        self.cfg = cfg
        d = cfg.drive
        self.track = d.track_cm * 10.0
        self.accel = d.accel_mm_s2
        self.decel = d.decel_mm_s2
        self.unit = d.mm_s_per_unit
        self.cmd_max = d.command_max
        self.cpm = d.counts_per_mm
        self.walls = np.asarray(walls_mm, dtype=float).reshape(-1, 4)
        self.outline = outline_array(cfg.body.outline_mm())
        self.radius = float(np.max(np.hypot(self.outline[:, 0], self.outline[:, 1])))
        self.sonar_model = SonarModel(cfg, preset, self.walls, rng)
        self.sonar = SonarSchedule(self.sonar_model, int(round(cfg.sonar.ping_s * 1e9)))
        self.pose = Pose(pose.x_mm, pose.y_mm, pose.theta)
        self.vl = 0.0                    # wheel speeds, mm/s, forward positive
        self.vr = 0.0
        self.sl = 0.0                    # accumulated wheel travel, mm (never rounded)
        self.sr = 0.0
        self.t_ns = 0
        self.steps = 0
        self.collided = False
        self.hit_walls: list[int] = []
        self._clear = 0.0                # travel left before the next exact collision test
        self.collided = self._collision_check()

    # ------------------------------------------------------------ registers
    @property
    def lpos(self) -> int:
        """Left encoder, 32-bit unsigned: counts up when the left wheel goes forward."""
        return (self.cfg.drive.initial_lpos + math.floor(self.sl * self.cpm)) & MASK32

    @property
    def rpos(self) -> int:
        """Right encoder, 32-bit unsigned: counts DOWN when the right wheel goes forward."""
        return (self.cfg.drive.initial_rpos + math.floor(-self.sr * self.cpm)) & MASK32

    @property
    def lvel(self) -> int:
        """Left wheel's actual speed in command units, signed (rounded)."""
        return int(round(self.vl / self.unit))

    @property
    def rvel(self) -> int:
        return int(round(self.vr / self.unit))

    @property
    def dist(self) -> list[int]:
        return list(self.sonar.dist)

    @property
    def moving(self) -> bool:
        return self.vl != 0.0 or self.vr != 0.0

    def clamp(self, cmd: int) -> int:
        return max(-self.cmd_max, min(self.cmd_max, int(cmd)))

    # ------------------------------------------------------------ stepping
    def step(self, dt_ns: int, lcmd: int, rcmd: int, sonaren: int) -> None:
        """Advance by ``dt_ns`` with these wheel commands (command units, clamped)
        and this SONAREN mask held over the step."""
        p = self.pose
        self.sonar.set_mask(sonaren, self.t_ns, (p.x_mm, p.y_mm, p.theta))
        ul = self.clamp(lcmd) * self.unit
        ur = self.clamp(rcmd) * self.unit
        x, y, th, self.vl, self.vr, dl, dr = step_drive(
            p.x_mm, p.y_mm, p.theta, self.vl, self.vr, ul, ur, dt_ns * 1e-9,
            self.track, self.accel, self.decel)
        self.sl += dl
        self.sr += dr
        self.pose = Pose(x, y, th)
        self.t_ns += dt_ns
        self.steps += 1
        self.sonar.advance(self.t_ns, (x, y, th))
        # the body's points move at most |ds| + R |dtheta|
        self._clear -= 0.5 * (abs(dl) + abs(dr)) + self.radius * abs(dr - dl) / self.track
        if self._clear <= 0.0:
            self.collided = self._collision_check() or self.collided

    def body_world(self, pose: Pose | None = None) -> np.ndarray:
        p = pose or self.pose
        return transform(self.outline, p.x_mm, p.y_mm, p.theta)

    def _collision_check(self) -> bool:
        """Exact test of the octagon against the walls near it; sets the budget
        of travel before the next exact test is needed."""
        if self.walls.shape[0] == 0:
            self._clear = math.inf
            return False
        p = self.pose
        dist = point_segment_distance(p.x_mm, p.y_mm, self.walls)
        near = dist <= self.radius + 1.0
        hit = False
        if near.any():
            hits = polygon_hits_walls(self.body_world(), self.walls[near])
            if hits.any():
                hit = True
                self.hit_walls = [int(j) for j in np.flatnonzero(near)[hits]]
        self._clear = float(dist.min()) - self.radius - 1.0
        if self._clear < 0.0:
            self._clear = 0.0            # close to a wall: test exactly every step
        return hit

    def sensor_world(self, i: int) -> tuple[float, float]:
        """Where transducer ``i`` is now (mm, world frame)."""
        t = self.cfg.sonar.transducers[i]
        p = self.pose
        c, s = math.cos(p.theta), math.sin(p.theta)
        return p.x_mm + c * t.x_mm - s * t.y_mm, p.y_mm + s * t.x_mm + c * t.y_mm
