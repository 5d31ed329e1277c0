"""The AmigoBot's eight sonars: ray-traced pings and the round-robin schedule.

A ping of transducer ``i`` traces a fan of ``rays`` rays spread evenly over
the cone (one ray = the axis only) from the transducer's pose, against all
wall segments at once (numpy).  Each ray stops at the first wall it meets; it
echoes if its angle of incidence there, against the wall's normal, is at most
the specular cut-off, and otherwise returns nothing (the sound is reflected
away; the ray does not look through the wall).  The reading is the nearest
echo over the fan, in mm from the transducer, plus seeded Gaussian noise of
``noise_mm + noise_frac * range``; no echo within ``max_range_mm`` reads
0xFFFF, an echo nearer than ``min_range_mm`` reads ``min_range_mm``.

Schedule (:class:`SonarSchedule`): the enabled sensors (SONAREN mask) are
pinged one at a time in ascending order, wrapping round, each ping lasting
``ping_s``.  The geometry is traced at the moment the ping starts (the
outgoing sound; the echo of anything within 5 m is back within 30 ms, so the
pose at the start is the one the echo describes) and the reading is
published, i.e. the DIST value changes, only when the ping ends.
A disabled sensor reads 0xFFFF at once and until its first ping after being
enabled again has ended.  Disabling the sensor being pinged abandons that ping;
the next enabled one starts at once.  With no sensor enabled the sonar is idle.
"""
from __future__ import annotations

import math

import numpy as np

from robot_model.config import RobotConfig, SonarPreset
from robot_model.geometry import fan_cast, ray_cast

NO_ECHO = 0xFFFF
N_SONARS = 8


class SonarModel:
    """Traces pings for one robot description, preset and set of walls (mm)."""

    def __init__(self, cfg: RobotConfig, preset: SonarPreset, segs_mm: np.ndarray,
                 rng: np.random.Generator) -> None:
        self.cfg = cfg
        self.preset = preset
        self.segs = np.asarray(segs_mm, dtype=float).reshape(-1, 4)
        self.rng = rng
        s = cfg.sonar
        self.max_range = s.max_range_mm
        self.min_range = s.min_range_mm
        self.pos = np.array([[t.x_mm, t.y_mm] for t in s.transducers])        # (8, 2) robot frame
        self.axis = np.radians([t.heading_deg for t in s.transducers])         # (8,)
        half = math.radians(preset.cone_deg) / 2
        self.offsets = (np.linspace(-half, half, preset.rays) if preset.rays > 1
                        else np.zeros(1))
        self.cos_cutoff = math.cos(math.radians(preset.specular_cutoff_deg))
        self._pos = self.pos.tolist()                     # plain floats for one ping's arithmetic
        self._axis = self.axis.tolist()

    def true_range(self, sensors: np.ndarray, x: float, y: float, theta: float) -> np.ndarray:
        """Noise-free nearest echo (mm, ``inf`` = none) of each listed sensor."""
        sensors = np.atleast_1d(np.asarray(sensors, dtype=int))
        c, s = math.cos(theta), math.sin(theta)
        px = x + c * self.pos[sensors, 0] - s * self.pos[sensors, 1]
        py = y + s * self.pos[sensors, 0] + c * self.pos[sensors, 1]
        ang = theta + self.axis[sensors][:, None] + self.offsets[None, :]      # (n, rays)
        n, r = ang.shape
        origins = np.repeat(np.column_stack([px, py]), r, axis=0)
        dirs = np.column_stack([np.cos(ang).ravel(), np.sin(ang).ravel()])
        t, cos_inc = ray_cast(origins, dirs, self.segs, self.max_range)
        # a small tolerance so that a head-on ray at exactly the cut-off still echoes
        t = np.where(cos_inc >= self.cos_cutoff - 1e-12, t, math.inf)
        return t.reshape(n, r).min(axis=1)

    def reading(self, true_mm: float) -> int:
        """The register value for a true range: noise, limits, rounding.

        One normal draw per ping, echo or not, so the random stream does not
        depend on what the robot happens to see.
        """
        z = self.rng.standard_normal()
        if not math.isfinite(true_mm) or true_mm > self.max_range:
            return NO_ECHO
        p = self.preset
        d = true_mm + z * (p.noise_mm + p.noise_frac * true_mm)
        d = min(max(d, self.min_range), self.max_range)
        return min(int(round(d)), NO_ECHO - 1)

    def fan_range(self, i: int, x: float, y: float, theta: float) -> float:
        """``true_range`` of one sensor, the same number bit for bit (the same
        operations in the same order, on plain floats where they are scalars, and
        :func:`fan_cast` for its rays, which share the origin), in fewer numpy calls."""
        c, s = math.cos(theta), math.sin(theta)
        p0, p1 = self._pos[i]
        px = x + c * p0 - s * p1
        py = y + s * p0 + c * p1
        ang = (theta + self._axis[i]) + self.offsets
        dirs = np.column_stack([np.cos(ang), np.sin(ang)])
        t, cos_inc = fan_cast(px, py, dirs, self.segs, self.max_range)
        t = np.where(cos_inc >= self.cos_cutoff - 1e-12, t, math.inf)
        return float(t.min())

    def ping(self, i: int, x: float, y: float, theta: float) -> int:
        return self.reading(self.fan_range(i, x, y, theta))


class SonarSchedule:
    """Which sensor is pinging, and the DIST values the robot reports.

    Time is in integer nanoseconds.  Call :meth:`set_mask` with the SONAREN
    mask in force from time ``t`` on (the pose at ``t`` given), then
    :meth:`advance` to the end of the step with the pose there.
    """

    def __init__(self, model: SonarModel, ping_ns: int) -> None:
        self.model = model
        self.ping_ns = ping_ns
        self.mask = 0
        self.dist = [NO_ECHO] * N_SONARS
        self.current: int | None = None       # the sensor pinging now
        self.end_ns = 0                       # when its ping ends
        self.pending = NO_ECHO                # its reading, published at end_ns
        self.last = N_SONARS - 1              # the last sensor pinged (so 0 goes first)
        self.pings = 0

    def _next(self) -> int | None:
        for k in range(1, N_SONARS + 1):
            i = (self.last + k) % N_SONARS
            if self.mask >> i & 1:
                return i
        return None

    def _start(self, t_ns: int, pose: tuple[float, float, float]) -> None:
        i = self._next()
        self.current = i
        if i is None:
            return
        self.last = i
        self.end_ns = t_ns + self.ping_ns
        self.pending = self.model.ping(i, *pose)
        self.pings += 1

    def set_mask(self, mask: int, t_ns: int, pose: tuple[float, float, float]) -> None:
        mask &= 0xFF
        if mask == self.mask and self.current is not None:
            return
        self.mask = mask
        for i in range(N_SONARS):
            if not mask >> i & 1:
                self.dist[i] = NO_ECHO
        if self.current is not None and not mask >> self.current & 1:
            self.current = None                # abandon the ping of a disabled sensor
        if self.current is None:
            self._start(t_ns, pose)

    def advance(self, t_ns: int, pose: tuple[float, float, float]) -> None:
        """Publish every ping that has ended by ``t_ns`` and start the next ones.

        A ping that starts before ``t_ns`` (only when ``ping_s`` is not a
        multiple of the plant step) is traced at the pose at ``t_ns``.
        """
        while self.current is not None and self.end_ns <= t_ns:
            self.dist[self.current] = self.pending
            end = self.end_ns
            self.current = None
            self._start(end, pose)
