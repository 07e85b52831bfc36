"""hand.state from Python: 1,000,000 points and one point, beside the baselines, in one run.

Baselines, computing the same outputs for the master hand of the reference design:
* a plain CasADi Function call (CasADi's virtual machine), one point;
* CasADi's map over the 1,000,000 points (the virtual machine, serial);
* sympy.lambdify with numpy of the same derivation (expressions inlined), 1,000,000 points.
Best of several repetitions each.
"""

from __future__ import annotations

import os
import platform
import sys
import timeit

import numpy as np

import pipeclamp
from pipeclamp.functions import loop_functions
from pipeclamp.compiled import compiled_hand
from pipeclamp.params import parameter_vector

N = 1_000_000


def best(fn, number: int, repeat: int = 7) -> float:
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def main() -> int:
    hand = pipeclamp.load_design().hand("master")
    if compiled_hand(hand) is None:
        print("compiled C unavailable: hand.state runs on CasADi's virtual machine", file=sys.stderr)
    s = np.linspace(hand.stroke[0], hand.stroke[1], N)
    v, a, m = 0.013, 0.1, 2.0
    hand.state(s[:10], v, a, m)

    fns = loop_functions(hand.loop)
    params = parameter_vector(hand, fns.params)
    f = fns.state
    fmap = f.map(N)
    row = s.reshape(1, -1)
    from pipeclamp_derive.state_program import loop_program

    prog = loop_program(hand.loop)
    inl = prog.inline_outputs()
    import sympy as sp

    lam = sp.lambdify(prog.input_symbols + prog.param_symbols, [inl[k] for k in ("phi1", "phi2", "dphi1", "dphi2", "ddphi1", "ddphi2", "force")], "numpy")

    rows = [
        ("hand.state, 1,000,000 points (compiled C)", best(lambda: hand.state(s, v, a, m), 3), "ms", 1e3),
        ("  CasADi map, 1,000,000 points", best(lambda: fmap(row, v, a, m, params), 1, 3), "ms", 1e3),
        ("  sympy.lambdify + numpy, 1,000,000 points", best(lambda: lam(s, v, a, m, *params), 1, 3), "ms", 1e3),
        ("hand.state, one point (compiled C)", best(lambda: hand.state(0.22, v, a, m), 20000), "us", 1e6),
        ("  CasADi Function call, one point", best(lambda: f(0.22, v, a, m, params), 2000), "us", 1e6),
    ]
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; python {platform.python_version()}")
    for name, t, unit, scale in rows:
        print(f"{name:<46} {t * scale:9.2f} {unit}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
