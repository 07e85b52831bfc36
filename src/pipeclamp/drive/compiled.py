"""The drive's fixed-step implicit integrator through the hand's compiled C library (ctypes).

``pipeclamp_<loop>_drive_step`` of the generated C (see ``pipeclamp_drive.h``) is the same method
as :meth:`pipeclamp.drive.plant.Plant.implicit_step`; the library is the one :mod:`pipeclamp.compiled`
builds and caches for ``hand.state``. ``PIPECLAMP_BACKEND=casadi`` (or a machine without a C
compiler) leaves the CasADi implementation in charge.
"""

from __future__ import annotations

import ctypes
import os
import subprocess

import numpy as np

from .. import compiled as C
from ..errors import GeneratedCodeError
from .plant import INTEGRALS, STATE

_pdbl = ctypes.POINTER(ctypes.c_double)
_steppers: dict = {}


class CompiledStep:
    """``step(x, integrals, u, moment) -> (x_next, integrals_next)`` over ``h`` s in ``substeps`` substeps."""

    def __init__(self, fn, params: np.ndarray, h: float, substeps: int):
        self._fn = fn
        self._params = np.ascontiguousarray(params, dtype=float)
        self._x = np.zeros(len(STATE))
        self._in = np.zeros(2)
        self._q = np.zeros(len(INTEGRALS))
        self.h, self.substeps = float(h), int(substeps)
        self._ptr = [a.ctypes.data_as(_pdbl) for a in (self._params, self._x, self._in, self._q)]

    def __call__(self, x, integrals, u: float, moment: float):
        self._x[:] = x
        self._q[:] = integrals
        self._in[0], self._in[1] = u, moment
        p, px, pin, pq = self._ptr
        rc = self._fn(p, px, pin, self.h, self.substeps, px, pq)
        if rc != 0:
            raise GeneratedCodeError(f"the compiled drive step failed with code {rc}")
        return self._x.copy(), self._q.copy()


def compiled_step(plant, h: float, substeps: int) -> CompiledStep | None:
    """The compiled step of ``plant``'s loop type, or None where the backend is CasADi or no C builds,
    or under a heel (the C step holds the moment over a step; the links' weight changes with s)."""
    if getattr(plant, "tilt_deg", 0.0):
        return None
    if os.environ.get("PIPECLAMP_BACKEND", "c").lower() == "casadi":
        return None
    hand = plant.hand
    key = (hand.loop.name, hand.loop.digest, hand.digest)
    if key not in _steppers:
        fn = None
        try:
            src, _ = C._sources(hand)
            lib = C._load(C.build_library(src))
            fn = getattr(lib, f"pipeclamp_{hand.loop.name}_drive_step")
            fn.argtypes = [_pdbl, _pdbl, _pdbl, ctypes.c_double, ctypes.c_int, _pdbl, _pdbl]
            fn.restype = ctypes.c_int
        except (GeneratedCodeError, OSError, subprocess.SubprocessError, AttributeError):
            fn = None
        _steppers[key] = fn
    fn = _steppers[key]
    return None if fn is None else CompiledStep(fn, plant.params, h, substeps)


def check_drive_folder(design, folder, points: int = 50) -> dict[str, float]:
    """Compare a built library's drive right-hand sides with the CasADi functions at ``points`` states of
    each hand (over its stroke, both directions, pressures up to relief); largest relative difference."""
    from pathlib import Path

    from .plant import Plant

    lib = ctypes.CDLL(str(Path(folder).resolve() / "libpipeclamp.so"))
    worst = {}
    rng = np.random.default_rng(0)
    for hand in design:
        plant = Plant(hand)
        fn = getattr(lib, f"pipeclamp_{hand.name}_drive_rhs")
        fn.argtypes = [_pdbl] * 5
        fn.restype = ctypes.c_int
        params = np.ascontiguousarray(plant.params)
        err = 0.0
        for _ in range(points):
            p_b, p_a = rng.uniform(0, plant.values["p_relief"], 2)
            x = np.array([rng.uniform(*hand.stroke), rng.uniform(-0.2, 0.2), rng.uniform(-1, 1), rng.uniform(-100, 100),
                          rng.uniform(0.5, 1.0) * plant.values["p_s"], p_b, p_a,
                          rng.uniform(0, 1) * plant.values["Q_pump"], p_b * rng.uniform(0.99, 1.01),
                          p_a * rng.uniform(0.99, 1.01)])
            inp = np.array([rng.uniform(-1, 1), rng.uniform(-10, 10)])
            xdot = np.zeros(len(STATE))
            rc = fn(*(a.ctypes.data_as(_pdbl) for a in (params, x, inp, xdot)), None)
            if rc != 0:
                raise GeneratedCodeError(f"hand '{hand.name}': the library's drive refused a state inside the stroke ({rc})")
            ref = plant.rhs(x, inp[0], inp[1])["xdot"]
            err = max(err, float(np.max(np.abs(xdot - ref) / (np.abs(ref) + 1e-300 + 1e-12 * np.abs(ref).max()))))
        worst[hand.name] = err
    return worst
