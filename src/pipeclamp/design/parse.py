"""Reading a design file: TOML to :class:`~.schema.Design`, every field checked as it is read.

Loading validates everything a later step relies on, so that an invalid design fails at once with
a one-line :class:`~pipeclamp.errors.DesignError` naming the hand and the field:

* missing or unknown fields, values of the wrong type or not finite;
* non-positive lengths, masses, inertias, pin radii, cylinder sizes;
* an arm inertia about the pivot below m1*c1**2 (parallel-axis theorem);
* a loop that does not close somewhere on the stroke;
* a dead point inside the stroke: the loop's Jacobian singular (the two unknown
  links aligned) or the velocity ratio dphi1/ds zero;
* start angles ``p1_start``/``p2_start`` that match no assembly branch at
  ``s = stroke[0]`` within 0.05 deg, or not the declared ``branch`` (``"open"``,
  ``"crossed"``, 1 or -1), which may be given in their place (:mod:`.validate`);
* the hydraulic drive's optional fields (``[hydraulics]`` bulk_modulus, relief_pressure,
  oil_density; a hand's ``valve`` table; the cylinder's dead volumes, leakage and seal
  friction): each a finite number in its range, with its default (:data:`~.schema.DRIVE_DEFAULTS`)
  when absent; relief above supply, laminar below rated pressure drop, breakaway at least Coulomb.
* a claw (``[hands.NAME.claw]``, optional) of an unknown kind or with fields out of range, without
  ``pipe_center`` (or ``pipe_distance``), on a loop without an arm pivoted on the frame, a
  ``pipe_center`` off the hand's symmetry line or not where ``pipe_distance`` puts it, or a claw
  that does not close on it as the rod extends; the ``[contact]`` section's coefficients out of range.
"""

from __future__ import annotations

import hashlib
import json
import math
import shlex
import tomllib
from dataclasses import replace
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

from ..contact.claw import KINDS as CLAW_KINDS, Claw, ContactSettings
from ..errors import DesignError, shown, shown_path
from ..loop import LoopSpec, check_name, parse_loop
from .schema import (_CYLINDER_DRIVE, _CYLINDER_KEYS, _HAND_FIXED, _HAND_LATER, _HAND_OPTIONAL, _MECHANICS, _PIN_KEYS,
                     _TABLE1_KEYS, _TOP_KEYS, _VALVE_KEYS, BRANCH_NAMES, BUILTIN_LOOPS, MAX_DESIGN_BYTES, MAX_HANDS,
                     MAX_LOOPS, MIN_STROKE, RANGES, Cylinder, Design, Friction, Hand, Hydraulics, PinRadii,
                     Table1Motion, Valve, _named, default_valve)
from .validate import Repairs, check_assembly, check_claw

def hand_from_json(text: str) -> Hand:
    """Rebuild (and validate again) a hand written by :meth:`Hand.to_json`; InputError (one line,
    naming the field) for text that is not such a JSON object."""
    from ..errors import InputError

    if isinstance(text, (bytes, bytearray)):
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise InputError(f"hand JSON: not valid UTF-8 (at byte {exc.start})") from None
    if not isinstance(text, str):
        raise InputError(f"hand JSON: expected the text Hand.to_json writes, got {type(text).__name__}")
    try:
        d = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"hand JSON: not valid JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})") from None
    except RecursionError:
        raise InputError("hand JSON: nested too deeply") from None
    if not isinstance(d, dict):
        raise InputError(f"hand JSON: expected an object with the fields name, hand, loop, got {type(d).__name__}")
    for key, kind in (("name", str), ("hand", dict), ("loop", dict)):
        if key not in d:
            raise InputError(f"hand JSON: missing field '{key}' (an object with the fields name, hand, loop)")
        if not isinstance(d[key], kind):
            raise InputError(f"hand JSON: field '{key}' must be {'text' if kind is str else 'an object'}, "
                             f"got {type(d[key]).__name__}")
    name, loop_name = d["name"], d["hand"].get("loop")
    if not isinstance(loop_name, str):
        raise InputError(f"hand JSON: field 'hand.loop' must be the loop type's name, got {shown(loop_name)}")
    loops = dict(BUILTIN_LOOPS)
    try:
        if loop_name not in loops:
            loops[loop_name] = parse_loop(loop_name, d["loop"])
        return parse_hand(name, d["hand"], loops)
    except DesignError as exc:  # a field of the hand or its loop type: the API's error for bad input
        raise InputError(f"hand JSON: {exc}") from None



def reference_design_text() -> str:
    """The embedded reference design, as TOML text."""
    return resources.files("pipeclamp").joinpath("data/reference.toml").read_text()


def read_design_file(path: str | Path) -> str:
    """The text of a design file: at most :data:`MAX_DESIGN_BYTES` bytes of UTF-8 (DesignError, one
    line, otherwise)."""
    from ..infile import read_text

    return read_text(path, "design file", MAX_DESIGN_BYTES, DesignError, "a design file")


def load_design(path: str | Path | None = None) -> Design:
    """Load and validate a design file; ``None`` loads the embedded reference design."""
    if path is None:
        return parse_design(reference_design_text(), "<reference design>")
    return parse_design(read_design_file(path), str(Path(path)))


def fix_hint(source: str) -> str:
    """How an error message names the design file in a command to run: the file's name (quoted for
    the shell) or ``FILE``."""
    if source.startswith("<"):
        return "FILE"
    quoted = shlex.quote(source)
    return quoted if quoted.isprintable() and len(quoted) <= 120 else "FILE"


def parse_design(text: str, source: str = "<string>") -> Design:
    """Parse and validate a design from TOML text."""
    return _parse_design(text, source)


def _parse_design(text: str, source: str, repairs: Repairs | None = None) -> Design:
    """:func:`parse_design`; with ``repairs``, stale derived fields mended (:class:`.validate.Repairs`)."""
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
    _no_unknown(hyd, {"supply_pressure", "return_pressure", "bulk_modulus", "relief_pressure", "oil_density",
                      "oil_viscosity", "supply", "supplies"}, "hydraulics")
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
    from ..cnames import check_clashes

    check_clashes(hands_table, loops)
    contact = _parse_contact(_table(data, "contact", "design", optional=True))
    hint = fix_hint(source)
    hands = {
        name: replace(parse_hand(name, table, loops, repairs, hint), friction=friction, hydraulics=hydraulics,
                      contact_settings=contact)
        for name, table in hands_table.items()
    }
    from ..supply.parse import check_hand_supply

    for h in hands.values():
        check_hand_supply(h.name, h.supply, h.pump_flow, hydraulics.supplies)
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    design = Design(MappingProxyType(hands), hydraulics, friction, MappingProxyType(loops), source, digest)
    return _named(design, design.name)


def parse_hand(name: str, t, loops: Mapping[str, LoopSpec], repairs: Repairs | None = None, hint: str = "FILE") -> Hand:
    """The hand ``name`` of a design file's table ``t``, validated (``loops``: the loop types by
    name; ``repairs``: stale derived fields to mend, see :class:`.validate.Repairs`; ``hint``: the
    file's name in the commands error messages suggest)."""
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
    later = _HAND_LATER - set(loop.parameters)  # a loop parameter of such a name stays a parameter
    allowed = _HAND_FIXED | later | set(loop.parameters)
    _no_unknown(t, allowed, w)
    by_branch = "branch" in later and "branch" in t
    for key in sorted(allowed - _HAND_OPTIONAL, key=lambda k: (k not in loop.parameters, k)):
        if key not in t:
            if key in ("p1_start", "p2_start"):
                other = "p2_start" if key == "p1_start" else "p1_start"
                if by_branch and other not in t:
                    continue  # solved on the branch
                if by_branch:
                    raise DesignError(f"{w}: missing field '{key}' (with branch, give both start angles or neither)")
                if "branch" in later:
                    raise DesignError(f"{w}: missing field '{key}' (or give the assembly branch in place of the start "
                                      'angles: branch = "open" or "crossed")')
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
    start_given = "p1_start" in t
    start = (_number(t, "p1_start", w, "deg", "start_angle"), _number(t, "p2_start", w, "deg", "start_angle")) \
        if start_given else None
    declared = _parse_branch(t, w) if by_branch else None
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
    height = _number(t, "height", w, "m", "height") if "height" in later and "height" in t else None
    from ..supply.parse import parse_lines

    lines = parse_lines(_table(t, "lines", w, optional=True), f"{w}.lines", (_number, _table, _no_unknown))
    supply_name = t.get("supply")
    if supply_name is not None and not isinstance(supply_name, str):
        raise DesignError(f"{w}.supply: expected the name of a supply of [hydraulics.supplies], got {shown(supply_name)}")
    branch, (p1s, p2s) = check_assembly(w, loop, geometry, (s0, s1), start, declared, repairs, hint)
    distance_key = "pipe_distance" if "pipe_distance" in later else None
    claw, center, distance = _parse_claw(w, t, loop, geometry, (s0, s1), branch, (p1s, p2s), distance_key, repairs,
                                         hint)
    return Hand(
        claw=claw,
        pipe_center=center,
        declared_branch=declared,
        start_given=start_given,
        pipe_distance=distance,
        center_given=center is None or "pipe_center" in t,
        pump_flow=pump_flow,
        height=height,
        lines=lines,
        supply=supply_name,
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
            "oil_density": ("kg/m^3", "density"), "oil_viscosity": ("Pa*s", "viscosity")}
    vals = _optional_numbers(hyd, spec, "hydraulics")
    relief = vals.get("relief_pressure")
    if relief is not None and relief <= supply:
        raise DesignError(f"hydraulics.relief_pressure: must be > supply_pressure = {supply:g} Pa, got {relief:g} Pa")
    from ..supply.parse import parse_supplies

    base = Hydraulics(supply, ret, **vals)
    default, named = parse_supplies(hyd, supply, base.relief_pressure, (_number, _table, _no_unknown))
    return replace(base, supply=default, supplies=named)


def _parse_cylinder_drive(cyl, where: str, bore: float, rod: float) -> Cylinder:
    vals = _optional_numbers(cyl, _CYLINDER_DRIVE, where)
    c = Cylinder(bore, rod, **vals)
    if c.seal_breakaway < c.seal_coulomb:
        raise DesignError(
            f"{where}.seal_breakaway: must be >= seal_coulomb = {c.seal_coulomb:g} N (the Stribeck rise), "
            f"got {c.seal_breakaway:g} N"
        )
    return c


def _parse_valve(t, where: str, cylinder: Cylinder) -> Valve:
    _no_unknown(t, set(_VALVE_KEYS), where)
    v = default_valve(cylinder, **_optional_numbers(t, _VALVE_KEYS, where))
    if v.laminar_pressure >= v.rated_pressure_drop:
        raise DesignError(
            f"{where}.laminar_pressure: must be below rated_pressure_drop = {v.rated_pressure_drop:g} Pa, "
            f"got {v.laminar_pressure:g} Pa"
        )
    return v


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


def _parse_claw(w: str, t, loop: LoopSpec, geometry, stroke, branch: int, start_deg, distance_key,
                repairs: Repairs | None = None, hint: str = "FILE"):
    """(claw, pipe centre, pipe_distance or None) of a hand table, checked against its linkage."""
    pipe = [k for k in ("pipe_center", distance_key) if k is not None and k in t]
    if "claw" not in t and not pipe:
        return None, None, None
    if not pipe:
        raise DesignError(f"{w}: a claw needs pipe_center = [x, y] (m, loop frame, on the hand's symmetry line) or "
                          "pipe_distance (m along that line from the foot of the arm's pivot on it)")
    if "claw" not in t:
        raise DesignError(f"{w}.{pipe[0]}: given without a claw; add [{w}.claw] or remove {pipe[0]}")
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
    center = _pair(t, "pipe_center", w) if "pipe_center" in t else None
    distance = _number(t, distance_key, w, "m", "position") if distance_key in pipe else None
    center = check_claw(w, claw, center, distance, loop, geometry, stroke, branch, start_deg, repairs, hint)
    return claw, center, distance


def _parse_branch(t, w: str) -> str | int:
    """The hand's ``branch``: "open", "crossed", 1 or -1."""
    v = t["branch"]
    if (isinstance(v, str) and v in BRANCH_NAMES) or (type(v) is int and v in (1, -1)):
        return v
    raise DesignError(f'{w}.branch: must be "open", "crossed", 1 or -1 (the assembly branch), got {shown(v)}')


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


