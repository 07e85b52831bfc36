"""The design sweep's batch entries in the generated C library: kernels and template context.

For every loop type the CasADi code generator writes three kernels of the sweep (:mod:`.sweep`):
``pipeclamp_kernel_<loop>_sweep_point`` (dphi1/ds, the links' angle, the closure factors at one
s), ``pipeclamp_kernel_<loop>_sweep_link`` (the links' angle alone) and
``pipeclamp_kernel_<loop>_sweep_force`` (the cylinder force at one piston state).
``templates/pipeclamp_sweep.h.j2`` and ``templates/pipeclamp_sweep.c.j2`` wrap them in the batch
entries ``pipeclamp_<loop>_sweep`` (many designs' parameter rows times a stroke grid and a
profile in one call), ``pipeclamp_<loop>_sweep_points`` (the kinematics of many designs at points
of their own) and ``pipeclamp_<loop>_sweep_omega_h`` (each design's lowest hydraulic natural
frequency over its stroke).
"""

from __future__ import annotations

import casadi as ca

from .sweep_io import FORCE_OUT, POINT_OUT

#: The outputs of ``pipeclamp_<loop>_sweep`` per design, in order: (name, unit, meaning).
SWEEP_OUT = (
    ("swing", "rad", "|phi1(s_max) - phi1(s_min)|, the arm's swing over the stroke"),
    ("phi1_start", "rad", "phi1 at s_min"),
    ("phi1_end", "rad", "phi1 at s_max"),
    ("transmission", "rad", "least transmission angle over the stroke, folded into [0, pi/2] (the angle between the "
                            "links of unknown angle; 0 at a dead point)"),
    ("transmission_at", "m", "s where it is least (grid minimum refined by golden-section search)"),
    ("singularity", "1", "least |sine| of the angle between the links on the grid and at the closure factors' "
                         "vertices"),
    ("ratio_min", "rad/m", "least dphi1/ds on the grid"),
    ("ratio_max", "rad/m", "largest dphi1/ds on the grid"),
    ("peak_force", "N", "largest |force| over the design's profile samples (0 without a profile)"),
    ("peak_force_at", "1", "index of that sample in the design's profile"),
    ("phi2_start", "rad", "phi2 at s_min"),
    ("phi2_end", "rad", "phi2 at s_max"),
)
#: Reason codes of ``pipeclamp_<loop>_sweep`` (reason[i]), in order of precedence: (macro, meaning).
REASONS = (
    ("OK", "the design assembles: the loop closes over the whole stroke, no dead point, dphi1/ds keeps its sign"),
    ("PARAM", "a parameter or stroke end is not finite, the branch is not +1 or -1, a length, mass or inertia is "
              "not positive, or s_max <= s_min"),
    ("NO_CLOSURE", "the loop does not close somewhere on the stroke (exactly: a closure factor is negative)"),
    ("DEAD_POINT", "the links of unknown angle come within PIPECLAMP_SWEEP_SINGULAR (|sine|) of aligned: the loop's "
                   "Jacobian is singular there"),
    ("RATIO", "dphi1/ds is zero (relative to its largest value) or changes sign on the grid"),
    ("RANGE", "a result is not finite"),
)
#: |sin| of the links' angle below which a point is a dead point (the design validation's tolerance).
SINGULAR = 1e-6
#: |dphi1/ds| at most this times max(its largest value, 1) is zero (the design validation's tolerance).
RATIO_ZERO = 1e-9
#: Golden-section iterations refining the lowest omega_h (as pipeclamp.drive.run.lowest_natural_frequency).
GOLDEN_ITERATIONS = 60
#: Golden-section iterations refining the least transmission angle (the interval shrinks to 1e-8 of two grid cells).
ANGLE_ITERATIONS = 40
#: Grid points of the lowest omega_h (pipeclamp.drive.run.lowest_natural_frequency).
OMEGA_GRID = 401


#: C text of CasADi's scalar operations ({0}, {1}: the operands), for :func:`inline_c`.
_C_OPS = {
    ca.OP_ASSIGN: "{0}", ca.OP_ADD: "{0} + {1}", ca.OP_SUB: "{0} - {1}", ca.OP_MUL: "{0} * {1}", ca.OP_DIV: "{0} / {1}",
    ca.OP_NEG: "-{0}", ca.OP_SQ: "{0} * {0}", ca.OP_TWICE: "{0} + {0}", ca.OP_INV: "1.0 / {0}", ca.OP_SQRT: "sqrt({0})",
    ca.OP_FABS: "fabs({0})", ca.OP_SIN: "sin({0})", ca.OP_COS: "cos({0})", ca.OP_TAN: "tan({0})",
    ca.OP_ASIN: "asin({0})", ca.OP_ACOS: "acos({0})", ca.OP_ATAN: "atan({0})", ca.OP_ATAN2: "atan2({0}, {1})",
    ca.OP_EXP: "exp({0})", ca.OP_LOG: "log({0})", ca.OP_POW: "pow({0}, {1})", ca.OP_CONSTPOW: "pow({0}, {1})",
    ca.OP_FMIN: "fmin({0}, {1})", ca.OP_FMAX: "fmax({0}, {1})", ca.OP_LT: "(double)({0} < {1})",
    ca.OP_LE: "(double)({0} <= {1})", ca.OP_EQ: "(double)({0} == {1})", ca.OP_NE: "(double)({0} != {1})",
    ca.OP_NOT: "(double)(!{0})", ca.OP_AND: "(double)({0} && {1})", ca.OP_OR: "(double)({0} || {1})",
    ca.OP_IF_ELSE_ZERO: "({0} ? {1} : 0.0)", ca.OP_HYPOT: "hypot({0}, {1})",
}


def _c_number(x: float) -> str:
    if x != x:
        return "NAN"
    if x in (float("inf"), float("-inf")):
        return "INFINITY" if x > 0 else "(-INFINITY)"
    text = repr(float(x))
    if not any(c in text for c in ".en"):
        text += ".0"
    return f"({text})" if text.startswith("-") else text


def inline_c(fn: ca.Function, cname: str, inputs: list[str], doc: str, stride: str | None = None) -> str | None:
    """A C99 ``static`` function ``cname`` computing the SX function ``fn`` instruction by instruction
    (the same operations in the same order as CasADi's own generated code, so the same numbers), for
    the compiler to inline into the sweep's loops: its scalar inputs by value, a vector input as a
    ``const double *`` (``inputs``: the C parameter declarations, in ``fn``'s input order), the outputs
    stacked into ``double *out``. ``stride``: the name of a ``size_t`` argument (after the inputs) by
    which the vector inputs' elements lie apart (element j at ``[j * stride]``): the parameters of a
    block of designs laid out one parameter after the other, so that one call per design in a loop
    over the block reads consecutive memory and the compiler can vectorize the loop across designs.
    None if ``fn`` uses an operation without a C text here."""
    if not fn.is_a("SXFunction"):
        return None
    n = fn.n_instructions()
    names = []
    for i in range(fn.n_in()):
        decl = inputs[i]
        names.append(decl.replace("const double *", "").replace("double ", "").strip())
    offsets, k = [], 0
    for i in range(fn.n_out()):
        offsets.append(k)
        k += fn.nnz_out(i)
    body = []
    for j in range(n):
        op = fn.instruction_id(j)
        ins, outs = fn.instruction_input(j), fn.instruction_output(j)
        if op == ca.OP_INPUT:
            if fn.nnz_in(ins[0]) == 1 and fn.size1_in(ins[0]) * fn.size2_in(ins[0]) == 1:
                src = names[ins[0]]
            else:
                src = f"{names[ins[0]]}[{ins[1]}]" if stride is None else f"{names[ins[0]]}[{ins[1]} * {stride}]"
            body.append(f"  w{outs[0]} = {src};")
        elif op == ca.OP_OUTPUT:
            body.append(f"  out[{offsets[outs[0]] + outs[1]}] = w{ins[0]};")
        elif op == ca.OP_CONST:
            body.append(f"  w{outs[0]} = {_c_number(fn.instruction_constant(j))};")
        elif op == ca.OP_PARAMETER:  # pragma: no cover - free parameters are refused by CasADi
            return None
        else:
            text = _C_OPS.get(op)
            if text is None:
                return None
            args = [f"w{a}" for a in ins]
            if op == ca.OP_CONSTPOW and len(args) == 1:  # pragma: no cover
                return None
            body.append(f"  w{outs[0]} = {text.format(*args)};")
    used = sorted({int(w) for line in body for w in __import__("re").findall(r"\bw(\d+)\b", line)})
    decl = f"  double {', '.join(f'w{w}' for w in used)};" if used else ""
    sig = ", ".join([*inputs, *([] if stride is None else [f"size_t {stride}"]), "double *out"])
    unused = [f"  (void){v};" for v in [*names, *([] if stride is None else [stride])]]
    from .writers import Written

    return Written("\n".join([f"/* {doc} */", f"static inline void {cname}({sig}) {{", decl, *unused, *body, "}"]) + "\n")


def sweep_loop_context(name: str, fn: ca.Function, kernel_of) -> tuple[dict, list[ca.Function]]:
    """The template context of loop type ``name``'s sweep and its C kernels, from its sweep program's
    function ``fn`` (:func:`.sweep.sweep_program`, named outputs); ``kernel_of(f)`` sizes a kernel."""
    names = fn.name_out()
    ins = [ca.SX.sym(n) for n in ("s", "sdot", "sddot", "moment")]
    p = ca.SX.sym("params", fn.size1_in(4))
    res = fn(*ins, p)
    pre = f"pipeclamp_kernel_{name}_sweep"
    # s alone: no output of the point kernel depends on sdot, sddot or the moment (CasADi refuses free symbols)
    point = ca.Function(f"{pre}_point", [ins[0], p], [ca.vertcat(*[res[names.index(o)] for o, _, _ in POINT_OUT])],
                        ["s", "params"], ["out"])
    link = ca.Function(f"{pre}_link", [ins[0], p], [ca.vertcat(res[names.index("link_cross")], res[names.index("link_dot")])],
                       ["s", "params"], ["out"])
    force = ca.Function(f"{pre}_force", [*ins, p], [res[names.index(FORCE_OUT[0][0])]],
                        ["s", "sdot", "sddot", "moment", "params"], ["force"])
    own = f"pipeclamp_{name}_sweep"
    ctx = {
        # the kernels as C of the sweep's own, for the compiler to inline (None: through CasADi's calling convention)
        # point and link with the parameters' stride: a block's parameters one after the other (pipeclamp_sweep.c.j2)
        "point_c": inline_c(point, f"{own}_point_c", ["double s", "const double *params"],
                            "dphi1_ds, link_cross, link_dot, closure_sum, closure_diff at s (derive/sweep.py); "
                            "parameter j at params[j * ps]", stride="ps"),
        "link_c": inline_c(link, f"{own}_link_c", ["double s", "const double *params"],
                           "link_cross, link_dot at s (derive/sweep.py); parameter j at params[j * ps]", stride="ps"),
        "force_c": inline_c(force, f"{own}_force_c", ["double s", "double sdot", "double sddot", "double moment",
                                                      "const double *params"],
                            "the cylinder force of the whole hand at (s, sdot, sddot) with the moment (Eq. 1-11)"),
        "point": kernel_of(point),
        "link": kernel_of(link),
        "force": kernel_of(force),
        "point_out": [{"name": n, "upper": n.upper(), "unit": u, "meaning": m, "index": i}
                      for i, (n, u, m) in enumerate(POINT_OUT)],
    }
    return ctx, [point, link, force]


def sweep_common_context() -> dict:
    """Outputs, reason codes and tolerances of every loop's sweep."""
    return {
        "sweep_out": [{"name": n, "upper": n.upper(), "unit": u, "meaning": m, "index": i}
                      for i, (n, u, m) in enumerate(SWEEP_OUT)],
        "sweep_reasons": [{"upper": n, "meaning": m, "index": i} for i, (n, m) in enumerate(REASONS)],
        "sweep_singular": "1e-6",
        "sweep_ratio_zero": "1e-9",
        "sweep_golden": GOLDEN_ITERATIONS,
        "sweep_angle_iterations": ANGLE_ITERATIONS,
        "sweep_omega_grid": OMEGA_GRID,
    }
