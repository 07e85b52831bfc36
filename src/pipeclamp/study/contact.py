"""The pipe in the claws of many designs at once: contact stroke, clamping force, reach.

The same computation as :mod:`pipeclamp.contact.solve` and :mod:`pipeclamp.contact.statics`
(frictionless static clamp at the supply pressure), step for step, on the rows of a study: the
clearance on a grid of :data:`pipeclamp.contact.solve.GRID` points over each row's stroke (the
kinematics from the C batch entry ``pipeclamp_<loop>_sweep_points``, the faces from
:mod:`pipeclamp.contact.features` on arrays), the first crossing bracketed on the grid and solved
by the same safeguarded Newton iteration, all rows of a chunk at each iteration; the reach by the
same golden-section search. So the clamping force of a row equals ``hand.clamp(pipe)`` of its
design file to rounding.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from ..contact import features, linkage
from ..contact import solve as _solve
from ..contact.solve import ACTIVE_TOLERANCE, S_TOLERANCE

#: The stroke grid of the contact metrics (points per row), the contact solver's.
GRID = _solve.GRID

_GOLDEN = (math.sqrt(5) - 1) / 2


def stroke_grid(rows, points: int) -> np.ndarray:
    """Each row's ``numpy.linspace(s_min, s_max, points)`` (n x points)."""
    s0, s1 = rows["stroke.0"], rows["stroke.1"]
    step = (s1 - s0) / (points - 1)
    s = np.arange(points)[None, :] * step[:, None] + s0[:, None]
    s[:, -1] = s1
    return s


class ClawRows:
    """The claws of a study's rows (the valid ones, ``index`` into the chunk)."""

    def __init__(self, rows, index: np.ndarray):
        self.rows = rows
        self.index = index
        self.params = rows.params[index]
        self.mount = linkage.mounting(rows.hand.loop)
        claw, center = rows.claw()
        self.claw = SimpleNamespace(kind=claw.kind, point=(claw.point[0][index, None], claw.point[1][index, None]),
                                    radius=claw.radius[index, None],
                                    bisector_deg=None if claw.bisector_deg is None else claw.bisector_deg[index, None],
                                    half_angle_deg=None if claw.half_angle_deg is None else claw.half_angle_deg[index, None])
        self.center = (center[0][index, None], center[1][index, None])
        self.geometry = {k: v[index, None] for k, v in rows.geometry().items()}

    def faces(self, s: np.ndarray, radius, sub=None) -> list[dict]:
        """The faces (gap, normal, point, rate) at points ``s`` (k x m) of the rows ``sub`` (default all)."""
        sub = slice(None) if sub is None else sub
        phi1, phi2, ratio = self.rows.batch.points(self.params[sub], s)
        loop = self.rows.hand.loop
        geo = {k: v[sub] for k, v in self.geometry.items()}
        pts = linkage.points(loop, self.mount, geo, s, phi1, phi2)
        theta = linkage.arm_angle(loop, self.mount, geo, phi1)
        px, py = (np.broadcast_to(c, s.shape)[:, :1] for c in pts["pivot"])
        c = self.claw
        claw = SimpleNamespace(kind=c.kind, point=(c.point[0][sub], c.point[1][sub]), radius=c.radius[sub],
                               bisector_deg=None if c.bisector_deg is None else c.bisector_deg[sub],
                               half_angle_deg=None if c.half_angle_deg is None else c.half_angle_deg[sub])
        center = (self.center[0][sub], self.center[1][sub])
        fs = features.faces(claw, (px, py), theta, center, radius)
        for f in fs:
            f["rate"] = features.gap_rate(f, (px, py), self.mount.arm_p1 * ratio)
        return fs

    def clearance(self, s: np.ndarray, sub=None) -> tuple[np.ndarray, np.ndarray]:
        """(clearance (m), its rate (m/m)) at ``s`` (k x m): the nearest face's gap to a pipe of radius 0."""
        fs = self.faces(s, 0.0, sub)
        gaps = np.stack([np.broadcast_to(f["gap"], s.shape) for f in fs])
        rates = np.stack([np.broadcast_to(f["rate"], s.shape) for f in fs])
        k = np.argmin(gaps, axis=0)
        return np.take_along_axis(gaps, k[None], 0)[0], np.take_along_axis(rates, k[None], 0)[0]


def reach(cr: ClawRows, s: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(od_min, od_max) (m) of each row from its clearance ``c`` on the grid ``s``
    (:func:`pipeclamp.contact.solve.reach`)."""
    n, m = s.shape
    k = np.argmin(c, axis=1)
    rows = np.arange(n)
    cmin = c[rows, k].copy()
    inner = np.nonzero((k > 0) & (k < m - 1))[0]
    if inner.size:
        lo, hi = s[inner, k[inner] - 1].copy(), s[inner, k[inner] + 1].copy()
        for _ in range(80):
            x1, x2 = hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo)
            c1 = cr.clearance(x1[:, None], inner)[0][:, 0]
            c2 = cr.clearance(x2[:, None], inner)[0][:, 0]
            left = c1 < c2
            hi = np.where(left, x2, hi)
            lo = np.where(left, lo, x1)
        cmid = cr.clearance((0.5 * (lo + hi))[:, None], inner)[0][:, 0]
        cmin[inner] = np.minimum(cmin[inner], cmid)
    return np.maximum(0.0, 2 * cmin), 2 * c[:, 0]


def contact_stroke(cr: ClawRows, s: np.ndarray, c: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """(s_contact (m, NaN out of reach), reaches) for a pipe of ``radius`` (m), each row as
    :func:`pipeclamp.contact.solve.contact` finds it."""
    n, m = s.shape
    below = c <= radius
    j = np.argmax(below, axis=1)
    reaches = below.any(axis=1) & (j > 0)
    out = np.full(n, np.nan)
    rows = np.arange(n)
    exact = reaches & (c[rows, j] == radius)
    out[exact] = s[exact, j[exact]]
    todo = np.nonzero(reaches & ~exact)[0]
    if todo.size:
        jj = j[todo]
        a, b = s[todo, jj - 1].copy(), s[todo, jj].copy()
        fa, fb = c[todo, jj - 1] - radius, c[todo, jj] - radius
        with np.errstate(all="ignore"):
            x = np.where(fb != fa, b - fb * (b - a) / (fb - fa), 0.5 * (a + b))
        active = np.ones(todo.size, dtype=bool)
        result = np.full(todo.size, np.nan)
        for _ in range(200):
            idx = np.nonzero(active)[0]
            if not idx.size:
                break
            xa, aa, ba = x[idx], a[idx], b[idx]
            xa = np.where((aa < xa) & (xa < ba), xa, 0.5 * (aa + ba))
            v, d = cr.clearance(xa[:, None], todo[idx])
            v, d = v[:, 0] - radius, d[:, 0]
            up = v > 0
            aa = np.where(up, xa, aa)
            ba = np.where(up, ba, xa)
            done = (v == 0) | (ba - aa <= S_TOLERANCE)
            result[idx[done]] = np.where(v[done] == 0, xa[done], ba[done])
            active[idx[done]] = False
            with np.errstate(all="ignore"):
                xn = np.where((d != 0) & np.isfinite(d), xa - v / d, 0.5 * (aa + ba))
            x[idx], a[idx], b[idx] = xn, aa, ba
        left = np.nonzero(active)[0]
        result[left] = b[left]
        out[todo] = result
    return out, reaches


def clamp_force(cr: ClawRows, s_contact: np.ndarray, radius: float, force: np.ndarray, claws: int) -> np.ndarray:
    """The frictionless static clamping force (N, both claws) at ``s_contact`` under the cylinder
    ``force`` (N), as :func:`pipeclamp.contact.statics.clamp` computes it (NaN where no face in
    contact closes as the rod extends, or the force does not close the claws)."""
    n = s_contact.size
    out = np.full(n, np.nan)
    ok = np.isfinite(s_contact) & (force > 0)
    idx = np.nonzero(ok)[0]
    if not idx.size:
        return out
    fs = cr.faces(s_contact[idx, None], radius, idx)
    gaps = [np.asarray(f["gap"])[:, 0] for f in fs]
    rates = [-np.asarray(f["rate"])[:, 0] for f in fs]
    active = [g <= ACTIVE_TOLERANCE for g in gaps]
    bad = np.zeros(idx.size, dtype=bool)
    sq = np.zeros(idx.size)
    first = np.ones(idx.size, dtype=bool)
    for act, r in zip(active, rates):
        bad |= act & ~(r > 0)
        sq = np.where(act, np.where(first, r * r, sq + r * r), sq)
        first &= ~act
    half = force[idx] / claws
    lam = (half + 0.0) / sq
    per_claw = np.zeros(idx.size)
    for act, r in zip(active, rates):
        per_claw = per_claw + np.where(act, lam * r, 0.0)
    total = np.zeros(idx.size)
    for _ in range(claws):
        total = total + per_claw
    total = np.where(bad | first, np.nan, total)
    out[idx] = total
    return out
