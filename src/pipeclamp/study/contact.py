"""The pipe in the claws of many designs at once: contact stroke, clamping force, reach.

The same computation as :mod:`pipeclamp.contact.solve` and :mod:`pipeclamp.contact.statics`
(frictionless static clamp at the supply pressure), step for step, on the rows of a study: the
clearance on a grid of :data:`pipeclamp.contact.solve.GRID` points over each row's stroke (the
kinematics from the C batch entry ``pipeclamp_<loop>_sweep_points``, the faces from
:mod:`pipeclamp.contact.features` on arrays), the first crossing bracketed on the grid and solved
by the same safeguarded Newton iteration, all rows of a chunk at each iteration; the reach by the
same golden-section search. So the clamping force of a row equals ``hand.clamp(pipe)`` of its
design file to rounding.

The seated clamp (the pipe's centre free along the symmetry line, :func:`pipeclamp.contact.solve.seated_contact`
and ``hand.clamp(pipe, seated=True)``) likewise: the V-block's seat point's offset across the line on
the same grid, the sign change nearest the fixed-centre contact stroke, the same safeguarded Newton
iteration, and the faces' split by the free pipe's balance along the line
(:func:`pipeclamp.contact.statics.seated_forces`).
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

    def _arm(self, s: np.ndarray, sub):
        """((x, y) of the arm's pivot (each k x 1), the arm's angle theta (k x m), rad, and the sweep's
        ratio dphi1/ds (k x m)) at points ``s`` (k x m) of the rows ``sub``."""
        phi1, phi2, ratio = self.rows.batch.points(self.params[sub], s)
        loop = self.rows.hand.loop
        geo = {k: v[sub] for k, v in self.geometry.items()}
        pts = linkage.points(loop, self.mount, geo, s, phi1, phi2)
        theta = linkage.arm_angle(loop, self.mount, geo, phi1)
        pivot = tuple(np.broadcast_to(c, s.shape)[:, :1] for c in pts["pivot"])
        return pivot, theta, ratio

    def faces(self, s: np.ndarray, radius, sub=None, center=None) -> list[dict]:
        """The faces (gap, normal, point, rate) at points ``s`` (k x m) of the rows ``sub`` (default all),
        the pipe centred at ``center`` ((x, y), each k x 1; default the rows' pipe_center)."""
        sub = slice(None) if sub is None else sub
        (px, py), theta, ratio = self._arm(s, sub)
        c = self.claw
        claw = SimpleNamespace(kind=c.kind, point=(c.point[0][sub], c.point[1][sub]), radius=c.radius[sub],
                               bisector_deg=None if c.bisector_deg is None else c.bisector_deg[sub],
                               half_angle_deg=None if c.half_angle_deg is None else c.half_angle_deg[sub])
        if center is None:
            center = (self.center[0][sub], self.center[1][sub])
        fs = features.faces(claw, (px, py), theta, center, radius)
        for f in fs:
            f["rate"] = features.gap_rate(f, (px, py), self.mount.arm_p1 * ratio)
        return fs

    def line(self) -> tuple[np.ndarray, np.ndarray]:
        """The unit vector (ux, uy) (each n x 1) along each row's symmetry line: the rod pin's
        displacement from the stroke start to its end (:func:`pipeclamp.contact.linkage.frame`)."""
        if getattr(self, "_line", None) is None:
            s = np.column_stack([self.rows["stroke.0"][self.index], self.rows["stroke.1"][self.index]])
            phi1, phi2, _ = self.rows.batch.points(self.params, s)
            pts = linkage.points(self.rows.hand.loop, self.mount, self.geometry, s, phi1, phi2)
            bx, by = np.broadcast_arrays(*pts["pin"], s)[:2]
            ex, ey = bx[:, 1:] - bx[:, :1], by[:, 1:] - by[:, :1]
            h = np.hypot(ex, ey)
            self._line = (ex / h, ey / h)
        return self._line

    def seat_offset(self, s: np.ndarray, radius: float, sub=None):
        """(offset across the line (m), its rate (m/m), position along the line (m)) of the V-block's
        seat point at ``s`` (k x m) of the rows ``sub``, from pipe_center
        (:func:`pipeclamp.contact.solve._seat_offset`)."""
        sub = slice(None) if sub is None else sub
        (ox, oy), theta, ratio = self._arm(s, sub)
        c = self.claw
        px0, py0 = c.point[0][sub], c.point[1][sub]
        cs, sn = np.cos(theta), np.sin(theta)
        qx, qy = ox + cs * px0 - sn * py0, oy + sn * px0 + cs * py0
        reach_v = radius / np.sin(np.radians(c.half_angle_deg[sub]))
        phi = theta + np.radians(c.bisector_deg[sub])
        px, py = qx + reach_v * np.cos(phi), qy + reach_v * np.sin(phi)
        ux, uy = (v[sub] for v in self.line())
        wx, wy = self.center[0][sub], self.center[1][sub]
        across = (px - wx) * -uy + (py - wy) * ux
        w = self.mount.arm_p1 * ratio
        rate = w * (-(py - oy) * -uy + (px - ox) * ux)
        along = (px - wx) * ux + (py - wy) * uy
        return across, rate, along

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

        def clearance(x, idx):  # the claws' clearance less the radius, and its slope, at x (m)
            v, d = cr.clearance(x[:, None], todo[idx])
            return v[:, 0] - radius, d[:, 0]

        out[todo] = _root(clearance, a, b, fa, fb)
    return out, reaches


def _root(fun, a, b, fa, fb) -> np.ndarray:
    """Each row's root of ``fun(x, rows) -> (value, derivative)`` in [a, b] with fa > 0 >= fb: the
    safeguarded Newton iteration of :func:`pipeclamp.contact.solve._solve`, all rows at once."""
    with np.errstate(all="ignore"):
        x = np.where(fb != fa, b - fb * (b - a) / (fb - fa), 0.5 * (a + b))
    a, b = a.copy(), b.copy()
    active = np.ones(a.size, dtype=bool)
    result = np.full(a.size, np.nan)
    for _ in range(200):
        idx = np.nonzero(active)[0]
        if not idx.size:
            break
        xa, aa, ba = x[idx], a[idx], b[idx]
        xa = np.where((aa < xa) & (xa < ba), xa, 0.5 * (aa + ba))
        v, d = fun(xa, idx)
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
    return result


def seated_stroke(cr: ClawRows, s: np.ndarray, s_contact: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """(stroke s (m), shift d (m) along the line) at which a pipe of ``radius`` free along the
    symmetry line seats on both faces of each V-block, per row as
    :func:`pipeclamp.contact.solve.seated_contact` finds it (NaN where the fixed-centre contact
    ``s_contact`` is NaN or the seat point does not cross the line within the stroke)."""
    n = s.shape[0]
    out, shift = np.full(n, np.nan), np.full(n, np.nan)
    ok = np.nonzero(np.isfinite(s_contact))[0]
    if not ok.size or cr.claw.kind != "v_block":
        return out, shift
    h = cr.seat_offset(s[ok], radius, ok)[0]
    change = np.sign(h[:, :-1]) * np.sign(h[:, 1:]) <= 0
    dist = np.where(change, np.abs(s[ok, :-1] - s_contact[ok, None]), np.inf)
    j = np.argmin(dist, axis=1)
    r = np.arange(ok.size)
    found = np.isfinite(dist[r, j])
    ok, j, r = ok[found], j[found], r[found]
    if not ok.size:
        return out, shift
    a, b = s[ok, j], s[ok, j + 1]
    fa, fb = h[r, j], h[r, j + 1]
    sign = np.where(fa > 0, 1.0, -1.0)

    def fun(x, idx):
        v, d, _ = cr.seat_offset(x[:, None], radius, ok[idx])
        return sign[idx] * v[:, 0], sign[idx] * d[:, 0]

    sc = np.where(fa == 0, a, np.where(fb == 0, b, np.nan))
    todo = np.nonzero((fa != 0) & (fb != 0))[0]
    if todo.size:
        sc[todo] = _root(lambda x, idx: fun(x, todo[idx]), a[todo], b[todo], sign[todo] * fa[todo],
                         sign[todo] * fb[todo])
    out[ok] = sc
    shift[ok] = cr.seat_offset(sc[:, None], radius, ok)[2][:, 0]
    return out, shift


def seated_clamp_force(cr: ClawRows, s_seat: np.ndarray, shift: np.ndarray, radius: float, force: np.ndarray,
                       claws: int) -> np.ndarray:
    """The frictionless static clamping force (N, both claws) of a pipe seated at ``s_seat`` (m), its
    centre shifted ``shift`` (m) along the line, under the cylinder ``force`` (N), as
    ``hand.clamp(pipe, seated=True)`` computes it (NaN where not both faces touch, a face does not
    close as the rod extends, or a face's normal force would pull)."""
    out = np.full(s_seat.size, np.nan)
    idx = np.nonzero(np.isfinite(s_seat) & (force > 0))[0]
    if not idx.size:
        return out
    ux, uy = (v[idx] for v in cr.line())
    center = (cr.center[0][idx] + shift[idx, None] * ux, cr.center[1][idx] + shift[idx, None] * uy)
    fs = cr.faces(s_seat[idx, None], radius, idx, center)
    act = np.ones(idx.size, dtype=bool)
    rates, lines = [], []
    for f in fs:
        act &= np.asarray(f["gap"])[:, 0] <= ACTIVE_TOLERANCE
        rates.append(-np.asarray(f["rate"])[:, 0])
        nx, ny = (np.asarray(c)[:, 0] for c in f["normal"])
        lines.append(nx * ux[:, 0] + ny * uy[:, 0])
    (r1, r2), (c1, c2) = rates, lines
    q = force[idx] / claws
    with np.errstate(all="ignore"):
        det = r1 * c2 - r2 * c1
        n1, n2 = q * c2 / det, -q * c1 / det
    good = act & (r1 > 0) & (r2 > 0) & (det != 0) & (n1 > 0) & (n2 > 0)
    per_claw = n1 + n2
    total = np.zeros(idx.size)
    for _ in range(claws):
        total = total + per_claw
    out[idx] = np.where(good, total, np.nan)
    return out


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
