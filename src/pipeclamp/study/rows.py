"""A chunk of a study's rows: every field's values, whether each row is a valid design and why not.

:class:`Rows` holds, for n rows of one hand, the value of every numeric field (the varied ones
from the samples, the others from the base design) and checks, all rows at once, what loading the
row's design file would check (:mod:`pipeclamp.design`), in the same order, so that a row is valid
exactly when its design file (:func:`.fields.row_design`) loads:

1. the design's own sections: return below supply pressure, relief above it, dynamic friction
   not above static;
2. the hand's fields: the stroke at least 1e-6 m long, J1 >= m1*c1^2, rod below bore, seal
   breakaway not below Coulomb, laminar below rated pressure drop, a claw's radius (a roller's > 0,
   a V's 0) and half angle (< 90 deg);
3. the loop: every vector length positive over the stroke (they are linear in s: at both ends);
   the start angles solved again at the stroke start (closing there), or, where they are varied,
   matching an assembly branch within 0.05 deg; then the C batch entry's exact closure, dead-point
   and velocity-ratio checks (:mod:`.batch`);
4. the claw: the pipe's centre on the symmetry line (moved onto it unless varied), inside a V's
   opening and clear of the open claws at the stroke start, the claws closing on it.

The first reason that applies is kept, in words (``reason``; empty for a valid row).
"""

from __future__ import annotations

import dataclasses

import math
from types import SimpleNamespace

import numpy as np

from ..contact import features, linkage
from ..design import (BRANCH_TOLERANCE_DEG, LINE_TOLERANCE, MIN_STROKE, Cylinder, Hydraulics, Valve)
from ..drive.parameters import drive_values
from ..functions import drive_functions
from . import batch as B

#: Where the generated parameters of pin radii and friction come from (the fields of a row).
PIN_FIELDS = {"r_pivot": "pin_radius.pivot", "r_arm_coupler": "pin_radius.arm_coupler", "r_coupler_rod": "pin_radius.coupler_rod"}
FRICTION_FIELDS = {"mu_static": "friction.static", "mu_dynamic": "friction.dynamic", "v_stiction": "friction.stiction_velocity"}
#: Start-angle and pipe-centre fields the study computes for each row (unless they are varied).
COMPUTED = ("p1_start", "p2_start", "pipe_center.0", "pipe_center.1")


def _remainder(x):
    """IEEE remainder of x by 2 pi (math.remainder for arrays)."""
    two_pi = 2 * math.pi
    return x - two_pi * np.round(x / two_pi)


class Rows:
    """n rows of a study of hand ``hand_name`` (see the module docstring).

    ``values``: the varied fields' values by name (arrays of n). After construction ``reason`` (n
    strings) says why each invalid row is invalid, :attr:`valid` which rows are valid, and
    :attr:`kinematics` holds the C batch entry's outputs (:data:`.batch.OUTPUTS`, NaN where invalid).
    """

    def __init__(self, design, hand_name: str, fields, values, n: int, n_grid: int = 101, profiles=None,
                 moment: float = 0.0):
        self.design = design
        self.hand = design.hand(hand_name)
        self.fields = fields
        self.n = n
        self.varied = set(values)
        self._v = {k: np.asarray(v, dtype=float) for k, v in values.items()}
        self._const: dict[str, np.ndarray] = {}
        self.reason = np.full(n, "", dtype=object)
        self._ok = np.ones(n, dtype=bool)  # reason == "", kept as booleans (comparing n strings costs)
        self.batch = B.loop_batch(self.hand)
        self._validate_fields()
        self._solve_start()
        self.params = self.param_matrix(self.batch.keys)
        prof_list, prof_of = ([], None) if profiles is None else profiles(self)
        self.codes, out = self.batch.sweep(self.params, np.column_stack([self["stroke.0"], self["stroke.1"]]), n_grid,
                                           prof_list, prof_of, moment)
        for code in (B.PARAM, B.NO_CLOSURE, B.DEAD_POINT):
            self.fail(self.codes == code, B.REASONS[code])
        if self._branch_miss is not None:
            self.fail(self._branch_miss, f"p1_start/p2_start match no assembly branch at the stroke start within "
                                         f"{BRANCH_TOLERANCE_DEG} deg")
        for code in (B.RATIO, B.RANGE):
            self.fail(self.codes == code, B.REASONS[code])
        self.kinematics = dict(zip(B.OUTPUTS, out))
        if self.hand.claw is not None:
            self._check_claw()

    # ---- values -----------------------------------------------------------------------
    def __getitem__(self, name: str) -> np.ndarray:
        v = self._v.get(name)
        if v is None:
            v = self._const.get(name)
            if v is None:  # a field that does not vary: one read-only array of its value, made once
                v = self._const[name] = np.full(self.n, self.fields[name].value)
                v.flags.writeable = False
        return v

    def values(self) -> dict[str, np.ndarray]:
        """The varied and computed fields' values, by name."""
        return {k: self[k] for k in self._v}

    @property
    def valid(self) -> np.ndarray:
        return self._ok.copy()

    def fail(self, mask, message: str) -> None:
        """Give the rows ``mask`` (that have none yet) the reason ``message``."""
        mask = np.asarray(mask, dtype=bool) & self._ok
        if mask.any():
            self.reason[mask] = message
            self._ok &= ~mask

    # ---- 1, 2: the design's sections and the hand's fields ------------------------------
    def _validate_fields(self):
        f = self.fields
        if "hydraulics.supply_pressure" in f:
            sup = self["hydraulics.supply_pressure"]
            self.fail(~(self["hydraulics.return_pressure"] < sup), "hydraulics.return_pressure must be below supply_pressure")
            self.fail(~(self["hydraulics.relief_pressure"] > sup), "hydraulics.relief_pressure must be above supply_pressure")
        if "friction.static" in f:
            self.fail(self["friction.dynamic"] > self["friction.static"], "friction.dynamic must not exceed friction.static")
        s0, s1 = self["stroke.0"], self["stroke.1"]
        self.fail(~(s1 >= s0 + MIN_STROKE), f"stroke: s_max must exceed s_min by at least {MIN_STROKE:g} m")
        self.fail(self["J1"] < self["m1"] * self["c1"] ** 2 * (1.0 - 1e-12),
                  "J1: the arm inertia about its pivot must be at least m1*c1^2")
        self.fail(self["cylinder.rod"] >= self["cylinder.bore"], "cylinder.rod must be smaller than the bore")
        self.fail(self["cylinder.seal_breakaway"] < self["cylinder.seal_coulomb"],
                  "cylinder.seal_breakaway must be >= seal_coulomb")
        self.fail(self["valve.laminar_pressure"] >= self["valve.rated_pressure_drop"],
                  "valve.laminar_pressure must be below rated_pressure_drop")
        claw = self.hand.claw
        if claw is not None:
            if claw.kind == "roller":
                self.fail(~(self["claw.radius"] > 0.0), "claw.radius: a roller needs a radius > 0 m")
            if claw.kind == "v_block":
                self.fail(self["claw.radius"] != 0.0, "claw.radius must be 0 m for a v_block")
                self.fail(self["claw.half_angle"] >= 90.0, "claw.half_angle must be in (0, 90) deg")
        loop = self.hand.loop
        geo = self.geometry()
        for v in loop.vectors:
            for s in (s0, s1):
                self.fail(~(np.broadcast_to(v.length.evaluate({**geo, "s": s}), (self.n,)) > 0.0),
                          f"the length of loop vector '{v.name}' must be positive over the stroke")

    def geometry(self, shape=None) -> dict[str, np.ndarray]:
        """The loop parameters' values, by name (arrays of n, or reshaped to ``shape``)."""
        return {p: (self[p] if shape is None else self[p].reshape(shape)) for p in self.hand.loop.parameters}

    # ---- 3: the start angles and the parameter rows -------------------------------------
    def _solve_start(self):
        hand, loop = self.hand, self.hand.loop
        s0 = self["stroke.0"]
        self._branch_miss = None
        if not {"p1_start", "p2_start"} & self.varied:
            with np.errstate(all="ignore"):
                sol = loop.solve(s0, self.geometry(), hand.branch, hand.start_angles)
            p1, p2 = np.degrees(sol.p1), np.degrees(sol.p2)
            self.fail(~(np.isfinite(p1) & np.isfinite(p2)), "the loop does not close at the stroke start")
            self._v["p1_start"] = np.where(np.isfinite(p1), p1, hand.p1_start_deg)
            self._v["p2_start"] = np.where(np.isfinite(p2), p2, hand.p2_start_deg)
            self.branch = np.full(self.n, float(hand.branch))
            return
        ref = (np.radians(self["p1_start"]), np.radians(self["p2_start"]))
        tol = math.radians(BRANCH_TOLERANCE_DEG)
        errs = {}
        with np.errstate(all="ignore"):
            for b in (1, -1):
                sol = loop.solve(s0, self.geometry(), b, ref)
                errs[b] = np.maximum(np.abs(_remainder(sol.p1 - ref[0])), np.abs(_remainder(sol.p2 - ref[1])))
        plus, minus = np.nan_to_num(errs[1], nan=np.inf), np.nan_to_num(errs[-1], nan=np.inf)
        self.branch = np.where(minus <= plus, -1.0, 1.0)
        best = np.minimum(plus, minus)
        self._branch_miss = ~(best <= tol)

    def param_matrix(self, keys) -> np.ndarray:
        """The parameter rows (n x len(keys)) of a generated function's ``keys`` ((source, name) pairs)."""
        cols = parameter_values(keys, self.__getitem__, self.branch, lambda f: np.radians(self[f]))
        return np.column_stack(cols) if cols else np.zeros((self.n, 0))

    def drive_hand(self):
        """The rows as a hand of arrays, for :func:`pipeclamp.drive.parameters.drive_values`."""
        return drive_hand(self.hand, self.__getitem__, self.varied)

    def drive_matrix(self) -> np.ndarray:
        """The drive's parameter rows (n x its parameters, ``pipeclamp_<loop>_drive_*``'s order)."""
        keys = drive_functions(self.hand.loop).params
        own = drive_values(self.drive_hand())
        base = self.param_matrix([k for k in keys if k[0] != "drive"])
        cols, j = [], 0
        for source, name in keys:
            if source == "drive":
                cols.append(np.broadcast_to(np.asarray(own[name], dtype=float), (self.n,)))
            else:
                cols.append(base[:, j])
                j += 1
        return np.column_stack(cols)

    # ---- 4: the claw ------------------------------------------------------------------
    def claw(self):
        """The rows' claw (numpy arrays of n where they vary) and pipe centre ((2, n))."""
        c = self.hand.claw
        claw = SimpleNamespace(kind=c.kind, point=(self["claw.point.0"], self["claw.point.1"]),
                               radius=self["claw.radius"],
                               bisector_deg=self["claw.bisector"] if c.kind == "v_block" else None,
                               half_angle_deg=self["claw.half_angle"] if c.kind == "v_block" else None)
        return claw, np.array([self["pipe_center.0"], self["pipe_center.1"]])

    def linkage_at(self, s: np.ndarray, phi1=None, phi2=None):
        """(pivot (2, n), arm angle theta (n, m), pins (2, n, m)) at the points ``s`` (n, m) of each row."""
        if phi1 is None:
            phi1, phi2, _ = self.batch.points(self.params, s)
        loop = self.hand.loop
        mount = linkage.mounting(loop)
        geo = self.geometry((self.n, 1))
        pts = linkage.points(loop, mount, geo, s, phi1, phi2)
        theta = linkage.arm_angle(loop, mount, geo, phi1)
        pv = np.broadcast_arrays(*pts["pivot"], s)[:2]
        return np.array([pv[0][:, 0], pv[1][:, 0]]), theta, np.array(np.broadcast_arrays(*pts["pin"], s)[:2])

    def _check_claw(self):
        # the two stroke ends along the first axis, the rows along the last: numpy's loops run over the rows
        s = np.array([self["stroke.0"], self["stroke.1"]])
        kin = self.kinematics  # phi1 and phi2 at the stroke ends from the C sweep (NaN where invalid)
        phi1 = np.array([kin["phi1_start"], kin["phi1_end"]])
        phi2 = np.array([kin["phi2_start"], kin["phi2_end"]])
        ok = self.valid
        cx, cy = self["pipe_center.0"], self["pipe_center.1"]
        loop = self.hand.loop
        mount = linkage.mounting(loop)
        geo = self.geometry()
        with np.errstate(all="ignore"):  # rows already invalid may divide by zero here: their reason stands
            pts = linkage.points(loop, mount, geo, s, phi1, phi2)
            theta = linkage.arm_angle(loop, mount, geo, phi1)
            pivot = [np.broadcast_to(c, s.shape)[0] for c in pts["pivot"]]
            pins = np.array(np.broadcast_arrays(*pts["pin"], s)[:2])  # (x, y), end, row
            e = (pins[:, 1] - pins[:, 0]) / (s[1] - s[0])
            h = np.hypot(e[0], e[1])
            nx, ny = -e[1] / h, e[0] / h
            off = (cx - pins[0, 0]) * nx + (cy - pins[1, 0]) * ny
        away = ok & (np.abs(off) > LINE_TOLERANCE)
        if {"pipe_center.0", "pipe_center.1"} & self.varied:
            self.fail(away, "pipe_center must lie on the hand's symmetry line, the rod pin's line")
        else:
            self._v["pipe_center.0"] = np.where(away, cx - off * nx, cx)
            self._v["pipe_center.1"] = np.where(away, cy - off * ny, cy)
        claw, center = self.claw()
        with np.errstate(all="ignore"):
            # features.clearance and features.inside_v of the same faces, computed once
            fs = features.faces(claw, pivot, theta, (center[0], center[1]), 0.0)
            gap = fs[0]["gap"]
            for f in fs[1:]:
                gap = np.fmin(gap, f["gap"])
            if claw.kind == "v_block":
                inside = np.fmin(fs[0]["inside"], fs[1]["inside"])
                self.fail(ok & ~(inside[0] > 0.0), "pipe_center must lie inside the V's opening at the stroke start")
        self.fail(ok & ~(gap[0] > 0.0), "at the stroke start the claw reaches past pipe_center")
        self.fail(ok & ~(gap[1] < gap[0]), "the claw must close on pipe_center as the rod extends")


def parameter_values(keys, get, branch, start_angle) -> list:
    """The values of a generated function's parameters ``keys`` ((source, name) pairs) in its order:
    ``get(field)`` gives a design field's value (numbers, arrays of rows or CasADi symbols),
    ``branch`` the assembly branch, ``start_angle(field)`` a start angle in rad."""
    out = []
    for source, name in keys:
        if source == "geometry":
            out.append(get(name))
        elif name in PIN_FIELDS:
            out.append(get(PIN_FIELDS[name]))
        elif name in FRICTION_FIELDS:
            out.append(get(FRICTION_FIELDS[name]))
        elif name == "branch":
            out.append(branch)
        elif name == "phi1_ref":
            out.append(start_angle("p1_start"))
        elif name == "phi2_ref":
            out.append(start_angle("p2_start"))
        else:
            out.append(get(name))
    return out


def drive_hand(hand, get, varied):
    """A hand of the fields ``get(field)`` gives (numbers, arrays or symbols), for
    :func:`pipeclamp.drive.parameters.drive_values`: ``hand`` the base, ``varied`` the varied fields."""
    cyl = Cylinder(get("cylinder.bore"), get("cylinder.rod"), *(get(f"cylinder.{k}") for k in (
        "dead_volume_bore", "dead_volume_annulus", "leakage", "seal_coulomb", "seal_viscous", "seal_breakaway",
        "seal_stribeck_velocity")))
    valve = Valve(*(get(f"valve.{k}") for k in ("bandwidth", "damping", "rated_flow", "rated_pressure_drop",
                                                 "laminar_pressure", "center_leakage")))
    hyd = Hydraulics(*(get(f"hydraulics.{k}") for k in ("supply_pressure", "return_pressure", "bulk_modulus",
                                                         "relief_pressure", "oil_density")))
    pump = None if hand.pump_flow is None and "pump_flow" not in varied else get("pump_flow")
    # the base hand's supply and hoses (pipeclamp.supply.hand_supply reads them as every model does)
    base = hand.hydraulics
    hyd = dataclasses.replace(hyd, oil_viscosity=base.oil_viscosity, supply=base.supply, supplies=base.supplies)
    return SimpleNamespace(name=hand.name, hydraulics=hyd, cylinder=cyl, valve=valve, pump_flow=pump,
                           stroke=(get("stroke.0"), get("stroke.1")), lines=hand.lines, supply=hand.supply,
                           table1=hand.table1)
