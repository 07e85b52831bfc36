"""What a design sweep evaluates per point: the loop's closure margins and link angle, derived.

A sweep (``pipeclamp sweep``, :mod:`pipeclamp.study`) evaluates many geometries of one loop type
on a grid over each one's stroke. Beside the state program's phi1, dphi1/ds and force (Eq. 1-11,
:mod:`.symbolic_loop`, :mod:`.equivalent_model`) it needs, for the same point:

* the sine and cosine of the angle between the two links of unknown angle (the arm and the
  coupler of the paper's hands), from the unit vectors uA = (cA, sA), uB = (cB, sB) of the
  position solution:

      link_cross = cA*sB - sA*cB,        link_dot = cA*cB + sA*sB;

  the transmission angle folded into [0, pi/2] is atan2(|link_cross|, |link_dot|), and
  |link_cross| -> 0 at a dead point (the loop's Jacobian is singular there);
* the two factors of the loop's closure margin. The unknown links of (true) lengths |a|, |b|
  span the vector d = -K(s) of the known part of the loop; they close a triangle iff

      closure_sum  = (|a| + |b|)^2 - |d|^2 >= 0   and   closure_diff = |d|^2 - (|a| - |b|)^2 >= 0,

  and their product is the state program's ``closure`` = 4 a^2 |d|^2 - (a^2 - b^2 + |d|^2)^2
  (16 times the triangle's area squared, Heron). Every length of a loop is linear in s and the
  known vectors' angles do not depend on it, so a, b and d are affine in s and both factors are
  quadratics in s: three values fix each, and its least value over a stroke is at an end or at
  its vertex. That makes the closure check of a sweep exact, not one on grid points.
"""

from __future__ import annotations

import sympy as sp

from pipeclamp.loop import LoopSpec

from .program import Program
from .sweep_io import POINT_OUT
from .state_program import loop_program
from .symbolic_loop import SymbolicLoop

def _step(prog: Program, name: str) -> sp.Symbol:
    for sym, _ in prog.steps:
        if str(sym) == name:
            return sym
    raise KeyError(f"the state program has no step {name}")


def sweep_program(spec: LoopSpec) -> Program:
    """The state program of ``spec`` with the sweep's outputs added (module docstring)."""
    prog = loop_program(spec)
    sl = SymbolicLoop(spec)
    ia, ib = spec.unknown_vectors
    vals = sl._values(*sl.phi, sl.s)
    va, vb = spec.vectors[ia], spec.vectors[ib]
    a = sp.Abs(sl.linear(va.length, vals))  # the link's true length: its length expression is > 0
    b = sp.Abs(sl.linear(vb.length, vals))
    dd = _step(prog, "dd")
    ca_, sa_, cb_, sb_ = (_step(prog, n) for n in ("cA", "sA", "cB", "sB"))
    prog.output("link_cross", ca_ * sb_ - sa_ * cb_, "1", POINT_OUT[1][2])
    prog.output("link_dot", ca_ * cb_ + sa_ * sb_, "1", POINT_OUT[2][2])
    prog.output("closure_sum", (a + b) ** 2 - dd, "m^2", POINT_OUT[3][2])
    prog.output("closure_diff", dd - (a - b) ** 2, "m^2", POINT_OUT[4][2])
    return prog
