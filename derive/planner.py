"""What the C minimum-time planner needs from the derivation (templates/pipeclamp_planner.c.j2).

The planner (phase-plane reachability over the stroke) uses the equivalent model written as

    F = m_eq(s) * sddot + c(s) * sdot**2 + k_M(s) * M

(paper Eq. 9-11, whole hand): :func:`planner_coefficients` takes m_eq, c and k_M from the derived
whole-hand force (:func:`pipeclamp_derive.equivalent_model.whole_hand_force`) as its derivatives
in sddot, sdot**2 and M, in terms of g0 = dphi1/ds, g1 = d2phi1/ds2 and the masses, and prints
them as C. The velocity ratio and its derivative come from a kernel of their own per hand
(``pipeclamp_kernel_<hand>_ratio``: s -> dphi1/ds, d2phi1/ds2 and the loop's closure) and per loop
type (``pipeclamp_kernel_<loop>_ratio_parametric``: s, params -> the same), cut from the state
functions, so that the planner evaluates nothing it does not use (no angle, no arctangent); each
call evaluates :data:`WIDTH` nodes.
"""

from __future__ import annotations

import casadi as ca

from .writers import c_double

#: Outputs of the state functions that the planner reads.
RATIO_OUT = ("dphi1_ds", "d2phi1_ds2")
#: Nodes per call of a ratio kernel: independent evaluations side by side, which the processor
#: overlaps (their divisions and square root would otherwise wait for each other).
WIDTH = 4


def planner_coefficients(claws: int) -> dict:
    """m_eq (kg), c (kg/m) and k_M (1/m) of F = m_eq*sddot + c*sdot^2 + k_M*M, from the derivation."""
    import sympy as sp

    from .equivalent_model import FORCE, MOMENT, SDDOT, SDOT, whole_hand_force

    F = sp.expand(whole_hand_force(claws))
    v2 = sp.Symbol("_v2")
    F2 = sp.expand(F.subs(SDOT, sp.sqrt(v2)))
    coef = {"m_eq": sp.diff(F2, SDDOT), "c": sp.diff(F2, v2), "k_M": sp.diff(F2, MOMENT)}
    rest = sp.simplify(F2 - coef["m_eq"] * SDDOT - coef["c"] * v2 - coef["k_M"] * MOMENT)
    if rest != 0 or any(sp.diff(e, x) != 0 for e in coef.values() for x in (SDDOT, v2, MOMENT, FORCE)):
        raise ValueError("the whole-hand force is not linear in sddot, sdot^2 and the moment")
    return {k: sp.expand(v) for k, v in coef.items()}


def coefficients_c(claws: int, j1: str, m_rod: str, g0: str = "g0", g1: str = "g1") -> dict[str, str]:
    """The coefficients as C expressions with the given C names of J1, m_rod, g0 and g1."""
    import sympy as sp

    from .equivalent_model import G0, G1, J1, M_ROD

    names = {J1: sp.Symbol(j1), M_ROD: sp.Symbol(m_rod), G0: sp.Symbol(g0), G1: sp.Symbol(g1)}
    out = {}
    for k, e in planner_coefficients(claws).items():
        out[k] = sp.ccode(e.subs(names), standard="c99").replace("pow(g0, 2)", "g0*g0")
    return out


def hand_ratio_kernel(full: ca.Function, name: str, outputs, width: int = WIDTH) -> ca.Function:
    """s[width] -> (dphi1/ds[width], d2phi1/ds2[width], closure[width]) cut from a hand's
    specialized full kernel (inputs s, sdot, sddot, moment; outputs out[FULL_N], closure)."""
    s = ca.SX.sym("s", width)
    cols = [full(s[i], 0, 0, 0) for i in range(width)]
    g0, g1 = (ca.vertcat(*[out[outputs.index(k)] for out, _ in cols]) for k in RATIO_OUT)
    closure = ca.vertcat(*[cl for _, cl in cols])
    return ca.Function(name, [s], [g0, g1, closure], ["s"], ["g0", "g1", "closure"])


def loop_ratio_kernel(fn: ca.Function, n_params: int, names, name: str, width: int = WIDTH) -> ca.Function:
    """(s[width], params) -> (dphi1/ds, d2phi1/ds2, closure), each [width], cut from a loop type's
    program function."""
    s = ca.SX.sym("s", width)
    p = ca.SX.sym("params", n_params)
    cols = [fn(s[i], 0, 0, 0, p) for i in range(width)]
    g0, g1, closure = (ca.vertcat(*[res[names.index(k)] for res in cols]) for k in (*RATIO_OUT, "closure"))
    return ca.Function(name, [s, p], [g0, g1, closure], ["s", "params"], ["g0", "g1", "closure"])


def _kernel_sizes(f: ca.Function) -> dict:
    return {"name": f.name(), "sz_arg": max(1, f.sz_arg()), "sz_res": max(1, f.sz_res()),
            "sz_iw": max(1, f.sz_iw()), "sz_w": max(1, f.sz_w())}


#: Margin of the bounds of the model's coefficients over a hand's stroke (relative).
BOUND_MARGIN = 0.05


def coefficient_function(claws: int, name: str) -> ca.Function:
    """(g0, g1, J1, m_rod) -> (m_eq, c, k_M), the planner's coefficients (:func:`planner_coefficients`)."""
    from .casadi_export import _Translator
    from .equivalent_model import G0, G1, J1, M_ROD

    syms = (G0, G1, J1, M_ROD)
    xs = [ca.SX.sym(n) for n in ("g0", "g1", "J1", "m_rod")]
    tr = _Translator(dict(zip(syms, xs)))
    coef = planner_coefficients(claws)
    return ca.Function(name, xs, [tr(coef[k]) for k in COEFFICIENTS], ["g0", "g1", "J1", "m_rod"], list(COEFFICIENTS))


#: The planner's coefficients, in order.
COEFFICIENTS = ("m_eq", "c", "k_M")
#: Stand-ins for a hand's J1 and m_rod in its coefficients' C expressions (replaced by its numbers).
HAND_J1, HAND_M_ROD = "PIPECLAMP_HAND_J1", "PIPECLAMP_HAND_M_ROD"


def coefficient_bounds(hand, kernel: ca.Function, coefficients: ca.Function,
                       points: int = 4001) -> tuple[float, float, float, float]:
    """(max |k_M|, max |c|/m_eq, min m_eq, max m_eq) over the hand's stroke, sampled, with
    BOUND_MARGIN (the least mass reduced by it, the others raised).

    The planner uses them only to decide that a move needs no separate feasibility pass (a moment
    the force limits hold everywhere, intervals short against the change of the velocity ratio),
    and the jerk-limited planner that the force limits cannot bind on a move (the constant-limit
    profile then needs no model evaluation); every node of the minimum-time planner is still
    checked exactly. ``coefficients``: :func:`coefficient_function`.
    """
    import numpy as np

    s = np.linspace(hand.stroke[0], hand.stroke[1], points)
    g0, g1, _ = (np.asarray(v).ravel() for v in kernel.map(points)(s.reshape(points, 1).repeat(WIDTH, 1).T))
    m, c, k = (np.asarray(v).ravel() for v in coefficients.map(g0.size)(g0[None], g1[None], hand.J1, hand.m_rod))
    return (float(np.max(np.abs(k))) * (1 + BOUND_MARGIN), float(np.max(np.abs(c) / m)) * (1 + BOUND_MARGIN),
            float(np.min(m)) * (1 - BOUND_MARGIN), float(np.max(m)) * (1 + BOUND_MARGIN))


def hand_planner(hand, full: ca.Function, outputs, planner: dict, coefficients: ca.Function,
                 prefix: str = "pipeclamp_kernel_") -> tuple[dict, ca.Function]:
    """(template context, ratio kernel) of one hand's planner: its masses as C constants, and the
    bounds of its coefficients over the stroke. ``planner``: the loop type's derived planner entry
    (its ``hand_c`` expressions), ``coefficients``: its coefficient function."""
    kernel = hand_ratio_kernel(full, f"{prefix}{hand.name}_ratio", outputs)
    j1, m_rod = c_double(hand.J1), c_double(hand.m_rod)
    coef = {k: e.replace(HAND_J1, j1).replace(HAND_M_ROD, m_rod) for k, e in planner["hand_c"].items()}
    k_max, q_max, m_min, m_max = coefficient_bounds(hand, kernel, coefficients)
    return {"kernel": _kernel_sizes(kernel), "coef": coef, "width": WIDTH, "k_max": f"{k_max:.6e}", "q_max": f"{q_max:.6e}",
            "m_min": f"{m_min:.6e}", "m_max": f"{m_max:.6e}"}, kernel


def loop_planner(name: str, fn: ca.Function, n_params: int, planner: dict,
                 prefix: str = "pipeclamp_kernel_") -> tuple[dict, ca.Function]:
    """(template context, ratio kernel) of one loop type's parametric planner: the masses read from
    params[] (``planner``: the loop type's derived planner entry, its ``loop_c`` expressions)."""
    kernel = loop_ratio_kernel(fn, n_params, fn.name_out(), f"{prefix}{name}_ratio_parametric")
    return {"kernel": _kernel_sizes(kernel), "coef": dict(planner["loop_c"]), "width": WIDTH}, kernel
