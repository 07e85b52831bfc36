"""Design files: loading, validation and the frozen design description.

A design is a TOML file (see ``data/reference.toml``, the embedded reference
design, for the format and its conventions). Loading validates everything a
later step relies on, so that an invalid design fails at once with a one-line
:class:`~pipeclamp.errors.DesignError` naming the hand and the field:

* missing or unknown fields, values of the wrong type or not finite;
* non-positive lengths, masses, inertias, pin radii, cylinder sizes;
* an arm inertia about the pivot below m1*c1**2 (parallel-axis theorem);
* a loop that does not close somewhere on the stroke;
* a dead point inside the stroke: the loop's Jacobian singular (the two unknown
  links aligned) or the velocity ratio dphi1/ds zero;
* start angles ``p1_start``/``p2_start`` that match no assembly branch at
  ``s = stroke[0]`` within 0.05 deg.

The objects here are immutable descriptions (like Pinocchio's Model); evaluation
lives in :mod:`pipeclamp.model`, results in :mod:`pipeclamp.state`.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import tomllib
from dataclasses import dataclass, field, replace
from functools import cached_property
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

import numpy as np

from .errors import DesignError, InputError
from .loop import LoopSpec, parse_loop

#: Tolerance on the start angles when matching an assembly branch, deg.
BRANCH_TOLERANCE_DEG = 0.05
#: Number of points on which the stroke is checked for closure and dead points.
STROKE_CHECK_POINTS = 4001
#: |sin(angle between the two unknown links)| below this counts as a dead point.
SINGULAR_TOLERANCE = 1e-6
#: Number of claws per hand (each hand is a symmetric two-claw linkage).
CLAWS = 2

_MECHANICS = {
    "m1": ("kg", "arm mass"),
    "c1": ("m", "arm centre of mass from its pivot, along pivot->tip"),
    "J1": ("kg*m^2", "arm inertia about its pivot"),
    "m2": ("kg", "coupler mass"),
    "J2": ("kg*m^2", "coupler inertia about its centre of mass"),
    "m_rod": ("kg", "piston and rod mass, whole cylinder"),
}
_PIN_KEYS = ("pivot", "arm_coupler", "coupler_rod")
_CYLINDER_KEYS = ("bore", "rod")
_TABLE1_KEYS = ("extend_speed", "extend_time", "retract_speed", "retract_time")
_HAND_FIXED = {"loop", "stroke", "p1_start", "p2_start", *_MECHANICS, "pin_radius", "cylinder", "table1", "pump_flow"}
_HAND_OPTIONAL = {"table1", "pump_flow"}
_TOP_KEYS = {"hydraulics", "friction", "hands", "loops"}
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def _load_builtin_loops() -> dict[str, LoopSpec]:
    text = resources.files("pipeclamp").joinpath("data/loops.toml").read_text()
    return {name: parse_loop(name, table, f"built-in loop {name}") for name, table in tomllib.loads(text).items()}


BUILTIN_LOOPS: Mapping[str, LoopSpec] = MappingProxyType(_load_builtin_loops())


@dataclass(frozen=True)
class Cylinder:
    """Hydraulic cylinder: bore and rod diameters, m."""

    bore: float
    rod: float

    @property
    def bore_area(self) -> float:
        """Piston area on the cap side, m^2."""
        return math.pi / 4.0 * self.bore**2

    @property
    def annulus_area(self) -> float:
        """Piston area on the rod side, m^2."""
        return math.pi / 4.0 * (self.bore**2 - self.rod**2)


@dataclass(frozen=True)
class PinRadii:
    """Pin radii of the revolute joints (friction arms), m."""

    pivot: float
    arm_coupler: float
    coupler_rod: float


@dataclass(frozen=True)
class Table1Motion:
    """The paper's Table 1 piston motion: speeds in m/s, times in s."""

    extend_speed: float
    extend_time: float
    retract_speed: float
    retract_time: float

    @property
    def extend_distance(self) -> float:
        """Rod travel while extending, m."""
        return self.extend_speed * self.extend_time

    @property
    def retract_distance(self) -> float:
        """Rod travel while retracting, m."""
        return self.retract_speed * self.retract_time


@dataclass(frozen=True)
class Hydraulics:
    """Supply and return pressures, Pa."""

    supply_pressure: float
    return_pressure: float


@dataclass(frozen=True)
class Friction:
    """Joint friction: coefficients (1) and the static->dynamic transition speed (rad/s or m/s)."""

    static: float
    dynamic: float
    stiction_velocity: float


@dataclass(frozen=True)
class Hand:
    """One hand: a symmetric two-claw linkage driven by one cylinder.

    Geometry (``geometry``) holds the loop's parameters in m (or rad for a
    parameter used in an angle); ``stroke`` is (s_min, s_max) in m;
    ``p1_start_deg``/``p2_start_deg`` are the design file's start angles in deg;
    ``branch`` (+1/-1) is the assembly branch they select. Masses in kg,
    inertias in kg*m^2, ``c1`` in m.
    """

    name: str
    loop: LoopSpec
    geometry: Mapping[str, float]
    stroke: tuple[float, float]
    p1_start_deg: float
    p2_start_deg: float
    branch: int
    m1: float
    c1: float
    J1: float
    m2: float
    J2: float
    m_rod: float
    pin_radius: PinRadii
    cylinder: Cylinder
    table1: Table1Motion | None = None
    claws: int = CLAWS
    #: the design's joint friction (it applies to every hand's joints)
    friction: "Friction | None" = None
    #: pump flow to this hand's cylinder, m^3/s (None: the flow that Table 1's extend speed implies)
    pump_flow: float | None = None
    #: the design's hydraulic supply (it feeds every hand's cylinder)
    hydraulics: "Hydraulics | None" = None

    def optimize(self, objective: str = "time", **options):
        """An optimal move of this hand; see :func:`pipeclamp.optimize.optimize` for the objectives and
        :func:`pipeclamp.optimize.minimum_time` for the options (``s_from``, ``s_to`` in m; ``limits``;
        ``moment`` in N*m; ``intervals``; ``method``) and the result."""
        from .optimize import optimize

        return optimize(self, objective, **options)

    @property
    def flow(self) -> float | None:
        """Pump flow to the cylinder, m^3/s: the design's ``pump_flow``, else Table 1's extend
        speed times the bore area, else None."""
        if self.pump_flow is not None:
            return self.pump_flow
        if self.table1 is not None:
            return self.table1.extend_speed * self.cylinder.bore_area
        return None

    @cached_property
    def digest(self) -> str:
        """Digest of everything that derived and compiled code of this hand depends on."""
        table = self.to_table()
        payload = {
            "name": self.name,
            "loop": self.loop.digest,
            "table": {k: _hex_floats(v) for k, v in table.items() if k != "loop"},
            "branch": self.branch,
            "claws": self.claws,
        }
        return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:16]

    def to_table(self) -> dict:
        """The hand as a design-file table (``[hands.NAME]``), plain numbers and strings."""
        t: dict = {"loop": self.loop.name, **dict(self.geometry)}
        t["stroke"] = list(self.stroke)
        t["p1_start"], t["p2_start"] = self.p1_start_deg, self.p2_start_deg
        for k in _MECHANICS:
            t[k] = getattr(self, k)
        t["pin_radius"] = {k: getattr(self.pin_radius, k) for k in _PIN_KEYS}
        t["cylinder"] = {"bore": self.cylinder.bore, "rod": self.cylinder.rod}
        if self.table1 is not None:
            t["table1"] = {k: getattr(self.table1, k) for k in _TABLE1_KEYS}
        if self.pump_flow is not None:
            t["pump_flow"] = self.pump_flow
        return t

    def to_json(self) -> str:
        """The hand and its loop type as JSON: what :func:`hand_from_json` reads back."""
        return json.dumps({"name": self.name, "hand": self.to_table(), "loop": json.loads(self.loop.source)})

    @property
    def start_angles(self) -> tuple[float, float]:
        """(p1, p2) at ``s = stroke[0]`` as given in the design file, rad."""
        return math.radians(self.p1_start_deg), math.radians(self.p2_start_deg)

    def solve_loop(self, s):
        """Plain numpy loop solution on this hand's branch (see :meth:`LoopSpec.solve`)."""
        return self.loop.solve(s, self.geometry, self.branch, self.start_angles)

    def state(self, s, sdot=0.0, sddot=0.0, moment=0.0, model: str = "equivalent", friction: bool = True):
        """Kinematics and cylinder force at piston coordinate(s) ``s``.

        Parameters (SI): ``s`` piston coordinate (m), ``sdot`` piston speed (m/s),
        ``sddot`` piston acceleration (m/s^2), ``moment`` resisting moment on
        each arm (N*m, generalized force -moment on phi1, as in Eq. 9). Scalars
        or numpy arrays (broadcast together). ``model="equivalent"`` (the
        paper's equivalent model) returns a :class:`~pipeclamp.state.HandState`;
        ``model="multibody"`` (every link's mass and inertia, joint reactions,
        joint friction unless ``friction=False``) a
        :class:`~pipeclamp.state.MultibodyState`.
        """
        if model == "equivalent":
            return _evaluate_state(self, s, sdot, sddot, moment)
        if model == "multibody":
            from .model import evaluate_multibody

            return evaluate_multibody(self, s, sdot, sddot, moment, friction)
        raise InputError(f"model: must be 'equivalent' or 'multibody', got {model!r}")


@dataclass(frozen=True)
class Design:
    """A whole manipulator design: hands, hydraulics, friction and loop types."""

    hands: Mapping[str, Hand]
    hydraulics: Hydraulics
    friction: Friction
    loops: Mapping[str, LoopSpec]
    source: str
    digest: str = field(default="")

    def hand(self, name: str) -> Hand:
        """The hand called ``name`` (``master``, ``positioning``, ``adjusting``, ...)."""
        try:
            return self.hands[name]
        except KeyError:
            raise DesignError(f"hand '{name}' is not in the design (hands: {', '.join(self.hands)})") from None

    def __iter__(self):
        return iter(self.hands.values())


def hand_from_json(text: str) -> Hand:
    """Rebuild (and validate again) a hand written by :meth:`Hand.to_json`."""
    d = json.loads(text)
    name, loop_name = d["name"], d["hand"]["loop"]
    loops = dict(BUILTIN_LOOPS)
    if loop_name not in loops:
        loops[loop_name] = parse_loop(loop_name, d["loop"])
    return _parse_hand(name, d["hand"], loops)


def _hex_floats(v):
    if isinstance(v, float):
        return v.hex()
    if isinstance(v, dict):
        return {k: _hex_floats(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_hex_floats(x) for x in v]
    return v


# --------------------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------------------
def reference_design_text() -> str:
    """The embedded reference design, as TOML text."""
    return resources.files("pipeclamp").joinpath("data/reference.toml").read_text()


def load_design(path: str | Path | None = None) -> Design:
    """Load and validate a design file; ``None`` loads the embedded reference design."""
    if path is None:
        text, source = reference_design_text(), "<reference design>"
    else:
        p = Path(path)
        try:
            text = p.read_text()
        except OSError as exc:
            raise DesignError(f"design file {str(p)!r}: cannot be read ({exc.strerror or exc})") from None
        source = str(p)
    return parse_design(text, source)


def parse_design(text: str, source: str = "<string>") -> Design:
    """Parse and validate a design from TOML text."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DesignError(f"{source}: not valid TOML ({exc})") from None
    _no_unknown(data, _TOP_KEYS, "design")
    for key in ("hydraulics", "friction", "hands"):
        if key not in data:
            raise DesignError(f"design: missing section [{key}]")

    hyd = _table(data, "hydraulics", "design")
    _no_unknown(hyd, {"supply_pressure", "return_pressure"}, "hydraulics")
    supply = _number(hyd, "supply_pressure", "hydraulics", "Pa", low=0.0)
    ret = _number(hyd, "return_pressure", "hydraulics", "Pa", low=0.0, inclusive=True)
    if ret >= supply:
        raise DesignError(f"hydraulics.return_pressure: must be below supply_pressure = {supply:g} Pa, got {ret:g} Pa")
    hydraulics = Hydraulics(supply, ret)

    fr = _table(data, "friction", "design")
    _no_unknown(fr, {"static", "dynamic", "stiction_velocity"}, "friction")
    mu_s = _number(fr, "static", "friction", "", low=0.0, inclusive=True)
    mu_d = _number(fr, "dynamic", "friction", "", low=0.0, inclusive=True)
    if mu_d > mu_s:
        raise DesignError(f"friction.dynamic: must not exceed friction.static = {mu_s:g}, got {mu_d:g}")
    v_s = _number(fr, "stiction_velocity", "friction", "rad/s", low=0.0)
    friction = Friction(mu_s, mu_d, v_s)

    loops = dict(BUILTIN_LOOPS)
    for name, table in _table(data, "loops", "design", optional=True).items():
        if name in BUILTIN_LOOPS:
            raise DesignError(f"loops.{name}: '{name}' is a built-in loop type; give your loop another name")
        loops[name] = parse_loop(name, table)

    hands_table = _table(data, "hands", "design")
    if not hands_table:
        raise DesignError("hands: the design has no hand")
    for section, names in (("hands", hands_table), ("loops", loops)):
        for name in names:
            if not _IDENT.match(name):
                raise DesignError(
                    f"{section}.{name}: the name must be a C identifier (letters, digits and _, not starting "
                    "with a digit), as it names generated functions"
                )
    hands = {
        name: replace(_parse_hand(name, table, loops), friction=friction, hydraulics=hydraulics)
        for name, table in hands_table.items()
    }
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    return Design(MappingProxyType(hands), hydraulics, friction, MappingProxyType(loops), source, digest)


def _parse_hand(name: str, t, loops: Mapping[str, LoopSpec]) -> Hand:
    w = f"hands.{name}"
    if not isinstance(t, dict):
        raise DesignError(f"{w}: expected a table")
    if "loop" not in t:
        raise DesignError(f"{w}: missing field 'loop'")
    loop_name = t["loop"]
    if loop_name not in loops:
        raise DesignError(f"{w}.loop: unknown loop type {loop_name!r} (known: {', '.join(loops)})")
    loop = loops[loop_name]
    allowed = _HAND_FIXED | set(loop.parameters)
    _no_unknown(t, allowed, w)
    for key in sorted(allowed - _HAND_OPTIONAL, key=lambda k: (k not in loop.parameters, k)):
        if key not in t:
            raise DesignError(f"{w}: missing field '{key}'")

    geometry = {}
    for p in loop.parameters:
        angle_only = all(p not in v.length.coef for v in loop.vectors)
        geometry[p] = _number(t, p, w, "rad" if angle_only else "m", low=None if angle_only else 0.0)
    stroke = t["stroke"]
    if not (isinstance(stroke, list) and len(stroke) == 2 and all(_is_number(x) for x in stroke)):
        raise DesignError(f"{w}.stroke: expected [s_min, s_max] in m, got {stroke!r}")
    s0, s1 = (float(x) for x in stroke)
    if not (math.isfinite(s0) and math.isfinite(s1) and s1 > s0):
        raise DesignError(f"{w}.stroke: expected finite [s_min, s_max] in m with s_max > s_min, got {stroke!r}")
    p1s = _number(t, "p1_start", w, "deg", low=None)
    p2s = _number(t, "p2_start", w, "deg", low=None)
    mech = {k: _number(t, k, w, unit, low=0.0) for k, (unit, _) in _MECHANICS.items()}
    if mech["J1"] < mech["m1"] * mech["c1"] ** 2 * (1.0 - 1e-12):
        raise DesignError(
            f"{w}.J1: the arm inertia about its pivot must be at least m1*c1^2 = "
            f"{mech['m1'] * mech['c1'] ** 2:g} kg*m^2 (parallel-axis theorem), got {mech['J1']:g} kg*m^2"
        )
    pins = _table(t, "pin_radius", w)
    _no_unknown(pins, set(_PIN_KEYS), f"{w}.pin_radius")
    pin_radius = PinRadii(*(_number(pins, k, f"{w}.pin_radius", "m", low=0.0) for k in _PIN_KEYS))
    cyl = _table(t, "cylinder", w)
    _no_unknown(cyl, set(_CYLINDER_KEYS), f"{w}.cylinder")
    bore, rod = (_number(cyl, k, f"{w}.cylinder", "m", low=0.0) for k in _CYLINDER_KEYS)
    if rod >= bore:
        raise DesignError(f"{w}.cylinder.rod: must be smaller than the bore {bore:g} m, got {rod:g} m")
    table1 = None
    if "table1" in t:
        tt = _table(t, "table1", w)
        _no_unknown(tt, set(_TABLE1_KEYS), f"{w}.table1")
        units = {"extend_speed": "m/s", "extend_time": "s", "retract_speed": "m/s", "retract_time": "s"}
        table1 = Table1Motion(*(_number(tt, k, f"{w}.table1", units[k], low=0.0) for k in _TABLE1_KEYS))

    pump_flow = _number(t, "pump_flow", w, "m^3/s", low=0.0) if "pump_flow" in t else None
    branch = _check_assembly(w, loop, geometry, (s0, s1), (p1s, p2s))
    return Hand(
        pump_flow=pump_flow,
        name=name,
        loop=loop,
        geometry=MappingProxyType(geometry),
        stroke=(s0, s1),
        p1_start_deg=p1s,
        p2_start_deg=p2s,
        branch=branch,
        pin_radius=pin_radius,
        cylinder=Cylinder(bore, rod),
        table1=table1,
        **mech,
    )


def _check_assembly(w: str, loop: LoopSpec, geometry, stroke, start_deg) -> int:
    """Check closure, dead points and the assembly branch over the stroke; return the branch."""
    s0, s1 = stroke
    grid = np.linspace(s0, s1, STROKE_CHECK_POINTS)
    vals = {**geometry, "s": grid}
    for i, v in enumerate(loop.vectors):
        length = np.broadcast_to(v.length.evaluate(vals), grid.shape)
        if np.any(length <= 0.0):
            j = int(np.argmax(length <= 0.0))
            raise DesignError(
                f"{w}: the length of loop vector '{v.name}' ({v.length_text}) must be positive over the stroke, "
                f"it is {length[j]:g} m at s = {grid[j]:.6g} m"
            )
    ref = tuple(math.radians(a) for a in start_deg)
    sols = {b: loop.solve(grid, geometry, b, ref) for b in (1, -1)}
    closes = sols[1].closes
    if not np.all(closes):
        j = int(np.argmin(closes))
        raise DesignError(
            f"{w}: the loop does not close at s = {grid[j]:.6g} m; it must close over the whole stroke "
            f"[{s0:g}, {s1:g}] m"
        )
    cross = np.abs(sols[1].cross)
    if np.min(cross) < SINGULAR_TOLERANCE:
        j = int(np.argmin(cross))
        raise DesignError(
            f"{w}: dead point at s = {grid[j]:.6g} m inside the stroke [{s0:g}, {s1:g}] m "
            f"(the loop's Jacobian is singular: dphi1/ds unbounded)"
        )
    tol = math.radians(BRANCH_TOLERANCE_DEG)
    found = []
    for b, sol in sols.items():
        e1 = abs(math.remainder(float(sol.p1[0]) - ref[0], 2 * math.pi))
        e2 = abs(math.remainder(float(sol.p2[0]) - ref[1], 2 * math.pi))
        found.append((max(e1, e2), b, math.degrees(sol.p1[0]), math.degrees(sol.p2[0])))
    found.sort()
    if found[0][0] > tol:
        alts = "; ".join(f"({p1:.3f}, {p2:.3f})" for _, _, p1, p2 in found)
        raise DesignError(
            f"{w}.p1_start/p2_start: ({start_deg[0]:g}, {start_deg[1]:g}) deg matches no assembly branch at "
            f"s = {s0:g} m within {BRANCH_TOLERANCE_DEG} deg (the branches there: {alts} deg)"
        )
    branch = found[0][1]
    ratio = sols[branch].dp1_ds
    scale = float(np.max(np.abs(ratio)))
    small = np.abs(ratio) <= 1e-9 * max(scale, 1.0)
    flips = np.nonzero(np.sign(ratio[1:]) != np.sign(ratio[:-1]))[0]
    if np.any(small) or flips.size:
        j = int(np.argmax(small)) if np.any(small) else int(flips[0])
        raise DesignError(
            f"{w}: dead point at s = {grid[j]:.6g} m inside the stroke [{s0:g}, {s1:g}] m "
            f"(the velocity ratio dphi1/ds is zero there: the cylinder cannot drive the arm)"
        )
    return branch


# --------------------------------------------------------------------------------------
# Field helpers
# --------------------------------------------------------------------------------------
def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _number(t, key: str, where: str, unit: str, low: float | None, inclusive: bool = False) -> float:
    if key not in t:
        raise DesignError(f"{where}: missing field '{key}'")
    x = t[key]
    u = f" {unit}" if unit else ""
    if not _is_number(x) or not math.isfinite(float(x)):
        raise DesignError(f"{where}.{key}: expected a finite number{' in ' + unit if unit else ''}, got {x!r}")
    x = float(x)
    if low is not None and (x < low or (x == low and not inclusive)):
        rng = f">= {low:g}{u}" if inclusive else f"> {low:g}{u}"
        raise DesignError(f"{where}.{key}: must be {rng}, got {x:g}{u}")
    return x


def _table(t, key: str, where: str, optional: bool = False) -> dict:
    if key not in t:
        if optional:
            return {}
        raise DesignError(f"{where}: missing field '{key}'")
    v = t[key]
    if not isinstance(v, dict):
        name = key if where == "design" else f"{where}.{key}"
        raise DesignError(f"{name}: expected a table, got {v!r}")
    return v


def _no_unknown(t, allowed, where: str) -> None:
    bad = sorted(set(t) - set(allowed))
    if bad:
        raise DesignError(f"{where}: unknown field '{bad[0]}' (valid: {', '.join(sorted(allowed))})")


def _evaluate_state(hand, s, sdot, sddot, moment):
    # bound on first use: pipeclamp.model imports this module
    global _evaluate_state
    from .model import evaluate_state

    _evaluate_state = evaluate_state
    return evaluate_state(hand, s, sdot, sddot, moment)
