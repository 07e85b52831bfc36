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
import sympy as sp

from pipeclamp.design import Design
from pipeclamp.loop import LoopSpec
from pipeclamp.outdir import OutputFolder

from . import DERIVE_VERSION
from .casadi_export import program_to_function
from .program import Program
from .state_program import loop_program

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


def role_function(full: ca.Function, prog: Program, role: str, name: str) -> ca.Function:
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


def write_loop_functions(spec: LoopSpec, out: OutputFolder, prefix: str = "") -> dict:
    """Derive ``spec``, write its CasADi functions under ``<prefix>casadi/`` and return its manifest entry."""
    prog = loop_program(spec)
    full = program_to_function(prog)
    units = {str(sym): (unit, meaning) for sym, unit, meaning in prog.inputs}
    units.update({n: (u, m) for n, _, u, m in prog.outputs})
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
        "function": roles["state"]["function"],
        "file": roles["state"]["file"],
        "roles": roles,
        "inputs": _io(prog.inputs) + [{"name": "params", "unit": "", "meaning": "parameter vector, order below"}],
        "params": prog.parameter_entries(),
        "outputs": [{"name": n, "unit": u, "meaning": m} for n, _, u, m in prog.outputs],
        "loop": json.loads(spec.source) if spec.source else {},
    }


def write_drive_functions(spec: LoopSpec, out: OutputFolder, prefix: str = "") -> dict:
    """The hydraulic drive's functions of ``spec`` (:mod:`.drive`) under ``<prefix>casadi/``; their manifest entry."""
    from .drive import drive_entry

    def write(fn: ca.Function) -> str:
        rel = f"casadi/{fn.name()}.casadi"
        out.write(prefix + rel, fn.serialize().encode())
        return rel

    return drive_entry(spec, write)


def manifest_header(design: Design | None) -> dict:
    return {
        "generator": f"pipeclamp_derive {DERIVE_VERSION}",
        "sympy": sp.__version__,
        "casadi": ca.__version__,
        "design": None if design is None else {"source": os.path.basename(design.source), "digest": design.digest},
        "note": "Generated by `pipeclamp derive`; do not edit. Regenerate after changing the design or derive/.",
    }


def write_casadi(specs, out: OutputFolder, design: Design | None = None, prefix: str = "") -> dict:
    """Derive and write the functions of the loop types ``specs`` (and, given a design, its hands'
    specialized functions), and the manifest; return the manifest."""
    manifest = manifest_header(design)
    manifest["loops"] = {spec.name: write_loop_functions(spec, out, prefix) for spec in specs}
    if design is not None:
        manifest["hands"] = write_hand_functions(design, out, prefix)
    out.write(prefix + MANIFEST, (json.dumps(manifest, indent=2, sort_keys=True) + "\n").encode())
    return manifest


def write_hand_functions(design: Design, out: OutputFolder, prefix: str = "") -> dict:
    """Specialized CasADi functions of every hand (constants baked in): ``casadi/<hand>_full.casadi``."""
    from .specialize import FULL_OUT, hand_functions

    entries = {}
    for h in design:
        hf = hand_functions(h, prefix="")
        rel = f"casadi/{hf.full.name()}.casadi"
        out.write(prefix + rel, hf.full.serialize().encode())
        entries[h.name] = {"function": hf.full.name(), "file": rel, "inputs": ["s", "sdot", "sddot", "moment"],
                           "outputs": {"out": list(FULL_OUT), "closure": "closure margin (>= 0 where the loop closes)"}}
    return entries
