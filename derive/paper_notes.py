"""The design's sentences in the paper check (:mod:`.paper_check`), apart from its symbolic work.

The symbolic check does not depend on a design and is derived once (:mod:`.artifacts`); it leaves
slots where the design's notes go: which eq1 hands lie on Eq. 13's branch, and the cross-frame
check of the corrected kinetic equation on their strokes. Filling them needs numpy and CasADi only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Working precision (decimal digits) of the numerical checks (:mod:`.checks`).
DPS = 50


#: Where the design's own sentences go into the design-independent findings (see :func:`fill_design_notes`).
BRANCH_SLOT = "<design: branches>"
CROSS_FRAME_SLOT = "<design: cross-frame check>"


@dataclass
class DesignHooks:
    """What the design's notes need from the symbolic check: the frame of Eq. 12 (new angle =
    eps*old + c), the sign of the coupler's sine on Eq. 13's branch, and the corrected kinetic
    equation's F (a CasADi function, see :func:`_paper_force_function`)."""

    eps: float
    c: float
    sign_pos: bool
    force_paper: object = None


def fill_design_notes(findings: list, hooks: DesignHooks | None, design=None, state=None) -> None:
    """Put the design's sentences into the findings' slots (in place): which eq1 hands lie on Eq.
    13's branch, and the cross-frame check of the kinetic equation on their strokes. The findings are
    :class:`Finding` objects or their dicts. ``state(hand)`` gives the hand's loop state function
    (CasADi, named inputs s, sdot, sddot, moment, params; default: the hand's loop functions)."""
    if hooks is None:
        return
    hands = [h for h in design if h.loop.name == "eq1"] if design is not None else []
    on_branch = []
    for h in hands:
        # the coupler's direction in the new frame: eps*old + c
        ang = hooks.eps * h.start_angles[1] + hooks.c
        on_branch.append(f"{h.name}: {'on' if (math.sin(ang) >= 0) == hooks.sign_pos else 'NOT on'} it")
    branch = f"; reference design: {', '.join(on_branch)}." if on_branch else "."
    cross = _cross_frame_check(hands, hooks, state) if hands else None
    for f in findings:
        notes = f["notes"] if isinstance(f, dict) else f.notes
        notes[:] = [n.replace(BRANCH_SLOT, branch) for n in notes if n != CROSS_FRAME_SLOT or cross is not None]
        notes[:] = [cross if n == CROSS_FRAME_SLOT else n for n in notes]


def _cross_frame_check(hands, hooks: DesignHooks, state=None) -> str:
    """The corrected kinetic equation in the paper's frame against pipeclamp's force_paper (eq1 frame)."""
    from pipeclamp.params import parameter_keys, parameter_vector

    if state is None:
        from pipeclamp.functions import loop_functions

        def state(h):
            fns = loop_functions(h.loop)
            return fns.state, fns.params

    worst = 0.0
    for h in hands:
        fn, params = state(h)
        s = np.linspace(h.stroke[0], h.stroke[1], 25)
        sdot, sddot, M = 0.02 + 0 * s, 0.3 + 0 * s, 1.5 + 0 * s
        o = fn(s=s[None], sdot=sdot[None], sddot=sddot[None], moment=M[None],
               params=parameter_vector(h, parameter_keys(params)))
        o = {k: np.asarray(v).ravel() for k, v in o.items()}
        eps, c = hooks.eps, hooks.c
        # new angle = eps*old + c; the moment's generalized force follows the angle: M_new = eps*M
        g = h.geometry
        Fp = np.asarray(hooks.force_paper(g["l1"], g["l2"], g["l3"], h.J1, h.m_rod, eps * M[None],
                                          eps * o["phi1"][None] + c, eps * o["dphi1"][None], eps * o["ddphi1"][None])).ravel()
        worst = max(worst, float(np.max(np.abs(Fp - o["force_paper"]) / np.maximum(np.abs(o["force_paper"]), 1e-9))))
    return (
        f"Cross-frame check: the corrected equation, evaluated in the paper's frame, gives pipeclamp's force_paper "
        f"(loop eq1's frame, moment sign following the angle) to {worst:.1e} relative on the "
        f"{', '.join(h.name for h in hands)} hand strokes."
    )
