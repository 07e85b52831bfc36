"""The design sweep's batch entries of a loop type's compiled C library (``pipeclamp_sweep.h``).

One call evaluates a whole chunk of designs: no Python runs per design. ctypes releases the GIL
during a call, so threads evaluating different chunks run in parallel.
"""

from __future__ import annotations

import ctypes

import numpy as np

from ..compiled import parametric_library
from ..errors import GeneratedCodeError
from ..params import parameter_keys

#: The outputs of ``pipeclamp_<loop>_sweep`` per design, in order (``pipeclamp_sweep.h``).
OUTPUTS = ("swing", "phi1_start", "phi1_end", "transmission", "transmission_at", "singularity", "ratio_min", "ratio_max",
           "peak_force", "peak_force_at", "phi2_start", "phi2_end")
#: Its reason codes: PIPECLAMP_SWEEP_<NAME> = index, and what each one means for a design.
REASONS = (
    "",
    "a parameter is out of its range",
    "the loop does not close over the whole stroke",
    "dead point inside the stroke (the loop's Jacobian is singular: arm and coupler aligned)",
    "dead point inside the stroke (dphi1/ds is zero there: the cylinder cannot drive the arm)",
    "a result is not finite",
)
OK, PARAM, NO_CLOSURE, DEAD_POINT, RATIO, RANGE = range(6)
#: Grid points of the lowest natural frequency (pipeclamp.drive.run.lowest_natural_frequency's).
OMEGA_GRID = 401

_pdbl = ctypes.POINTER(ctypes.c_double)
_psize = ctypes.POINTER(ctypes.c_size_t)
_pint = ctypes.POINTER(ctypes.c_int)
_size = ctypes.c_size_t


def _ptr(a: np.ndarray, kind=_pdbl):
    return a.ctypes.data_as(kind)


class LoopBatch:
    """The batch entries of one loop type (the loop of ``hand``), with its parameter order."""

    def __init__(self, hand):
        lib, entries = parametric_library(hand)
        name = hand.loop.name
        self.loop = name
        self.keys = parameter_keys(entries)
        self.n_params = len(self.keys)
        try:
            self._sweep = getattr(lib, f"pipeclamp_{name}_sweep")
            self._points = getattr(lib, f"pipeclamp_{name}_sweep_points")
            self._omega = getattr(lib, f"pipeclamp_{name}_sweep_omega_h")
        except AttributeError:
            raise GeneratedCodeError(f"the C library of loop '{name}' has no sweep entries: regenerate "
                                     "(`pipeclamp derive`)") from None
        self._sweep.argtypes = [_size, _pdbl, _size, _pdbl, _size, _size, _pdbl, _psize, _size, _psize, ctypes.c_double,
                                _pint, _pdbl, _size]
        self._points.argtypes = [_size, _pdbl, _size, _size, _pdbl, _size, _pdbl, _pdbl, _pdbl]
        self._omega.argtypes = [_size, _pdbl, _size, _size, _pdbl, _pdbl]
        self._min_time = getattr(lib, f"pipeclamp_{name}_sweep_min_time", None)
        for f in (self._sweep, self._points, self._omega, self._min_time):
            if f is not None:
                f.restype = ctypes.c_int
        if self._min_time is not None:
            self._min_time.argtypes = [_size, _pdbl, _size, _pdbl, _size, _pdbl, _size, _size, _pdbl, _pdbl, _pint]

    def sweep(self, params: np.ndarray, stroke: np.ndarray, n_grid: int, profiles=(), profile_of=None,
              moment: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(reason codes (n,), outputs (len(OUTPUTS), n)) of the designs ``params`` (n x n_params) with
        strokes ``stroke`` (n x 2, m) on ``n_grid`` stroke points; ``profiles``: a list of (ds, sdot,
        sddot) arrays (m from s_min, m/s, m/s^2), design i using ``profiles[profile_of[i]]``."""
        params = np.ascontiguousarray(params, dtype=float)
        stroke = np.ascontiguousarray(stroke, dtype=float)
        n = params.shape[0]
        reason = np.zeros(n, dtype=np.intc)
        out = np.empty((len(OUTPUTS), max(n, 1)))
        if profiles:
            starts = np.zeros(len(profiles) + 1, dtype=np.uintp)
            starts[1:] = np.cumsum([len(p[0]) for p in profiles])
            samples = np.ascontiguousarray(np.concatenate([np.concatenate([np.asarray(p[k], dtype=float) for p in profiles])
                                                           for k in range(3)]))
            of = None if profile_of is None else np.ascontiguousarray(profile_of, dtype=np.uintp)
            prof = (_ptr(samples), _ptr(starts, _psize), len(profiles), None if of is None else _ptr(of, _psize))
        else:
            prof = (None, None, 0, None)
        rc = self._sweep(n, _ptr(params), self.n_params, _ptr(stroke), 2, n_grid, *prof, float(moment),
                         _ptr(reason, _pint), _ptr(out), max(n, 1))
        if rc:
            raise GeneratedCodeError(f"pipeclamp_{self.loop}_sweep refused its arguments (code {rc})")
        return reason, out[:, :n]

    def points(self, params: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(phi1, phi2, dphi1_ds) of design i at ``s[i, j]`` (n x m; NaN where the loop does not close)."""
        params = np.ascontiguousarray(params, dtype=float)
        s = np.ascontiguousarray(np.broadcast_to(s, (params.shape[0], np.shape(s)[-1])), dtype=float)
        n, m = s.shape
        phi1, phi2, ratio = (np.empty((n, m)) for _ in range(3))
        rc = self._points(n, _ptr(params), self.n_params, m, _ptr(s), m, _ptr(phi1), _ptr(phi2), _ptr(ratio))
        if rc:
            raise GeneratedCodeError(f"pipeclamp_{self.loop}_sweep_points refused its arguments (code {rc})")
        return phi1, phi2, ratio

    def omega(self, drive_params: np.ndarray, n_grid: int = OMEGA_GRID) -> tuple[np.ndarray, np.ndarray]:
        """(lowest omega_h (rad/s), where (m)) of each design's drive parameter row (NaN where refused)."""
        p = np.ascontiguousarray(drive_params, dtype=float)
        n = p.shape[0]
        w, at = np.empty(n), np.empty(n)
        rc = self._omega(n, _ptr(p), p.shape[1], n_grid, _ptr(w), _ptr(at))
        if rc:
            raise GeneratedCodeError(f"pipeclamp_{self.loop}_sweep_omega_h refused its arguments (code {rc})")
        return w, at


    def min_time(self, params: np.ndarray, stroke: np.ndarray, limits: np.ndarray, intervals: int) -> tuple[np.ndarray,
                                                                                                           np.ndarray]:
        """(durations (s, NaN where refused), the planner's return codes) of the minimum-time moves over
        each design's whole stroke, rest to rest; ``limits`` (n x 6): force_max, force_min (N),
        speed_max, speed_min (m/s), accel_max (m/s^2, inf for none), moment (N*m)."""
        if self._min_time is None:
            raise GeneratedCodeError(f"the C library of loop '{self.loop}' has no minimum-time planner: regenerate "
                                     "(`pipeclamp derive`)")
        params = np.ascontiguousarray(params, dtype=float)
        stroke = np.ascontiguousarray(stroke, dtype=float)
        limits = np.ascontiguousarray(limits, dtype=float)
        n = params.shape[0]
        work = np.empty(3 * (intervals + 1))
        duration = np.empty(n)
        code = np.zeros(n, dtype=np.intc)
        rc = self._min_time(n, _ptr(params), self.n_params, _ptr(stroke), 2, _ptr(limits), limits.shape[1], intervals,
                            _ptr(work), _ptr(duration), _ptr(code, _pint))
        if rc:
            raise GeneratedCodeError(f"pipeclamp_{self.loop}_sweep_min_time refused its arguments (code {rc})")
        return duration, code


_BATCHES: dict[str, LoopBatch] = {}


def loop_batch(hand) -> LoopBatch:
    """The (cached, by loop digest and name) batch entries of ``hand``'s loop type."""
    key = f"{hand.loop.name}:{hand.loop.digest}:{hash(hand.loop.source)}"
    b = _BATCHES.get(key)
    if b is None:
        b = _BATCHES[key] = LoopBatch(hand)
    return b
