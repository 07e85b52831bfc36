"""The design's description: the frozen objects a design file loads into, and the file's schema.

:class:`Design` holds the hands (:class:`Hand`), the hydraulic supply, the joint friction and the
loop types; a hand its loop, geometry, stroke, assembly, masses, cylinder and optional claw. The
objects are immutable descriptions (like Pinocchio's Model); evaluation lives in
:mod:`pipeclamp.model`, results in :mod:`pipeclamp.state`. Here too: the constants of the file
format (field names, units, :data:`RANGES`, tolerances) and :func:`write_toml`. Reading and
checking a file is :mod:`.parse` and :mod:`.validate`.
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from dataclasses import asdict, dataclass, field, fields, replace
from functools import cached_property
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

import numpy as np

from ..contact.claw import ContactSettings, Claw
from ..errors import DesignError, InputError, printable, shown
from ..loop import LoopSpec, parse_loop
from ..supply.model import OIL_VISCOSITY, Lines, Supply

BRANCH_TOLERANCE_DEG = 0.05
#: Number of points on which the stroke is checked for closure and dead points.
STROKE_CHECK_POINTS = 4001
#: |sin(angle between the two unknown links)| below this counts as a dead point.
SINGULAR_TOLERANCE = 1e-6
#: Number of claws per hand (each hand is a symmetric two-claw linkage).
CLAWS = 2
#: The paper's order of the clamping sequence (its section on the manipulator's structure): the
#: adjusting hand first, then the positioning hand, at last the master hand. Every sequence of
#: the three hands (``simulate --all``, ``optimize --sequence``, ``capture``) is in this order.
PAPER_ORDER = ("adjusting", "positioning", "master")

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
               "valve", "claw", "pipe_center", "lines", "supply"}
#: Hand fields added after loop parameters of any other name were allowed: a loop parameter of
#: one of these names stays a parameter (the hand then gives the start angles, or pipe_center).
_HAND_LATER = {"branch", "pipe_distance", "height"}
_HAND_OPTIONAL = {"table1", "pump_flow", "valve", "claw", "pipe_center", "lines", "supply", *_HAND_LATER}
#: The names of the two assembly branches in a design file (``branch``), besides +1 and -1; see
#: :func:`pipeclamp.design.validate.branch_signs` for which is which.
BRANCH_NAMES = ("open", "crossed")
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
    "position": (-1e3, 1e3, True),  # m: stroke ends, points (pipe_center, a claw's point), pipe_distance
    # the lower ends of masses, inertias and diameters: physical plausibility (below them the drive's and the
    # contact's time scales, and areas, leave what double precision carries)
    "mass": (1e-3, 1e6, True),  # kg
    "inertia": (1e-9, 1e6, True),  # kg*m^2
    "centre": (0.0, 1e3, False),  # m: c1
    "height": (0.0, 1e3, False),  # m: a hand's height below the elevator (capture)
    "pin": (0.0, 1.0, False),  # m: pin radii
    "diameter": (1e-3, 10.0, True),  # m: bore, rod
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
    "viscosity": (0.0, 100.0, False),  # Pa*s
    "hose_length": (0.0, 1e3, False),  # m
    "loss_coefficient": (0.0, 1e3, True),  # 1: a hose's fittings
    "polytropic": (1.0, 2.0, True),  # 1: isothermal (1) to beyond adiabatic (1.4)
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
    and the ``oil_density`` (kg/m^3), ``oil_viscosity`` (Pa*s); the ``supply`` of each hand
    (``[hydraulics.supply]``, :class:`pipeclamp.supply.Supply`) and the named ``supplies`` that hands
    share (``supply = "NAME"``); :func:`pipeclamp.supply.hand_supply` resolves a hand's."""

    supply_pressure: float
    return_pressure: float
    bulk_modulus: float = DRIVE_DEFAULTS["bulk_modulus"]
    relief_pressure: float | None = None
    oil_density: float = DRIVE_DEFAULTS["oil_density"]
    oil_viscosity: float = OIL_VISCOSITY
    supply: Supply = field(default_factory=Supply)
    supplies: tuple = ()

    def __post_init__(self):
        if self.relief_pressure is None:
            object.__setattr__(self, "relief_pressure", DRIVE_DEFAULTS["relief_factor"] * self.supply_pressure)

    @property
    def default_supply(self) -> Supply:
        return self.supply

    def named_supply(self, name: str) -> Supply:
        for s in self.supplies:
            if s.name == name:
                return s
        raise DesignError(f"hydraulics.supplies: no supply named {shown(name)}")

    def to_table(self) -> dict:
        """The ``[hydraulics]`` table of a design file."""
        t = {k: getattr(self, k) for k in ("supply_pressure", "return_pressure", "bulk_modulus", "relief_pressure",
                                           "oil_density", "oil_viscosity")}
        sup = self.supply.to_table()
        if sup:
            t["supply"] = sup
        if self.supplies:
            t["supplies"] = {s.name: s.to_table() for s in self.supplies}
        return t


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
    ``p1_start_deg``/``p2_start_deg`` are the start angles in deg at ``s = stroke[0]``, the
    design file's or, where it gives the assembly ``branch`` alone, solved on it; ``branch``
    (+1/-1) is the assembly branch. Masses in kg, inertias in kg*m^2, ``c1`` in m.

    Where the design file gives a derived field in the form that survives an edit of the
    geometry (``branch`` for the start angles, ``pipe_distance`` for the pipe's centre),
    ``declared_branch`` and ``pipe_distance`` keep it, and ``start_given``/``center_given`` say
    whether the file gives the explicit form too; :meth:`to_table` with ``derived=False`` writes
    the hand back in the forms it was given.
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
    #: the hoses between the valve and the cylinder (None: none, the valve on the cylinder)
    lines: Lines | None = None
    #: the named supply the hand shares with others (None: its own, ``[hydraulics.supply]``)
    supply: str | None = None
    #: the hand's height below the elevator that holds the stand, m (``capture``; None: its default there)
    height: float | None = None

    def __post_init__(self):
        if self.valve is None:
            object.__setattr__(self, "valve", default_valve(self.cylinder))

    def natural_frequency(self, s):
        """The hydraulic natural frequency omega_h(s), rad/s, at piston coordinate(s) ``s`` (m):
        sqrt((A_bore^2 / C_bore + A_annulus^2 / C_annulus) / m_eq(s)), the oil columns of both
        chambers, each with its hose (C = V / beta + V_line / beta_line, ``lines``), as springs on the
        equivalent mass; see :mod:`pipeclamp.drive`."""
        from ..drive import natural_frequency

        return natural_frequency(self, s)

    def linearize(self, s, sdot=0.0, command=None, moment=0.0, drive="valve", tilt_deg: float = 0.0):
        """The drive's linear state-space model about the steady operating point at ``s`` (m), on a deck
        heeled by ``tilt_deg`` (deg): see :func:`pipeclamp.drive.linearize.linearize`."""
        from ..drive.linearize import linearize

        return linearize(self, s, sdot=sdot, command=command, moment=moment, drive=drive, tilt_deg=tilt_deg)

    def lowest_natural_frequency(self) -> tuple[float, float]:
        """(omega_h, s): the lowest hydraulic natural frequency over the stroke (rad/s) and where (m)."""
        from ..drive import lowest_natural_frequency

        return lowest_natural_frequency(self)
    #: the claw's contact feature (None: the hand has no contact features)
    claw: Claw | None = None
    #: the pipe's centre, m, loop frame, on the hand's symmetry line (with ``claw``)
    pipe_center: tuple[float, float] | None = None
    #: the design's contact settings (grip friction, contact stiffness and damping)
    contact_settings: ContactSettings = field(default_factory=ContactSettings)
    #: the name of the design the hand belongs to (:attr:`Design.name`; labels figures, not compared)
    design: str = field(default="", compare=False, repr=False)
    #: the design file's ``branch`` as given (``"open"``, ``"crossed"``, 1 or -1); None where the
    #: file gives the start angles alone
    declared_branch: str | int | None = None
    #: whether the design file gives ``p1_start``/``p2_start`` (False: solved on ``declared_branch``)
    start_given: bool = True
    #: the design file's ``pipe_distance``, m: the pipe's centre along the symmetry line from the
    #: foot of the arm's pivot on it; None where the file gives ``pipe_center`` alone
    pipe_distance: float | None = None
    #: whether the design file gives ``pipe_center`` (False: placed by ``pipe_distance``)
    center_given: bool = True

    def contact(self, pipe):
        """Where the claws first touch ``pipe`` (a catalogue name, an outside diameter in m or a
        :class:`~pipeclamp.pipes.Pipe`) as the hand closes: see :func:`pipeclamp.contact.contact`."""
        from ..contact import contact

        return contact(self, pipe)

    def clamp(self, pipe, pressure: float | None = None, force: float | None = None, friction: bool = False,
              seated: bool = False):
        """The static clamping force on ``pipe`` from a supply ``pressure`` (Pa, default the design's)
        or a cylinder ``force`` (N); ``seated``: the pipe's centre free along the symmetry line (it
        settles onto both faces of each V-block): see :func:`pipeclamp.contact.clamp`."""
        from ..contact import clamp

        return clamp(self, pipe, pressure=pressure, force=force, friction=friction, seated=seated)

    def reach(self):
        """The outside diameters (m) the claws can clamp within the stroke: see :func:`pipeclamp.contact.reach`."""
        from ..contact import reach

        return reach(self)

    def sensitivities(self, metric: str, names, **options) -> dict:
        """The exact derivatives (CasADi) of ``metric`` with respect to the fields ``names`` (``l1``,
        ``stroke.1``, ``m_rod``, ...) at this hand, by field, in the metric's unit per the field's unit:
        every sweep metric with a derivative (``swing``, ``min_transmission_angle``: deg; ``peak_force``,
        ``clamp_force``, ``clamp_force_seated``: N; ``natural_frequency``) and a metric of your own,
        ``"NAME=EXPR"`` (:func:`pipeclamp.study.sensitivity.local`, which lists the refused ones;
        ``options``: ``points``, ``profile``, ``pipes``, ...)."""
        from ..study.sensitivity import local

        design = Design({self.name: self}, self.hydraulics, self.friction, {self.loop.name: self.loop},
                        f"<hand {self.name}>")
        return local(design, self.name, metric, names, **options)["derivatives"]

    def optimize(self, objective: str = "time", **options):
        """An optimal move of this hand; see :func:`pipeclamp.optimize.optimize` for the objectives and
        :func:`pipeclamp.optimize.minimum_time` for the options (``s_from``, ``s_to`` in m; ``limits``;
        ``moment`` in N*m; ``intervals``; ``method``) and the result."""
        from ..optimize import optimize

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
            # the claw does not enter derived or compiled code; nor does the form in which the file
            # gives the start angles (the resolved angles and branch do)
            "table": {k: _hex_floats(v) for k, v in table.items()
                      if k not in ("loop", "claw", "pipe_center", "pipe_distance", "branch", "height")},
            "branch": self.branch,
            "claws": self.claws,
        }
        return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:16]

    def to_table(self, derived: bool = True) -> dict:
        """The hand as a design-file table (``[hands.NAME]``), plain numbers and strings.

        It holds the start angles and the pipe's centre (with a claw) always, and ``branch`` and
        ``pipe_distance`` where the design file gives them (they agree). With ``derived=False`` it
        holds each of these in the forms the design file gives: what :meth:`Design.to_toml` writes,
        so that a design given by ``branch`` and ``pipe_distance`` survives an edit of its geometry.
        """
        t: dict = {"loop": self.loop.name, **dict(self.geometry)}
        t["stroke"] = list(self.stroke)
        if derived or self.start_given:
            t["p1_start"], t["p2_start"] = self.p1_start_deg, self.p2_start_deg
        if self.declared_branch is not None:
            t["branch"] = self.declared_branch
        for k in _MECHANICS:
            t[k] = getattr(self, k)
        t["pin_radius"] = {k: getattr(self.pin_radius, k) for k in _PIN_KEYS}
        t["cylinder"] = {k: getattr(self.cylinder, k) for k in (*_CYLINDER_KEYS, *_CYLINDER_DRIVE)}
        t["valve"] = {k: getattr(self.valve, k) for k in _VALVE_KEYS}
        if self.table1 is not None:
            t["table1"] = {k: getattr(self.table1, k) for k in _TABLE1_KEYS}
        if self.pump_flow is not None:
            t["pump_flow"] = self.pump_flow
        if self.lines is not None:
            t["lines"] = self.lines.to_table()
        if self.supply is not None:
            t["supply"] = self.supply
        if self.height is not None:
            t["height"] = self.height
        if self.claw is not None:
            t["claw"] = self.claw.to_table()
            if derived or self.center_given:
                t["pipe_center"] = list(self.pipe_center)
            if self.pipe_distance is not None:
                t["pipe_distance"] = self.pipe_distance
        return t

    def __reduce__(self):
        """Pickled field by field (results carry their hand to Dask workers and back); the geometry's
        read-only mapping travels as a dict."""
        state = {f.name: getattr(self, f.name) for f in fields(self)}
        state["geometry"] = dict(self.geometry)
        return (_rebuild_hand, (type(self), state))

    def __repr__(self) -> str:
        unit = {k: " m" if any(k in v.length.coef for v in self.loop.vectors) else " rad" for k in self.geometry}
        geo = ", ".join(f"{k}={v:g}{unit[k]}" for k, v in self.geometry.items())
        return f"Hand({self.name!r}, loop {self.loop.name}, stroke [{self.stroke[0]:g}, {self.stroke[1]:g}] m, {geo})"

    def to_json(self) -> str:
        """The hand and its loop type as JSON: what :func:`hand_from_json` reads back."""
        return json.dumps({"name": self.name, "hand": self.to_table(derived=False), "loop": json.loads(self.loop.source)})

    @property
    def start_angles(self) -> tuple[float, float]:
        """(p1, p2) at ``s = stroke[0]``, rad: as the design file gives them, or solved on its ``branch``."""
        return math.radians(self.p1_start_deg), math.radians(self.p2_start_deg)

    def solve_loop(self, s):
        """Plain numpy loop solution on this hand's branch (see :meth:`LoopSpec.solve`) at the piston
        coordinate(s) ``s``, m: real, finite numbers (else InputError)."""
        from ..numeric import real_array

        return self.loop.solve(real_array(s, "s", "m"), self.geometry, self.branch, self.start_angles)

    def state(self, s, sdot=0.0, sddot=0.0, moment=0.0, model: str = "equivalent", friction: bool = True,
              tilt_deg: float = 0.0):
        """Kinematics and cylinder force at piston coordinate(s) ``s``.

        Parameters (SI): ``s`` piston coordinate (m), ``sdot`` piston speed (m/s),
        ``sddot`` piston acceleration (m/s^2), ``moment`` the moment M on each
        arm (N*m, a generalized force -M on phi1, as in Eq. 9: in the reference
        hands phi1 falls as s grows, so M > 0 assists the extension). Scalars
        or numpy arrays (broadcast together). ``model="equivalent"`` (the
        paper's equivalent model) returns a :class:`~pipeclamp.state.HandState`;
        ``model="multibody"`` (every link's mass and inertia, joint reactions,
        joint friction unless ``friction=False``) a
        :class:`~pipeclamp.state.MultibodyState`. ``tilt_deg``: the deck's heel, deg within (-45, 45):
        the links' weight in the hands' plane (:mod:`pipeclamp.gravity`, docs/gravity.md) lowers the
        cylinder force by Q_g(s); 0 gives the level-deck numbers exactly. In the multibody model each
        link's weight enters its Newton-Euler equations (reactions and friction too), the mirrored
        claws evaluated each with its own view of gravity.
        """
        if model not in ("equivalent", "multibody"):
            raise InputError(f"model: must be 'equivalent' or 'multibody', got {model!r}")
        from ..gravity import check_tilt

        tilt_deg = check_tilt(tilt_deg)
        if model == "equivalent":
            st = _evaluate_state(self, s, sdot, sddot, moment)
        else:
            from ..model import evaluate_multibody

            st = evaluate_multibody(self, s, sdot, sddot, moment, friction, tilt_deg)
        if tilt_deg == 0.0:
            return st
        from ..gravity import generalized_force

        q = generalized_force(self, st.s, tilt_deg)
        if model == "multibody":  # the multibody force carries the weight itself
            return st._replace(force_equivalent=st.force_equivalent - q)
        return st._replace(force=st.force - q)


def _rebuild_hand(cls, state: dict) -> "Hand":
    """The hand :meth:`Hand.__reduce__` pickled: its fields as they were (no validation again)."""
    obj = cls.__new__(cls)
    for key, value in state.items():
        object.__setattr__(obj, key, MappingProxyType(value) if key == "geometry" else value)
    return obj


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
        from ..loop import check_text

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

        Each hand is written in the forms its file gave (``branch`` or the start angles,
        ``pipe_distance`` or ``pipe_center``: :meth:`Hand.to_table` with ``derived=False``).
        Comments are not kept; numbers are written in their shortest exact form.
        """
        data: dict = {
            "hydraulics": self.hydraulics.to_table(),
            "friction": {k: v for k, v in asdict(self.friction).items() if v is not None},
        }
        contact = next(iter(self.hands.values())).contact_settings if self.hands else ContactSettings()
        if contact != ContactSettings():
            data["contact"] = asdict(contact)
        own = {n: json.loads(spec.source) for n, spec in self.loops.items() if n not in BUILTIN_LOOPS}
        if own:
            data["loops"] = own
        data["hands"] = {h.name: h.to_table(derived=False) for h in self}
        return write_toml(data)

    def with_hand(self, name: str, **changes) -> "Design":
        """A new design with the fields ``changes`` of hand ``name`` replaced, validated as a design file is.

        Any field of the hand's table may be given (``l1=0.125``, ``stroke=(0.2, 0.25)``, ``m_rod=6.0``,
        ``branch="open"``, ``pipe_distance=0.31``); a table field (``cylinder``, ``pin_radius``,
        ``table1``, ...) as a dict of the entries to change (``claw`` with another ``kind``: the whole
        claw, since each kind has fields of its own). The derived fields follow the change
        unless ``changes`` gives them:

        * the start angles are solved again at the new stroke start, on the hand's declared
          ``branch`` or else on its assembly branch, so that the hand stays assembled the same way;
          start angles given in ``changes`` select the branch themselves (a declared ``branch`` then
          goes, unless ``changes`` gives it too, and must agree);
        * the pipe's centre is placed again by the hand's ``pipe_distance``, or else (a hand given
          by ``pipe_center``) moved onto the new symmetry line, to its nearest point there; a
          ``pipe_center`` given in ``changes`` replaces a ``pipe_distance`` and the other way round.

        The new hand keeps the forms its fields were given in (``branch``, ``pipe_distance``).
        """
        from .parse import parse_hand
        from .validate import Repairs

        hand = self.hand(name)
        table = hand.to_table(derived=False)
        for key, value in changes.items():
            if (key == "claw" and isinstance(value, Mapping) and "kind" in value
                    and value["kind"] != (table.get(key) or {}).get("kind")):
                table[key] = dict(value)  # another kind of claw: its own fields only (a pad has no bisector)
            elif isinstance(value, Mapping) and isinstance(table.get(key), dict):
                table[key] = {**table[key], **value}
            else:
                table[key] = list(value) if isinstance(value, tuple) else value
        given = set(changes)
        branch_key = "branch" if "branch" not in hand.loop.parameters else None
        distance_key = "pipe_distance" if "pipe_distance" not in hand.loop.parameters else None
        start = {"p1_start", "p2_start"}
        if start & given and branch_key not in given:
            table.pop(branch_key, None)  # the angles given select the branch, as in a file without one
        if "pipe_center" in given and distance_key not in given:
            table.pop(distance_key, None)
        if distance_key in given and "pipe_center" not in given:
            table.pop("pipe_center", None)
        keep_start = keep_center = False
        if not start & given:
            if branch_key in table:  # solved on the declared branch
                keep_start = "p1_start" in table
                table.pop("p1_start", None)
                table.pop("p2_start", None)
            else:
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
        repairs = None
        if not {"pipe_center", distance_key} & given:
            if distance_key in table:  # placed by pipe_distance
                keep_center = "pipe_center" in table
                table.pop("pipe_center", None)
            elif "pipe_center" in table:  # moved onto the (new) symmetry line
                repairs = Repairs({"pipe_center"})
        new = parse_hand(name, table, self.loops, repairs=repairs)
        new = replace(new, friction=self.friction, hydraulics=self.hydraulics, contact_settings=hand.contact_settings,
                      start_given=new.start_given or keep_start, center_given=new.center_given or keep_center)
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
            from ..textsafe import toml_string

            return toml_string(v)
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


def _hex_floats(v):
    if isinstance(v, float):
        return v.hex()
    if isinstance(v, dict):
        return {k: _hex_floats(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_hex_floats(x) for x in v]
    return v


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


def _evaluate_state(hand, s, sdot, sddot, moment):
    # bound on first use: pipeclamp.model imports this module
    global _evaluate_state
    from ..model import evaluate_state

    _evaluate_state = evaluate_state
    return evaluate_state(hand, s, sdot, sddot, moment)
