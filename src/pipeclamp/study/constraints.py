"""Constraints on a study's metrics: ``min_transmission_angle >= 40 and swing > 20``.

A small grammar of its own, parsed and evaluated here (never ``eval`` of user text)::

    expression := term ("or" term)*
    term       := factor ("and" factor)*
    factor     := "not" factor | "(" expression ")" | comparison
    comparison := operand OP operand         OP: <  <=  >  >=  ==  !=
    operand    := NUMBER [UNIT] | METRIC     (a metric's name or its column's, e.g. swing or swing_deg,
                                              clamp_force[5in] for one pipe)

Each comparison needs a metric on one side and a number on the other: a bare number is in the
metric's unit (its column says which); a number may carry a unit of the same dimension as the
metric's, as in ``--metric`` (:data:`pipeclamp.study.expression.UNITS`: ``19 deg``, ``0.3 rad``,
``45 kN``), converted to the metric's unit; another dimension is refused, naming both. A row where a metric the constraint reads has no value (a design that does not
assemble, a pipe out of reach) does not satisfy it.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, shown
from .expression import UNITS, parse_unit, unit_text

_UNIT_WORDS = "|".join(sorted(UNITS, key=len, reverse=True))
_TOKEN = re.compile(r"\s*(?:(?P<num>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?:\s*(?:" + _UNIT_WORDS
                    + r")(?![A-Za-z0-9_]))?)(?![A-Za-z_\[])|(?P<op><=|>=|==|!=|<|>)"
                    r"|(?P<name>[A-Za-z_][A-Za-z0-9_.]*(?:\[[^\]\s]*\])?)|(?P<paren>[()])|(?P<bad>\S))")
_OPS = {"<": np.less, "<=": np.less_equal, ">": np.greater, ">=": np.greater_equal, "==": np.equal,
        "!=": np.not_equal}
_FLIP = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "==": "==", "!=": "!="}
#: Longest constraint text, characters; most comparisons in one.
MAX_TEXT = 1000
MAX_TERMS = 100


@dataclass(frozen=True)
class Comparison:
    metric: str
    op: str
    value: float


@dataclass(frozen=True)
class Node:
    kind: str  # "and", "or", "not", "cmp"
    items: tuple = ()
    cmp: Comparison | None = None


class Constraint:
    """A parsed constraint: :attr:`metrics` it reads, :meth:`holds` on columns."""

    def __init__(self, text: str, resolve, units=None):
        """Parse ``text``; ``resolve(name)`` maps a metric name to its column (InputError if unknown);
        ``units``: each column's unit ("" or "1": none; a column not in it takes no number with a unit)."""
        if not isinstance(text, str) or not text.strip():
            raise InputError("--constraint: empty; expected e.g. 'min_transmission_angle >= 40'")
        if len(text) > MAX_TEXT:
            raise InputError(f"--constraint: longer than {MAX_TEXT} characters")
        self.text = text
        self._resolve = resolve
        self._units = dict(units or {})
        self._tokens = self._lex(text)
        self._pos = 0
        self._count = 0
        self.tree = self._expression()
        if self._pos != len(self._tokens):
            self._fail("expected 'and', 'or' or the end")
        self.metrics = sorted({c.metric for c in self._comparisons(self.tree)})

    # ---- parsing ----------------------------------------------------------------------
    def _lex(self, text):
        out = []
        for m in _TOKEN.finditer(text):
            kind = m.lastgroup
            if kind == "bad":
                raise InputError(f"--constraint: unexpected {shown(m.group(kind))} at character {m.start(kind) + 1} in "
                                 f"{shown(text)}")
            out.append((kind, m.group(kind), m.start(kind) + 1))
        return out

    def _peek(self):
        return self._tokens[self._pos] if self._pos < len(self._tokens) else (None, None, len(self.text) + 1)

    def _fail(self, what: str):
        kind, tok, at = self._peek()
        got = "the end" if kind is None else shown(tok)
        raise InputError(f"--constraint: {what}, got {got} at character {at} in {shown(self.text)}")

    def _word(self, word: str) -> bool:
        kind, tok, _ = self._peek()
        if kind == "name" and tok == word:
            self._pos += 1
            return True
        return False

    def _expression(self):
        items = [self._term()]
        while self._word("or"):
            items.append(self._term())
        return items[0] if len(items) == 1 else Node("or", tuple(items))

    def _term(self):
        items = [self._factor()]
        while self._word("and"):
            items.append(self._factor())
        return items[0] if len(items) == 1 else Node("and", tuple(items))

    def _factor(self):
        if self._word("not"):
            return Node("not", (self._factor(),))
        kind, tok, _ = self._peek()
        if kind == "paren" and tok == "(":
            self._pos += 1
            node = self._expression()
            kind, tok, _ = self._peek()
            if not (kind == "paren" and tok == ")"):
                self._fail("expected ')'")
            self._pos += 1
            return node
        return self._comparison()

    def _operand(self):
        kind, tok, _ = self._peek()
        if kind == "num":
            m = re.fullmatch(r"(\S+?)\s*(" + _UNIT_WORDS + r")?", tok)
            value = float(m.group(1))
            if not math.isfinite(value):
                self._fail("expected a finite number")
            self._pos += 1
            return ("num", value, m.group(2))
        if kind == "name" and tok not in ("and", "or", "not"):
            self._pos += 1
            return ("metric", self._resolve(tok))
        self._fail("expected a metric or a number")

    def _comparison(self):
        self._count += 1
        if self._count > MAX_TERMS:
            raise InputError(f"--constraint: more than {MAX_TERMS} comparisons")
        left = self._operand()
        kind, op, _ = self._peek()
        if kind != "op":
            self._fail("expected a comparison operator (<, <=, >, >=, ==, !=)")
        self._pos += 1
        right = self._operand()
        if left[0] == right[0]:
            self._fail("expected a metric on one side and a number on the other" if left[0] == "num" else
                       "a comparison takes one metric and one number")
        if left[0] == "num":
            left, right, op = right, left, _FLIP[op]
        return Node("cmp", cmp=Comparison(left[1], op, self._in_unit_of(left[1], right)))

    def _in_unit_of(self, col: str, number) -> float:
        """The number ``("num", value, unit word or None)`` in column ``col``'s unit."""
        _, value, word = number
        if word is None:
            return value
        unit = self._units.get(col)
        if unit is None:
            raise InputError(f"--constraint: {col} has no unit known here; give {value:g} without {word} (in {col}'s "
                             f"own unit) in {shown(self.text)}")
        have, f_have = UNITS[word]
        want, f_want = parse_unit(unit)
        if tuple(float(x) for x in have) != tuple(float(x) for x in want):
            raise InputError(f"--constraint: {value:g} {word} is {unit_text(have)}, {col} is in "
                             f"{unit_text(want) if unit not in ('', '1') else 'unit 1'} (different units) in {shown(self.text)}")
        out = value * f_have / f_want
        if not math.isfinite(out):
            raise InputError(f"--constraint: {value:g} {word} is not a finite number in {unit} in {shown(self.text)}")
        return out

    def _comparisons(self, node):
        if node.kind == "cmp":
            yield node.cmp
        for item in node.items:
            yield from self._comparisons(item)

    # ---- evaluation -------------------------------------------------------------------
    def holds(self, columns) -> np.ndarray:
        """Per row, whether the constraint holds; never where a metric it reads has no value (NaN)."""
        known = np.logical_and.reduce([~np.isnan(np.asarray(columns[m], dtype=float)) for m in self.metrics])
        return self._eval(self.tree, columns) & known

    def _eval(self, node, columns):
        if node.kind == "cmp":
            c = node.cmp
            x = np.asarray(columns[c.metric], dtype=float)
            with np.errstate(invalid="ignore"):
                return np.where(np.isnan(x), False, _OPS[c.op](x, c.value))
        parts = [self._eval(i, columns) for i in node.items]
        if node.kind == "not":
            return ~parts[0]
        out = parts[0]
        for p in parts[1:]:
            out = (out & p) if node.kind == "and" else (out | p)
        return out
