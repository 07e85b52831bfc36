"""Closed vector loops: the declarative description of a hand's linkage.

A loop is the paper's closed vector graph: a list of planar vectors whose signed
sum is zero,

    sum_k  sign_k * length_k * (cos angle_k, sin angle_k) = 0,

where each ``length_k`` is a linear expression in the piston coordinate ``s``
and the hand's constant parameters, and each ``angle_k`` (rad) a linear
expression in the two unknown angles ``p1`` (the arm, the paper's phi1) and
``p2`` (the paper's phi2) and the constant parameters. The paper's two loop
types are two such lists (see ``data/loops.toml``):

* ``eq1`` (Eq. 1-2): l1*(cos p1, sin p1) + l2*(cos p2, sin p2) - (s, 0) - (0, l3) = 0
* ``eq3`` (Eq. 3-4): (0, l3) + l1*(cos p1, -sin p1) - l2*(cos p2, sin p2) - (s, 0) = 0

Exactly two vectors may carry the unknowns, their lengths may not, and the map
from (p1, p2) to those two vector angles must be unimodular (integer, det +-1),
so that p1 and p2 follow from the two vector angles without ambiguity. That is
the single-loop, one-degree-of-freedom linkage with two unknown angles
(Chace's case 4): the position problem is a triangle with two solutions, the
assembly branches, picked by the sign ``branch``.

This module holds the description and a plain numpy evaluation of it (used to
validate a design when it is loaded, before anything is derived or compiled).
The symbolic derivation lives in ``derive/`` and reads the same description.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping

import numpy as np

from .errors import DesignError, shown

#: Names with a fixed meaning inside loop expressions.
DRIVE = "s"
UNKNOWNS = ("p1", "p2")
_RESERVED = {DRIVE, *UNKNOWNS, "pi"}
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
#: Longest name (of a hand, loop type, loop vector or parameter), characters.
MAX_NAME = 40
#: Longest line of prose (a loop's description or equation), and longest expression, characters.
MAX_TEXT = 200
#: Most vectors in a loop.
MAX_VECTORS = 12


def check_name(name, section: str) -> str:
    """A hand or loop-type name: it names generated C functions (``pipeclamp_<name>_eval``), so it is
    an identifier of ASCII letters, digits and single underscores, at most :data:`MAX_NAME` long,
    neither starting nor ending with ``_`` (C++ reserves identifiers with ``__``)."""
    where = f"{section}.{name}" if isinstance(name, str) and _NAME.match(name) else section
    if not isinstance(name, str) or not _NAME.match(name) or name.startswith("_") or name.endswith("_") or "__" in name:
        raise DesignError(
            f"{where}: the name {shown(name)} must be a C identifier (ASCII letters, digits and single _, not starting "
            "with a digit or _, not ending with _), as it names generated functions"
        )
    if len(name) > MAX_NAME:
        raise DesignError(f"{section}: the name {shown(name)} is longer than {MAX_NAME} characters")
    return name


def check_text(value, where: str, default: str = "") -> str:
    """One line of prose from a design file: a string of printable characters, at most :data:`MAX_TEXT` long."""
    if value is None:
        return default
    if not isinstance(value, str):
        raise DesignError(f"{where}: expected a string, got {shown(value)}")
    if len(value) > MAX_TEXT:
        raise DesignError(f"{where}: longer than {MAX_TEXT} characters")
    if not value.isprintable():
        bad = next(c for c in value if not c.isprintable())
        raise DesignError(f"{where}: holds the control or format character U+{ord(bad):04X}; one line of plain text is expected")
    return value


# --------------------------------------------------------------------------------------
# Linear expressions
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class LinearExpr:
    """``const + sum(coef[name] * name)``; ``pi`` is folded into ``const``."""

    coefficients: tuple[tuple[str, float], ...]
    const: float = 0.0

    @property
    def coef(self) -> Mapping[str, float]:
        return MappingProxyType(dict(self.coefficients))

    def names(self) -> tuple[str, ...]:
        return tuple(n for n, _ in self.coefficients)

    def evaluate(self, values: Mapping[str, object]):
        """Value for numeric ``values`` (floats or numpy arrays) of every name used."""
        out = self.const
        for name, c in self.coefficients:
            out = out + c * values[name]
        return out

    def canonical(self) -> list:
        return [[n, _exact(c)] for n, c in self.coefficients] + [["", _exact(self.const)]]


def _exact(x: float) -> str:
    return float(x).hex()


_TOKEN = re.compile(r"[ \t]*(?:([0-9]+(?:\.[0-9]*)?(?:[eE][-+]?[0-9]+)?|\.[0-9]+(?:[eE][-+]?[0-9]+)?)|([A-Za-z_][A-Za-z0-9_]*)|(.))", re.S)


def parse_linear(text: str, where: str) -> LinearExpr:
    """Parse ``text`` such as ``"p1"``, ``"-p1 + pi/2"``, ``"s + 0.5*l0"``.

    Grammar: terms joined by ``+``/``-``; a term is a product of numbers and at
    most one name, divided by numbers only. ``where`` names the field in error
    messages.
    """
    if isinstance(text, bool) or not isinstance(text, (str, int, float)):
        raise DesignError(f"{where}: expected a linear expression (string or number), got {shown(text)}")
    if isinstance(text, float) and not math.isfinite(text):
        raise DesignError(f"{where}: expected a finite number, got {text!r}")
    src = check_text(str(text), where)

    def fail(msg: str):
        raise DesignError(f"{where}: {msg} in {shown(src)} (expected a linear expression such as 2*l1, -p1, pi/2)")

    tokens: list[tuple[str, object]] = []
    for m in _TOKEN.finditer(src):
        num, name, other = m.groups()
        if num is not None:
            value = float(num)
            if not math.isfinite(value):
                fail(f"the number {num[:20]} is too large")
            tokens.append(("num", value))
        elif name is not None:
            if len(name) > MAX_NAME:
                fail(f"the name {name[:20]}... is longer than {MAX_NAME} characters")
            tokens.append(("num", math.pi) if name == "pi" else ("name", name))
        elif other is not None and other.strip():
            if other not in "+-*/":
                fail(f"unexpected character {shown(other)}")
            tokens.append(("op", other))
    if not tokens:
        fail("empty expression")
    pos = 0

    def peek():
        return tokens[pos] if pos < len(tokens) else ("end", None)

    def atom():
        nonlocal pos
        kind, val = peek()
        if kind not in ("num", "name"):
            fail("expected a number or a name")
        pos += 1
        return kind, val

    coef: dict[str, float] = {}
    const = 0.0
    while True:
        sign = 1.0
        while peek()[0] == "op" and peek()[1] in "+-":
            sign = -sign if peek()[1] == "-" else sign
            pos += 1
        factor, name = sign, None
        kind, val = atom()
        while True:
            if kind == "num":
                factor *= val
            elif name is not None:
                fail("not linear (a product of two names)")
            else:
                name = val
            if peek() == ("op", "*"):
                pos += 1
                kind, val = atom()
            elif peek() == ("op", "/"):
                pos += 1
                kind, val = atom()
                if kind != "num":
                    fail("not linear (division by a name)")
                if val == 0:
                    fail("division by zero")
                kind, val = "num", 1.0 / val
            else:
                break
        if name is None:
            const += factor
        else:
            coef[name] = coef.get(name, 0.0) + factor
        kind, val = peek()
        if kind == "end":
            break
        if kind != "op" or val not in "+-":
            fail("missing operator between terms")
        if pos == len(tokens) - 1:
            fail("expression ends with an operator")
    if not (math.isfinite(const) and all(math.isfinite(c) for c in coef.values())):
        fail("a coefficient is not finite")
    items = tuple((n, c) for n, c in coef.items() if c != 0.0)
    return LinearExpr(items, const)


# --------------------------------------------------------------------------------------
# Loop description
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class LoopVector:
    """One term ``sign * length * (cos angle, sin angle)`` of a closed loop."""

    name: str
    length: LinearExpr
    angle: LinearExpr
    sign: int = 1
    length_text: str = ""
    angle_text: str = ""


@dataclass(frozen=True)
class LoopSpec:
    """A closed vector loop with the unknown angles p1, p2 and the drive s.

    Attributes
    ----------
    name: loop type name (``eq1``, ``eq3`` or a design's own).
    description: one line of prose.
    vectors: the loop's terms, in order.
    parameters: the constant parameters the loop uses, in order of first use.
    """

    name: str
    description: str
    vectors: tuple[LoopVector, ...]
    parameters: tuple[str, ...]
    equation: str = ""
    #: The loop's table as written (JSON text), so that it can be handed to derive.
    source: str = ""

    def __repr__(self) -> str:
        return f"LoopSpec({self.name!r}: {len(self.vectors)} vectors, parameters {', '.join(self.parameters)})"

    # ---- structure ---------------------------------------------------------------
    @property
    def unknown_vectors(self) -> tuple[int, int]:
        """Indices (A, B) of the two vectors whose angles carry p1 and p2."""
        idx = [i for i, v in enumerate(self.vectors) if any(v.angle.coef.get(u, 0.0) for u in UNKNOWNS)]
        return idx[0], idx[1]

    @property
    def angle_matrix(self) -> tuple[tuple[int, int], tuple[int, int]]:
        """Integer matrix S with (angle_A, angle_B) = S @ (p1, p2) + offsets."""
        a, b = self.unknown_vectors
        return tuple(
            tuple(int(round(self.vectors[k].angle.coef.get(u, 0.0))) for u in UNKNOWNS) for k in (a, b)
        )  # type: ignore[return-value]

    @property
    def unknown_matrix(self) -> tuple[tuple[int, int], tuple[int, int]]:
        """Integer inverse T of ``angle_matrix``: (p1, p2) = T @ (angle_A - off_A, angle_B - off_B)."""
        (s11, s12), (s21, s22) = self.angle_matrix
        det = s11 * s22 - s12 * s21
        return ((s22 * det, -s12 * det), (-s21 * det, s11 * det))

    def canonical(self) -> dict:
        return {
            "name": self.name,
            "vectors": [
                {"length": v.length.canonical(), "angle": v.angle.canonical(), "sign": v.sign} for v in self.vectors
            ],
        }

    @property
    def digest(self) -> str:
        """Hash of the loop's mathematical content (names and prose excluded)."""
        payload = json.dumps({"vectors": self.canonical()["vectors"]}, sort_keys=True).encode()
        return hashlib.sha256(payload).hexdigest()[:16]

    # ---- numeric evaluation (numpy) -------------------------------------------------
    def _values(self, s, params: Mapping[str, float]) -> dict:
        vals = dict(params)
        vals[DRIVE] = s
        return vals

    def residual(self, p1, p2, s, params: Mapping[str, float]):
        """Loop closure residual (x, y) in m for angles p1, p2 (rad) and s (m)."""
        vals = self._values(s, params)
        vals["p1"], vals["p2"] = p1, p2
        rx = 0.0
        ry = 0.0
        for v in self.vectors:
            length = v.length.evaluate(vals)
            ang = v.angle.evaluate(vals)
            rx = rx + v.sign * length * np.cos(ang)
            ry = ry + v.sign * length * np.sin(ang)
        return rx, ry

    def solve(self, s, params: Mapping[str, float], branch: int, p_ref=(0.0, 0.0)) -> "LoopSolution":
        """Closed-form position solution and velocity ratios for piston coordinate(s) ``s``.

        ``branch`` (+1/-1) picks the assembly; the angles are returned within pi of
        ``p_ref`` (rad). Points where the loop cannot close give NaN and
        ``closes == False``.
        """
        s = np.asarray(s, dtype=float)
        vals = self._values(s, params)
        ia, ib = self.unknown_vectors
        zero = np.zeros_like(s)
        kx, ky = zero.copy(), zero.copy()
        dkx, dky = zero.copy(), zero.copy()
        for k, v in enumerate(self.vectors):
            if k in (ia, ib):
                continue
            length = v.length.evaluate(vals)
            dlen = v.length.coef.get(DRIVE, 0.0)
            ang = v.angle.evaluate(vals)
            kx = kx + v.sign * length * np.cos(ang)
            ky = ky + v.sign * length * np.sin(ang)
            dkx = dkx + v.sign * dlen * np.cos(ang)
            dky = dky + v.sign * dlen * np.sin(ang)
        va, vb = self.vectors[ia], self.vectors[ib]
        a = va.sign * va.length.evaluate(vals) + zero  # signed lengths
        b = vb.sign * vb.length.evaluate(vals) + zero
        da = va.sign * va.length.coef.get(DRIVE, 0.0)
        db = vb.sign * vb.length.coef.get(DRIVE, 0.0)
        # a*uA + b*uB = d
        dx, dy = -kx, -ky
        d2 = dx * dx + dy * dy
        with np.errstate(invalid="ignore", divide="ignore"):
            k = (a * a - b * b + d2) / (2.0 * d2)
            h2 = a * a / d2 - k * k
            closes = (h2 >= 0.0) & (d2 > 0.0)
            h = np.sqrt(np.where(closes, h2, np.nan))
            # |a| vA = k d + branch h perp(d), uA = sign(a) vA
            ax = k * dx - branch * h * dy
            ay = k * dy + branch * h * dx
            uax, uay = ax / a, ay / a
            ubx, uby = (dx - ax) / b, (dy - ay) / b
            psi_a = np.arctan2(uay, uax)
            psi_b = np.arctan2(uby, ubx)
            # offsets of the two vector angles (parameters and constants)
            off = [self.vectors[i].angle.evaluate({**vals, "p1": 0.0, "p2": 0.0}) for i in (ia, ib)]
            t = self.unknown_matrix
            q = [t[r][0] * (psi_a - off[0]) + t[r][1] * (psi_b - off[1]) for r in range(2)]
            q = [p_ref[r] + np.arctan2(np.sin(q[r] - p_ref[r]), np.cos(q[r] - p_ref[r])) for r in range(2)]
            # velocity ratio: Phi_psi dpsi/ds = -Phi_s
            # Phi_psi columns: a*perp(uA), b*perp(uB); Phi_s = dk + da*uA + db*uB
            fsx = dkx + da * uax + db * ubx
            fsy = dky + da * uay + db * uby
            j11, j21 = -a * uay, a * uax
            j12, j22 = -b * uby, b * ubx
            det = j11 * j22 - j12 * j21
            dpsi_a = -(j22 * fsx - j12 * fsy) / det
            dpsi_b = -(-j21 * fsx + j11 * fsy) / det
            dq = [t[r][0] * dpsi_a + t[r][1] * dpsi_b for r in range(2)]
            cross = uax * uby - uay * ubx
        return LoopSolution(s, q[0], q[1], dq[0], dq[1], closes, cross)


@dataclass(frozen=True)
class LoopSolution:
    """Numeric loop solution at piston coordinates ``s`` (m).

    p1, p2 in rad; dp1_ds, dp2_ds in rad/m; ``closes`` whether the loop closes;
    ``cross`` the sine of the angle between the two unknown vectors (zero at a
    dead point, where the loop's Jacobian is singular).
    """

    s: np.ndarray
    p1: np.ndarray
    p2: np.ndarray
    dp1_ds: np.ndarray
    dp2_ds: np.ndarray
    closes: np.ndarray
    cross: np.ndarray


# --------------------------------------------------------------------------------------
# Parsing a loop table
# --------------------------------------------------------------------------------------
_VECTOR_KEYS = {"name", "length", "angle", "sign"}
_LOOP_KEYS = {"description", "equation", "vectors"}


def parse_loop(name: str, table: Mapping, where: str | None = None) -> LoopSpec:
    """Build a :class:`LoopSpec` from a TOML table ``{description, vectors = [...]}``."""
    where = where or f"loops.{name}"
    if not isinstance(table, Mapping):
        raise DesignError(f"{where}: expected a table with 'vectors'")
    unknown = set(table) - _LOOP_KEYS
    if unknown:
        raise DesignError(f"{where}: unknown field {shown(sorted(unknown)[0])} (valid: {', '.join(sorted(_LOOP_KEYS))})")
    if "vectors" not in table:
        raise DesignError(f"{where}: missing field 'vectors'")
    raw = table["vectors"]
    if not isinstance(raw, list) or len(raw) < 3:
        raise DesignError(f"{where}.vectors: expected a list of at least 3 vectors, got {shown(raw)}")
    if len(raw) > MAX_VECTORS:
        raise DesignError(f"{where}.vectors: {len(raw)} vectors, more than the {MAX_VECTORS} a loop may have")
    description = check_text(table.get("description"), f"{where}.description")
    equation = check_text(table.get("equation"), f"{where}.equation")
    vectors = []
    params: list[str] = []
    for i, item in enumerate(raw):
        w = f"{where}.vectors[{i}]"
        if not isinstance(item, Mapping):
            raise DesignError(f"{w}: expected a table {{length, angle, sign}}")
        bad = set(item) - _VECTOR_KEYS
        if bad:
            raise DesignError(f"{w}: unknown field {shown(sorted(bad)[0])} (valid: {', '.join(sorted(_VECTOR_KEYS))})")
        for key in ("length", "angle"):
            if key not in item:
                raise DesignError(f"{w}: missing field '{key}'")
        sign = item.get("sign", 1)
        if isinstance(sign, bool) or not isinstance(sign, int) or sign not in (1, -1):
            raise DesignError(f"{w}.sign: must be 1 or -1, got {shown(sign)}")
        vname = item.get("name", f"v{i}")
        if not isinstance(vname, str) or not _NAME.match(vname) or len(vname) > MAX_NAME:
            raise DesignError(
                f"{w}.name: expected an identifier (ASCII letters, digits, _) of at most {MAX_NAME} characters, "
                f"got {shown(vname)}"
            )
        length = parse_linear(item["length"], f"{w}.length")
        angle = parse_linear(item["angle"], f"{w}.angle")
        if any(u in length.coef for u in UNKNOWNS):
            raise DesignError(f"{w}.length: may not depend on the unknown angles p1, p2")
        if DRIVE in angle.coef:
            raise DesignError(f"{w}.angle: may not depend on the piston coordinate s")
        for n in length.names() + angle.names():
            if n not in _RESERVED and n not in params:
                params.append(n)
        vectors.append(LoopVector(vname, length, angle, int(sign), str(item["length"]), str(item["angle"])))
    spec = LoopSpec(name, description, tuple(vectors), tuple(params), equation, json.dumps(dict(table), sort_keys=True))
    carriers = [i for i, v in enumerate(vectors) if any(v.angle.coef.get(u, 0.0) for u in UNKNOWNS)]
    if len(carriers) != 2:
        raise DesignError(
            f"{where}.vectors: exactly 2 vectors must have angles depending on p1/p2, found {len(carriers)}"
        )
    for i in carriers:
        for u in UNKNOWNS:
            c = vectors[i].angle.coef.get(u, 0.0)
            if c != round(c):
                raise DesignError(f"{where}.vectors[{i}].angle: the coefficient of {u} must be an integer, got {c}")
    (s11, s12), (s21, s22) = spec.angle_matrix
    if abs(s11 * s22 - s12 * s21) != 1:
        raise DesignError(
            f"{where}.vectors: the angles of the two unknown vectors must determine p1 and p2 uniquely "
            f"(integer map with determinant +-1), got [[{s11}, {s12}], [{s21}, {s22}]]"
        )
    if not any(DRIVE in v.length.coef for v in vectors):
        raise DesignError(f"{where}.vectors: no vector length depends on the piston coordinate s")
    return spec
