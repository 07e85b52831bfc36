"""The numeric design fields a study may vary, their units and ranges, and a row's design.

A field is named by its place in the design file, with dots: a hand field by its key (``l1``,
``m_rod``, ``p1_start``, ``pump_flow``), an entry of one of its tables by ``table.key``
(``cylinder.bore``, ``valve.rated_flow``, ``pin_radius.pivot``, ``table1.extend_speed``,
``claw.radius``), an element of one of its pairs by ``key.index`` (``stroke.0``, ``stroke.1``,
``pipe_center.0``, ``claw.point.1``), and a field of the design's own sections by
``section.key`` (``hydraulics.supply_pressure``, ``friction.static``, ``contact.friction``).

Every field carries the unit and range kind (:data:`pipeclamp.design.RANGES`) the design file
has for it. A row of a study is the base design with some fields changed, as
:meth:`pipeclamp.design.Design.with_hand` makes it: every other field keeps the base design's
value (the defaults the base design derived, such as a valve's rated flow from its bore, stay
what they were). Two fields follow the changed ones unless they are varied themselves:

* the start angles ``p1_start``/``p2_start``, solved again at the new stroke start on the
  hand's assembly branch (as ``with_hand`` does);
* the pipe's centre ``pipe_center``, moved onto the new symmetry line (its nearest point there),
  where a change of geometry moves that line.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from typing import Mapping

from ..design import (_CYLINDER_DRIVE, _MECHANICS, _PIN_KEYS, _TABLE1_KEYS, _VALVE_KEYS, RANGES, Design,
                      parse_design, write_toml)
from ..errors import InputError, PipeclampError, shown

#: Units of the column names: a design unit -> its token in a column name (``l1_m``, ``J1_kg_m2``).
UNIT_TOKENS = {
    "m": "m", "rad": "rad", "deg": "deg", "kg": "kg", "kg*m^2": "kg_m2", "N": "N", "s": "s", "Hz": "Hz", "Pa": "Pa",
    "m^3": "m3", "m^3/s": "m3_s", "m^3/(s*Pa)": "m3_s_Pa", "N*s/m": "N_s_m", "m/s": "m_s", "rad/m": "rad_m",
    "N/m": "N_m", "kg/m^3": "kg_m3", "rad/s": "rad_s", "": "", "1": "",
}
#: Design sections whose numbers a study may vary, and each one's fields: (unit, range kind).
DESIGN_SECTIONS = {
    "hydraulics": {"supply_pressure": ("Pa", "pressure"), "return_pressure": ("Pa", "return_pressure"),
                   "bulk_modulus": ("Pa", "bulk_modulus"), "relief_pressure": ("Pa", "pressure"),
                   "oil_density": ("kg/m^3", "density")},
    "friction": {"static": ("", "coefficient"), "dynamic": ("", "coefficient"), "stiction_velocity": ("rad/s", "stiction")},
    "contact": {"friction": ("", "grip_friction"), "stiffness": ("N/m", "contact_stiffness"),
                "damping": ("N*s/m", "contact_damping"), "damping_depth": ("m", "damping_depth")},
}
_MASS_KINDS = {"m1": "mass", "c1": "centre", "J1": "inertia", "m2": "mass", "J2": "inertia", "m_rod": "mass"}


def column(name: str, unit: str) -> str:
    """The column name of a field or metric: ``name`` and its unit token (``l1_m``, ``swing_deg``)."""
    token = UNIT_TOKENS.get(unit, unit.replace("*", "_").replace("/", "_").replace("^", ""))
    return f"{name}_{token}" if token else name


@dataclass(frozen=True)
class Field:
    """One numeric field: its ``name`` (see the module docstring), ``unit``, range ``kind``, ``path`` in
    the hand's table (or the design's, for ``section``), and the base design's ``value``."""

    name: str
    unit: str
    kind: str
    path: tuple
    section: str | None
    value: float

    @property
    def column(self) -> str:
        return column(self.name, self.unit)

    @property
    def bounds(self) -> tuple[float, float, bool]:
        return RANGES[self.kind]

    def check(self, x: float, what: str) -> None:
        """InputError (one line) unless ``x`` lies in the field's range."""
        low, high, low_in = self.bounds
        u = f" {self.unit}" if self.unit else ""
        if not math.isfinite(x) or x < low or (x == low and not low_in) or x > high:
            raise InputError(f"{what}: {self.name} must be {'>=' if low_in else '>'} {low:g}{u} and <= {high:g}{u}, "
                             f"got {x:g}{u}")


def hand_fields(design: Design, hand_name: str) -> dict[str, Field]:
    """Every numeric field of hand ``hand_name`` and of the design's sections, by name."""
    hand = design.hand(hand_name)
    table = hand.to_table()
    out: dict[str, Field] = {}

    def add(name, unit, kind, path, value, section=None):
        out[name] = Field(name, unit, kind, tuple(path), section, float(value))

    for p in hand.loop.parameters:
        length = any(p in v.length.coef for v in hand.loop.vectors)
        add(p, "m" if length else "rad", "length" if length else "angle", (p,), table[p])
    for i in (0, 1):
        add(f"stroke.{i}", "m", "position", ("stroke", i), table["stroke"][i])
    add("p1_start", "deg", "start_angle", ("p1_start",), table["p1_start"])
    add("p2_start", "deg", "start_angle", ("p2_start",), table["p2_start"])
    for k, (unit, _) in _MECHANICS.items():
        add(k, unit, _MASS_KINDS[k], (k,), table[k])
    for k in _PIN_KEYS:
        add(f"pin_radius.{k}", "m", "pin", ("pin_radius", k), table["pin_radius"][k])
    for k in ("bore", "rod"):
        add(f"cylinder.{k}", "m", "diameter", ("cylinder", k), table["cylinder"][k])
    for k, (unit, kind) in _CYLINDER_DRIVE.items():
        add(f"cylinder.{k}", unit, kind, ("cylinder", k), table["cylinder"][k])
    for k, (unit, kind) in _VALVE_KEYS.items():
        add(f"valve.{k}", unit, kind, ("valve", k), table["valve"][k])
    if "table1" in table:
        for k in _TABLE1_KEYS:
            unit = "m/s" if k.endswith("speed") else "s"
            add(f"table1.{k}", unit, "speed" if unit == "m/s" else "time", ("table1", k), table["table1"][k])
    flow = hand.flow
    add("pump_flow", "m^3/s", "flow", ("pump_flow",), table.get("pump_flow", flow if flow is not None else math.nan))
    if "claw" in table:
        claw = table["claw"]
        for i in (0, 1):
            add(f"claw.point.{i}", "m", "position", ("claw", "point", i), claw["point"][i])
            add(f"pipe_center.{i}", "m", "position", ("pipe_center", i), table["pipe_center"][i])
        add("claw.radius", "m", "claw_radius", ("claw", "radius"), claw["radius"])
        if claw["kind"] == "v_block":
            add("claw.bisector", "deg", "start_angle", ("claw", "bisector"), claw["bisector"])
            add("claw.half_angle", "deg", "half_angle", ("claw", "half_angle"), claw["half_angle"])
    sections = {"hydraulics": hand.hydraulics, "friction": hand.friction, "contact": hand.contact_settings}
    for section, spec in DESIGN_SECTIONS.items():
        obj = sections[section]
        if obj is None:
            continue
        for k, (unit, kind) in spec.items():
            add(f"{section}.{k}", unit, kind, (k,), getattr(obj, k), section)
    return out


def field_named(fields: Mapping[str, Field], name: str, option: str = "--vary") -> Field:
    """The field ``name``; InputError (one line, with the valid names) for any other."""
    f = fields.get(name)
    if f is None:
        close = [n for n in fields if n.split(".")[0] == str(name).split(".")[0]]
        hint = f" (fields of that table: {', '.join(close)})" if close else ""
        raise InputError(f"{option}: {shown(name)} is not a numeric field of the hand or design{hint}; numeric fields: "
                         + ", ".join(fields))
    if not math.isfinite(f.value):
        raise InputError(f"{option}: {name} has no value in the design to vary (give it in the design file)")
    return f


# --------------------------------------------------------------------------------------
# One row as a design
# --------------------------------------------------------------------------------------
#: How near (deg, m) a row's start angles and pipe centre must be to those the hand's own forms give
#: (``branch``, ``pipe_distance``) to be taken for them: the study solves them the same way.
_SAME_ANGLE_DEG, _SAME_POSITION_M = 1e-7, 1e-10


def _in_the_hands_forms(design: Design, hand_name: str, changes: dict) -> Design | None:
    """The row's design with the start angles and pipe centre left to the hand's ``branch`` and
    ``pipe_distance`` (where it gives them), if that design has the row's values; else None."""
    hand = design.hand(hand_name)
    drop = set()
    if not hand.start_given:
        drop |= {"p1_start", "p2_start"} & set(changes)
    if not hand.center_given and "pipe_center" in changes:
        drop.add("pipe_center")
    if not drop:
        return None
    try:
        trial = design.with_hand(hand_name, **{k: v for k, v in changes.items() if k not in drop})
    except PipeclampError:
        return None
    h = trial.hand(hand_name)
    if "p1_start" in drop and abs(h.p1_start_deg - changes["p1_start"]) > _SAME_ANGLE_DEG:
        return None
    if "p2_start" in drop and abs(h.p2_start_deg - changes["p2_start"]) > _SAME_ANGLE_DEG:
        return None
    if "pipe_center" in drop and (h.pipe_center is None or max(
            abs(a - b) for a, b in zip(h.pipe_center, changes["pipe_center"])) > _SAME_POSITION_M):
        return None
    return trial
def changes_of(fields: Mapping[str, Field], values: Mapping[str, float]) -> tuple[dict, dict]:
    """(``with_hand`` changes of the hand's table, changes of the design's sections) for field values."""
    hand: dict = {}
    design: dict = {}
    pairs: dict = {}
    for name, x in values.items():
        f = fields[name]
        x = float(x)
        if f.section is not None:
            design.setdefault(f.section, {})[f.path[0]] = x
            continue
        key = f.path[0]
        if key in ("stroke", "pipe_center"):
            pairs.setdefault(key, [fields[f"{key}.0"].value, fields[f"{key}.1"].value])[f.path[1]] = x
        elif key == "claw":
            claw = hand.setdefault("claw", {})
            if f.path[1] == "point":
                claw.setdefault("point", [fields["claw.point.0"].value, fields["claw.point.1"].value])[f.path[2]] = x
            else:
                claw[f.path[1]] = x
        elif len(f.path) == 2:
            hand.setdefault(key, {})[f.path[1]] = x
        else:
            hand[key] = x
    for key, pair in pairs.items():
        hand[key] = pair
    return hand, design


def row_design(design: Design, hand_name: str, fields: Mapping[str, Field], values: Mapping[str, float]) -> Design:
    """The design of one row: ``design`` with the fields ``values`` (name -> number) of hand ``hand_name``
    and of its sections changed, validated as a design file is (DesignError, one line, otherwise).

    ``values`` should hold the row's start angles and pipe centre (the study computes them, see the
    module docstring); without them ``with_hand`` solves the start angles again itself. A hand given
    by ``branch`` or ``pipe_distance`` keeps that form where the row's values are the ones it gives
    (a design file written from the row then survives an edit of its geometry, as the base design's).
    """
    hand_changes, design_changes = changes_of(fields, values)
    if "claw" in hand_changes:
        hand_changes["claw"] = {**design.hand(hand_name).claw.to_table(), **hand_changes["claw"]}
    out = _in_the_hands_forms(design, hand_name, hand_changes)
    if out is None:
        out = design.with_hand(hand_name, **hand_changes) if hand_changes else design
    if design_changes:
        data = tomllib.loads(out.to_toml())
        for section, entries in design_changes.items():
            data.setdefault(section, {}).update(entries)
        text = write_toml(data)
        source = f"{out.source} with " + ", ".join(f"{s}.{k}={v!r}" for s, e in design_changes.items() for k, v in e.items())
        out = parse_design(text, source)
    return out
