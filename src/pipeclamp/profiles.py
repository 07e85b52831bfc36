"""Piston motion profiles: s, sdot, sddot on an explicit time grid.

* :func:`table1`: the paper's constant-speed extend-then-retract motion (Table 1), exactly as
  published: the speed jumps at the start, at the turn and at the end (the acceleration there is
  an impulse, which a sampled profile cannot hold: ``sddot`` is 0 between the jumps and the jump
  instants are listed in ``events``).
* :func:`table1_smooth`: the same motion with every speed change made an ADAMS-style STEP (cubic)
  or STEP5 (quintic) ramp of a given duration, centred on the instant of the change, so that the
  net distances stay exactly those of Table 1 and accelerations are finite (the rod turns during
  the middle ramp, so its peak extension is a little short of Table 1's).
* :func:`trapezoid` (acceleration-limited) and :func:`s_curve` (jerk-limited) point-to-point
  moves, at rest at both ends.
* :func:`from_csv`: user samples (t, s and optionally sdot, sddot).

Every profile is checked against the hand's stroke. A Table 1 motion that would carry the rod past
an end of its stroke by no more than Table 1's printed rounding allows (the adjusting hand's
retraction: 0.04 mm) stops there, as a cylinder bottoming out does, and says so in ``notes``;
beyond that rounding it is rejected. Bad input raises :class:`~pipeclamp.errors.InputError` with a
one-line message.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .csvio import read_columns
from .errors import InputError
from .table1 import SPEED_ROUNDING, TIME_ROUNDING

#: Default time step of sampled profiles, s.
DEFAULT_DT = 1e-3
#: Default duration of a Table 1 speed ramp, s.
DEFAULT_RAMP = 0.05
#: Tolerance on the stroke ends for sampled profiles, m.
STROKE_TOLERANCE = 1e-12
#: Most time steps a sampled profile (and so a simulation) may have: its memory and time budget.
MAX_SAMPLES = 500_000
#: Fewest time steps of a profile (a coarser dt gives numbers that mean little).
MIN_STEPS = 10


@dataclass(frozen=True)
class Profile:
    """A piston motion sampled on a time grid (all arrays of one length).

    t (s), s (m), sdot (m/s), sddot (m/s^2); ``events``: instants (s) where the speed jumps;
    ``notes``: what was adjusted and why.
    """

    name: str
    t: np.ndarray
    s: np.ndarray
    sdot: np.ndarray
    sddot: np.ndarray
    events: tuple[float, ...] = ()
    notes: tuple[str, ...] = field(default=())
    #: the motion as a function of time where the profile has a closed form: motion(t, ops) ->
    #: (s, sdot, sddot), ``ops`` numpy or casadi (for exact forward runs, see pipeclamp.forward)
    motion: object = field(default=None, compare=False, repr=False)

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    def check_stroke(self, hand) -> "Profile":
        """Raise InputError if the profile leaves the hand's stroke; return self."""
        s0, s1 = hand.stroke
        bad = (self.s < s0 - STROKE_TOLERANCE) | (self.s > s1 + STROKE_TOLERANCE)
        if np.any(bad):
            i = int(np.argmax(bad))
            raise InputError(
                f"profile {self.name}: s = {self.s[i]:.6g} m at t = {self.t[i]:.6g} s is outside the stroke of hand "
                f"'{hand.name}': valid range [{s0:g}, {s1:g}] m"
            )
        return self


def _positive(name: str, x: float, unit: str) -> float:
    if isinstance(x, bool) or not isinstance(x, numbers.Real) or not math.isfinite(x) or x <= 0:
        raise InputError(f"{name}: must be a finite number > 0 {unit}, got {x!r}")
    return float(x)


def _grid(duration: float, dt: float) -> np.ndarray:
    dt = _positive("dt", dt, "s")
    steps = duration / dt
    if steps < MIN_STEPS:
        raise InputError(f"dt: {dt:g} s is coarser than the {duration:.6g} s profile / {MIN_STEPS} (a profile has at "
                         f"least {MIN_STEPS} time steps); use dt <= {duration / MIN_STEPS:.3g} s")
    if not steps <= MAX_SAMPLES - 1:
        raise InputError(
            f"dt: {dt:g} s over {duration:.6g} s is {steps:.3g} time steps, more than the {MAX_SAMPLES} a run may "
            f"have; use dt >= {duration / (MAX_SAMPLES - 1):.3g} s"
        )
    n = max(2, int(math.ceil(steps - 1e-9)) + 1)
    return np.linspace(0.0, duration, n)


# --------------------------------------------------------------------------------------
# Table 1
# --------------------------------------------------------------------------------------
def _table1_phases(hand):
    """(extend speed, extend time, retract speed, retract time, notes), cut at the stroke ends."""
    t1 = hand.table1
    if t1 is None:
        raise InputError(f"hand '{hand.name}' has no table1 motion in the design")
    ve, te, vr, tr = t1.extend_speed, t1.extend_time, t1.retract_speed, t1.retract_time
    notes = []
    stroke = hand.stroke[1] - hand.stroke[0]
    rounding_e = SPEED_ROUNDING * te + ve * TIME_ROUNDING
    if ve * te > stroke + STROKE_TOLERANCE:
        over = ve * te - stroke
        if over > rounding_e:
            raise InputError(
                f"hands.{hand.name}.table1: the extension ({ve * te * 1e3:.3f} mm) passes the stroke end by "
                f"{over * 1e3:.3f} mm, more than Table 1's rounding ({rounding_e * 1e3:.3f} mm)"
            )
        te = stroke / ve
        notes.append(f"extension stops at the stroke end {over / ve:.6g} s early ({over * 1e3:.3f} mm cut)")
    extended = min(ve * te, stroke)
    rounding_r = SPEED_ROUNDING * tr + vr * TIME_ROUNDING + rounding_e
    if vr * tr > extended + STROKE_TOLERANCE:
        over = vr * tr - extended
        if over > rounding_r:
            raise InputError(
                f"hands.{hand.name}.table1: the retraction ({vr * tr * 1e3:.3f} mm) passes the stroke start by "
                f"{over * 1e3:.3f} mm, more than Table 1's rounding ({rounding_r * 1e3:.3f} mm)"
            )
        tr = extended / vr
        notes.append(f"retraction stops at the stroke start {over / vr:.6g} s early ({over * 1e3:.3f} mm cut)")
    return ve, te, vr, tr, tuple(notes)


def table1(hand, dt: float = DEFAULT_DT) -> Profile:
    """The paper's Table 1 motion of ``hand``: extend at constant speed, then retract."""
    ve, te, vr, tr, notes = _table1_phases(hand)
    total = te + tr
    t = _grid(total, dt)
    t = np.union1d(t, [te])  # the turn is a grid point
    s0 = hand.stroke[0]
    s = np.where(t <= te, s0 + ve * t, s0 + ve * te - vr * (t - te))
    v = np.where(t < te, ve, -vr)
    return Profile("table1", t, s, v, np.zeros_like(t), events=(0.0, te, total), notes=notes).check_stroke(hand)


_STEPS = {
    # smooth step H(x) from 0 to 1 on [0, 1], its derivative, and its integral G(x) (G(1) = 1/2)
    "step": (lambda x: x * x * (3 - 2 * x), lambda x: 6 * x * (1 - x), lambda x: x**3 - 0.5 * x**4),
    "step5": (
        lambda x: x**3 * (10 - 15 * x + 6 * x * x),
        lambda x: 30 * x * x * (1 - x) ** 2,
        lambda x: 2.5 * x**4 - 3 * x**5 + x**6,
    ),
}


class _NumpyOps:
    where = staticmethod(np.where)
    clip = staticmethod(np.clip)


def smooth_speed_changes(t, changes, ramp: float, kind: str = "step", ops=_NumpyOps):
    """s - s(0), sdot, sddot of a speed that changes by dv at t_k, each change a ramp centred on t_k.

    ``changes``: [(t_k, dv_k)]; the distance travelled equals that of the instant changes once
    each ramp is over (the ramps are symmetric). ``ops`` gives ``where`` and ``clip`` (numpy by
    default; :data:`pipeclamp.forward.CASADI_OPS` for symbolic time).
    """
    if kind not in _STEPS:
        raise InputError(f"ramp kind: must be one of {', '.join(_STEPS)}, got {kind!r}")
    H, dH, G = _STEPS[kind]
    ds = v = a = 0.0 * t
    for tk, dv in changes:
        x = (t - tk) / ramp + 0.5
        xi = ops.clip(x, 0.0, 1.0)
        v = v + dv * ops.where(x >= 1, 1.0, ops.where(x > 0, H(xi), 0.0))
        a = a + dv / ramp * ops.where(x >= 1, 0.0, ops.where(x > 0, dH(xi), 0.0))
        ds = ds + dv * ramp * ops.where(x >= 1, x - 0.5, ops.where(x > 0, G(xi), 0.0))
    return ds, v, a


def table1_smooth(hand, ramp: float = DEFAULT_RAMP, kind: str = "step", dt: float = DEFAULT_DT) -> Profile:
    """Table 1 with each speed change an ADAMS STEP (``kind="step"``, cubic) or STEP5 (quintic) ramp.

    ``ramp`` (s) is the duration of each ramp; they are centred on the instants of Table 1's speed
    changes, shifted by ramp/2 so that the motion starts at rest at t = 0. The net distance of each
    phase is exactly Table 1's (the ramps are symmetric about the instants of the changes), so the rod
    ends where Table 1 ends it; but the rod turns during the middle ramp, before Table 1's extension is
    complete, so its peak extension falls short of Table 1's, the more the longer the ramp (the master
    hand: 41.464 of 41.600 mm at the default 0.05 s).
    """
    ramp = _positive("ramp", ramp, "s")
    ve, te, vr, tr, notes = _table1_phases(hand)
    if ramp > min(te, tr):
        raise InputError(f"ramp: must not exceed the shortest Table 1 phase, {min(te, tr):g} s, got {ramp:g} s")
    shift = 0.5 * ramp
    total = te + tr + ramp
    t = _grid(total, dt)
    changes = [(shift, ve), (shift + te, -ve - vr), (shift + te + tr, vr)]
    s0 = hand.stroke[0]

    def motion(tt, ops=_NumpyOps):
        ds, v, a = smooth_speed_changes(tt, changes, ramp, kind, ops)
        return s0 + ds, v, a

    ds, v, a = smooth_speed_changes(t, changes, ramp, kind)
    name = "table1-smooth" if kind == "step" else f"table1-smooth-{kind}"
    return Profile(name, t, s0 + ds, v, a, notes=notes, motion=motion).check_stroke(hand)


# --------------------------------------------------------------------------------------
# Point-to-point moves
# --------------------------------------------------------------------------------------
def _sample_jerk_segments(t, segments, s0: float):
    """Sample a motion of piecewise-constant jerk: segments [(duration, jerk)], from rest at s0."""
    s = np.full_like(t, s0)
    v = np.zeros_like(t)
    a = np.zeros_like(t)
    t0, x0, v0, a0 = 0.0, s0, 0.0, 0.0
    for dur, j in segments:
        if dur <= 0:
            continue
        m = (t >= t0) & (t <= t0 + dur + 1e-15)
        tau = t[m] - t0
        s[m] = x0 + v0 * tau + a0 * tau**2 / 2 + j * tau**3 / 6
        v[m] = v0 + a0 * tau + j * tau**2 / 2
        a[m] = a0 + j * tau
        x0, v0, a0 = x0 + v0 * dur + a0 * dur**2 / 2 + j * dur**3 / 6, v0 + a0 * dur + j * dur**2 / 2, a0 + j * dur
        t0 += dur
    after = t > t0
    s[after], v[after], a[after] = x0, v0, a0
    return s, v, a


def _move(hand, s_from, s_to, name):
    s0, s1 = hand.stroke
    for label, x in (("from", s_from), ("to", s_to)):
        if isinstance(x, bool) or not isinstance(x, numbers.Real) or not math.isfinite(x):
            raise InputError(f"{label}: must be a finite number in m, got {x!r}")
        if not (s0 - STROKE_TOLERANCE <= x <= s1 + STROKE_TOLERANCE):
            raise InputError(f"{label}: {x:g} m is outside the stroke of hand '{hand.name}': valid range [{s0:g}, {s1:g}] m")
    if s_to == s_from:
        raise InputError(f"{name}: from and to are the same point ({s_from:g} m); nothing to move")
    return float(s_from), float(s_to)


def trapezoid(hand, s_from: float, s_to: float, speed: float, accel: float, dt: float = DEFAULT_DT) -> Profile:
    """Acceleration-limited move from rest to rest: |sdot| <= speed (m/s), |sddot| <= accel (m/s^2)."""
    a_from, a_to = _move(hand, s_from, s_to, "trapezoid")
    vmax = _positive("speed", speed, "m/s")
    amax = _positive("accel", accel, "m/s^2")
    dist = abs(a_to - a_from)
    sign = 1.0 if a_to > a_from else -1.0
    v = min(vmax, math.sqrt(dist * amax))  # triangular when the plateau speed is not reached
    ta = v / amax
    tc = (dist - v * ta) / v
    total = 2 * ta + tc
    t = _grid(total, dt)
    # constant accelerations: the sampler with zero jerk needs the accelerations as jumps
    s = np.empty_like(t)
    vv = np.empty_like(t)
    acc = np.empty_like(t)
    p1, p2 = t <= ta, (t > ta) & (t <= ta + tc)
    p3 = t > ta + tc
    s[p1], vv[p1], acc[p1] = amax * t[p1] ** 2 / 2, amax * t[p1], amax
    s[p2], vv[p2], acc[p2] = v * ta / 2 + v * (t[p2] - ta), v, 0.0
    tau = total - t[p3]
    s[p3], vv[p3], acc[p3] = dist - amax * tau**2 / 2, amax * tau, -amax
    prof = Profile("trapezoid", t, a_from + sign * s, sign * vv, sign * acc, events=(0.0, ta, ta + tc, total))
    return prof.check_stroke(hand)


def _s_curve_accel_phase(v: float, amax: float, jmax: float):
    """(jerk time, constant-acceleration time) to reach speed v from rest within amax, jmax."""
    if v * jmax >= amax * amax:
        tj = amax / jmax
        return tj, v / amax - tj
    return math.sqrt(v / jmax), 0.0


def s_curve(hand, s_from: float, s_to: float, speed: float, accel: float, jerk: float, dt: float = DEFAULT_DT) -> Profile:
    """Jerk-limited move from rest to rest: |sdot| <= speed, |sddot| <= accel, |jerk| <= jerk (SI)."""
    a_from, a_to = _move(hand, s_from, s_to, "s-curve")
    vmax = _positive("speed", speed, "m/s")
    amax = _positive("accel", accel, "m/s^2")
    jmax = _positive("jerk", jerk, "m/s^3")
    dist = abs(a_to - a_from)
    sign = 1.0 if a_to > a_from else -1.0

    def accel_distance(v):
        tj, tca = _s_curve_accel_phase(v, amax, jmax)
        return v * (2 * tj + tca) / 2  # symmetric speed ramp: mean speed v/2

    v = vmax
    if 2 * accel_distance(v) > dist:  # the plateau speed is not reached: bisect on the peak speed
        lo, hi = 0.0, vmax
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if 2 * accel_distance(mid) <= dist else (lo, mid)
        v = lo
    tj, tca = _s_curve_accel_phase(v, amax, jmax)
    tc = max(0.0, (dist - 2 * accel_distance(v)) / v)
    segments = [(tj, jmax), (tca, 0.0), (tj, -jmax), (tc, 0.0), (tj, -jmax), (tca, 0.0), (tj, jmax)]
    total = sum(d for d, _ in segments)
    t = _grid(total, dt)
    s, vv, acc = _sample_jerk_segments(t, segments, 0.0)
    return Profile("s-curve", t, a_from + sign * s, sign * vv, sign * acc).check_stroke(hand)


# --------------------------------------------------------------------------------------
# User samples
# --------------------------------------------------------------------------------------
def from_csv(hand, path: str | Path) -> Profile:
    """A profile from a CSV file with a header naming the columns t (s), s (m) and, optionally,
    sdot (m/s) and sddot (m/s^2); missing rates are second-order finite differences of s."""
    p = Path(path)
    cols = read_columns(p, ("t", "s"), ("sdot", "sddot"), "profile file")
    return sampled_profile(hand, f"csv:{p.name}", cols["t"], cols["s"], cols.get("sdot"), cols.get("sddot"),
                           f"profile file {str(p)!r}")


#: Latest time of a sampled profile, s.
MAX_PROFILE_TIME = 1e5


def sampled_profile(hand, name: str, t, s, sdot=None, sddot=None, what: str = "profile") -> Profile:
    """A profile from samples (a file's columns, a JSON's arrays): t (s) finite, from 0 to at most
    :data:`MAX_PROFILE_TIME`, increasing strictly, at least 3 samples; s (m) finite and inside the
    stroke; sdot, sddot (m/s, m/s^2) finite, or second-order differences of s. InputError, one line
    naming ``what``, otherwise."""
    from .numeric import real_array

    t = real_array(t, f"{what}: t", "s")
    s = real_array(s, f"{what}: s", "m")
    if t.ndim != 1 or s.shape != t.shape:
        raise InputError(f"{what}: t and s must be one-dimensional and of one length, got {t.shape} and {s.shape}")
    if len(t) < 3:
        raise InputError(f"{what}: needs at least 3 samples, got {len(t)}")
    if np.any(t < 0):
        raise InputError(f"{what}: time must not be negative, got t = {t[t < 0][0]:g} s")
    if np.any(t > MAX_PROFILE_TIME):
        raise InputError(f"{what}: time must end by {MAX_PROFILE_TIME:g} s, got t = {t[t > MAX_PROFILE_TIME][0]:g} s")
    if np.any(np.diff(t) <= 0):
        raise InputError(f"{what}: time must increase strictly from sample to sample")
    rates = []
    for x, key, unit in ((sdot, "sdot", "m/s"), (sddot, "sddot", "m/s^2")):
        if x is not None:
            x = real_array(x, f"{what}: {key}", unit)
            if x.shape != t.shape:
                raise InputError(f"{what}: {key} must have as many samples as t ({len(t)}), got {x.shape}")
        rates.append(x)
    v = rates[0] if rates[0] is not None else np.gradient(s, t, edge_order=2)
    a = rates[1] if rates[1] is not None else np.gradient(v, t, edge_order=2)
    try:
        return Profile(name, t, s, v, a).check_stroke(hand)
    except InputError as exc:  # named by what holds the samples
        raise InputError(f"{what}: {str(exc).split(': ', 1)[1]}") from None
