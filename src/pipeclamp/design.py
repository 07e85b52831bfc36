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
  ``s = stroke[0]`` within 0.05 deg;
* the hydraulic drive's optional fields (``[hydraulics]`` bulk_modulus, relief_pressure,
  oil_density; a hand's ``valve`` table; the cylinder's dead volumes, leakage and seal
  friction): each a finite number in its range, with its default (:data:`DRIVE_DEFAULTS`) when
  absent; relief above supply, laminar below rated pressure drop, breakaway at least Coulomb.
* a claw (``[hands.NAME.claw]``, optional) of an unknown kind or with fields out of range, without
  ``pipe_center``, on a loop without an arm pivoted on the frame, a ``pipe_center`` off the hand's
  symmetry line, or a claw that does not close on it as the rod extends; the ``[contact]``
  section's coefficients out of range.

The objects here are immutable descriptions (like Pinocchio's Model); evaluation
lives in :mod:`pipeclamp.model`, results in :mod:`pipeclamp.state`.
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from dataclasses import asdict, dataclass, field, replace
from functools import cached_property
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

import numpy as np

from .contact.claw import KINDS as CLAW_KINDS, Claw, ContactSettings
from .errors import DesignError, InputError, printable, shown, shown_path
from .loop import LoopSpec, check_name, parse_loop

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
#: The drive's fields of the cylinder table (issue 10), all optional: (unit, kind of :data:`RANGES`).
_CYLINDER_DRIVE = {
    "dead_volume_bore": ("m^3", "volume"),
    "dead_volume_annulus": ("m^3", "volume"),
    "leakage": ("m^3/(s*Pa)", "conductance"),
    "seal_coulomb": ("N", "seal_force"),
    "seal_viscous": ("N*s/m", "seal_viscous"),
    "seal_breakaway": ("N", "seal_force"),
    "seal_stribeck_velocity": ("m/s", "stribeck"),
}
#: The fields of a hand's ``valve`` table, all optional: (unit, kind of :data:`RANGES`).
_VALVE_KEYS = {
    "bandwidth": ("Hz", "bandwidth"),
    "damping": ("", "damping"),
    "rated_flow": ("m^3/s", "flow"),
    "rated_pressure_drop": ("Pa", "pressure"),
    "laminar_pressure": ("Pa", "pressure"),
    "center_leakage": ("m^3/(s*Pa)", "conductance"),
}
#: Defaults of the drive's fields, typical of the reference design's cylinders (bores of 50 to
#: 100 mm at 16 MPa); where each comes from is in the reference design's comments.
DRIVE_DEFAULTS = {
    "bulk_modulus": 1.0e9,  # Pa, effective: oil (about 1.6 GPa) in series with hoses and walls
    "oil_density": 870.0,  # kg/m^3, ISO VG 46 mineral oil at 40 C
    "relief_factor": 1.1,  # relief_pressure = 1.1 * supply_pressure
    "dead_volume": 1.0e-4,  # m^3 per chamber: 1 m of hose of 10 mm bore, valve channels, ports
    "leakage": 1.0e-14,  # m^3/(s*Pa) across the piston seal
    "seal_coulomb_per_m": 1000.0,  # N per m of seal circumference (piston seal on the bore, rod seal)
    "seal_viscous_per_m": 5000.0,  # N*s/m per m of seal circumference
    "breakaway_factor": 1.5,  # breakaway = 1.5 * Coulomb (the Stribeck rise)
    "stribeck_velocity": 0.01,  # m/s
    "bandwidth": 50.0,  # Hz, -90 deg frequency of a direct-operated proportional valve
    "damping": 0.7,
    "rated_speed": 0.1,  # m/s: rated_flow = 0.1 m/s * bore area
    "rated_pressure_drop": 3.5e6,  # Pa per edge (catalogue convention: 7 MPa over two edges)
    "laminar_pressure": 1.0e5,  # Pa
    "center_leakage": 0.0,  # m^3/(s*Pa)
}
_TABLE1_KEYS = ("extend_speed", "extend_time", "retract_speed", "retract_time")
_HAND_FIXED = {"loop", "stroke", "p1_start", "p2_start", *_MECHANICS, "pin_radius", "cylinder", "table1", "pump_flow",
               "valve", "claw", "pipe_center"}
_HAND_OPTIONAL = {"table1", "pump_flow", "valve", "claw", "pipe_center"}
_TOP_KEYS = {"hydraulics", "friction", "hands", "loops", "contact"}
#: A pipe_center this far (m) from the hand's symmetry line counts as on it.
LINE_TOLERANCE = 1e-9

#: Largest design file read, bytes.
MAX_DESIGN_BYTES = 1 << 20
#: Most hands, and most loop types of its own, that a design may have.
MAX_HANDS = 32
MAX_LOOPS = 32

#: The valid range of every number of a design, SI units: (low, high, low included).
#: Wide enough for any hand of this kind of machine, narrow enough that no evaluation overflows.
RANGES = {
    "length": (1e-6, 1e3, True),  # m: loop lengths
    "angle": (-2 * math.pi, 2 * math.pi, True),  # rad: loop angle parameters
    "start_angle": (-360.0, 360.0, True),  # deg
    "position": (-1e3, 1e3, True),  # m: stroke ends
    "mass": (0.0, 1e6, False),  # kg
    "inertia": (0.0, 1e6, False),  # kg*m^2
    "centre": (0.0, 1e3, False),  # m: c1
    "pin": (0.0, 1.0, False),  # m: pin radii
    "diameter": (0.0, 10.0, False),  # m: bore, rod
    "speed": (0.0, 100.0, False),  # m/s: Table 1 speeds
    "time": (0.0, 1e5, False),  # s: Table 1 times
    "flow": (0.0, 10.0, False),  # m^3/s
    "pressure": (0.0, 1e10, False),  # Pa: supply
    "return_pressure": (0.0, 1e10, True),  # Pa
    "coefficient": (0.0, 10.0, True),  # 1: friction coefficients
    "stiction": (0.0, 100.0, False),  # rad/s or m/s
    # the hydraulic drive
    "volume": (0.0, 1.0, False),  # m^3: dead volumes
    "conductance": (0.0, 1e-6, True),  # m^3/(s*Pa): leakages
    "seal_force": (0.0, 1e7, True),  # N
    "seal_viscous": (0.0, 1e7, True),  # N*s/m
    "stribeck": (0.0, 10.0, False),  # m/s
    "bandwidth": (0.0, 1e6, False),  # Hz (far above any valve: limit studies use a fast one)
    "damping": (0.0, 100.0, False),  # 1
    "bulk_modulus": (0.0, 1e13, False),  # Pa (far above any oil: limit studies use a stiff one)
    "density": (0.0, 1e5, False),  # kg/m^3
    # the pipe contact
    "grip_friction": (0.0, 10.0, False),  # 1
    "contact_stiffness": (0.0, 1e13, False),  # N/m
    "contact_damping": (0.0, 1e10, True),  # N*s/m
    "damping_depth": (0.0, 1.0, False),  # m
    "claw_radius": (0.0, 10.0, True),  # m
    "half_angle": (0.0, 90.0, False),  # deg
}
#: Shortest stroke, m.
MIN_STROKE = 1e-6


def _load_builtin_loops() -> dict[str, LoopSpec]:
    text = resources.files("pipeclamp").joinpath("data/loops.toml").read_text()
    return {name: parse_loop(name, table, f"built-in loop {name}") for name, table in tomllib.loads(text).items()}


BUILTIN_LOOPS: Mapping[str, LoopSpec] = MappingProxyType(_load_builtin_loops())


@dataclass(frozen=True)
class Cylinder:
    """Hydraulic cylinder: bore and rod diameters (m) and what the drive model needs.

    ``dead_volume_bore``/``dead_volume_annulus`` (m^3): oil volume of each side at its end of
    the stroke, hoses included; ``leakage`` (m^3/(s*Pa)): across the piston, bore to annulus;
    seal friction: ``seal_coulomb`` (N), ``seal_viscous`` (N*s/m), ``seal_breakaway`` (N, the
    Stribeck rise at rest) and ``seal_stribeck_velocity`` (m/s). Left None, a field takes its
    default (:data:`DRIVE_DEFAULTS`, scaled by the seal circumference where it says so).
    """

    bore: float
    rod: float
    dead_volume_bore: float | None = None
    dead_volume_annulus: float | None = None
    leakage: float | None = None
    seal_coulomb: float | None = None
    seal_viscous: float | None = None
    seal_breakaway: float | None = None
    seal_stribeck_velocity: float | None = None

    def __post_init__(self):
        d = DRIVE_DEFAULTS
        circumference = math.pi * (self.bore + self.rod)
        defaults = {
            "dead_volume_bore": d["dead_volume"],
            "dead_volume_annulus": d["dead_volume"],
            "leakage": d["leakage"],
            "seal_coulomb": d["seal_coulomb_per_m"] * circumference,
            "seal_viscous": d["seal_viscous_per_m"] * circumference,
            "seal_stribeck_velocity": d["stribeck_velocity"],
        }
        for k, v in defaults.items():
            if getattr(self, k) is None:
                object.__setattr__(self, k, v)
        if self.seal_breakaway is None:
            object.__setattr__(self, "seal_breakaway", d["breakaway_factor"] * self.seal_coulomb)

    @property
    def bore_area(self) -> float:
        """Piston area on the cap side, m^2."""
        return math.pi / 4.0 * self.bore**2

    @property
    def annulus_area(self) -> float:
        """Piston area on the rod side, m^2."""
        return math.pi / 4.0 * (self.bore**2 - self.rod**2)


@dataclass(frozen=True)
class Valve:
    """A hand's critically centred 4/3 proportional valve (the drive model, issue 10).

    ``bandwidth`` (Hz) and ``damping`` (1) of the spool's second-order response; ``rated_flow``
    (m^3/s) through one open edge at ``rated_pressure_drop`` (Pa) across it; below
    ``laminar_pressure`` (Pa) the edge's flow turns laminar; ``center_leakage`` (m^3/(s*Pa)),
    laminar leakage across each edge.
    """

    bandwidth: float
    damping: float
    rated_flow: float
    rated_pressure_drop: float
    laminar_pressure: float
    center_leakage: float = 0.0

    @property
    def flow_coefficient(self) -> float:
        """K = rated_flow / sqrt(rated_pressure_drop), m^3/(s*Pa^0.5): Q = K * x * sqrt(dp)."""
        return self.rated_flow / math.sqrt(self.rated_pressure_drop)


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
    """Supply and return pressures (Pa); the oil's effective ``bulk_modulus`` (Pa, oil, hoses and
    walls in series), the chambers' ``relief_pressure`` (Pa, None: 1.1 times the supply pressure)
    and the ``oil_density`` (kg/m^3)."""

    supply_pressure: float
    return_pressure: float
    bulk_modulus: float = DRIVE_DEFAULTS["bulk_modulus"]
    relief_pressure: float | None = None
    oil_density: float = DRIVE_DEFAULTS["oil_density"]

    def __post_init__(self):
        if self.relief_pressure is None:
            object.__setattr__(self, "relief_pressure", DRIVE_DEFAULTS["relief_factor"] * self.supply_pressure)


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
    #: the proportional valve of this hand's cylinder (None: the defaults for its cylinder)
    valve: Valve | None = None

    def __post_init__(self):
        if self.valve is None:
            object.__setattr__(self, "valve", default_valve(self.cylinder))

    def natural_frequency(self, s):
        """The hydraulic natural frequency omega_h(s), rad/s, at piston coordinate(s) ``s`` (m):
        sqrt(beta * (A_bore^2 / V_bore + A_annulus^2 / V_annulus) / m_eq(s)), the oil columns of
        both chambers as springs on the equivalent mass; see :mod:`pipeclamp.drive`."""
        from .drive import natural_frequency

        return natural_frequency(self, s)

    def lowest_natural_frequency(self) -> tuple[float, float]:
        """(omega_h, s): the lowest hydraulic natural frequency over the stroke (rad/s) and where (m)."""
        from .drive import lowest_natural_frequency

        return lowest_natural_frequency(self)
    #: the claw's contact feature (None: the hand has no contact features)
    claw: Claw | None = None
    #: the pipe's centre, m, loop frame, on the hand's symmetry line (with ``claw``)
    pipe_center: tuple[float, float] | None = None
    #: the design's contact settings (grip friction, contact stiffness and damping)
    contact_settings: ContactSettings = field(default_factory=ContactSettings)
    #: the name of the design the hand belongs to (:attr:`Design.name`; labels figures, not compared)
    design: str = field(default="", compare=False, repr=False)

    def contact(self, pipe):
        """Where the claws first touch ``pipe`` (a catalogue name, an outside diameter in m or a
        :class:`~pipeclamp.pipes.Pipe`) as the hand closes: see :func:`pipeclamp.contact.contact`."""
        from .contact import contact

        return contact(self, pipe)

    def clamp(self, pipe, pressure: float | None = None, force: float | None = None, friction: bool = False):
        """The static clamping force on ``pipe`` from a supply ``pressure`` (Pa, default the design's)
        or a cylinder ``force`` (N): see :func:`pipeclamp.contact.clamp`."""
        from .contact import clamp

        return clamp(self, pipe, pressure=pressure, force=force, friction=friction)

    def reach(self):
        """The outside diameters (m) the claws can clamp within the stroke: see :func:`pipeclamp.contact.reach`."""
        from .contact import reach

        return reach(self)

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
            "loop_name": self.loop.name,
            "loop_source": hashlib.sha256(self.loop.source.encode()).hexdigest(),
            # the claw does not enter derived or compiled code
            "table": {k: _hex_floats(v) for k, v in table.items() if k not in ("loop", "claw", "pipe_center")},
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
        t["cylinder"] = {k: getattr(self.cylinder, k) for k in (*_CYLINDER_KEYS, *_CYLINDER_DRIVE)}
        t["valve"] = {k: getattr(self.valve, k) for k in _VALVE_KEYS}
        if self.table1 is not None:
            t["table1"] = {k: getattr(self.table1, k) for k in _TABLE1_KEYS}
        if self.pump_flow is not None:
            t["pump_flow"] = self.pump_flow
        if self.claw is not None:
            t["claw"] = self.claw.to_table()
            t["pipe_center"] = list(self.pipe_center)
        return t

    def __repr__(self) -> str:
        unit = {k: " m" if any(k in v.length.coef for v in self.loop.vectors) else " rad" for k in self.geometry}
        geo = ", ".join(f"{k}={v:g}{unit[k]}" for k, v in self.geometry.items())
        return f"Hand({self.name!r}, loop {self.loop.name}, stroke [{self.stroke[0]:g}, {self.stroke[1]:g}] m, {geo})"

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
        ``sddot`` piston acceleration (m/s^2), ``moment`` the moment M on each
        arm (N*m, a generalized force -M on phi1, as in Eq. 9: in the reference
        hands phi1 falls as s grows, so M > 0 assists the extension). Scalars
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


class HandName(str):
    """A hand's name (a ``str``: printed, compared and written to JSON as the name) that also gives the
    hand's description: ``run.hand.stroke``, ``run.hand.cylinder.bore`` on a result."""

    def __new__(cls, hand: "Hand"):
        obj = str.__new__(cls, hand.name)
        obj._hand = hand
        return obj

    def __getattr__(self, key):
        if key.startswith("__"):
            raise AttributeError(key)
        return getattr(self._hand, key)

    def __reduce__(self):
        return (str, (str(self),))


@dataclass(frozen=True)
class Design:
    """A whole manipulator design: hands, hydraulics, friction and loop types."""

    hands: Mapping[str, Hand]
    hydraulics: Hydraulics
    friction: Friction
    loops: Mapping[str, LoopSpec]
    source: str
    digest: str = field(default="")
    #: a short name for figures and tables: the file's stem, ``reference`` for the embedded design
    #: (:func:`design_name`); :meth:`renamed` gives another
    name: str = field(default="")

    def __post_init__(self):
        if not self.name:
            object.__setattr__(self, "name", design_name(self.source))

    def renamed(self, name: str) -> "Design":
        """The same design under another :attr:`name` (one line of text, at most 200 characters)."""
        from .loop import check_text

        try:
            name = check_text(name, "name")
        except DesignError as exc:
            raise InputError(str(exc)) from None
        if not name.strip():
            raise InputError("name: give a non-empty name for the design")
        return _named(self, name)

    def hand(self, name: str) -> Hand:
        """The hand called ``name`` (``master``, ``positioning``, ``adjusting``, ...)."""
        try:
            return self.hands[name]
        except KeyError:
            raise DesignError(f"hand {shown(name)} is not in the design (hands: {', '.join(self.hands)})") from None

    def __iter__(self):
        return iter(self.hands.values())

    def __repr__(self) -> str:
        own = [n for n in self.loops if n not in BUILTIN_LOOPS]
        return (f"Design({self.source!r}, hands: {', '.join(self.hands)}"
                + (f"; loop types of its own: {', '.join(own)}" if own else "") + ")")

    def to_toml(self) -> str:
        """The design as a design file (TOML): what :func:`parse_design` reads back to the same hands.

        Comments are not kept; numbers are written in their shortest exact form.
        """
        data: dict = {
            "hydraulics": {k: v for k, v in asdict(self.hydraulics).items() if v is not None},
            "friction": {k: v for k, v in asdict(self.friction).items() if v is not None},
        }
        contact = next(iter(self.hands.values())).contact_settings if self.hands else ContactSettings()
        if contact != ContactSettings():
            data["contact"] = asdict(contact)
        own = {n: json.loads(spec.source) for n, spec in self.loops.items() if n not in BUILTIN_LOOPS}
        if own:
            data["loops"] = own
        data["hands"] = {h.name: h.to_table() for h in self}
        return write_toml(data)

    def with_hand(self, name: str, **changes) -> "Design":
        """A new design with the fields ``changes`` of hand ``name`` replaced, validated as a design file is.

        Any field of the hand's table may be given (``l1=0.125``, ``stroke=(0.2, 0.25)``, ``m_rod=6.0``);
        a table field (``cylinder``, ``pin_radius``, ``table1``, ...) as a dict of the entries to change.
        Unless ``p1_start``/``p2_start`` are given, the start angles are solved again at the new stroke
        start on the hand's assembly branch, so that the hand stays assembled the same way.
        """
        hand = self.hand(name)
        table = hand.to_table()
        for key, value in changes.items():
            if isinstance(value, Mapping) and isinstance(table.get(key), dict):
                table[key] = {**table[key], **value}
            else:
                table[key] = list(value) if isinstance(value, tuple) else value
        if not {"p1_start", "p2_start"} & set(changes):
            geometry = {p: table.get(p, hand.geometry.get(p)) for p in hand.loop.parameters}
            try:
                s0 = float(table["stroke"][0])
                sol = hand.loop.solve(np.array([s0]), geometry, hand.branch, hand.start_angles)
                p1, p2 = math.degrees(float(sol.p1[0])), math.degrees(float(sol.p2[0]))
            except (TypeError, ValueError, KeyError, IndexError):
                p1 = p2 = math.nan
            if not (math.isfinite(p1) and math.isfinite(p2)):
                raise DesignError(f"hands.{name}: with these changes the loop does not close at the stroke start")
            table["p1_start"], table["p2_start"] = p1, p2
        new = replace(_parse_hand(name, table, self.loops), friction=self.friction, hydraulics=self.hydraulics,
                      contact_settings=hand.contact_settings)
        hands = dict(self.hands)
        hands[name] = new
        text = ", ".join(f"{k}={v!r}" for k, v in changes.items())
        design = replace(self, hands=MappingProxyType(hands), source=f"{self.source} with {name}: {text}")
        design = replace(design, digest=hashlib.sha256(design.to_toml().encode()).hexdigest()[:16])
        return _named(design, f"{self.name}, {name} {text}")


def _named(design: Design, name: str) -> Design:
    """``design`` called ``name``, its hands too."""
    hands = {k: replace(h, design=name) for k, h in design.hands.items()}
    return replace(design, hands=MappingProxyType(hands), name=name)


def design_name(source: str) -> str:
    """The short name of a design read from ``source``: ``reference`` for the embedded design, the
    file's name without its folder and ``.toml`` for a file, ``design`` for text of no file."""
    if source == "<reference design>":
        return "reference"
    if source.startswith("<"):
        return "design"
    name = printable(Path(source).name.removesuffix(".toml"))
    return (name if len(name) <= 200 else name[:196] + "....") or "design"


def write_toml(data: Mapping) -> str:
    """A TOML text of ``data`` (tables of tables of values): each second-level table a section."""

    def value(v) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, int):
            return str(v)
        if isinstance(v, float):
            return repr(v) if math.isfinite(v) else ("nan" if math.isnan(v) else ("inf" if v > 0 else "-inf"))
        if isinstance(v, str):
            out = []
            for c in v:
                if c in '"\\':
                    out.append("\\" + c)
                elif c.isprintable() and c != "\x7f":
                    out.append(c)
                else:
                    out.append(f"\\u{ord(c):04X}" if ord(c) < 0x10000 else f"\\U{ord(c):08X}")
            return '"' + "".join(out) + '"'
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, Mapping):
            return "{ " + ", ".join(f"{key(k)} = {value(x)}" for k, x in v.items()) + " }"
        raise TypeError(f"no TOML form for {type(v).__name__}")

    def key(k: str) -> str:
        return k if k and all(c.isascii() and (c.isalnum() or c in "_-") for c in k) else value(k)

    lines: list[str] = []
    for section, body in data.items():
        if all(isinstance(x, Mapping) for x in body.values()) and body:
            for name, table in body.items():
                lines += ["", f"[{key(section)}.{key(name)}]"] + [f"{key(k)} = {value(v)}" for k, v in table.items()]
        else:
            lines += ["", f"[{key(section)}]"] + [f"{key(k)} = {value(v)}" for k, v in body.items()]
    return "\n".join(lines).lstrip("\n") + "\n"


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
        if str(path) == "":
            raise DesignError("design file: give a file name, not an empty string")
        p = Path(path)
        where = f"design file {shown_path(p)}"
        try:
            if p.is_dir():
                raise DesignError(f"{where}: is a folder, not a file")
            with p.open("rb") as f:
                data = f.read(MAX_DESIGN_BYTES + 1)
        except OSError as exc:
            raise DesignError(f"{where}: cannot be read ({exc.strerror or exc})") from None
        if len(data) > MAX_DESIGN_BYTES:
            raise DesignError(f"{where}: larger than {MAX_DESIGN_BYTES} bytes, the most a design file may be")
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise DesignError(f"{where}: not valid UTF-8 (byte 0x{data[exc.start]:02x} at offset {exc.start})") from None
        source = str(p)
    return parse_design(text, source)


def parse_design(text: str, source: str = "<string>") -> Design:
    """Parse and validate a design from TOML text."""
    where = source if source.startswith("<") else shown(source, 200)
    if len(text) > MAX_DESIGN_BYTES:
        raise DesignError(f"{where}: larger than {MAX_DESIGN_BYTES} characters, the most a design may be")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DesignError(f"{where}: not valid TOML ({str(exc).splitlines()[0]})") from None
    except RecursionError:
        raise DesignError(f"{where}: not a design (arrays or tables nested too deeply)") from None
    _no_unknown(data, _TOP_KEYS, "design")
    for key in ("hydraulics", "friction", "hands"):
        if key not in data:
            raise DesignError(f"design: missing section [{key}]")

    hyd = _table(data, "hydraulics", "design")
    _no_unknown(hyd, {"supply_pressure", "return_pressure", "bulk_modulus", "relief_pressure", "oil_density"}, "hydraulics")
    supply = _number(hyd, "supply_pressure", "hydraulics", "Pa", "pressure")
    ret = _number(hyd, "return_pressure", "hydraulics", "Pa", "return_pressure")
    if ret >= supply:
        raise DesignError(f"hydraulics.return_pressure: must be below supply_pressure = {supply:g} Pa, got {ret:g} Pa")
    hydraulics = _parse_hydraulics_drive(hyd, supply, ret)

    fr = _table(data, "friction", "design")
    _no_unknown(fr, {"static", "dynamic", "stiction_velocity"}, "friction")
    mu_s = _number(fr, "static", "friction", "", "coefficient")
    mu_d = _number(fr, "dynamic", "friction", "", "coefficient")
    if mu_d > mu_s:
        raise DesignError(f"friction.dynamic: must not exceed friction.static = {mu_s:g}, got {mu_d:g}")
    v_s = _number(fr, "stiction_velocity", "friction", "rad/s", "stiction")
    friction = Friction(mu_s, mu_d, v_s)

    loops = dict(BUILTIN_LOOPS)
    own_loops = _table(data, "loops", "design", optional=True)
    if len(own_loops) > MAX_LOOPS:
        raise DesignError(f"loops: {len(own_loops)} loop types, more than the {MAX_LOOPS} a design may declare")
    for name, table in own_loops.items():
        check_name(name, "loops")
        if name in BUILTIN_LOOPS:
            raise DesignError(f"loops.{name}: '{name}' is a built-in loop type; give your loop another name")
        loops[name] = parse_loop(name, table)

    hands_table = _table(data, "hands", "design")
    if not hands_table:
        raise DesignError("hands: the design has no hand")
    if len(hands_table) > MAX_HANDS:
        raise DesignError(f"hands: {len(hands_table)} hands, more than the {MAX_HANDS} a design may have")
    for name in hands_table:
        check_name(name, "hands")
    from .cnames import check_clashes

    check_clashes(hands_table, loops)
    contact = _parse_contact(_table(data, "contact", "design", optional=True))
    hands = {
        name: replace(_parse_hand(name, table, loops), friction=friction, hydraulics=hydraulics,
                      contact_settings=contact)
        for name, table in hands_table.items()
    }
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    design = Design(MappingProxyType(hands), hydraulics, friction, MappingProxyType(loops), source, digest)
    return _named(design, design.name)


def _parse_hand(name: str, t, loops: Mapping[str, LoopSpec]) -> Hand:
    w = f"hands.{name}"
    if not isinstance(t, dict):
        raise DesignError(f"{w}: expected a table")
    if "loop" not in t:
        raise DesignError(f"{w}: missing field 'loop'")
    loop_name = t["loop"]
    if not isinstance(loop_name, str) or loop_name not in loops:
        raise DesignError(f"{w}.loop: unknown loop type {shown(loop_name)} (known: {', '.join(loops)})")
    loop = loops[loop_name]
    for p in loop.parameters:
        if p in _HAND_FIXED:
            raise DesignError(
                f"{w}.loop: the parameter '{p}' of loop type '{loop_name}' has the name of a hand field; "
                "rename the parameter in the loop"
            )
    allowed = _HAND_FIXED | set(loop.parameters)
    _no_unknown(t, allowed, w)
    for key in sorted(allowed - _HAND_OPTIONAL, key=lambda k: (k not in loop.parameters, k)):
        if key not in t:
            raise DesignError(f"{w}: missing field '{key}'")

    geometry = {}
    for p in loop.parameters:
        angle_only = all(p not in v.length.coef for v in loop.vectors)
        geometry[p] = _number(t, p, w, "rad" if angle_only else "m", "angle" if angle_only else "length")
    stroke = t["stroke"]
    if not (isinstance(stroke, list) and len(stroke) == 2 and all(_is_number(x) for x in stroke)):
        raise DesignError(f"{w}.stroke: expected [s_min, s_max] in m, got {shown(stroke)}")
    s0, s1 = (_number({"stroke": x}, "stroke", w, "m", "position") for x in stroke)
    if not s1 >= s0 + MIN_STROKE:
        raise DesignError(
            f"{w}.stroke: expected finite [s_min, s_max] in m with s_max > s_min (by at least {MIN_STROKE:g} m), "
            f"got {shown(stroke)}"
        )
    p1s = _number(t, "p1_start", w, "deg", "start_angle")
    p2s = _number(t, "p2_start", w, "deg", "start_angle")
    kinds = {"m1": "mass", "c1": "centre", "J1": "inertia", "m2": "mass", "J2": "inertia", "m_rod": "mass"}
    mech = {k: _number(t, k, w, unit, kinds[k]) for k, (unit, _) in _MECHANICS.items()}
    if mech["J1"] < mech["m1"] * mech["c1"] ** 2 * (1.0 - 1e-12):
        raise DesignError(
            f"{w}.J1: the arm inertia about its pivot must be at least m1*c1^2 = "
            f"{mech['m1'] * mech['c1'] ** 2:g} kg*m^2 (parallel-axis theorem), got {mech['J1']:g} kg*m^2"
        )
    pins = _table(t, "pin_radius", w)
    _no_unknown(pins, set(_PIN_KEYS), f"{w}.pin_radius")
    pin_radius = PinRadii(*(_number(pins, k, f"{w}.pin_radius", "m", "pin") for k in _PIN_KEYS))
    cyl = _table(t, "cylinder", w)
    _no_unknown(cyl, {*_CYLINDER_KEYS, *_CYLINDER_DRIVE}, f"{w}.cylinder")
    bore, rod = (_number(cyl, k, f"{w}.cylinder", "m", "diameter") for k in _CYLINDER_KEYS)
    if rod >= bore:
        raise DesignError(f"{w}.cylinder.rod: must be smaller than the bore {bore:g} m, got {rod:g} m")
    cylinder = _parse_cylinder_drive(cyl, f"{w}.cylinder", bore, rod)
    valve = _parse_valve(_table(t, "valve", w, optional=True), f"{w}.valve", cylinder)
    table1 = None
    if "table1" in t:
        tt = _table(t, "table1", w)
        _no_unknown(tt, set(_TABLE1_KEYS), f"{w}.table1")
        units = {"extend_speed": "m/s", "extend_time": "s", "retract_speed": "m/s", "retract_time": "s"}
        table1 = Table1Motion(*(_number(tt, k, f"{w}.table1", units[k], "speed" if units[k] == "m/s" else "time")
                                for k in _TABLE1_KEYS))

    pump_flow = _number(t, "pump_flow", w, "m^3/s", "flow") if "pump_flow" in t else None
    branch = _check_assembly(w, loop, geometry, (s0, s1), (p1s, p2s))
    claw, center = _parse_claw(w, t, loop, geometry, (s0, s1), branch, (p1s, p2s))
    return Hand(
        claw=claw,
        pipe_center=center,
        pump_flow=pump_flow,
        name=name,
        loop=loop,
        geometry=MappingProxyType(geometry),
        stroke=(s0, s1),
        p1_start_deg=p1s,
        p2_start_deg=p2s,
        branch=branch,
        pin_radius=pin_radius,
        cylinder=cylinder,
        valve=valve,
        table1=table1,
        **mech,
    )


def _optional_numbers(t, spec: dict, where: str) -> dict:
    """The fields of ``spec`` (name -> (unit, kind of :data:`RANGES`)) that ``t`` gives, validated."""
    return {k: _number(t, k, where, unit, kind) for k, (unit, kind) in spec.items() if k in t}


def _parse_hydraulics_drive(hyd, supply: float, ret: float) -> Hydraulics:
    spec = {"bulk_modulus": ("Pa", "bulk_modulus"), "relief_pressure": ("Pa", "pressure"),
            "oil_density": ("kg/m^3", "density")}
    vals = _optional_numbers(hyd, spec, "hydraulics")
    relief = vals.get("relief_pressure")
    if relief is not None and relief <= supply:
        raise DesignError(f"hydraulics.relief_pressure: must be > supply_pressure = {supply:g} Pa, got {relief:g} Pa")
    return Hydraulics(supply, ret, **vals)


def _parse_cylinder_drive(cyl, where: str, bore: float, rod: float) -> Cylinder:
    vals = _optional_numbers(cyl, _CYLINDER_DRIVE, where)
    c = Cylinder(bore, rod, **vals)
    if c.seal_breakaway < c.seal_coulomb:
        raise DesignError(
            f"{where}.seal_breakaway: must be >= seal_coulomb = {c.seal_coulomb:g} N (the Stribeck rise), "
            f"got {c.seal_breakaway:g} N"
        )
    return c


def default_valve(cylinder: Cylinder, **given) -> Valve:
    """The valve of a cylinder: ``given`` fields, the rest from :data:`DRIVE_DEFAULTS` (the rated flow
    is the bore area times 0.1 m/s)."""
    d = DRIVE_DEFAULTS
    vals = {
        "bandwidth": d["bandwidth"],
        "damping": d["damping"],
        "rated_flow": d["rated_speed"] * cylinder.bore_area,
        "rated_pressure_drop": d["rated_pressure_drop"],
        "laminar_pressure": d["laminar_pressure"],
        "center_leakage": d["center_leakage"],
    }
    vals.update(given)
    return Valve(**vals)


def _parse_valve(t, where: str, cylinder: Cylinder) -> Valve:
    _no_unknown(t, set(_VALVE_KEYS), where)
    v = default_valve(cylinder, **_optional_numbers(t, _VALVE_KEYS, where))
    if v.laminar_pressure >= v.rated_pressure_drop:
        raise DesignError(
            f"{where}.laminar_pressure: must be below rated_pressure_drop = {v.rated_pressure_drop:g} Pa, "
            f"got {v.laminar_pressure:g} Pa"
        )
    return v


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


def _parse_contact(t) -> ContactSettings:
    """The ``[contact]`` section: grip friction (1), contact stiffness (N/m), damping (N*s/m) and
    damping depth (m)."""
    _no_unknown(t, {"friction", "stiffness", "damping", "damping_depth"}, "contact")
    d = ContactSettings()
    return ContactSettings(
        _number(t, "friction", "contact", "", "grip_friction") if "friction" in t else d.friction,
        _number(t, "stiffness", "contact", "N/m", "contact_stiffness") if "stiffness" in t else d.stiffness,
        _number(t, "damping", "contact", "N*s/m", "contact_damping") if "damping" in t else d.damping,
        _number(t, "damping_depth", "contact", "m", "damping_depth") if "damping_depth" in t else d.damping_depth,
    )


def _pair(t, key: str, where: str) -> tuple[float, float]:
    v = t[key]
    if not (isinstance(v, list) and len(v) == 2 and all(_is_number(x) for x in v)):
        raise DesignError(f"{where}.{key}: expected [x, y], two finite numbers in m, got {shown(v)}")
    return tuple(_number({key: x}, key, where, "m", "position") for x in v)


def _parse_claw(w: str, t, loop: LoopSpec, geometry, stroke, branch: int, start_deg):
    """The claw's feature and the pipe's centre of a hand table, checked against its linkage."""
    if "claw" not in t and "pipe_center" not in t:
        return None, None
    if "pipe_center" not in t:
        raise DesignError(f"{w}: a claw needs pipe_center = [x, y] (m, loop frame, on the hand's symmetry line)")
    if "claw" not in t:
        raise DesignError(f"{w}.pipe_center: given without a claw; add [{w}.claw] or remove pipe_center")
    c = _table(t, "claw", w)
    wc = f"{w}.claw"
    kind = c.get("kind")
    if kind not in CLAW_KINDS:
        raise DesignError(f"{wc}.kind: must be one of {', '.join(repr(k) for k in CLAW_KINDS)}, got {shown(kind)}")
    allowed = {"kind", "point", "radius"} | ({"bisector", "half_angle"} if kind == "v_block" else set())
    _no_unknown(c, allowed, wc)
    if "point" not in c:
        raise DesignError(f"{wc}: missing field 'point'")
    point = _pair(c, "point", wc)
    radius = _number(c, "radius", wc, "m", "claw_radius") if "radius" in c else 0.0
    bisector = half = None
    if kind == "roller" and radius <= 0.0:
        raise DesignError(f"{wc}.radius: a roller needs a radius > 0 m, got {radius:g} m")
    if kind == "v_block":
        if radius != 0.0:
            raise DesignError(f"{wc}.radius: must be 0 m for a v_block (its faces meet at a sharp apex), got {radius:g} m")
        bisector = _number(c, "bisector", wc, "deg", "start_angle")
        half = _number(c, "half_angle", wc, "deg", "half_angle")
        if half >= 90.0:
            raise DesignError(f"{wc}.half_angle: must be in (0, 90) deg, got {half:g} deg")
    claw = Claw(kind, point, radius, bisector, half)
    center = _pair(t, "pipe_center", w)

    from .contact import features, linkage

    try:
        mount = linkage.mounting(loop)
        ref = tuple(math.radians(a) for a in start_deg)

        def solve(s):
            sol = loop.solve(s, geometry, branch, ref)
            return sol.p1, sol.p2

        fr = linkage.frame(loop, mount, geometry, stroke, solve)
    except linkage.LinkageError as exc:
        raise DesignError(f"{wc}: {exc}") from None
    off = fr.offset(center)
    if abs(off) > LINE_TOLERANCE:
        raise DesignError(
            f"{w}.pipe_center: must lie on the hand's symmetry line, the rod pin's line ({fr.describe_line()}); "
            f"[{center[0]:g}, {center[1]:g}] m is {abs(off):.6g} m off it"
        )
    ends = np.array(stroke)
    p1, _ = solve(ends)
    theta = linkage.arm_angle(loop, mount, geometry, p1)
    gap = features.clearance(claw, fr.pivot, theta, center)
    if kind == "v_block":
        inside = features.inside_v(claw, fr.pivot, theta, center)
        if inside[0] <= 0.0:
            raise DesignError(f"{wc}: pipe_center must lie inside the V's opening at the stroke start (the open claws); "
                              f"it is {-inside[0]:.6g} m behind a face")
    if not gap[0] > 0.0:
        raise DesignError(f"{wc}: at the stroke start (the open claws) the claw reaches past pipe_center "
                          f"(clearance {gap[0]:.6g} m); it must be clear of it")
    if not gap[1] < gap[0]:
        raise DesignError(f"{wc}: the claw must close on pipe_center as the rod extends: its clearance is "
                          f"{gap[0]:.6g} m at the stroke start and {gap[1]:.6g} m at the end")
    return claw, center


# --------------------------------------------------------------------------------------
# Field helpers
# --------------------------------------------------------------------------------------
def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _number(t, key: str, where: str, unit: str, kind: str) -> float:
    """The number ``t[key]``, checked against :data:`RANGES` ``[kind]``; DesignError naming the field and the range."""
    if key not in t:
        raise DesignError(f"{where}: missing field '{key}'")
    x = t[key]
    u = f" {unit}" if unit else ""
    low, high, low_in = RANGES[kind]
    if isinstance(x, int) and not isinstance(x, bool) and abs(x) > 1e300:
        rng = f"{'>=' if low_in else '>'} {low:g}{u} and <= {high:g}{u}"
        raise DesignError(f"{where}.{key}: must be {rng}, got an integer of {len(str(abs(x)))} digits")
    if not _is_number(x) or not math.isfinite(float(x)):
        raise DesignError(f"{where}.{key}: expected a finite number{' in ' + unit if unit else ''}, got {shown(x)}")
    x = float(x)
    if x < low or (x == low and not low_in) or x > high:
        rng = f"{'>=' if low_in else '>'} {low:g}{u} and <= {high:g}{u}"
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
        raise DesignError(f"{name}: expected a table, got {shown(v)}")
    return v


def _no_unknown(t, allowed, where: str) -> None:
    bad = sorted(set(t) - set(allowed))
    if bad:
        raise DesignError(f"{where}: unknown field {shown(bad[0])} (valid: {', '.join(sorted(allowed))})")


def _evaluate_state(hand, s, sdot, sddot, moment):
    # bound on first use: pipeclamp.model imports this module
    global _evaluate_state
    from .model import evaluate_state

    _evaluate_state = evaluate_state
    return evaluate_state(hand, s, sdot, sddot, moment)
