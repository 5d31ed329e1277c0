"""Differential drive: wheel speed dynamics, exact wheel travel, arc integration.

Each wheel's speed ``v`` (mm/s, forward positive) follows its target ``u``
(the command times mm/s per unit) with a rate limit:

* **slowing down** means ``|v|`` is getting smaller: ``v != 0`` and the target
  lies on the far side of ``v`` from zero's opposite, i.e. ``(u - v)`` has the
  opposite sign to ``v``.  The rate is then ``decel``.  When the command
  reverses sign (``v > 0 > u`` or ``v < 0 < u``) the wheel first slows down at
  ``decel`` to 0 and then speeds up at ``accel`` towards ``u``: a reversal is
  two phases, split exactly inside the step.
* otherwise (from rest, or ``|u| > |v|`` with the same sign) it speeds up at ``accel``.

Within a step the speed is therefore piecewise linear in time, and the wheel
travel (used for the encoders) is integrated exactly.  The pose is advanced
per piece on the circular arc the two wheel travels define (exact when the
wheel speeds keep their ratio over the piece, as at constant speed; otherwise
the error is third order in the piece length).
"""
from __future__ import annotations

import math


def wheel_pieces(v: float, u: float, dt: float, accel: float,
                 decel: float) -> tuple[list[tuple[float, float, float]], float]:
    """The speed profile over ``dt``: ``([(duration, v_start, a), ...], v_end)``."""
    pieces: list[tuple[float, float, float]] = []
    t = 0.0
    while dt - t > 1e-15:
        if v == u:
            pieces.append((dt - t, v, 0.0))
            break
        if v != 0.0 and (u - v) * v < 0.0:           # |v| shrinking: slow down
            a = -math.copysign(decel, v)
            target = u if u * v >= 0.0 else 0.0       # a reversal stops at 0 first
        else:                                         # from rest or growing: speed up
            a = math.copysign(accel, u - v)
            target = u
        need = (target - v) / a
        left = dt - t
        if need <= left:
            pieces.append((need, v, a))
            v = target
            t += need
        else:
            pieces.append((left, v, a))
            v = v + a * left
            t = dt
    return pieces, v


def _at(pieces: list[tuple[float, float, float]], t: float) -> tuple[float, float]:
    """Speed and acceleration at time ``t`` (the piece starting at or before ``t``)."""
    t0 = 0.0
    for dur, v, a in pieces[:-1]:
        if t < t0 + dur - 1e-15:
            return v + a * (t - t0), a
        t0 += dur
    dur, v, a = pieces[-1]
    return v + a * (t - t0), a


def _bounds(pieces: list[tuple[float, float, float]]) -> list[float]:
    out, t = [], 0.0
    for dur, _, _ in pieces[:-1]:
        t += dur
        out.append(t)
    return out


def step_drive(x: float, y: float, theta: float, vl: float, vr: float, ul: float, ur: float,
               dt: float, track: float, accel: float,
               decel: float) -> tuple[float, float, float, float, float, float, float]:
    """Advance the robot by ``dt`` seconds.

    Returns ``(x, y, theta, vl, vr, dl, dr)``: the new pose, the new wheel
    speeds, and each wheel's travel during the step (mm, signed).
    """
    pl, vl_end = wheel_pieces(vl, ul, dt, accel, decel)
    pr, vr_end = wheel_pieces(vr, ur, dt, accel, decel)
    if len(pl) == 1 and len(pr) == 1:
        spans = [(dt, pl[0][1], pl[0][2], pr[0][1], pr[0][2])]
    else:                                   # cut the step where either wheel changes phase
        cuts = sorted(set(_bounds(pl)) | set(_bounds(pr)) | {dt})
        spans, t0 = [], 0.0
        for t1 in cuts:
            if t1 - t0 > 1e-15:
                v0l, al = _at(pl, t0)
                v0r, ar = _at(pr, t0)
                spans.append((t1 - t0, v0l, al, v0r, ar))
                t0 = t1
    dl_total = dr_total = 0.0
    for tau, v0l, al, v0r, ar in spans:
        dl = v0l * tau + 0.5 * al * tau * tau
        dr = v0r * tau + 0.5 * ar * tau * tau
        dth = (dr - dl) / track
        ds = 0.5 * (dl + dr)
        half = 0.5 * dth
        if abs(half) < 1e-6:
            chord = ds * (1.0 - half * half / 6.0)
        else:
            chord = ds * math.sin(half) / half
        mid = theta + half
        x += chord * math.cos(mid)
        y += chord * math.sin(mid)
        theta += dth
        dl_total += dl
        dr_total += dr
    return x, y, theta, vl_end, vr_end, dl_total, dr_total
