"""The generated CasADi functions and their manifest.

Into an output folder (:class:`pipeclamp.outdir.OutputFolder`):

* ``manifest.json``: derive version, SymPy/CasADi versions, the design's digest,
  and for every loop type its digest, the function files, and the order, unit
  and meaning (and, for parameters, the source) of every input, parameter and output;
* ``casadi/<loop>_<role>.casadi``: serialized CasADi Functions ``<loop>_state``
  (inputs s, sdot, sddot, moment, params; outputs phi1 ... force_paper) and its
  roles (position, velocity, ...), the multibody model, and each hand's specialized
  function ``<hand>_full``.
* ``casadi/<loop>_drive*.casadi``, ``casadi/<loop>_omega_h.casadi``: the hydraulic drive
  (:mod:`.drive`): right-hand side, its Jacobian, the feedforward and omega_h(s).
"""

from __future__ import annotations

import json
import os

import casadi as ca

from pipeclamp.design import Design
from pipeclamp.loop import LoopSpec

from . import DERIVE_VERSION
from .artifacts import entry_files, tool_versions

MANIFEST = "manifest.json"


def _io(entries) -> list[dict]:
    return [{"name": str(sym), "unit": unit, "meaning": meaning} for sym, unit, meaning in entries]


#: The role functions of every loop type: (inputs besides params, outputs).
ROLES = {
    "state": (("s", "sdot", "sddot", "moment"), None),
    "position": (("s",), ("phi1", "phi2")),
    "velocity": (("s", "sdot"), ("dphi1", "dphi2")),
    "acceleration": (("s", "sdot", "sddot"), ("ddphi1", "ddphi2")),
    "ratio": (("s",), ("dphi1_ds", "d2phi1_ds2", "dphi2_ds", "d2phi2_ds2")),
    "force": (("s", "sdot", "sddot", "moment"), ("force", "force_paper")),
}


def role_function(full: ca.Function, prog, role: str, name: str) -> ca.Function:
    """The function of one role (position, velocity, ...) cut from the full state function."""
    inputs, outputs = ROLES[role]
    names = [n for n, _, _, _ in prog.outputs]
    outputs = outputs or tuple(names)
    syms = {n: ca.SX.sym(n) for n in inputs}
    p = ca.SX.sym("params", len(prog.params))
    args = [syms.get(str(sym), ca.SX(0)) for sym, _, _ in prog.inputs] + [p]
    res = full(*args)
    return ca.Function(name, [syms[n] for n in inputs] + [p], [res[names.index(o)] for o in outputs],
                       list(inputs) + ["params"], list(outputs))


def write_loop_functions(spec: LoopSpec, out, prefix: str = "") -> dict:
    """Derive ``spec`` (SymPy), write its CasADi functions under ``<prefix>casadi/`` and return its
    manifest entry: the state function and its roles, the multibody model, the hydraulic drive,
    and for the code generators the sweep program, the specialization template and the planner's
    coefficients (:func:`write_derive_functions`). ``out`` has ``write(rel, data)``."""
    from .casadi_export import program_to_function
    from .state_program import loop_program

    prog = loop_program(spec)
    full = program_to_function(prog)
    roles = {}
    for role in ROLES:
        fn = full if role == "state" else role_function(full, prog, role, f"{spec.name}_{role}")
        rel = f"casadi/{fn.name()}.casadi"
        out.write(prefix + rel, fn.serialize().encode())
        roles[role] = {
            "function": fn.name(),
            "file": rel,
            "inputs": [fn.name_in(i) for i in range(fn.n_in())],
            "outputs": [fn.name_out(i) for i in range(fn.n_out())],
        }
    entry_mb = None
    try:
        from .multibody import MultibodyError, multibody_program

        mb = multibody_program(spec)
    except MultibodyError as exc:
        entry_mb = {"unavailable": str(exc)}
    else:
        fn = program_to_function(mb)
        rel = f"casadi/{fn.name()}.casadi"
        out.write(prefix + rel, fn.serialize().encode())
        entry_mb = {
            "function": fn.name(),
            "file": rel,
            "inputs": [fn.name_in(i) for i in range(fn.n_in())],
            "params": mb.parameter_entries(),
            "outputs": [{"name": n, "unit": u, "meaning": m} for n, _, u, m in mb.outputs],
        }
    entry_drive = write_drive_functions(spec, out, prefix)
    return {
        "digest": spec.digest,
        "description": spec.description,
        "multibody": entry_mb,
        "drive": entry_drive,
        "derive": write_derive_functions(spec, out, prefix),
        "function": roles["state"]["function"],
        "file": roles["state"]["file"],
        "roles": roles,
        "inputs": _io(prog.inputs) + [{"name": "params", "unit": "", "meaning": "parameter vector, order below"}],
        "params": prog.parameter_entries(),
        "outputs": [{"name": n, "unit": u, "meaning": m} for n, _, u, m in prog.outputs],
        "loop": json.loads(spec.source) if spec.source else {},
    }


def write_derive_functions(spec: LoopSpec, out, prefix: str = "") -> dict:
    """The functions the code generators build on, so that they need no SymPy for a design:
    ``special`` (the template of a hand's specialized functions, :func:`.specialize.special_program`),
    ``sweep`` (the sweep program, :mod:`.sweep`) and ``planner`` (the planner's coefficients m_eq, c,
    k_M of (g0, g1, J1, m_rod), and as C expressions, :mod:`.planner`)."""
    from pipeclamp.design import CLAWS

    from .casadi_export import program_to_function
    from .planner import coefficient_function, coefficients_c, HAND_J1, HAND_M_ROD
    from .specialize import special_program
    from .sweep import sweep_program

    entry = {}
    special = special_program(spec, CLAWS)
    for role, prog in (("special", special), ("sweep", sweep_program(spec))):
        fn = program_to_function(prog, f"{spec.name}_{role}")
        rel = f"casadi/{fn.name()}.casadi"
        out.write(prefix + rel, fn.serialize().encode())
        entry[role] = {"function": fn.name(), "file": rel, "params": prog.parameter_entries(),
                       "outputs": [fn.name_out(i) for i in range(fn.n_out())]}
    coef = coefficient_function(CLAWS, f"{spec.name}_planner_coefficients")
    rel = f"casadi/{coef.name()}.casadi"
    out.write(prefix + rel, coef.serialize().encode())
    names = [e["name"] if e["source"] == "hand" else None for e in special.parameter_entries()]
    entry["planner"] = {
        "function": coef.name(), "file": rel, "claws": CLAWS,
        "loop_c": coefficients_c(CLAWS, f"params[{names.index('J1')}]", f"params[{names.index('m_rod')}]"),
        "hand_c": coefficients_c(CLAWS, HAND_J1, HAND_M_ROD),
    }
    return entry


def write_drive_functions(spec: LoopSpec, out, prefix: str = "") -> dict:
    """The hydraulic drive's functions of ``spec`` (:mod:`.drive`) under ``<prefix>casadi/``; their manifest entry."""
    from .drive import drive_entry

    def write(fn: ca.Function) -> str:
        rel = f"casadi/{fn.name()}.casadi"
        out.write(prefix + rel, fn.serialize().encode())
        return rel

    return drive_entry(spec, write)


def manifest_header(design: Design | None) -> dict:
    sympy_version, casadi_version = tool_versions()
    return {
        "generator": f"pipeclamp_derive {DERIVE_VERSION}",
        "sympy": sympy_version,
        "casadi": casadi_version,
        "design": None if design is None else {"source": os.path.basename(design.source), "digest": design.digest},
        "note": "Generated by `pipeclamp derive`; do not edit. Regenerate after changing the design or derive/.",
    }


def write_casadi(loops, out, design: Design | None = None, prefix: str = "") -> dict:
    """Write the functions of the loop types' artifacts ``loops`` (:class:`.artifacts.LoopArtifact`,
    each entry with its key) and, given a design, its hands' specialized functions, and the manifest;
    return the manifest."""
    manifest = manifest_header(design)
    manifest["loops"] = {}
    for art in loops:
        entry = art.entry
        for rel in entry_files(entry):
            out.write(prefix + rel, (art.folder / rel).read_bytes())
        manifest["loops"][art.spec.name] = {**entry, "key": art.key}
    if design is not None:
        manifest["hands"] = write_hand_functions(design, {a.spec.name: a for a in loops}, out, prefix)
    out.write(prefix + MANIFEST, (json.dumps(manifest, indent=2, sort_keys=True) + "\n").encode())
    return manifest


def write_hand_functions(design: Design, loops, out, prefix: str = "") -> dict:
    """Specialized CasADi functions of every hand (constants baked in): ``casadi/<hand>_full.casadi``."""
    from .specialize import FULL_OUT, hand_functions

    entries = {}
    for h in design:
        art = loops[h.loop.name]
        special = art.entry["derive"]["special"]
        hf = hand_functions(h, art.function(special["file"]), special["params"], prefix="")
        rel = f"casadi/{hf.full.name()}.casadi"
        out.write(prefix + rel, hf.full.serialize().encode())
        entries[h.name] = {"function": hf.full.name(), "file": rel, "inputs": ["s", "sdot", "sddot", "moment"],
                           "outputs": {"out": list(FULL_OUT), "closure": "closure margin (>= 0 where the loop closes)"}}
    return entries
