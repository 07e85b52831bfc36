"""Mechanism quality over the stroke: transmission angle, mechanical advantage, distance to the toggle.

* **Transmission angle**: the acute angle between the arm (toward its pivot) and the coupler
  (toward the rod pin), deg, the interior angle at their joint folded about 90 deg (0 to 90 deg, the
  convention of every command and of ``sweep``); 90 deg transmits best, 0 is a dead point (arm and
  coupler aligned). For a loop without vectors named arm, coupler and rod: the angle between the two
  links of unknown angle, folded the same way.
* **Mechanical advantage** (hands with a claw): ``clamp_force / force`` at each s, the clamping
  force of both claws per cylinder force on the pipe that the claws touch at that s (its outside
  diameter is twice the clearance there), frictionless: 1/r for one face in contact, where
  r = -d gap/ds (:mod:`.statics`).
* **Distance to the toggle point**: how far (m of rod travel) the rod still is, in the closing
  direction (increasing s), from the nearest dead point of the linkage beyond the stroke: where
  arm and coupler align (the loop's Jacobian is singular, the rod can go no further) or where the
  velocity ratio dphi1/ds vanishes (the coupler across the rod's motion: the toggle of a toggle
  clamp, infinite mechanical advantage). Found on the loop's plain closed-form solution
  (:meth:`pipeclamp.loop.LoopSpec.solve`), which reaches past the stroke, on a grid and refined by
  bisection; None where there is none within 20 stroke lengths.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .kinematics import ClawKinematics, claw_kinematics
from .linkage import LinkageError

#: How far beyond the stroke (in stroke lengths) dead points are looked for.
SEARCH_STROKES = 20.0
SEARCH_POINTS = 40001


def _solution(hand, s):
    return hand.loop.solve(np.asarray(s, dtype=float), hand.geometry, hand.branch, hand.start_angles)


_TOGGLES: dict[str, tuple | None] = {}


def toggle_point(hand) -> tuple[float, str] | None:
    """(s, kind) of the nearest dead point beyond the stroke's end (increasing s), or None (cached by
    the hand's digest)."""
    if hand.digest not in _TOGGLES:
        _TOGGLES[hand.digest] = _toggle_point(hand)
    return _TOGGLES[hand.digest]


def _toggle_point(hand) -> tuple[float, str] | None:
    s0, s1 = hand.stroke
    L = s1 - s0
    grid = np.linspace(s1, s1 + SEARCH_STROKES * L, SEARCH_POINTS)
    sol = _solution(hand, grid)
    ok = sol.closes & np.isfinite(sol.dp1_ds) & (np.abs(sol.cross) > 0)
    sign0 = np.sign(sol.dp1_ds[0])
    flip = ok & (np.sign(sol.dp1_ds) != sign0)
    bad_closure = ~ok
    idx_c = int(np.argmax(bad_closure)) if np.any(bad_closure) else None
    idx_f = int(np.argmax(flip)) if np.any(flip) else None
    cands = []
    if idx_c is not None:
        lo, hi = grid[idx_c - 1], grid[idx_c]
        for _ in range(100):
            mid = 0.5 * (lo + hi)
            m = _solution(hand, np.array([mid]))
            good = bool(m.closes[0] and np.isfinite(m.dp1_ds[0]) and abs(m.cross[0]) > 0)
            lo, hi = (mid, hi) if good else (lo, mid)
        cands.append((float(lo), "arm and coupler aligned"))
    if idx_f is not None and (idx_c is None or idx_f < idx_c):
        lo, hi = grid[idx_f - 1], grid[idx_f]
        for _ in range(100):
            mid = 0.5 * (lo + hi)
            m = _solution(hand, np.array([mid]))
            lo, hi = (mid, hi) if np.sign(m.dp1_ds[0]) == sign0 else (lo, mid)
        cands.append((float(0.5 * (lo + hi)), "velocity ratio dphi1/ds zero (toggle)"))
    return min(cands) if cands else None


def toggle_ahead(hand, s) -> float | None:
    """Rod travel (m) from ``s`` to the nearest dead point beyond the stroke's end, or None."""
    tp = toggle_point(hand)
    return None if tp is None else tp[0] - float(s)


@dataclass(frozen=True)
class Quality:
    """Mechanism quality at the piston coordinates ``s`` (m) of a hand (see the module docstring):
    ``transmission_angle`` (deg, the acute angle between arm and coupler, 90 best), ``mechanical_advantage`` (1; NaN where no pipe is touched or
    the hand has no claw), ``od`` (m, the outside diameter touched at s; NaN without a claw),
    ``toggle_distance`` (m, NaN where there is no dead point), ``toggle`` ((s, kind) or None)."""

    hand: str
    s: np.ndarray
    transmission_angle: np.ndarray
    mechanical_advantage: np.ndarray
    od: np.ndarray
    toggle_distance: np.ndarray
    toggle: tuple | None

    def as_dict(self) -> dict:
        def clean(a):
            return [None if not math.isfinite(x) else float(x) for x in np.asarray(a, dtype=float)]

        def rng(a):
            a = np.asarray(a, dtype=float)
            a = a[np.isfinite(a)]
            return [float(a.min()), float(a.max())] if a.size else None

        return {
            "s": clean(self.s),
            "transmission_angle_deg": clean(self.transmission_angle),
            "mechanical_advantage": clean(self.mechanical_advantage),
            "od_m": clean(self.od),
            "toggle_distance_m": clean(self.toggle_distance),
            "transmission_angle_range_deg": rng(self.transmission_angle),
            "mechanical_advantage_range": rng(self.mechanical_advantage),
            "toggle": None if self.toggle is None else {"s_m": self.toggle[0], "kind": self.toggle[1]},
        }


def mechanical_advantage(gaps, rates) -> np.ndarray:
    """The frictionless mechanical advantage (clamping force per cylinder force) on the pipe that the
    claws touch at each s, from each face's gap to a pipe of radius 0 (``gaps``, m, one row per face)
    and closing rate (``rates = -d gap/ds``, m/m): the faces nearest the pipe are the ones in contact,
    and by virtual work the advantage is sum(r) / sum(r^2) over them (1/r for one face); NaN where no
    pipe fits or a face in contact does not close as the rod extends."""
    c = np.min(gaps, axis=0)
    active = gaps <= c + 1e-9
    r = np.where(active, rates, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        ma = np.sum(r, axis=0) / np.sum(r * r, axis=0)
    ok = (c > 0) & np.all(np.where(active, rates > 0, True), axis=0)
    return np.where(ok, ma, np.nan)


def quality(hand, points: int = 201) -> Quality:
    """The mechanism quality of ``hand`` at ``points`` piston coordinates over its stroke."""
    s = np.linspace(hand.stroke[0], hand.stroke[1], points)
    ma = np.full(points, np.nan)
    od = np.full(points, np.nan)
    try:
        kin = ClawKinematics(hand) if hand.claw is None else claw_kinematics(hand)
    except LinkageError:  # no arm/coupler/rod: the angle between the two links of unknown angle
        sol = _solution(hand, s)
        ta = np.degrees(np.arcsin(np.clip(np.abs(sol.cross), 0.0, 1.0)))
        kin = None
    if kin is not None:
        cfg = kin.at(s)
        ta = np.degrees(cfg.transmission_angle())
    if hand.claw is not None:
        fs = cfg.faces(hand.claw, hand.pipe_center, 0.0)
        gaps = np.stack([np.asarray(f["gap"], dtype=float) for f in fs])
        rates = -np.stack([np.asarray(f["rate"], dtype=float) for f in fs])
        ma = mechanical_advantage(gaps, rates)
        od = np.where(np.min(gaps, axis=0) > 0, 2 * np.min(gaps, axis=0), np.nan)
    tp = toggle_point(hand)
    dist = np.full(points, np.nan) if tp is None else tp[0] - s
    return Quality(hand.name, s, ta, ma, od, dist, tp)
