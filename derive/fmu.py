"""The model inside a hand's Functional Mock-up Unit (issue 12), derived for any loop type.

An FMU (``pipeclamp fmu``) carries one hand as an ordinary differential equation
``dx/dt = f(x, in, params)`` with outputs ``y = g(x, in, params)``, in one of two forms:

* ``valve``: the hydraulic drive of :mod:`.drive` (state s, sdot, spool, spool_rate, p_supply,
  p_bore, p_annulus; inputs u, moment): ``f`` is the drive's generated right-hand side, unchanged;
* ``force``: the equivalent model (Eq. 9-11, whole hand) driven by the cylinder force (state s,
  sdot; inputs force, moment): ``sddot`` solved from the Lagrange derivation of
  :func:`.equivalent_model.whole_hand_force`, ``F_eq(g0, g1, sdot, sddot, M) = F + F_stop``, with the
  drive's end stops ``F_stop`` (Hunt-Crossley, ``k_stop d (1 + d'/v_stop)``, never pulling, on the
  overtravel d beyond s_min or s_max; the same as the valve drive's) and the kinematics evaluated at
  s clipped onto the stroke. Within the stroke it is the model ``pipeclamp simulate --drive force``
  integrates.

The outputs besides the states are the arm and coupler angles and rates (the loop's closed form,
Eq. 1-8, at s clipped onto the stroke, as ``pipeclamp simulate`` reports them), the cylinder force
(valve drive) and the rod's acceleration. The stroke ends are the end stops' smooth contact, not
state events: the model has no discontinuity an integrator must locate.

:func:`model_functions` gives the two CasADi functions the FMU's C is generated from: the model
``(x, in, params) -> (xdot, y)`` and its Jacobian ``d(xdot, y)/d(x, in)``, dense and row-major
(directional derivatives and the implicit integrators use it), with its structural sparsity (the
model description's dependencies).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import sympy as sp

from pipeclamp.loop import LoopSpec

from .casadi_export import program_to_function
from .drive import AUX, INPUTS, PARAMS, STATES, drive_functions, prune
from .equivalent_model import G0, G1, J1, M_ROD, MOMENT, SDDOT, SDOT, whole_hand_force
from .program import Program
from .symbolic_loop import SymbolicLoop

#: The two forms of the model, by the drive of ``pipeclamp fmu --drive``.
DRIVES = ("valve", "force")
#: The state of the force-driven model: (name, unit, meaning).
FORCE_STATES = STATES[:2]
#: The inputs of the force-driven model.
FORCE_INPUTS = (
    ("force", "N", "cylinder force of the whole hand, positive pushing the rod toward increasing s"),
    INPUTS[1],
)
#: The drive parameters the force-driven model uses (the end stops and the stroke).
FORCE_PARAMS = ("s_min", "s_max", "k_stop", "v_stop")
#: The outputs besides the states: (name, unit, meaning), per drive.
KINEMATIC_OUTPUTS = (
    ("phi1", "rad", "arm angle phi1 (as the loop defines it), at s clipped onto the stroke"),
    ("dphi1", "rad/s", "arm angular speed d(phi1)/dt"),
    ("phi2", "rad", "coupler angle phi2 (as the loop defines it), at s clipped onto the stroke"),
    ("dphi2", "rad/s", "coupler angular speed d(phi2)/dt"),
)
OUTPUTS = {
    "valve": KINEMATIC_OUTPUTS + (
        ("force", "N", "cylinder force p_bore*A_bore - p_annulus*A_annulus - F_seal, positive extending"),
        ("sddot", "m/s^2", "piston-rod acceleration"),
    ),
    "force": KINEMATIC_OUTPUTS + (("sddot", "m/s^2", "piston-rod acceleration"),),
}
#: The states that are outputs of the FMU as well (the others are local).
STATE_OUTPUTS = ("s", "sdot", "spool", "p_supply", "p_bore", "p_annulus")


def _sym(name: str) -> sp.Symbol:
    """A symbol of the drive's own (``drive.`` prefix: no design name can meet it), as in :mod:`.drive`."""
    return sp.Symbol(f"drive.{name}", real=True)


def force_program(spec: LoopSpec, claws: int = 2) -> Program:
    """The force-driven equivalent model (module docstring): outputs ``d_s``, ``d_sdot`` and ``sddot``."""
    kin = SymbolicLoop(spec).kinematics_program(f"{spec.name}_fmu_force")
    prog = Program(f"{spec.name}_fmu_force")
    prog.design_names = dict(kin.design_names)
    units = {n: (u, m) for n, u, m in PARAMS}
    p = {n: _sym(n) for n in FORCE_PARAMS}
    prog.params = list(kin.params) + [
        (J1, "kg*m^2", "arm inertia about its pivot, one claw (the paper's J1)"),
        (M_ROD, "kg", "piston and rod mass, whole cylinder (the paper's m3)"),
    ] + [(p[n], *units[n]) for n in FORCE_PARAMS]
    ins = {str(sym): sym for sym, _, _ in kin.inputs}
    s, v, moment = ins["s"], ins["sdot"], ins["moment"]
    force = _sym("force")
    prog.inputs = [(s, *FORCE_STATES[0][1:]), (v, *FORCE_STATES[1][1:]), (force, *FORCE_INPUTS[0][1:]),
                   (moment, *FORCE_INPUTS[1][1:])]
    # the loop's steps at s clipped onto the stroke (the end stops may push past it)
    s_k = prog.let("drive.s_kin", sp.Min(sp.Max(s, p["s_min"]), p["s_max"]))
    for sym, e in kin.steps:
        prog.steps.append((sym, e.subs(s, s_k)))
    step = {str(sym): sym for sym, _ in kin.steps}
    d_hi = prog.let("drive.stop_over_hi", sp.Max(s - p["s_max"], 0))
    d_lo = prog.let("drive.stop_over_lo", sp.Max(p["s_min"] - s, 0))
    k, v_stop = p["k_stop"], p["v_stop"]
    f_stop = prog.let("drive.F_stop", sp.Max(k * d_lo * (1 - v / v_stop), 0) - sp.Max(k * d_hi * (1 + v / v_stop), 0))
    # Eq. 9-11 for the whole hand, solved for the acceleration: F_eq(sddot) = F + F_stop
    f_eq = whole_hand_force(claws).subs({G0: step["dphi1_ds"], G1: step["d2phi1_ds2"], SDOT: v, MOMENT: moment})
    (acc,) = sp.solve(sp.Eq(f_eq, force + f_stop), SDDOT)
    sddot = prog.let("drive.sddot", acc)
    prog.output("d_s", v, "m/s", "time derivative of s")
    prog.output("d_sdot", sddot, "m/s^2", "time derivative of sdot")
    prog.output("sddot", sddot, "m/s^2", "piston-rod acceleration")
    return prune(prog)


def _entries(prog: Program) -> list[dict]:
    """Parameter entries with their sources; the drive's own (``drive.`` names) have the source ``drive``."""
    return [{**e, "name": e["name"].removeprefix("drive."), "source": "drive"} if e["name"].startswith("drive.") else e
            for e in prog.parameter_entries()]


@dataclass(frozen=True)
class ModelFunctions:
    """The FMU's model of one loop type and drive (see the module docstring)."""

    drive: str
    #: (x, in, params) -> (xdot, y)
    model: ca.Function
    #: (x, in, params) -> jac: d(xdot, y)/d(x, in), dense, row-major
    jacobian: ca.Function
    states: tuple
    inputs: tuple
    outputs: tuple
    #: the parameter entries (name, source, unit, meaning), in the order of ``params``
    params: list
    #: structural nonzeros of the Jacobian: for each row (xdot, then y), the columns (x, then in)
    sparsity: tuple


_CACHE: dict = {}


#: The outputs a pipe's contact adds (``pipeclamp fmu --pipe``).
CONTACT_OUTPUTS = (
    ("clamp_force", "N", "clamping force on the pipe: the normal forces of every face of both claws"),
    ("contact", "1", "1 where a claw touches the pipe (a face's overlap > 0), else 0"),
)


def model_functions(spec: LoopSpec, drive: str, claws: int = 2, contact=None) -> ModelFunctions:
    """The model and Jacobian kernels of the FMU of loop type ``spec`` with drive ``drive``; with a
    ``contact`` (:class:`pipeclamp.contact.dynamics.ContactModel` of a hand and a pipe), the claws press
    on that pipe (its geometry fixed in the kernels): its moment on each arm joins the moment input, and
    the outputs gain :data:`CONTACT_OUTPUTS`."""
    if contact is not None:
        return _model_functions(spec, drive, claws, contact)
    key = (spec.name, spec.digest, drive, claws)
    if key not in _CACHE:
        _CACHE[key] = _model_functions(spec, drive, claws)
    return _CACHE[key]


def _model_functions(spec: LoopSpec, drive: str, claws: int, contact=None) -> ModelFunctions:
    if drive not in DRIVES:
        raise ValueError(f"drive: must be one of {', '.join(DRIVES)}, got {drive!r}")
    kinematics = program_to_function(SymbolicLoop(spec).kinematics_program(f"{spec.name}_fmu_kinematics"))
    n_loop = kinematics.size1_in(kinematics.n_in() - 1)  # the loop's parameters: the first of the model's
    ct, moment_in = None, None
    if drive == "valve":
        fns = drive_functions(spec, claws)
        states, inputs, entries = STATES, INPUTS, fns["params"]
        x, inp = ca.SX.sym("x", len(states)), ca.SX.sym("in", len(inputs))
        p = ca.SX.sym("params", len(entries))
        moment_in = inp[1]
        if contact is not None:
            ct = contact.terms(x[0], x[1])
            moment_in = inp[1] + ct["moment"]
        res = fns["rhs"](x, inp[0], moment_in, p)
        aux = {a[0]: res[1 + i] for i, a in enumerate(AUX)}
        xdot, extra = res[0], [aux["force"], aux["sddot"]]
    else:
        prog = force_program(spec, claws)
        states, inputs, entries = FORCE_STATES, FORCE_INPUTS, _entries(prog)
        x, inp = ca.SX.sym("x", len(states)), ca.SX.sym("in", len(inputs))
        p = ca.SX.sym("params", len(entries))
        moment_in = inp[1]
        if contact is not None:
            ct = contact.terms(x[0], x[1])
            moment_in = inp[1] + ct["moment"]
        res = program_to_function(prog)(x[0], x[1], inp[0], moment_in, p)
        xdot, extra = ca.vertcat(res[0], res[1]), [res[2]]
    index = {(e["source"], e["name"]): i for i, e in enumerate(entries)}
    s_k = ca.fmin(ca.fmax(x[0], p[index[("drive", "s_min")]]), p[index[("drive", "s_max")]])
    sddot = extra[-1]
    kin = kinematics(s_k, x[1], sddot, moment_in, p[:n_loop])
    names = [kinematics.name_out(i) for i in range(kinematics.n_out())]
    outputs = OUTPUTS[drive]
    if ct is not None:
        touching = 0
        for g in ct["gap"]:
            touching = ca.fmax(touching, ca.if_else(g < 0, 1, 0))
        extra = [*extra, claws * sum(ct["normal"]), touching]
        outputs = outputs + CONTACT_OUTPUTS
    y = ca.vertcat(*[kin[names.index(n)] for n, _, _ in KINEMATIC_OUTPUTS], *extra)
    model = ca.Function("fmu_kernel_model", [x, inp, p], [xdot, y], ["x", "in", "params"], ["xdot", "y"])
    rows = ca.vertcat(xdot, y)
    jac = ca.jacobian(rows, ca.vertcat(x, inp))
    pattern = jac.sparsity()
    sparsity = tuple(tuple(sorted(c for r, c in zip(pattern.get_triplet()[0], pattern.get_triplet()[1]) if r == i))
                     for i in range(rows.numel()))
    jacobian = ca.Function("fmu_kernel_jacobian", [x, inp, p], [ca.vec(ca.densify(jac).T)], ["x", "in", "params"],
                           ["jac"])
    return ModelFunctions(drive, model, jacobian, tuple(states), tuple(inputs), outputs, list(entries), sparsity)
