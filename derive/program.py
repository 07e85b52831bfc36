"""Straight-line programs: an ordered list of SymPy assignments and named outputs.

The derivation keeps its intermediate quantities (the loop's sines and cosines,
the Jacobian entries, the velocity ratios) as named steps instead of one
expanded expression per output: the code generated from it then shares them,
and a reader can follow the derivation step by step.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

#: Prefix of the SymPy names of the parameters a design file names (a loop's lengths and angles).
#: No symbol of the derivation's own (inputs, steps, the hand's masses, ...) starts with it, so a
#: design may name its parameters anything the loop grammar allows without meeting one of ours.
DESIGN_NAMESPACE = "design__"


def design_symbol(index: int, length: bool) -> sp.Symbol:
    """The SymPy symbol of the design's ``index``-th loop parameter (in order of first use): positive
    for a length, real for an angle. It is named by its place, never by the design's name for it,
    so that the derivation, down to the order of every sum, is the same whatever the names."""
    return sp.Symbol(f"{DESIGN_NAMESPACE}{index}", **({"positive": True} if length else {"real": True}))


def check_own_name(name: str) -> None:
    """Refuse a name of the derivation's own that would enter the design's namespace."""
    if name.startswith(DESIGN_NAMESPACE):
        raise ValueError(f"{name}: the prefix {DESIGN_NAMESPACE} is reserved for design parameters")


@dataclass
class Program:
    """Inputs, parameters, ordered assignments ``symbol = expr`` and named outputs.

    ``inputs`` and ``params`` are lists of (symbol, unit, meaning); every
    assignment may use inputs, parameters and earlier assignments; outputs are
    (name, expr, unit, meaning), ``expr`` in terms of all of these.
    """

    name: str
    inputs: list[tuple[sp.Symbol, str, str]] = field(default_factory=list)
    params: list[tuple[sp.Symbol, str, str]] = field(default_factory=list)
    steps: list[tuple[sp.Symbol, sp.Expr]] = field(default_factory=list)
    outputs: list[tuple[str, sp.Expr, str, str]] = field(default_factory=list)
    #: the design's name of each design-parameter symbol (see :func:`design_symbol`)
    design_names: dict = field(default_factory=dict)

    def parameter_entries(self) -> list[dict]:
        """How each parameter is described to the runtime, in order: its name, unit, meaning and where
        the runtime takes its value from (``geometry``: the hand's loop parameter of that name;
        ``hand``: one of the hand's own fields, see :func:`pipeclamp.params.parameter_value`)."""
        out = []
        for sym, unit, meaning in self.params:
            if sym in self.design_names:
                out.append({"name": self.design_names[sym], "source": "geometry", "unit": unit, "meaning": meaning})
            else:
                out.append({"name": str(sym), "source": "hand", "unit": unit, "meaning": meaning})
        return out

    def let(self, name: str, expr) -> sp.Symbol:
        """Append the step ``name = expr`` and return its symbol."""
        check_own_name(name)
        sym = sp.Symbol(name, real=True)
        if any(s == sym for s, _ in self.steps):
            raise ValueError(f"step {name} assigned twice")
        self.steps.append((sym, sp.sympify(expr)))
        return sym

    def output(self, name: str, expr, unit: str, meaning: str) -> None:
        self.outputs.append((name, sp.sympify(expr), unit, meaning))

    def output_expr(self, name: str) -> sp.Expr:
        for n, e, _, _ in self.outputs:
            if n == name:
                return e
        raise KeyError(name)

    def inline(self, expr) -> sp.Expr:
        """``expr`` with every step substituted, in terms of inputs and parameters only."""
        out = sp.sympify(expr)
        for sym, e in reversed(self.steps):
            if out.has(sym):
                out = out.subs(sym, e)
        return out

    def inline_outputs(self) -> dict[str, sp.Expr]:
        return {n: self.inline(e) for n, e, _, _ in self.outputs}

    @property
    def input_symbols(self) -> list[sp.Symbol]:
        return [s for s, _, _ in self.inputs]

    @property
    def param_symbols(self) -> list[sp.Symbol]:
        return [s for s, _, _ in self.params]

    def evaluator(self, modules="numpy"):
        """A Python function ``f(*inputs, *params) -> dict`` evaluating every output.

        Steps are evaluated in order (``modules`` as for :func:`sympy.lambdify`:
        ``"numpy"`` for arrays, ``"mpmath"`` for high precision).
        """
        args = self.input_symbols + self.param_symbols
        step_fns = []
        known = list(args)
        for sym, e in self.steps:
            step_fns.append(sp.lambdify(known, e, modules=modules))
            known = known + [sym]
        out_fns = [(n, sp.lambdify(known, e, modules=modules)) for n, e, _, _ in self.outputs]

        def run(*values):
            vals = list(values)
            for fn in step_fns:
                vals.append(fn(*vals))
            return {n: fn(*vals) for n, fn in out_fns}

        return run
