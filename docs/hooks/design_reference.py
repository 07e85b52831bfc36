"""The design-file reference page, generated from the parser and schema at every build.

Which fields each table takes, which of them are required, each number's unit and valid range, and
the value an optional field takes when left out are all asked of the code that reads a design file
(:mod:`pipeclamp.design.parse`, with the ranges and defaults of :mod:`pipeclamp.design.schema`):

* the fields of a table: from the message a field it does not know gets (``valid: ...``);
* required or optional: whether the design still loads with the field removed;
* unit and range: from the messages a string and a huge number get (``expected a finite number in
  UNIT``, ``must be > LOW UNIT and <= HIGH UNIT``);
* the default: the value the loaded design holds with the field removed (:meth:`Design.to_toml`).

Only the sentence saying what each field means is written here (:data:`MEANING`). A field the
parser takes without a sentence here fails the build, so the page cannot fall behind the code.
"""

from __future__ import annotations

import copy
import re
import tomllib

#: What each field means, by its place in the file (``NAME`` for any hand or loop type). The units,
#: ranges and defaults come from the parser; a rule for a default that depends on other fields
#: follows ``default:``.
MEANING = {
    "hydraulics": "the hydraulic circuit: the oil, the pressures and the supplies (each hand's own by default)",
    "friction": "the joint friction of the multibody model and of the static clamp with friction",
    "contact": "the claws' grip on the pipe and the simulated contact (optional)",
    "hands": "one table per hand, `[hands.NAME]`",
    "loops": "loop types of the design's own, `[loops.NAME]` (optional; `eq1` and `eq3` are built in)",
    "hydraulics.supply_pressure": "supply pressure at the valve",
    "hydraulics.return_pressure": "return (tank) pressure; below the supply pressure",
    "hydraulics.bulk_modulus": "effective bulk modulus of the oil, hoses and walls in series",
    "hydraulics.relief_pressure": "pressure at which each chamber's relief valve opens; above the supply pressure."
                                  " default: 1.1 times the supply pressure",
    "hydraulics.oil_density": "oil density",
    "hydraulics.oil_viscosity": "dynamic viscosity of the oil (the hoses' laminar loss)",
    "hydraulics.supply": "the supply of each hand: a pressure-compensated pump of its own (optional)",
    "hydraulics.supply.max_flow": "the pump's largest flow. default: the hand's pump_flow, else the flow its Table 1"
                                  " extend speed implies",
    "hydraulics.supply.compensator_pressure": "the pump compensator's set pressure. default: supply_pressure",
    "hydraulics.supply.time_constant": "the compensator's first-order response time",
    "hydraulics.supply.line_volume": "volume of the pressure line from the pump to the valve",
    "hydraulics.supply.accumulator": "optional gas accumulator on that line: `{ volume, precharge_pressure,"
                                     " polytropic_exponent }` (m^3, Pa, 1)",
    "hydraulics.supply.ideal": "`true`: an ideal source at supply_pressure instead (no flow limit)",
    "hydraulics.supply.relief_pressure": "the supply line's relief pressure",
    "hydraulics.supplies": "supplies that several hands share, `[hydraulics.supplies.NAME]` (each needs its max_flow)",
    "hands.NAME.supply": "the name of a shared supply of `[hydraulics.supplies]` that feeds this hand (in `capture` "
                         "its hands share one supply pressure, which drops when they move at once)",
    "hands.NAME.lines": "the hose from the valve block to each chamber (optional; without it the dead volumes"
                        " include the hoses)",
    "hands.NAME.lines.length": "hose length",
    "hands.NAME.lines.inner_diameter": "hose inner diameter",
    "hands.NAME.lines.bulk_modulus_effective": "the hose's oil in series with its wall",
    "hands.NAME.lines.wall_stiffness": "the empty hose's V dp/dV, in place of bulk_modulus_effective (neither: a"
                                       " rigid tube)",
    "hands.NAME.lines.fitting_loss": "loss coefficient of the hose's fittings (entry, exit, a bend)",
    "friction.static": "static friction coefficient of every joint",
    "friction.dynamic": "dynamic friction coefficient; at most the static one",
    "friction.stiction_velocity": "relative speed at which friction has reached its static value (rad/s for"
                                  " revolute joints, m/s for the rod guide)",
    "contact.friction": "grip friction coefficient between claws and pipe",
    "contact.stiffness": "stiffness of each simulated contact (ADAMS's IMPACT law)",
    "contact.damping": "damping of each simulated contact at full depth",
    "contact.damping_depth": "overlap at which the contact's damping is full",
    "hands.NAME.loop": "the loop type: `eq1` (master, positioning: paper Fig. 4, Eq. 1-2), `eq3` (adjusting:"
                       " Fig. 5, Eq. 3-4) or one of the design's `[loops]`",
    "hands.NAME.l1": "a loop parameter: every parameter the loop type names is a field of the hand (for `eq1`"
                     " and `eq3`: `l1`, `l2`, `l3`); m in a length, rad where it appears in angles only",
    "hands.NAME.stroke": "`[s_min, s_max]`, the piston-rod coordinate's range, m; at least 1e-6 m long",
    "hands.NAME.p1_start": "arm angle phi1 at `s = stroke[0]`, deg: picks the assembly branch (within 0.05 deg)."
                           " default: solved on `branch`",
    "hands.NAME.p2_start": "coupler angle phi2 at `s = stroke[0]`, deg. default: solved on `branch`",
    "hands.NAME.branch": "the assembly branch in place of the start angles: `\"open\"`, `\"crossed\"`, `1` or"
                         " `-1` (see [Design files](../design-files.md#the-assembly-start-angles-or-branch))",
    "hands.NAME.m1": "arm mass",
    "hands.NAME.c1": "arm's centre of mass from its pivot, along pivot to tip",
    "hands.NAME.J1": "arm inertia about its pivot; at least m1*c1^2",
    "hands.NAME.m2": "coupler mass",
    "hands.NAME.J2": "coupler inertia about its centre of mass",
    "hands.NAME.m_rod": "piston and rod mass, whole cylinder (the paper's m3)",
    "hands.NAME.pin_radius": "pin radii of the revolute joints: the friction arms",
    "hands.NAME.pin_radius.pivot": "pin radius of the arm's pivot on the frame",
    "hands.NAME.pin_radius.arm_coupler": "pin radius of the joint between arm and coupler",
    "hands.NAME.pin_radius.coupler_rod": "pin radius of the joint between coupler and rod",
    "hands.NAME.cylinder": "the hydraulic cylinder",
    "hands.NAME.cylinder.bore": "bore (piston) diameter",
    "hands.NAME.cylinder.rod": "rod diameter; below the bore",
    "hands.NAME.cylinder.dead_volume_bore": "oil volume of the bore side at its end of the stroke, hoses included",
    "hands.NAME.cylinder.dead_volume_annulus": "oil volume of the rod side at its end of the stroke, hoses included",
    "hands.NAME.cylinder.leakage": "laminar leakage across the piston, bore to annulus",
    "hands.NAME.cylinder.seal_coulomb": "Coulomb seal friction. default: 1000 N per m of seal circumference,"
                                        " pi*(bore + rod)",
    "hands.NAME.cylinder.seal_viscous": "viscous seal friction. default: 5000 N*s/m per m of seal circumference",
    "hands.NAME.cylinder.seal_breakaway": "seal friction at rest (the Stribeck rise); at least `seal_coulomb`."
                                          " default: 1.5 times `seal_coulomb`",
    "hands.NAME.cylinder.seal_stribeck_velocity": "speed over which the breakaway friction falls to Coulomb",
    "hands.NAME.valve": "the hand's critically centred 4/3 proportional valve (optional)",
    "hands.NAME.valve.bandwidth": "spool natural frequency (the -90 deg frequency)",
    "hands.NAME.valve.damping": "spool damping ratio",
    "hands.NAME.valve.rated_flow": "flow through one open edge at `rated_pressure_drop`. default: 0.1 m/s times"
                                   " the bore area",
    "hands.NAME.valve.rated_pressure_drop": "pressure drop per edge at which `rated_flow` passes",
    "hands.NAME.valve.laminar_pressure": "below this drop an edge's flow turns laminar; below `rated_pressure_drop`",
    "hands.NAME.valve.center_leakage": "laminar leakage of each edge",
    "hands.NAME.table1": "the paper's Table 1 piston motion (optional)",
    "hands.NAME.table1.extend_speed": "piston speed while extending",
    "hands.NAME.table1.extend_time": "time of the extension",
    "hands.NAME.table1.retract_speed": "piston speed while retracting",
    "hands.NAME.table1.retract_time": "time of the retraction",
    "hands.NAME.height": "the hand's height below the elevator that holds the stand (`pipeclamp capture`)",
    "hands.NAME.pump_flow": "flow of the pressure-compensated pump that feeds the hand's valve. default: the flow"
                            " Table 1's extend speed implies",
    "hands.NAME.pipe_center": "`[x, y]`, the pipe's centre in the loop's frame, m, on the hand's symmetry line",
    "hands.NAME.pipe_distance": "the pipe's centre as a distance along the symmetry line from the foot of the arm's"
                                " pivot on it, in place of `pipe_center`",
    "hands.NAME.claw": "the claw's contact feature, fixed on the arm, in the arm frame (optional)",
    "hands.NAME.claw.kind": "`\"pad\"`, `\"roller\"` or `\"v_block\"`",
    "hands.NAME.claw.point": "`[x, y]`, m, arm frame: the pad's contact point, the roller's centre, the V's apex",
    "hands.NAME.claw.radius": "roller or rounded-pad radius (a roller needs one above 0; a V-block has none)",
    "hands.NAME.claw.bisector": "direction in which the V opens, arm frame (v_block only)",
    "hands.NAME.claw.half_angle": "angle between each face and the bisector, below 90 deg (v_block only)",
    "loops.NAME.description": "one line of text describing the loop type",
    "loops.NAME.equation": "the loop's equation as text, for the reports",
    "loops.NAME.vectors": "the loop's vectors, whose signed sum is zero (3 to 12)",
    "loops.NAME.vectors[].name": "the vector's name (`arm`, `coupler`, `rod` name the links the models need)",
    "loops.NAME.vectors[].length": "a linear expression in `s` and the hand's parameters",
    "loops.NAME.vectors[].angle": "a linear expression in the unknowns `p1`, `p2` (rad), the parameters and `pi`",
    "loops.NAME.vectors[].sign": "`1` or `-1`, the vector's sign in the sum",
}

#: Fields required in some designs only: when (in words), and the edit of the reference design
#: without the field that must load (the build checks that it does).
CONDITIONAL = {
    "hands.NAME.p1_start": ("unless `branch`", lambda h: (h.pop("p1_start"), h.pop("p2_start"),
                                                         h.update(branch="crossed"))),
    "hands.NAME.p2_start": ("unless `branch`", lambda h: (h.pop("p1_start"), h.pop("p2_start"),
                                                         h.update(branch="crossed"))),
    "hands.NAME.claw": ("no", lambda h: (h.pop("claw"), h.pop("pipe_center"))),
    "hands.NAME.pipe_center": ("with a claw, unless `pipe_distance`",
                               lambda h: h.update(pipe_distance=h.pop("pipe_center")[0])),
    "hands.NAME.claw.bisector": ("for a `v_block`", lambda h: h.update(claw={"kind": "pad", "point": h["claw"]["point"]})),
    "hands.NAME.claw.half_angle": ("for a `v_block`", lambda h: h.update(claw={"kind": "pad", "point": h["claw"]["point"]})),
}
#: The order of the sections on the page (a file's usual order).
ORDER = ("hydraulics", "friction", "contact", "hands", "loops")

_PROBE = "zz_not_a_field"


def _parse(data: dict):
    from pipeclamp.design.parse import parse_design
    from pipeclamp.design.schema import write_toml
    from pipeclamp.errors import DesignError

    try:
        return parse_design(write_toml(data), "<probe>"), None
    except DesignError as exc:
        return None, str(exc)


def _get(data: dict, path: list[str]):
    for k in path:
        data = data[k]
    return data


def _base() -> dict:
    """The reference design with its master hand alone (it has every kind of field: a V-block claw)."""
    from pipeclamp.design.parse import reference_design_text

    data = tomllib.loads(reference_design_text())
    data["hands"] = {"master": data["hands"]["master"]}
    for table in ("valve",):
        data["hands"]["master"].setdefault(table, {})
    return data


def _valid_fields(data: dict, path: list[str]) -> list[str]:
    probe = copy.deepcopy(data)
    _get(probe, path)[_PROBE] = {"x": 1.0}
    _, msg = _parse(probe)
    m = re.search(r"\(valid: ([^)]*)\)", msg or "")
    if not m:
        raise RuntimeError(f"design reference: {'.'.join(path) or 'the design'} names no valid fields ({msg})")
    return [f.strip() for f in m.group(1).split(",")]


def _number_facts(data: dict, path: list[str], key: str):
    """(unit, range) of a number field, from the parser's messages; None where it is no number."""
    probe = copy.deepcopy(data)
    _get(probe, path)[key] = "x"
    _, msg = _parse(probe)
    m = re.search(r"expected a finite number(?: in (\S+))?, got", msg or "")
    if not m:
        return None
    unit = m.group(1) or ""
    probe = copy.deepcopy(data)
    _get(probe, path)[key] = 1e300
    _, msg = _parse(probe)
    r = re.search(r"must be (.*?), got", msg or "")
    return unit, (r.group(1) if r else "")


def _default(data: dict, path: list[str], key: str):
    """(optional, the value the design holds without the field) of a field."""
    probe = copy.deepcopy(data)
    table = _get(probe, path)
    table.pop(key, None)  # (a field the reference does not give is optional: its default is what loads)
    design, msg = _parse(probe)
    if design is None:
        return False, None
    return True, _resolved(design, path, key)


def _resolved(design, path: list[str], key: str):
    hand = design.hand("master")
    if path == ["contact"]:
        return getattr(hand.contact_settings, key)
    out = tomllib.loads(design.to_toml())
    try:
        return _get(out, path)[key]
    except (KeyError, TypeError):
        return None


def _shown(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"`{value:g}`"
    return f"`{value}`"


def _generic(path: list[str], key: str) -> str:
    parts = ["NAME" if (i == 1 and p in ("master",)) else p for i, p in enumerate(path)]
    return ".".join([*parts, key])


def fields() -> list[dict]:
    """Every field of a design file: its place, whether required, unit, range, default, meaning."""
    from pipeclamp.design.schema import BUILTIN_LOOPS

    data = _base()
    hand = data["hands"]["master"]
    loop_params = set(BUILTIN_LOOPS[hand["loop"]].parameters)
    rows, seen = [], set()

    def ordered(path: list[str]) -> list[str]:
        given = list(_get(data, path))
        return sorted(_valid_fields(data, path), key=lambda k: (k not in given, given.index(k) if k in given else 0, k))

    def table(path: list[str]):
        for key in ordered(path):
            generic = _generic(path, key)
            if path == ["hands", "master"] and key in loop_params:
                if key != sorted(loop_params)[0]:
                    continue  # the loop's parameters: one row for them all
            given = key in _get(data, path)
            value = _get(data, path).get(key)
            sub = isinstance(value, dict) or (not given and key in ("valve",))
            if key in ("hands", "loops"):
                rows.append(dict(field=key, required=key == "hands", unit="", range="", default="", table=True))
                seen.add(key)
                continue
            if sub:
                optional, _ = _default(data, path, key) if given else (True, None)
                rows.append(dict(field=generic, required=not optional, unit="", range="", default="", table=True))
                seen.add(generic)
                table([*path, key])
                continue
            facts = _number_facts(data, path, key)
            optional, default = _default(data, path, key)
            unit, rng = facts if facts else ("", "")
            rows.append(dict(field=generic, required=not optional, unit=unit, range=rng,
                             default=_shown(default) if optional else "", table=False))
            seen.add(generic)

    for top in sorted(_valid_fields(data, []), key=lambda k: ORDER.index(k) if k in ORDER else len(ORDER)):
        if top in ("hands", "loops"):
            rows.append(dict(field=top, required=top == "hands", unit="", range="", default="", table=True))
            seen.add(top)
            if top == "hands":
                table(["hands", "master"])
            continue
        optional = top == "contact" or _default(data, [], top)[0]
        rows.append(dict(field=top, required=not optional, unit="", range="", default="", table=True))
        seen.add(top)
        table([top])
    rows += _loop_rows(seen)
    for row in rows:
        if row["field"] in CONDITIONAL:
            text, edit = CONDITIONAL[row["field"]]
            probe = copy.deepcopy(data)
            edit(probe["hands"]["master"])
            if _parse(probe)[0] is None:
                raise RuntimeError(f"design reference: {row['field']} is said to be required {text!r}, "
                                   f"but the design does not load without it: {_parse(probe)[1]}")
            row["required"] = text
    missing = sorted(seen - set(MEANING))
    if missing:  # (a meaning of a field the parser no longer takes is left out of the page)
        raise RuntimeError(f"design reference: fields without a meaning in docs/hooks/design_reference.py: {missing}")
    for row in rows:
        row["meaning"] = MEANING[row["field"]]
    return rows


def _loop_rows(seen: set) -> list[dict]:
    """The fields of a loop type of a design's own, from the loop parser's messages."""
    from pipeclamp.errors import DesignError
    from pipeclamp.loop import parse_loop

    def valid(table) -> list[str]:
        try:
            parse_loop("probe", table)
        except DesignError as exc:
            m = re.search(r"\(valid: ([^)]*)\)", str(exc))
            if m:
                return [f.strip() for f in m.group(1).split(",")]
            raise RuntimeError(f"design reference: a loop names no valid fields ({exc})") from None
        raise RuntimeError("design reference: a loop with an unknown field was accepted")

    vec = {"name": "arm", "length": "l1", "angle": "p1"}
    rows = []
    for key in valid({"vectors": [vec] * 3, _PROBE: 1}):
        rows.append(dict(field=f"loops.NAME.{key}", required=key == "vectors", unit="", range="", default="",
                         table=False))
        seen.add(f"loops.NAME.{key}")
    for key in valid({"vectors": [{**vec, _PROBE: 1}] * 3}):
        rows.append(dict(field=f"loops.NAME.vectors[].{key}", required=key in ("length", "angle"), unit="", range="",
                         default="`1`" if key == "sign" else "", table=False))
        seen.add(f"loops.NAME.vectors[].{key}")
    return rows


def markdown() -> str:
    """The page: a section per table of the file, a row per field."""
    lines = [
        "# Design-file reference",
        "",
        "Every field of a design file (TOML), generated at each build of this site from the code that reads the "
        "file (`pipeclamp.design.parse`, with the ranges and defaults of `pipeclamp.design.schema`): which fields a "
        "table takes, which are required, each number's unit and valid range, and the value an optional field takes "
        "when left out (for the reference design's master hand, where it depends on other fields). `NAME` stands for "
        "a hand's or a loop type's name. How the fields fit together (the assembly branch, the claw, loops of your "
        "own, `pipeclamp design fix`) is in [Design files](../design-files.md).",
        "",
    ]
    rows = fields()
    groups: dict[str, list] = {}
    about: dict[str, dict] = {}
    for r in rows:
        if r["table"]:
            key = {"hands": "hands.NAME", "loops": "loops.NAME"}.get(r["field"], r["field"])
            about[key] = r
            groups.setdefault(key, [])
            continue
        parent, _, name = r["field"].rpartition(".")
        if parent == "loops.NAME" and name == "vectors":
            about["loops.NAME.vectors[]"] = r
        groups.setdefault(parent, []).append(r)
    for group, members in groups.items():
        head = about.get(group)
        required = ""
        if head is not None:
            req = head["required"]
            required = req if isinstance(req, str) else ("required" if req else "optional")
        meaning = head["meaning"] if head else ""
        if required and "(optional" not in meaning:
            meaning += f" ({required})"
        lines += [f"## `[{group}]`", "", meaning, ""]
        if not members:
            continue
        lines += ["| field | required | unit | valid range | default | meaning |", "|---|---|---|---|---|---|"]
        for r in members:
            key = r["field"].rpartition(".")[2]
            name = "`l1`, `l2`, ... (the loop's parameters)" if r["field"] == "hands.NAME.l1" else f"`{key}`"
            req = r["required"] if isinstance(r["required"], str) else ("yes" if r["required"] else "no")
            rng = r["range"].replace(f" {r['unit']}", "") if r["unit"] else r["range"]
            lines.append(f"| {name} | {req} | {r['unit']} | {rng} | {r['default']} | {r['meaning']} |")
        lines.append("")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(markdown())
