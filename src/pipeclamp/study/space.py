"""The design space of a study: the varied fields, their ranges, and the samples taken of it.

``--vary NAME=LOW:HIGH:COUNT`` gives a field (:mod:`.fields`) and its range; the samples are

* ``grid``: every combination of COUNT evenly spaced values per field (both ends included; each
  the double nearest to the exact grid point of the ends as written, :func:`grid_values`), the
  first ``--vary`` varying slowest (row-major order);
* ``sobol``: ``--count`` points of a scrambled Sobol sequence (scipy.stats.qmc.Sobol, seeded by
  ``--seed``), scaled onto the ranges (``NAME=LOW:HIGH``, no COUNT);
* ``lhs``: ``--count`` points of a Latin hypercube (scipy.stats.qmc.LatinHypercube, seeded).

Row ``i`` of a study is sample ``i``: the same arguments give the same rows in the same order,
whatever the engine and the chunks, so a row number names a design (``--export-design ROW``).
Work is bounded before it starts (:func:`check_budget`).
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from ..errors import InputError, shown
from .fields import Field, field_named

SAMPLES = ("grid", "sobol", "lhs")
#: The most designs a study may have.
MAX_DESIGNS = 10_000_000
#: The most values of one field on a grid, and the most fields varied.
MAX_COUNT = 10_000_000
MAX_FIELDS = 32

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_VARY = re.compile(rf"\A([A-Za-z_][A-Za-z0-9_.]*)=({_NUMBER}):({_NUMBER})(?::(\d+))?\Z")


def grid_values(low: float, high: float, count: int, index) -> np.ndarray:
    """Values ``index`` of the grid of ``count`` evenly spaced values from ``low`` to ``high``, both ends
    included: each the double nearest to the exact grid point between the ends as decimals (their
    shortest ``repr``, the numbers as written), so that ``0.10:0.14:21`` gives 0.11, where
    ``numpy.linspace``'s rounding gives 0.11000000000000001, and a row's values are written back
    (``--export-design``, results files) as the user wrote them. Exact integer arithmetic and one
    correctly rounded division; ``numpy.linspace`` where the integers would pass 2^53 (ends with many
    digits on a huge grid)."""
    index = np.asarray(index, dtype=np.int64)
    if count == 1:
        return np.full(index.shape, float(low))
    lo, hi = Fraction(repr(float(low))), Fraction(repr(float(high)))
    den = math.lcm(lo.denominator, hi.denominator)
    a, c = lo.numerator * (den // lo.denominator), hi.numerator * (den // hi.denominator)
    total = den * (count - 1)
    if total < 2**53 and max(abs(a), abs(c)) * (count - 1) < 2**53:
        num = a * (count - 1) + index * (c - a)  # = a (count - 1 - k) + c k: exact in int64 and in a double
        return num.astype(np.float64) / float(total)
    return np.linspace(low, high, count)[index]


@dataclass(frozen=True)
class Axis:
    """One varied field: [``low``, ``high``] in its unit, ``count`` values on a grid (None otherwise)."""

    field: Field
    low: float
    high: float
    count: int | None

    @property
    def name(self) -> str:
        return self.field.name

    def text(self) -> str:
        return f"{self.name}={self.low!r}:{self.high!r}" + (f":{self.count}" if self.count is not None else "")


def parse_axis(text: str, fields, sample: str) -> Axis:
    """An :class:`Axis` from ``NAME=LOW:HIGH[:COUNT]``; InputError (one line) for anything else."""
    m = _VARY.match(str(text).strip())
    if not m:
        raise InputError(f"--vary: expected NAME=LOW:HIGH:COUNT (numbers in the field's unit; COUNT only with --sample "
                         f"grid), got {shown(text)}")
    name, lo, hi, count = m.group(1), float(m.group(2)), float(m.group(3)), m.group(4)
    f = field_named(fields, name)
    for x in (lo, hi):
        f.check(x, f"--vary {name}")
    if hi < lo:
        raise InputError(f"--vary {name}: LOW {lo:g} must not exceed HIGH {hi:g}")
    if sample == "grid":
        if count is None:
            raise InputError(f"--vary {name}: give the number of values, NAME=LOW:HIGH:COUNT, with --sample grid")
        n = int(count)
        if not 1 <= n <= MAX_COUNT:
            raise InputError(f"--vary {name}: COUNT must be 1 to {MAX_COUNT}, got {count}")
        if n > 1 and hi == lo:
            raise InputError(f"--vary {name}: {n} values of an empty range [{lo:g}, {hi:g}]; give LOW < HIGH or COUNT 1")
        if n == 1 and hi != lo:
            raise InputError(f"--vary {name}: COUNT 1 of the range [{lo:g}, {hi:g}]; give LOW = HIGH for one value")
        return Axis(f, lo, hi, n)
    if count is not None:
        raise InputError(f"--vary {name}: COUNT is for --sample grid; with --sample {sample} give NAME=LOW:HIGH and --count N")
    if hi == lo:
        raise InputError(f"--vary {name}: the range [{lo:g}, {hi:g}] is empty; give LOW < HIGH")
    return Axis(f, lo, hi, None)


@dataclass(frozen=True)
class Space:
    """The samples of a study: ``axes``, the ``sample`` kind, ``count`` rows (sobol/lhs) and ``seed``."""

    axes: tuple[Axis, ...]
    sample: str = "grid"
    count: int | None = None
    seed: int = 0
    #: ``sample == "given"``: the rows' field values themselves (rows x fields, in the axes' order; the
    #: samples of a sensitivity analysis or a tolerance study, drawn before the study runs)
    given: np.ndarray | None = field(default=None, compare=False, repr=False)

    @property
    def rows(self) -> int:
        if self.sample == "given":
            return int(self.given.shape[0])
        if self.sample == "grid":
            return math.prod(a.count for a in self.axes) if self.axes else 1
        return int(self.count)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.axes)

    def unit_samples(self) -> np.ndarray | None:
        """The whole (rows x fields) sample in [0, 1) for ``lhs``, which cannot be drawn by parts; else None."""
        if self.sample != "lhs" or not self.axes:
            return None
        from scipy.stats import qmc

        return qmc.LatinHypercube(d=len(self.axes), rng=np.random.default_rng(self.seed)).random(self.rows)

    def values(self, start: int, stop: int, unit: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Field values of rows ``start`` to ``stop - 1``, by name (``unit``: the lhs sample of
        :meth:`unit_samples`, for lhs)."""
        n = stop - start
        if not self.axes:
            return {}
        if self.sample == "given":
            return {a.name: np.array(self.given[start:stop, k], dtype=float) for k, a in enumerate(self.axes)}
        if self.sample == "grid":
            idx = np.arange(start, stop, dtype=np.int64)
            out = {}
            for k in range(len(self.axes) - 1, -1, -1):
                a = self.axes[k]
                idx, i = np.divmod(idx, a.count)
                out[a.name] = grid_values(a.low, a.high, a.count, i)
            return {a.name: out[a.name] for a in self.axes}
        if self.sample == "sobol":
            from scipy.stats import qmc

            eng = qmc.Sobol(d=len(self.axes), scramble=True, rng=np.random.default_rng(self.seed))
            if start:
                eng.fast_forward(start)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # a count that is not a power of 2 loses some balance: documented
                u = eng.random(n)
        else:
            u = (self.unit_samples() if unit is None else unit)[start:stop]
        return {a.name: a.low + u[:, k] * (a.high - a.low) for k, a in enumerate(self.axes)}


def make_space(vary, fields, sample: str = "grid", count: int | None = None, seed: int = 0) -> Space:
    """The space of the ``--vary`` texts ``vary`` (InputError for a bad one, a repeated field, or a count
    that does not fit the sample kind)."""
    if sample not in SAMPLES:
        raise InputError(f"--sample: must be one of {', '.join(SAMPLES)}, got {shown(sample)}")
    vary = list(vary or [])
    if len(vary) > MAX_FIELDS:
        raise InputError(f"--vary: {len(vary)} fields, more than the {MAX_FIELDS} a study may vary")
    axes = [parse_axis(v, fields, sample) for v in vary]
    seen = set()
    for a in axes:
        if a.name in seen:
            raise InputError(f"--vary: {a.name} is given twice")
        seen.add(a.name)
    if sample == "grid":
        if count is not None:
            raise InputError("--count: only with --sample sobol or lhs (a grid has the product of the COUNTs)")
        total = math.prod(a.count for a in axes) if axes else 1
        if total > MAX_DESIGNS:
            raise InputError(f"--vary: the grid has {total:.4g} designs, more than the {MAX_DESIGNS:,} a study may have; "
                             "use fewer values or --sample sobol --count N")
        return Space(tuple(axes), sample, None, seed)
    if not axes:
        raise InputError(f"--sample {sample}: give the fields to vary (--vary NAME=LOW:HIGH)")
    if count is None:
        raise InputError(f"--sample {sample}: give the number of designs, --count N")
    if not 1 <= count <= MAX_DESIGNS:
        raise InputError(f"--count: must be 1 to {MAX_DESIGNS:,}, got {count}")
    if not 0 <= seed < 2**63:
        raise InputError(f"--seed: must be 0 to 2^63 - 1, got {seed}")
    return Space(tuple(axes), sample, int(count), int(seed))
