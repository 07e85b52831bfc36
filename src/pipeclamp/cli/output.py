"""What every command prints, in one place: the JSON keys (a number's key ends in its unit), the
deprecated names kept as aliases, the numbers a person reads (forces in kN, pressures in MPa) and
the line naming each file written (docs/conventions.md).

The JSON of each command is described by ``pipeclamp/schemas/<command>.schema.json``. The
library's own dictionaries (``Clamp.as_dict()``, ``OptimalMove.as_dict()``, ...) keep their names;
the command line renames them here, so that a command's JSON follows the convention whatever the
module that computed it.
"""

from __future__ import annotations

import math
import sys

#: The release through which the deprecated names stay (then they go).
ALIASES_UNTIL = "0.1"

# --- renames: old key -> new key (the old key stays after the new ones, as a deprecated alias) ------

CLAMP = {
    "pipe_od": "pipe_od_m", "s_contact": "s_contact_m", "phi1_contact": "phi1_contact_rad", "force": "cylinder_force_N",
    "pressure": "pressure_Pa", "normal_forces": "normal_forces_N", "clamp_force": "clamp_force_N",
    "transmission_angle": "transmission_angle_deg", "hold_axial": "grip_capacity_N",
    "hold_torque": "grip_torque_capacity_N_m", "clamp_force_newton_euler": "clamp_force_newton_euler_N",
    "arm_moment": "arm_moment_N_m", "reactions": "reactions_N", "toggle_distance": "toggle_distance_m",
    "line_force": "line_force_N", "stand_length": "stand_length_m", "pipe_weight": "pipe_weight_N",
    "holding_margin": "slip_margin", "safety_factor": "required_margin",
    "pressure_for_safety_factor": "required_pressure_Pa",
}
CLAMP_FACE = {"gap": "gap_m", "point": "point_m"}

SEA_STATE = {"height": "height_m", "stand_length": "stand_length_m", "margin": "required_margin", "pressure": "pressure_Pa"}
SEA_STATE_PIPE = {
    "pipe_od": "pipe_od_m", "mass": "pipe_mass_kg", "clamp_force": "clamp_force_N", "capacity": "grip_capacity_N",
    "min_margin": "min_slip_margin", "required_pressure": "required_pressure_Pa",
}
SEA_STATE_STATIC = {"axial": "axial_load_N", "in_plane": "in_plane_load_N", "demand": "load_N", "margin": "slip_margin"}
SEA_STATE_DYNAMIC = {
    "min_margin": "min_slip_margin", "time": "time_s", "axial": "axial_load_N", "in_plane": "in_plane_load_N",
    "demand": "load_N", "heave_accel": "heave_accel_m_per_s2",
}

OPTIMIZE = {"duration": "duration_s", "solve_time": "solve_time_s"}
OPTIMIZE_PHASE = {"start": "start_s", "end": "end_s"}
OPTIMIZE_DRIVE = {"pressure_max": "pressure_max_Pa"}
SEQUENCE = {"overlap": "overlap_s", "cycle_time": "cycle_time_s", "start": "start_s"}
#: A contact's summary (simulate, optimize): speeds per second as ``_per_s``.
CONTACT = {
    "pipe_od": "pipe_od_m", "s_contact": "s_contact_m", "arm_speed_at_contact_rad_s": "arm_speed_at_contact_rad_per_s",
    "piston_speed_at_contact_m_s": "piston_speed_at_contact_m_per_s", "end_arm_speed_rad_s": "end_arm_speed_rad_per_s",
}
SIMULATE_SUMMARY = {"moment_Nm": "moment_N_m", "peak_speed_m_s": "peak_speed_m_per_s"}
HANDS = {"natural_frequency_min_rad_s": "natural_frequency_min_rad_per_s"}
TABLE1 = {
    "extend_distance": "extend_distance_m", "retract_distance": "retract_distance_m", "stroke_length": "stroke_length_m",
    "difference": "difference_m", "rounding_tolerance": "rounding_tolerance_m", "extend_flow": "extend_flow_m3_per_s",
    "retract_flow": "retract_flow_m3_per_s",
}

#: Every deprecated name of a command's JSON and the name that replaced it (docs/conventions.md's table,
#: the schemas' ``deprecated`` properties).
DEPRECATED = {
    "clamp": {**CLAMP, **{f"faces[].{k}": v for k, v in CLAMP_FACE.items()}},
    "sea-state": {**SEA_STATE, **{f"pipes[].{k}": v for k, v in SEA_STATE_PIPE.items()},
                  **{f"pipes[].static.{k}": v for k, v in SEA_STATE_STATIC.items()},
                  **{f"pipes[].dynamic.{k}": v for k, v in SEA_STATE_DYNAMIC.items()}},
    "optimize": {**OPTIMIZE, **{f"phases[].{k}": v for k, v in OPTIMIZE_PHASE.items()},
                 **{f"contact.{k}": v for k, v in CONTACT.items() if k != "end_arm_speed_rad_s"},
                 **{f"drive.{k}": v for k, v in OPTIMIZE_DRIVE.items()},
                 "limits.force_max": "limits.force_max_N", "limits.force_min": "limits.force_min_N",
                 "limits.speed_max": "limits.speed_max_m_per_s", "limits.speed_min": "limits.speed_min_m_per_s",
                 "limits.accel_max": "limits.accel_max_m_per_s2",
                 "overlap": "overlap_s", "cycle_time": "cycle_time_s", "hands[].start": "start_s"},  # --sequence
    "simulate": {**{f"summary.{k}": v for k, v in SIMULATE_SUMMARY.items()},
                 **{f"summary.contact.{k}": v for k, v in CONTACT.items() if k not in ("pipe_od", "s_contact")}},
    "hands": {f"hands[].{k}": v for k, v in HANDS.items()},
    "equations": {f"table1[].{k}": v for k, v in TABLE1.items()},
}


def renamed(d: dict | None, names: dict, aliases: bool = True) -> dict | None:
    """``d`` with each key of ``names`` renamed in its place, and (``aliases``) the old key again at
    the end with the same value: a deprecated alias, kept through :data:`ALIASES_UNTIL`."""
    if d is None:
        return None
    out = {names.get(k, k): v for k, v in d.items()}
    if aliases:
        out.update({k: v for k, v in d.items() if k in names})
    return out


def clamp_json(d: dict) -> dict:
    """``clamp --json``: :meth:`Clamp.as_dict` with :meth:`Clamp.holding`, in the convention."""
    d = dict(d)
    d["faces"] = [renamed(f, CLAMP_FACE) for f in d["faces"]]
    return renamed(d, CLAMP)


def contact_json(c: dict | None) -> dict | None:
    return renamed(c, CONTACT)


def sea_state_json(top: dict, pipes: list) -> dict:
    """``sea-state --json``: the options, then per pipe (a :class:`SlipResult`) its grip and margins."""
    rows = []
    for r in pipes:
        d = r.as_dict()
        weight = r.pipe.weight(top["stand_length"])
        d = renamed(d, SEA_STATE_PIPE)
        out = {}
        for k, v in d.items():  # the weight beside the mass (clamp's pipe_weight_N)
            out[k] = v
            if k == "pipe_mass_kg":
                out["pipe_weight_N"] = weight
        out["static"] = renamed(d["static"], SEA_STATE_STATIC)
        out["dynamic"] = renamed(d["dynamic"], SEA_STATE_DYNAMIC)
        rows.append(out)
    return {**renamed(top, SEA_STATE), "pipes": rows}


def _limit_key(name: str, unit: str) -> str:
    return f"{name}_{unit.replace('/', '_per_').replace('^', '')}"


def optimize_json(d: dict) -> dict:
    """``optimize --json`` (one move): :meth:`OptimalMove.as_dict` in the convention; the limits as
    plain numbers, keys with their units (the ``{value, unit}`` objects stay as deprecated aliases)."""
    d = dict(d)
    unit = {"time": "s", "energy": "J", "jerk": "m^2/s^5", "mix": "1"}.get(d.get("objective_name"))
    out = {}
    for k, v in d.items():
        out[k] = v
        if k == "objective":
            out["objective_unit"] = unit
    limits = d["limits"]
    out["limits"] = {**{_limit_key(k, v["unit"]): v["value"] for k, v in limits.items()}, **limits}
    out["phases"] = [renamed(p, OPTIMIZE_PHASE) for p in d["phases"]]
    out["contact"] = contact_json(d["contact"])
    if "drive" in d:
        out["drive"] = renamed(d["drive"], OPTIMIZE_DRIVE)
    return renamed(out, OPTIMIZE)


def sequence_json(d: dict) -> dict:
    """``optimize --sequence --json``."""
    d = dict(d)
    d["hands"] = [renamed(optimize_json(h), SEQUENCE) for h in d["hands"]]
    return renamed(d, SEQUENCE)


def simulate_summary(sm: dict) -> dict:
    sm = dict(sm)
    if "contact" in sm:
        sm["contact"] = contact_json(sm["contact"])
    return renamed(sm, SIMULATE_SUMMARY)


def simulate_json(d: dict) -> dict:
    """``simulate --json`` (one run): the arrays as they are (the model's variables), the summary in
    the convention."""
    return {**d, "summary": simulate_summary(d["summary"])}


def hands_json(row: dict) -> dict:
    return renamed(row, HANDS)


def table1_json(t: dict) -> dict:
    return renamed(t, TABLE1)


# --- text: the numbers a person reads -------------------------------------------------------------

def kN(force: float) -> str:
    """A force as every command prints it: kN, four significant digits (JSON stays in N)."""
    return f"{force / 1e3:.4g} kN"


def MPa(pressure: float) -> str:
    """A pressure as every command prints it: MPa, four significant digits (JSON stays in Pa)."""
    return f"{pressure / 1e6:.4g} MPa"


#: SI units a person reads in larger units (the first factor of a compound unit: ``N/m`` -> ``kN/m``).
READABLE = {"N": ("kN", 1e3), "Pa": ("MPa", 1e6)}


def readable(value, unit: str):
    """``(value, unit)`` as text shows them: a force in kN, a pressure in MPa, and a compound unit
    that starts with one (``N/m``, ``N*m``, ``Pa/m``) scaled the same way; any other unit as given.
    ``value`` may be None (passed through)."""
    unit = unit or ""
    head = unit
    for sep in "/*_ ":
        head = head.split(sep, 1)[0]
    if head not in READABLE:
        return value, unit
    name, factor = READABLE[head]
    return (None if value is None else float(value) / factor), name + unit[len(head):]


def wrote(path, args) -> None:
    """The line naming a file written (``wrote master.png``), unless ``--quiet``; on standard error
    with ``--json`` (standard output holds the JSON alone)."""
    if getattr(args, "quiet", False):
        return
    from ..errors import printable

    print(f"wrote {printable(path)}", file=sys.stderr if getattr(args, "json", False) else sys.stdout)


def fmu_json(result, hand: str) -> dict:
    """``fmu --json``: what :func:`pipeclamp.fmu.export_fmu` wrote."""
    return {"hand": hand, "path": str(result.path), "fmi": result.fmi, "kind": result.kind, "drive": result.drive,
            "model_identifier": result.model_identifier, "binary": result.binary, "size_bytes": result.size,
            "seconds": {f"{k}_s": v for k, v in result.seconds.items()}}
