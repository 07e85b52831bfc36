"""Metrics of your own: ``--metric NAME=EXPR``, an expression over a design's per-point quantities.

A grammar of its own, parsed here into a tree (never ``eval`` of user text)::

    expression := disjunction
    disjunction:= conjunction ("or" conjunction)*
    conjunction:= negation ("and" negation)*
    negation   := "not" negation | comparison
    comparison := sum (OP sum)?                   OP: <  <=  >  >=  ==  !=
    sum        := product (("+" | "-") product)*
    product    := unary (("*" | "/") unary)*
    unary      := "-" unary | power
    power      := atom ("^" NUMBER)?
    atom       := NUMBER [UNIT] | QUANTITY | METRIC | clamp_force[SIZE] | clamp_force_seated[SIZE]
                | "(" expression ")"
                | FUNCTION "(" expression ("," expression)* ")" | at "(" expression "," "s" "=" NUMBER [UNIT] ")"

The per-point quantities (:data:`POINT_QUANTITIES`) are arrays over a grid of each design: ``s``,
``phi1``, ``phi2``, ``dphi1_ds``, ``transmission_angle``, ``mechanical_advantage``, ``omega_h``
over its stroke grid (``--points``), ``force`` over the samples of its ``--profile``. A
reduction makes one number per design of them: ``min``, ``max``, ``mean`` (the trapezoidal mean
over the grid), ``range`` (max - min), ``at(EXPR, s=X)`` (the quantities evaluated at the piston
coordinate X, m). ``min(a, b)`` and ``max(a, b)`` of two arguments, ``abs`` and ``sqrt`` are
pointwise. The study's own metrics (``swing``, ``peak_force``, ``min_time``, ...) and per pipe
``clamp_force[SIZE]`` and ``clamp_force_seated[SIZE]`` (the pipe's centre free along the symmetry
line, seated on both faces of each V-block; N) are one number per design already. Comparisons give 1 (true) or 0 (false).

Units are checked: each value carries the dimension of its SI unit (m, kg, s and the angle, rad);
``+``, ``-``, ``min``/``max`` of two and comparisons need the same dimension on both sides (adding
N to m is an error naming both), ``sqrt`` halves the exponents, ``^`` takes a plain number. A
number may carry a unit (``40 deg``, ``2.5 kN``, ``0.2 m``); a bare number beside a quantity in
``+``, ``-`` or a comparison is in that quantity's displayed unit (deg for an angle, else SI), as
in ``--constraint``; in ``*`` and ``/`` it is a plain number. The result must be one number per
design; its column is ``NAME_<unit>`` (angles in deg, as the other columns).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from ..errors import InputError, shown

#: The dimension of a unit: exponents of (m, kg, s, rad).
BASES = ("m", "kg", "s", "rad")
NONE = (0.0, 0.0, 0.0, 0.0)
ANGLE = (0.0, 0.0, 0.0, 1.0)
_N = (1.0, 1.0, -2.0, 0.0)
#: Unit words a number may carry: (dimension, factor to SI).
UNITS = {
    "m": ((1.0, 0, 0, 0), 1.0), "mm": ((1.0, 0, 0, 0), 1e-3), "cm": ((1.0, 0, 0, 0), 1e-2),
    "s": ((0, 0, 1.0, 0), 1.0), "ms": ((0, 0, 1.0, 0), 1e-3),
    "kg": ((0, 1.0, 0, 0), 1.0),
    "N": (_N, 1.0), "kN": (_N, 1e3),
    "Pa": ((-1.0, 1.0, -2.0, 0), 1.0), "kPa": ((-1.0, 1.0, -2.0, 0), 1e3), "MPa": ((-1.0, 1.0, -2.0, 0), 1e6),
    "bar": ((-1.0, 1.0, -2.0, 0), 1e5),
    "J": ((2.0, 1.0, -2.0, 0), 1.0), "W": ((2.0, 1.0, -3.0, 0), 1.0), "Hz": ((0, 0, -1.0, 0), 1.0),
    "rad": (ANGLE, 1.0), "deg": (ANGLE, math.pi / 180),
}
#: Names of dimensions shown in messages and columns (the others are composed of the bases).
NAMED = {(1.0, 1.0, -2.0, 0.0): "N", (-1.0, 1.0, -2.0, 0.0): "Pa", (2.0, 1.0, -2.0, 0.0): "N*m",
         (2.0, 1.0, -3.0, 0.0): "W", (0.0, 0.0, -1.0, 0.0): "Hz", (1.0, 0.0, -1.0, 0.0): "m/s",
         (1.0, 0.0, -2.0, 0.0): "m/s^2", (-1.0, 0.0, 0.0, 1.0): "rad/m", (0.0, 0.0, -1.0, 1.0): "rad/s",
         (0.0, 1.0, -2.0, 0.0): "N/m", NONE: "1", ANGLE: "deg"}
#: Per-point quantities: (dimension, grid, meaning).
POINT_QUANTITIES = {
    "s": ((1.0, 0, 0, 0), "stroke", "piston coordinate, m"),
    "phi1": (ANGLE, "stroke", "arm angle phi1 (Eq. 2-3)"),
    "phi2": (ANGLE, "stroke", "coupler angle phi2 (Eq. 2-3)"),
    "dphi1_ds": ((-1.0, 0, 0, 1.0), "stroke", "velocity ratio dphi1/ds (Eq. 4), rad/m"),
    "transmission_angle": (ANGLE, "stroke", "transmission angle folded into [0, 90] deg"),
    "mechanical_advantage": (NONE, "stroke", "clamping force / cylinder force of the pipe touched at s (1)"),
    "omega_h": ((0, 0, -1.0, 1.0), "stroke", "hydraulic natural frequency, rad/s"),
    "force": (_N, "profile", "cylinder force along the --profile (Eq. 1), N"),
}
REDUCTIONS = ("min", "max", "mean", "range")
POINTWISE = ("abs", "sqrt")
_OPS = ("<=", ">=", "==", "!=", "<", ">")
_TOKEN = re.compile(
    r"\s*(?:(?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)(?:\s*(?P<unit>" + "|".join(sorted(UNITS, key=len, reverse=True))
    + r")(?![A-Za-z0-9_]))?(?![A-Za-z_])|(?P<op><=|>=|==|!=|<|>|[-+*/^=,])"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_]*(?:\[[^\]\s]*\])?)|(?P<paren>[()])|(?P<bad>\S))")
#: Longest expression, characters; most nodes in one.
MAX_TEXT = 1000
MAX_NODES = 200
NAME_RE = re.compile(r"\A[A-Za-z_][A-Za-z0-9_]{0,63}\Z")


def unit_text(dim) -> str:
    """The unit of dimension ``dim`` as text: a name (N, Pa, deg, ...) or the bases' product."""
    dim = tuple(float(x) for x in dim)
    if dim in NAMED:
        return NAMED[dim]
    num, den = [], []
    for b, e in zip(BASES, dim):
        if e == 0:
            continue
        k = abs(e)
        t = b if k == 1 else f"{b}^{k:g}"
        (num if e > 0 else den).append(t)
    text = "*".join(num) or "1"
    if den:
        text += "/" + (den[0] if len(den) == 1 else "(" + "*".join(den) + ")")
    return text


def parse_unit(text: str) -> tuple[tuple, float]:
    """(dimension, factor to SI) of a unit as :func:`unit_text` writes it or a column carries it: a word
    of :data:`UNITS` (``deg``, ``kN``), a product and a quotient of them with powers (``N*m``,
    ``m/s^2``, ``kg/(m*s)``); "" or "1": a plain number. InputError for another text."""
    text = str(text).strip()
    if text in ("", "1"):
        return NONE, 1.0
    num, _, den = text.partition("/")
    den = den[1:-1] if den.startswith("(") and den.endswith(")") else den
    dim, factor = [0.0] * len(BASES), 1.0
    for part, sign in ((num, 1.0), (den, -1.0)):
        if not part:
            continue
        for word in part.split("*"):
            base, _, power = word.partition("^")
            if base == "1" and not power:
                continue
            try:
                d, f = UNITS[base]
                k = float(power) if power else 1.0
            except (KeyError, ValueError):
                raise InputError(f"unit: {shown(text)} is not a unit (words: {', '.join(UNITS)})") from None
            dim = [a + sign * k * b for a, b in zip(dim, d)]
            factor *= f ** (sign * k)
    return tuple(dim), factor


def display_factor(dim) -> float:
    """SI value per displayed unit: pi/180 for an angle (shown in deg), else 1."""
    return math.pi / 180 if tuple(float(x) for x in dim) == ANGLE else 1.0


@dataclass(frozen=True)
class Node:
    """A node of an expression's tree: ``kind`` (num, quantity, scalar, pipe, op, cmp, and, or, not, neg,
    pipe_seated, reduce, pointwise, pair, at, pow), its ``items``, ``value`` (a number, a name, an operator),
    ``dim`` (None: a bare number, its unit taken from its neighbour), ``grid`` (None: one value per
    design; stroke, profile)."""

    kind: str
    items: tuple = ()
    value: object = None
    dim: tuple | None = NONE
    grid: str | None = None


class Expression:
    """A parsed metric: ``name``, ``text``, ``tree``, its ``unit`` and ``column``; what it reads:
    ``quantities`` (per point), ``metrics`` (the study's own), ``pipes`` (clamp_force[SIZE]) and
    ``seated_pipes`` (clamp_force_seated[SIZE]), pipe names."""

    def __init__(self, name: str, text: str, scalars: dict, pipe_of):
        """Parse ``text``; ``scalars``: the study's metric names -> their dimension; ``pipe_of(size)``: a
        pipe size's catalogue name (InputError if none)."""
        self.name, self.text = name, text
        self._scalars, self._pipe_of = scalars, pipe_of
        self.quantities: set[str] = set()
        self.metrics: set[str] = set()
        self.pipes: list[str] = []
        self.seated_pipes: list[str] = []
        self._count = 0
        self._tokens = self._lex(text)
        self._pos = 0
        tree = self._disjunction()
        if self._pos != len(self._tokens):
            self._fail("expected an operator or the end")
        if tree.grid is not None:
            raise InputError(f"--metric {name}: {shown(text)} is one value per point of the "
                             f"{'stroke' if tree.grid == 'stroke' else 'profile'}; reduce it to one per design "
                             "with min, max, mean, range or at(..., s=X)")
        self.tree = tree if tree.dim is not None else Node("num", (), tree.value, NONE)
        self.dim = self.tree.dim
        self.unit = unit_text(self.dim)
        from .fields import column

        self.column = column(name, "" if self.unit == "1" else self.unit)

    # ---- lexing and parsing ------------------------------------------------------------
    def _err(self, text: str):
        return InputError(f"--metric {self.name}: {text}")

    def _lex(self, text):
        out = []
        for m in _TOKEN.finditer(text):
            kind = m.lastgroup
            if kind == "bad":
                raise self._err(f"unexpected {shown(m.group(kind))} at character {m.start(kind) + 1} in {shown(text)}")
            if kind == "unit":
                kind = "num"
            if kind == "num":
                out.append(("num", (m.group("num"), m.group("unit")), m.start("num") + 1))
            else:
                out.append((kind, m.group(kind), m.start(kind) + 1))
        return out

    def _peek(self):
        return self._tokens[self._pos] if self._pos < len(self._tokens) else (None, None, len(self.text) + 1)

    def _fail(self, what: str):
        kind, tok, at = self._peek()
        got = "the end" if kind is None else shown(tok[0] if kind == "num" else tok)
        raise self._err(f"{what}, got {got} at character {at} in {shown(self.text)}")

    def _is(self, kind: str, tok) -> bool:
        k, t, _ = self._peek()
        if k == kind and t == tok:
            self._pos += 1
            return True
        return False

    def _node(self, *args, **kw) -> Node:
        self._count += 1
        if self._count > MAX_NODES:
            raise self._err(f"more than {MAX_NODES} terms")
        return Node(*args, **kw)

    def _disjunction(self):
        node = self._conjunction()
        while self._is("name", "or"):
            node = self._logic("or", node, self._conjunction())
        return node

    def _conjunction(self):
        node = self._negation()
        while self._is("name", "and"):
            node = self._logic("and", node, self._negation())
        return node

    def _negation(self):
        if self._is("name", "not"):
            a = self._negation()
            return self._node("not", (a,), None, NONE, a.grid)
        return self._comparison()

    def _logic(self, kind, a, b):
        return self._node(kind, (a, b), None, NONE, self._grid(a, b, kind))

    def _comparison(self):
        a = self._sum()
        k, op, _ = self._peek()
        if k == "op" and op in _OPS:
            self._pos += 1
            b = self._sum()
            a, b = self._same(a, b, op)
            return self._node("cmp", (a, b), op, NONE, self._grid(a, b, op))
        return a

    def _sum(self):
        a = self._product()
        while True:
            k, op, _ = self._peek()
            if k != "op" or op not in "+-":
                return a
            self._pos += 1
            b = self._product()
            a, b = self._same(a, b, op)
            a = self._node("op", (a, b), op, a.dim, self._grid(a, b, op))

    def _product(self):
        a = self._unary()
        while True:
            k, op, _ = self._peek()
            if k != "op" or op not in "*/":
                return a
            self._pos += 1
            b = self._unary()
            a, b = self._plain(a), self._plain(b)
            sign = 1.0 if op == "*" else -1.0
            dim = tuple(x + sign * y for x, y in zip(a.dim, b.dim))
            a = self._node("op", (a, b), op, dim, self._grid(a, b, op))

    def _unary(self):
        if self._is("op", "-"):
            a = self._unary()
            return self._node("neg", (a,), None, a.dim, a.grid)
        if self._is("op", "+"):
            return self._unary()
        return self._power()

    def _power(self):
        a = self._atom()
        if self._is("op", "^"):
            neg = self._is("op", "-")
            k, tok, _ = self._peek()
            if k != "num" or tok[1] is not None:
                self._fail("expected a plain number after '^'")
            self._pos += 1
            e = float(tok[0]) * (-1.0 if neg else 1.0)
            if not math.isfinite(e) or abs(e) > 16:
                self._fail("expected an exponent from -16 to 16")
            a = self._plain(a)
            return self._node("pow", (a,), e, tuple(x * e for x in a.dim), a.grid)
        return a

    def _atom(self):
        kind, tok, at = self._peek()
        if kind == "num":
            self._pos += 1
            value = float(tok[0])
            if not math.isfinite(value):
                self._fail("expected a finite number")
            if tok[1] is None:
                return self._node("num", (), value, None)
            dim, factor = UNITS[tok[1]]
            return self._node("num", (), value * factor, tuple(float(x) for x in dim))
        if kind == "paren" and tok == "(":
            self._pos += 1
            node = self._disjunction()
            if not self._is("paren", ")"):
                self._fail("expected ')'")
            return node
        if kind != "name" or tok in ("and", "or", "not"):
            self._fail("expected a number, a quantity, a metric or a function")
        self._pos += 1
        if tok in REDUCTIONS + POINTWISE + ("at",) and self._is("paren", "("):
            return self._call(tok)
        if tok in POINT_QUANTITIES:
            dim, grid, _ = POINT_QUANTITIES[tok]
            self.quantities.add(tok)
            return self._node("quantity", (), tok, tuple(float(x) for x in dim), grid)
        m = re.match(r"\A(clamp_force(?:_seated)?)(?:_N)?\[([^\]]+)\]\Z", tok)
        if m:
            pipe = self._pipe_of(m.group(2))
            seated = m.group(1) == "clamp_force_seated"
            read = self.seated_pipes if seated else self.pipes
            if pipe not in read:
                read.append(pipe)
            return self._node("pipe_seated" if seated else "pipe", (), pipe, _N)
        if tok in self._scalars:
            self.metrics.add(tok)
            return self._node("scalar", (), tok, tuple(float(x) for x in self._scalars[tok]))
        raise self._err(f"{shown(tok)} at character {at} is not a quantity, metric or function; quantities: "
                        f"{', '.join(POINT_QUANTITIES)}, clamp_force[SIZE], clamp_force_seated[SIZE]; metrics: {', '.join(self._scalars)}; "
                        f"functions: {', '.join(REDUCTIONS + POINTWISE)}, at(EXPR, s=X)")

    def _call(self, fn):
        if fn == "at" and [k[:2] for k in self._tokens[self._pos:self._pos + 2]] == [("name", "s"), ("op", "=")]:
            # at(s=X) without the expression to evaluate there
            raise self._err(f"at takes one expression and s=X: at(phi1, s=0.25), in {shown(self.text)}")
        args = [self._disjunction()]
        where = None
        while self._is("op", ","):
            if fn == "at":
                if not (self._is("name", "s") and self._is("op", "=")):
                    self._fail("expected s=X (the piston coordinate, m) in at(EXPR, s=X)")
                k, tok, _ = self._peek()
                neg = False
                if k == "op" and tok == "-":
                    self._pos += 1
                    neg = True
                    k, tok, _ = self._peek()
                if k != "num" or tok[1] not in (None, "m", "mm", "cm"):
                    self._fail("expected the piston coordinate, a number in m (or mm)")
                self._pos += 1
                where = float(tok[0]) * UNITS[tok[1] or "m"][1] * (-1.0 if neg else 1.0)
                break
            args.append(self._disjunction())
        if not self._is("paren", ")"):
            self._fail("expected ')'")
        if fn == "at":
            if where is None or len(args) != 1:
                raise self._err(f"at takes one expression and s=X: at(phi1, s=0.25), in {shown(self.text)}")
            a = args[0]
            if a.grid != "stroke":
                raise self._err(f"at(..., s=X) takes quantities over the stroke (not {'force' if a.grid else 'one value per design'})"
                                f" in {shown(self.text)}")
            return self._node("at", (a,), where, a.dim, None)
        if fn in ("min", "max") and len(args) == 2:
            a, b = self._same(args[0], args[1], fn)
            return self._node("pair", (a, b), fn, a.dim, self._grid(a, b, fn))
        if len(args) != 1:
            raise self._err(f"{fn} takes one argument{' (or two: pointwise)' if fn in ('min', 'max') else ''}, got "
                            f"{len(args)} in {shown(self.text)}")
        a = args[0]
        if fn in POINTWISE:
            a = self._plain(a) if fn == "sqrt" else a
            dim = a.dim if fn == "abs" else (None if a.dim is None else tuple(x / 2 for x in a.dim))
            return self._node("pointwise", (a,), fn, dim, a.grid)
        if a.grid is None:
            raise self._err(f"{fn}(...) reduces a quantity over the stroke or the profile; its argument is one value "
                            f"per design already, in {shown(self.text)}")
        return self._node("reduce", (a,), fn, a.dim, None)

    # ---- dimensions and grids ------------------------------------------------------------
    def _plain(self, a: Node) -> Node:
        """A bare number as a plain number."""
        if a.dim is None:
            return Node(a.kind, a.items, a.value, NONE, a.grid) if a.kind == "num" else self._fix(a, NONE)
        return a

    def _fix(self, a: Node, dim) -> Node:
        """Node ``a`` of no unit of its own (bare numbers) given dimension ``dim``: its numbers in the
        displayed unit of ``dim``."""
        if a.dim is not None:
            return a
        if a.kind == "num":
            return Node("num", (), a.value * display_factor(dim), tuple(dim), None)
        items = tuple(self._fix(i, dim) if a.kind in ("op", "neg", "pair", "pointwise") and a.value in
                      ("+", "-", None, "min", "max", "abs") else self._plain(i) for i in a.items)
        return Node(a.kind, items, a.value, tuple(dim), a.grid)

    def _same(self, a: Node, b: Node, op: str):
        if a.dim is None and b.dim is None:
            return a, b
        if a.dim is None:
            return self._fix(a, b.dim), b
        if b.dim is None:
            return a, self._fix(b, a.dim)
        if tuple(a.dim) != tuple(b.dim):
            raise self._err(f"'{op}' of {unit_text(a.dim)} and {unit_text(b.dim)} (different units) in {shown(self.text)}")
        return a, b

    def _grid(self, a: Node, b: Node, op: str):
        if a.grid and b.grid and a.grid != b.grid:
            raise self._err(f"'{op}' of a quantity over the stroke and one over the profile (force) point by point, "
                            f"in {shown(self.text)}; reduce each first")
        return a.grid or b.grid


def split_metric(text: str) -> tuple[str, str] | None:
    """(NAME, EXPR) of ``NAME=EXPR`` (None for a plain metric name); InputError for a bad NAME."""
    if not isinstance(text, str) or "=" not in text:
        return None
    head, expr = text.split("=", 1)
    if head.endswith(("<", ">", "!", "=")) or expr.startswith("="):
        raise InputError(f"--metric: expected NAME=EXPR, got {shown(text)}")
    name = head.strip()
    if not NAME_RE.match(name):
        raise InputError(f"--metric: {shown(name)} is not a metric name (letters, digits and _, not starting with a digit, "
                         "at most 64 characters) in NAME=EXPR")
    if not expr.strip():
        raise InputError(f"--metric {name}: no expression after '='")
    if len(expr) > MAX_TEXT:
        raise InputError(f"--metric {name}: the expression is longer than {MAX_TEXT} characters")
    return name, expr
