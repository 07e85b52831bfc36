"""The drill-pipe catalogue: API 5DP sizes in SI units, shipped with the package.

``data/drill_pipes.csv`` holds the API Specification 5DP nominal sizes and nominal weights of
the common drill pipes, with the typical tool-joint outside diameter of each (it varies with the
connection: treat it as typical). pipeclamp uses the SI columns: outside diameter (m), nominal
mass per length (kg/m), tool-joint outside diameter (m).

>>> from pipeclamp import pipes
>>> pipes.get("5in").od            # m
0.127
>>> pipes.get(0.1143).name         # a diameter of the catalogue finds its entry
'4-1/2in'
>>> [p.name for p in pipes.CATALOGUE][:2]
['2-3/8in', '2-7/8in']

:func:`get` takes a catalogue name (``5in``, ``3-1/2in``; case, spaces and ``"`` for inches are
forgiven), or an outside diameter in m (a number, or a string such as ``"0.127"`` or ``"0.127 m"``,
the name :func:`get` gives such a pipe, so that a name always finds its pipe again). A diameter
that is not in the catalogue gives a :class:`Pipe` without a weight.
"""

from __future__ import annotations

import csv
import io
import math
import numbers
from dataclasses import dataclass
from importlib import resources

from .errors import InputError

#: Standard gravity, m/s^2.
GRAVITY = 9.80665
#: Default stand length, m: a triple stand (three Range 2 joints of about 9.3 m).
STAND_LENGTH = 28.0
#: Stand lengths accepted, m: from a short pup joint to a quadruple stand of the longest joints.
STAND_LENGTH_RANGE = (0.5, 60.0)
#: Largest outside diameter accepted as a number, m.
MAX_OD = 1.0
#: A number within this of a catalogue diameter is that catalogue size, m.
MATCH_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Pipe:
    """One pipe size: ``od`` outside diameter (m); ``mass_per_length`` nominal mass (kg/m) and
    ``tool_joint_od`` (m), None for a diameter that is not in the catalogue; ``od_in`` and
    ``weight_lb_ft`` the catalogue's own units."""

    name: str
    od: float
    mass_per_length: float | None = None
    tool_joint_od: float | None = None
    od_in: float | None = None
    weight_lb_ft: float | None = None

    @property
    def radius(self) -> float:
        """Outside radius, m."""
        return 0.5 * self.od

    def mass(self, length: float = STAND_LENGTH) -> float | None:
        """Mass of a stand of ``length`` m, kg (None without a catalogue weight)."""
        return None if self.mass_per_length is None else self.mass_per_length * length

    def weight(self, length: float = STAND_LENGTH) -> float | None:
        """Weight of a stand of ``length`` m, N (None without a catalogue weight)."""
        m = self.mass(length)
        return None if m is None else m * GRAVITY

    def as_dict(self) -> dict:
        return {"name": self.name, "od_m": self.od, "mass_per_length_kg_m": self.mass_per_length,
                "tool_joint_od_m": self.tool_joint_od}


def _load() -> tuple[Pipe, ...]:
    text = resources.files("pipeclamp").joinpath("data/drill_pipes.csv").read_text()
    rows = csv.DictReader(io.StringIO("".join(line for line in text.splitlines(True) if not line.startswith("#"))))
    return tuple(
        Pipe(r["name"], float(r["od_m"]), float(r["nominal_mass_kg_m"]), float(r["tool_joint_od_m"]),
             float(r["od_in"]), float(r["nominal_weight_lb_ft"]))
        for r in rows
    )


#: The catalogue, smallest first.
CATALOGUE: tuple[Pipe, ...] = _load()


def names() -> list[str]:
    """The catalogue's names, smallest first."""
    return [p.name for p in CATALOGUE]


def _normal(name: str) -> str:
    return name.strip().lower().replace(" ", "").replace('"', "in")


def get(size) -> Pipe:
    """The pipe of a catalogue name or an outside diameter in m (see the module docstring)."""
    if isinstance(size, Pipe):
        return size
    od = None
    if isinstance(size, numbers.Real) and not isinstance(size, bool):
        od = float(size)
    elif isinstance(size, str):
        key = _normal(size)
        for p in CATALOGUE:
            if _normal(p.name) == key:
                return p
        if key.endswith("in"):
            try:
                inches = float(key[:-2])
            except ValueError:
                inches = None
            for p in CATALOGUE:
                if inches is not None and abs(p.od_in - inches) < 1e-9:
                    return p
        else:
            if key.endswith("m") and not key.endswith("mm"):  # "0.04 m": a diameter's own name
                key = key[:-1]
            try:
                od = float(key)
            except ValueError:
                od = None
    if od is None:
        raise InputError(f"pipe: unknown size {size!r}; give a catalogue name ({', '.join(names())}) "
                         f"or an outside diameter in m")
    if not math.isfinite(od) or od <= 0 or od > MAX_OD:
        raise InputError(f"pipe: outside diameter must be a number in (0, {MAX_OD:g}] m, got {od!r} "
                         f"(catalogue names: {', '.join(names())})")
    for p in CATALOGUE:
        if abs(p.od - od) <= MATCH_TOLERANCE:
            return p
    return Pipe(f"{od:g} m", od)


def check_stand_length(length, name: str = "stand_length") -> float:
    """A stand length in :data:`STAND_LENGTH_RANGE`, m (InputError naming ``name`` and the range otherwise)."""
    lo, hi = STAND_LENGTH_RANGE
    if isinstance(length, bool) or not isinstance(length, numbers.Real) or not math.isfinite(length) \
            or not lo <= length <= hi:
        raise InputError(f"{name}: must be a stand length from {lo:g} to {hi:g} m, got {length!r}")
    return float(length)
