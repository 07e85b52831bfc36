"""The values of metrics of your own (:mod:`.expression`) on a chunk of a study's rows.

The per-point quantities come from the loop type's derived CasADi functions (the sweep program's
phi1, phi2, dphi1/ds, the links' sine and cosine, the cylinder force, Eq. 1-11; the drive's
omega_h), evaluated numerically over many points at once (``Function.map``); the mechanical
advantage from the claws' faces (:mod:`.contact`, as ``pipeclamp hands`` has it). A row that is
not valid, or where a quantity has no value at a point it reads (no pipe touched there, a point
outside the stroke), gets no value (NaN), and its ``notes`` say why.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..functions import _deserialize, drive_functions, loop_functions
from ..errors import GeneratedCodeError
from .expression import Expression

#: Points evaluated per CasADi call at most.
BLOCK = 200_000


@lru_cache(maxsize=16)
def _kinematics(name: str, digest: str, source: str):
    """(s, params) -> phi1, phi2, dphi1_ds, link_cross, link_dot of a loop type, and (s, sdot, sddot,
    moment, params) -> force (CasADi Functions)."""
    import casadi as ca

    from ..loop import LoopSpec  # noqa: F401 - the spec's functions

    spec = _SPECS[(name, digest, source)]
    lf = loop_functions(spec)
    entry = (lf.entry.get("derive") or {}).get("sweep")
    if not entry:
        raise GeneratedCodeError(f"loop '{name}' has no sweep function: regenerate (`pipeclamp derive`)")
    fn = _deserialize(lf.folder / entry["file"], name)
    s, sdot, sddot, moment = (ca.SX.sym(k) for k in ("s", "sdot", "sddot", "moment"))
    p = ca.SX.sym("params", fn.size1_in(4))
    z = ca.SX(0)
    r = fn(s=s, sdot=z, sddot=z, moment=z, params=p)
    kin = ca.Function("kinematics", [s, p], [ca.vertcat(r["phi1"], r["phi2"], r["dphi1_ds"], r["link_cross"],
                                                        r["link_dot"])])
    f = fn(s=s, sdot=sdot, sddot=sddot, moment=moment, params=p)
    force = ca.Function("force", [s, sdot, sddot, moment, p], [f["force"]])
    return kin, force


_SPECS: dict = {}


def _fns(hand):
    spec = hand.loop
    key = (spec.name, spec.digest, spec.source)
    _SPECS[key] = spec
    return _kinematics(*key)


def _mapped(fn, args: list[np.ndarray]) -> np.ndarray:
    """``fn`` at every column of ``args`` (each k x N, or 1 x N): its outputs (n_out x N)."""
    n = args[0].shape[1]
    out = np.empty((fn.size1_out(0), n))
    for a in range(0, n, BLOCK):
        b = min(a + BLOCK, n)
        res = fn.map(b - a)(*[x[:, a:b] for x in args])
        out[:, a:b] = np.asarray(res[0] if isinstance(res, (tuple, list)) else res)
    return out


class PointValues:
    """The per-point quantities of the rows ``idx`` of ``rows`` at the points ``s`` (k x m), on demand."""

    def __init__(self, rows, idx, s, profile=None, moment: float = 0.0):
        self.rows, self.idx, self.s, self.moment = rows, idx, s, moment
        self.profile = profile  # (t, ds, sdot, sddot) for force
        self._kin = None
        self._cache = {}

    def _kinematics(self):
        if self._kin is None:
            kin, _ = _fns(self.rows.hand)
            k, m = self.s.shape
            params = np.repeat(self.rows.params[self.idx], m, axis=0).T
            self._kin = _mapped(kin, [self.s.reshape(1, -1), params]).reshape(5, k, m)
        return self._kin

    def __call__(self, name: str) -> np.ndarray:
        if name in self._cache:
            return self._cache[name]
        k, m = self.s.shape
        if name == "s":
            v = self.s
        elif name in ("phi1", "phi2", "dphi1_ds"):
            v = self._kinematics()[("phi1", "phi2", "dphi1_ds").index(name)]
        elif name == "transmission_angle":
            e = self._kinematics()
            v = np.arctan2(np.abs(e[3]), np.abs(e[4]))
        elif name == "omega_h":
            df = drive_functions(self.rows.hand.loop)
            p = np.repeat(self.rows.drive_matrix()[self.idx], m, axis=0).T
            v = _mapped(df.omega_h, [self.s.reshape(1, -1), p])[0].reshape(k, m)
        elif name == "mechanical_advantage":
            v = self._mechanical_advantage()
        elif name == "force":
            v = self._force()
        else:  # pragma: no cover - the parser admits only these
            raise KeyError(name)
        self._cache[name] = v
        return v

    def _mechanical_advantage(self):
        from .contact import ClawRows

        k, m = self.s.shape
        if self.rows.hand.claw is None or not k:
            return np.full((k, m), np.nan)
        cr = ClawRows(self.rows, self.idx)
        fs = cr.faces(self.s, 0.0)
        gaps = np.stack([np.broadcast_to(np.asarray(f["gap"], dtype=float), (k, m)) for f in fs])
        rates = -np.stack([np.broadcast_to(np.asarray(f["rate"], dtype=float), (k, m)) for f in fs])
        from ..contact.mechanism import mechanical_advantage

        return mechanical_advantage(gaps, rates)

    def _force(self):
        _, force = _fns(self.rows.hand)
        _, ds, sdot, sddot = self.profile
        k, j = len(self.idx), len(ds)
        s0 = self.rows["stroke.0"][self.idx]
        s = (s0[:, None] + ds[None, :]).reshape(1, -1)
        rep = lambda a: np.tile(np.asarray(a, dtype=float), k)[None, :]  # noqa: E731
        params = np.repeat(self.rows.params[self.idx], j, axis=0).T
        moment = np.full((1, k * j), float(self.moment))
        return _mapped(force, [s, rep(sdot), rep(sddot), moment, params])[0].reshape(k, j)


def _reduce(fn: str, x: np.ndarray) -> np.ndarray:
    """min, max, range (over the points that have a value), the trapezoidal mean (NaN where a point has none)."""
    import warnings

    with np.errstate(invalid="ignore", divide="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN rows: NaN, noted by the caller
        if fn == "min":
            return np.nanmin(x, axis=1)
        if fn == "max":
            return np.nanmax(x, axis=1)
        if fn == "range":
            return np.nanmax(x, axis=1) - np.nanmin(x, axis=1)
        # the trapezoidal mean over the grid (uniform spacing: the weights alone)
        m = x.shape[1]
        if m == 1:
            return x[:, 0]
        w = np.ones(m)
        w[0] = w[-1] = 0.5
        return x @ w / (m - 1)


_CMP = {"<": np.less, "<=": np.less_equal, ">": np.greater, ">=": np.greater_equal, "==": np.equal, "!=": np.not_equal}


class _Evaluator:
    def __init__(self, rows, idx, scalars, stroke_s, profile, moment):
        self.rows, self.idx, self.scalars, self.moment = rows, idx, scalars, moment
        self.points = {"stroke": PointValues(rows, idx, stroke_s, profile, moment)}
        self.profile = profile

    def __call__(self, node, grid="stroke", at=None):
        k = node.kind
        if k == "num":
            return np.float64(node.value)
        if k == "quantity":
            return self._quantity(node.value, at)
        if k == "scalar":
            return self._scalar(node.value, at)
        if k == "pipe":
            return self._scalar(f"clamp_force_N[{node.value}]", at)
        if k == "pipe_seated":
            return self._scalar(f"clamp_force_seated_N[{node.value}]", at)
        if k == "at":
            key = ("at", node.value)
            if key not in self.points:
                s = np.full((len(self.idx), 1), node.value)
                self.points[key] = PointValues(self.rows, self.idx, s, self.profile, self.moment)
            return np.broadcast_to(self(node.items[0], at=key), (len(self.idx), 1))
        if k == "reduce":
            x = np.broadcast_to(np.asarray(self(node.items[0], at=at), dtype=float), self._shape(node.items[0], at))
            return _reduce(node.value, x)[:, None]
        a = [self(i, at=at) for i in node.items]
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            if k == "neg":
                return -a[0]
            if k == "pow":
                return np.power(a[0], node.value)
            if k == "pointwise":
                return np.abs(a[0]) if node.value == "abs" else np.sqrt(a[0])
            if k == "pair":
                return (np.minimum if node.value == "min" else np.maximum)(a[0], a[1])
            if k == "op":
                x, y = a
                return {"+": np.add, "-": np.subtract, "*": np.multiply, "/": np.divide}[node.value](x, y)
            if k == "cmp":
                x, y = a
                nan = np.isnan(x) | np.isnan(y)
                return np.where(nan, np.nan, _CMP[node.value](x, y).astype(float))
            if k in ("and", "or"):
                x, y = a
                nan = np.isnan(x) | np.isnan(y)
                v = np.logical_and(x != 0, y != 0) if k == "and" else np.logical_or(x != 0, y != 0)
                return np.where(nan, np.nan, v.astype(float))
            if k == "not":
                return np.where(np.isnan(a[0]), np.nan, (a[0] == 0).astype(float))
        raise KeyError(k)  # pragma: no cover

    def _shape(self, node, at):
        pv = self.points[at or "stroke"]
        if node.grid == "profile":
            return (len(self.idx), len(self.profile[1]))
        return pv.s.shape

    def _quantity(self, name, at):
        key = at or "stroke"
        return self.points[key](name)

    def _scalar(self, column, at):
        return np.asarray(self.scalars[column], dtype=float)[self.idx][:, None]


def evaluate_expression(expr: Expression, rows, valid, columns: dict, stroke_s: np.ndarray, profiles=None,
                        moment: float = 0.0, note=None) -> np.ndarray:
    """The values (n) of ``expr`` on the rows of ``rows``; ``columns``: the study's metric columns
    (by column name), ``stroke_s``: each row's stroke grid (n x points), ``profiles``: (of, list of
    (t, ds, sdot, sddot)) of the rows' profiles when the expression reads ``force``."""
    n = rows.n
    out = np.full(n, np.nan)
    scalars = {**columns}
    for m in expr.metrics:  # the study's metrics in SI (their columns show angles in deg)
        from .metrics import metric_columns

        col = metric_columns(m)[0][0]
        v = np.asarray(columns[col], dtype=float)
        scalars[m] = np.radians(v) if col.endswith("_deg") else v
    groups = [(np.nonzero(valid)[0], None)]
    if "force" in expr.quantities:
        of, plist = profiles
        groups = [(np.nonzero(valid & (of == k))[0], p) for k, p in enumerate(plist)]
    for idx, prof in groups:
        if not idx.size:
            continue
        ev = _Evaluator(rows, idx, scalars, stroke_s[idx], prof, moment)
        v = np.asarray(ev(expr.tree), dtype=float)
        out[idx] = np.broadcast_to(v.reshape(-1) if v.ndim else v, idx.shape)
    # at(s=X) outside a row's stroke: no value
    for x in _at_points(expr.tree):
        outside = valid & ((x < rows["stroke.0"] - 1e-12) | (x > rows["stroke.1"] + 1e-12))
        out[outside] = np.nan
        if note is not None:
            note(outside, f"{expr.name}: s = {x:g} m is outside the stroke")
    if note is not None:
        note(valid & ~np.isfinite(out), f"{expr.name}: no value (a quantity it reads has none)")
        out[valid & ~np.isfinite(out)] = np.nan
    if expr.unit == "deg":
        out = np.degrees(out)
    return out


def _at_points(node):
    if node.kind == "at":
        yield node.value
    for i in node.items:
        yield from _at_points(i)
