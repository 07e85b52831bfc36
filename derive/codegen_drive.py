"""The hydraulic drive in the generated C library: kernels and template context.

For every loop type the CasADi code generator writes four kernels of the drive (:mod:`.drive`):
the right-hand side with the bookkeeping outputs, its Jacobian (dense, row-major), the
feedforward (inverse) model and omega_h(s). ``templates/pipeclamp_drive.h.j2`` and
``templates/pipeclamp_drive.c.j2`` wrap them in the documented API ``pipeclamp_<loop>_drive_*``
(and ``pipeclamp_<hand>_drive_*`` with the design's parameters), with a fixed-step implicit
integrator; ``templates/example_drive.c.j2`` is a closed-loop example.
"""

from __future__ import annotations

import casadi as ca

from pipeclamp.drive.parameters import drive_parameter_vector
from pipeclamp.drive.plant import INTEGRALS, NEWTON_ITERATIONS

from .drive_io import AUX, INPUTS, STATES
from .writers import DesignText

#: Drive parameters that must be > 0 (the others >= 0, s_max > s_min); the C API checks them.
POSITIVE = {"A_bore", "A_annulus", "V0_bore", "V0_annulus", "beta", "p_s", "p_relief", "bandwidth", "zeta", "Q_rated",
            "dp_rated", "p_lam", "v_stribeck", "V_supply", "G_relief", "G_check", "k_stop", "v_stop",
            "tau_pump", "n_poly", "beta_line"}
#: Outputs of the feedforward and omega_h kernels, in order: (name, unit, meaning).
FEEDFORWARD_OUT = (
    ("u", "1", "valve command for the reference motion in steady flow, in [-1, 1]"),
    ("force", "N", "cylinder force the motion needs (equivalent model and seal friction)"),
    ("p_load", "Pa", "load pressure, force over bore area"),
    ("q_bore", "m^3/s", "flow the motion needs into the bore side"),
)
OMEGA_OUT = (
    ("omega_h", "rad/s", "hydraulic natural frequency"),
    ("m_eq", "kg", "equivalent mass at the rod"),
    ("dphi1_ds", "rad/m", "velocity ratio d(phi1)/ds"),
)


def _entries(rows):
    return [{"name": n, "upper": n.upper(), "unit": u, "meaning": m, "index": i} for i, (n, u, m) in enumerate(rows)]


def drive_loop_context(name: str, fns: dict, kernel_of) -> tuple[dict, list[ca.Function]]:
    """The template context of loop type ``name``'s drive and its C kernels, from its drive functions
    ``fns`` (``rhs``, ``jacobian``, ``omega_h``, ``feedforward`` and the parameter entries ``params``,
    as :func:`.drive.drive_functions` gives them); ``kernel_of(f)`` sizes a kernel."""
    rhs, jac, om, ff = fns["rhs"], fns["jacobian"], fns["omega_h"], fns["feedforward"]
    pre = f"pipeclamp_kernel_{name}_drive"
    n = len(STATES)
    x = ca.SX.sym("x", n)
    u, m = ca.SX.sym("u"), ca.SX.sym("moment")
    p = ca.SX.sym("params", len(fns["params"]))
    r = rhs(x, u, m, p)
    k_rhs = ca.Function(f"{pre}_rhs", [x, u, m, p], [r[0], ca.vertcat(*r[1:])], ["x", "u", "moment", "params"],
                        ["xdot", "aux"])
    a, b = jac(x, u, m, p)
    # dense and row-major: the column-major storage of the transpose
    k_jac = ca.Function(f"{pre}_jacobian", [x, u, m, p],
                        [ca.vec(ca.densify(a).T), ca.vec(ca.densify(b).T)], ["x", "u", "moment", "params"],
                        ["dxdot_dx", "dxdot_din"])
    s, v, acc = ca.SX.sym("s"), ca.SX.sym("sdot"), ca.SX.sym("sddot")
    k_ff = ca.Function(f"{pre}_feedforward", [s, v, acc, m, p], [ca.vertcat(*ff(s, v, acc, m, p))],
                       ["s", "sdot", "sddot", "moment", "params"], ["out"])
    k_om = ca.Function(f"{pre}_omega_h", [s, p], [ca.vertcat(*om(s, p))], ["s", "params"], ["out"])
    params = []
    for i, q in enumerate(fns["params"]):
        check, drive = "", q["source"] == "drive"
        if drive:
            check = "positive" if q["name"] in POSITIVE else ("" if q["name"] in ("s_min", "s_max") else "nonnegative")
        elif q["source"] == "hand" and q["name"] == "branch":
            check = "branch"
        elif q["unit"] in ("m", "kg", "kg*m^2"):
            check = "positive"
        if q["source"] == "geometry":  # the design's name and prose: text for the writers
            q = {**q, "name": DesignText(q["name"]), "meaning": DesignText(q["meaning"])}
        params.append({**q, "upper": q["name"].upper() if drive else None, "index": i, "check": check, "drive": drive})
    ctx = {
        "params": params,
        "n_params": len(params),
        "rhs": kernel_of(k_rhs),
        "jacobian": kernel_of(k_jac),
        "feedforward": kernel_of(k_ff),
        "omega_h": kernel_of(k_om),
        "s_min": next(q["index"] for q in params if q["drive"] and q["name"] == "s_min"),
        "s_max": next(q["index"] for q in params if q["drive"] and q["name"] == "s_max"),
    }
    return ctx, [k_rhs, k_jac, k_ff, k_om]


def drive_hand_context(hand, loop_ctx: dict, c_double) -> dict | None:
    """The design's drive parameters of ``hand`` (None for a hand without a hydraulic supply)."""
    if hand.hydraulics is None:
        return None
    values = drive_parameter_vector(hand, [(q["source"], str(q["name"])) for q in loop_ctx["params"]])
    return {"params": [{**q, "value": c_double(val)} for q, val in zip(loop_ctx["params"], values)]}


def drive_common_context() -> dict:
    """State, inputs, bookkeeping outputs and integrals of every loop's drive."""
    aux_names = [a[0] for a in AUX]
    integrals = [{"name": name, "upper": name.upper(), "aux": aux_names.index(k), "of": k,
                  "unit": "J" if k.startswith("power") else "m^3"}
                 for k, name in INTEGRALS.items()]
    return {
        "drive_states": _entries(STATES),
        "drive_inputs": _entries(INPUTS),
        "drive_aux": _entries(AUX),
        "drive_integrals": integrals,
        "drive_ff": _entries(FEEDFORWARD_OUT),
        "drive_omega": _entries(OMEGA_OUT),
        "drive_newton": NEWTON_ITERATIONS,
    }
