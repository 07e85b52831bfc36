"""A hand's claw geometry along its stroke, evaluated through the generated (derived) functions.

The loop's generated ``position`` function gives phi1, phi2 and its ``ratio`` function the
velocity ratios dphi1/ds, dphi2/ds (derived with SymPy, :mod:`pipeclamp_derive.symbolic_loop`);
from them the arm's direction angle theta = arm_p1 * phi1 + const and its rate
theta' = arm_p1 * dphi1/ds, the coupler's rate, the linkage's points (:mod:`.linkage`) and each
contact face's gap, normal, contact point and gap rate (:mod:`.features`). :meth:`ClawKinematics.at`
evaluates numpy arrays of s; :meth:`ClawKinematics.symbolic` builds the same as CasADi
expressions of a symbolic s (for the forward simulation's contact).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import InputError
from ..functions import loop_functions
from ..params import parameter_vector
from . import features, linkage


def require_claw(hand) -> None:
    """InputError (one line) for a hand without contact features."""
    if hand.claw is None:
        raise InputError(f"hand '{hand.name}' has no claw: no contact features (give [hands.{hand.name}.claw] "
                         "and pipe_center in the design)")


@dataclass
class Configuration:
    """The linkage at piston coordinates s (arrays of one shape; points as (x, y) pairs, m)."""

    s: np.ndarray
    phi1: np.ndarray
    phi2: np.ndarray
    dphi1_ds: np.ndarray
    theta: np.ndarray  # arm direction, pivot to tip, rad
    dtheta_ds: np.ndarray  # rad/m
    dcoupler_ds: np.ndarray  # rate of the coupler's direction, rad/m
    pivot: tuple
    tip: tuple
    pin: tuple

    def faces(self, claw, center, radius) -> list[dict]:
        """Each contact face's gap, normal, point and ``rate`` (d gap/ds) for a pipe of ``radius``."""
        fs = features.faces(claw, self.pivot, self.theta, center, radius)
        for f in fs:
            f["rate"] = features.gap_rate(f, self.pivot, self.dtheta_ds)
        return fs

    def clearance(self, claw, center) -> np.ndarray:
        """The largest pipe radius that fits at each s (m) and its rate (m/m)."""
        fs = self.faces(claw, center, 0.0)
        gaps = np.stack([np.asarray(f["gap"], dtype=float) for f in fs])
        rates = np.stack([np.asarray(f["rate"], dtype=float) for f in fs])
        k = np.argmin(gaps, axis=0)
        return np.take_along_axis(gaps, k[None], 0)[0], np.take_along_axis(rates, k[None], 0)[0]

    def transmission_angle(self) -> np.ndarray:
        """The transmission angle, rad: the acute angle between arm and coupler (0 to pi/2, pi/2 best),
        the interior angle at their joint folded about pi/2, the one convention of every command."""
        ax, ay = self.pivot[0] - self.tip[0], self.pivot[1] - self.tip[1]
        bx, by = self.pin[0] - self.tip[0], self.pin[1] - self.tip[1]
        interior = np.abs(np.arctan2(ax * by - ay * bx, ax * bx + ay * by))
        return np.minimum(interior, np.pi - interior)


class ClawKinematics:
    """The generated position and ratio functions of a hand's loop, with its linkage structure."""

    def __init__(self, hand):
        self.hand = hand
        self.mount = linkage.mounting(hand.loop)
        fns = loop_functions(hand.loop)
        self.position = fns.role("position")
        self.ratio = fns.role("ratio")
        self.params = parameter_vector(hand, fns.params)
        self.geometry = dict(hand.geometry)
        self._frame = None

    @property
    def frame(self) -> linkage.Frame:
        """The arm's pivot and the symmetry line (the rod pin's line), from the generated positions."""
        if self._frame is None:
            def solve(s):
                c = self.at(s)
                return c.phi1, c.phi2

            self._frame = linkage.frame(self.hand.loop, self.mount, self.geometry, self.hand.stroke, solve)
        return self._frame

    def at(self, s) -> Configuration:
        s = np.atleast_1d(np.asarray(s, dtype=float))
        row = s.reshape(1, -1)
        pos = self.position(s=row, params=self.params)
        rat = self.ratio(s=row, params=self.params)
        p1, p2 = (np.asarray(pos[k]).ravel() for k in ("phi1", "phi2"))
        g1, g2 = (np.asarray(rat[k]).ravel() for k in ("dphi1_ds", "dphi2_ds"))
        if not (np.all(np.isfinite(p1)) and np.all(np.isfinite(p2))):
            raise InputError(f"hand '{self.hand.name}': the loop does not close at some s in "
                             f"[{float(s.min()):g}, {float(s.max()):g}] m")
        m = self.mount
        pts = linkage.points(self.hand.loop, m, self.geometry, s, p1, p2)
        pv = pts["pivot"]
        pivot = (float(np.mean(pv[0])), float(np.mean(pv[1])))
        theta = linkage.arm_angle(self.hand.loop, m, self.geometry, p1)
        c1, c2 = m.coupler_rates
        return Configuration(s, p1, p2, g1, theta, m.arm_p1 * g1, c1 * g1 + c2 * g2, pivot, pts["tip"], pts["pin"])

    def symbolic(self, s):
        """(theta, dtheta_ds, dphi1_ds, d2phi1_ds2, pivot) as CasADi expressions of the symbolic ``s``."""
        p = ca.DM(self.params)
        pos = self.position(s=s, params=p)
        rat = self.ratio(s=s, params=p)
        theta = linkage.arm_angle(self.hand.loop, self.mount, self.geometry, pos["phi1"], linkage.casadi_ops())
        return theta, self.mount.arm_p1 * rat["dphi1_ds"], rat["dphi1_ds"], rat["d2phi1_ds2"], self.frame.pivot


_CACHE: dict[str, ClawKinematics] = {}


def claw_kinematics(hand) -> ClawKinematics:
    """The (cached, by the hand's digest) :class:`ClawKinematics` of ``hand``; InputError if it has no claw."""
    require_claw(hand)
    k = _CACHE.get(hand.digest)
    if k is None:
        k = _CACHE[hand.digest] = ClawKinematics(hand)
    return k
