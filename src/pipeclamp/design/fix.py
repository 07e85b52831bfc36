"""``pipeclamp design fix``: rewrite the derived fields of a design file that an edit made stale.

After an edit of a hand's geometry (``l2``, ``l3``, the stroke, ...) its start angles
``p1_start``/``p2_start`` may match no assembly branch any more, and its ``pipe_center`` may lie
off the moved symmetry line. :func:`fix_text` loads the design mending those fields
(:class:`.validate.Repairs`): the start angles solved at ``s = stroke[0]`` on the declared
``branch``, or where the hand declares none on the branch nearest the stale angles (the one the
file meant); the pipe's centre placed by ``pipe_distance``, or where the hand gives none moved onto
the symmetry line (its nearest point there). It then edits the values of those keys in place, on
their lines, leaving every other byte of the file (comments, spacing, order, line ends) as it was,
and reads the result back: it must parse to the old data with exactly those values changed, and
load. Anything else wrong with the design is refused with its usual one-line error.
"""

from __future__ import annotations

import os
import re
import stat
import tomllib
from dataclasses import dataclass
from pathlib import Path

from ..errors import DesignError, InputError, printable, shown_path
from ..outdir import _atomic_write
from .parse import _parse_design, parse_design, read_design_file
from .validate import Repairs

#: Decimals of the start angles written (deg), unless the file gave more: 0.0005 deg, a hundredth of
#: the tolerance with which the start angles are matched to a branch.
ANGLE_DECIMALS = 3
MAX_ANGLE_DECIMALS = 12


@dataclass(frozen=True)
class Edit:
    """One field rewritten: ``field`` (``hands.master.p1_start``), its ``old`` and ``new`` text as
    written in the file, the ``unit`` and how the new value was found (``note``)."""

    field: str
    old: str
    new: str
    unit: str
    note: str = ""

    def line(self) -> str:
        return f"{self.field}: {self.old} -> {self.new} {self.unit}" + (f" ({self.note})" if self.note else "")


# --------------------------------------------------------------------------------------
# Where each value of a TOML text is
# --------------------------------------------------------------------------------------
class _ScanError(ValueError):
    pass


@dataclass(frozen=True)
class _Value:
    """A value's span [start, end) in the text; ``elements``: an array's elements' spans, where
    each is a bare token (a number), else None."""

    start: int
    end: int
    elements: tuple[tuple[int, int], ...] | None = None


_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")
_BARE_END = set(" \t\r\n,]}#")


class _Scanner:
    """The key/value statements of a (valid) TOML text: {full key path: :class:`_Value`}.

    A small lexer of TOML's statement structure (table headers, dotted and quoted keys, strings of
    the four kinds, arrays over several lines, inline tables, comments); values are not decoded.
    Keys in arrays of tables are not recorded."""

    def __init__(self, text: str):
        self.t = text
        self.n = len(text)
        self.values: dict[tuple, _Value] = {}
        self._scan()

    def _ws(self, i: int, newlines: bool = False) -> int:
        t = self.t
        while i < self.n:
            c = t[i]
            if c in " \t" or (newlines and c in "\r\n"):
                i += 1
            elif newlines and c == "#":
                while i < self.n and t[i] != "\n":
                    i += 1
            else:
                break
        return i

    def _line_rest(self, i: int) -> int:
        """Past the end of the statement's line: spaces, a comment, the line end."""
        i = self._ws(i)
        if i < self.n and self.t[i] == "#":
            while i < self.n and self.t[i] != "\n":
                i += 1
        if i < self.n and self.t[i] == "\r":
            i += 1
        if i < self.n:
            if self.t[i] != "\n":
                raise _ScanError(f"unexpected text at offset {i}")
            i += 1
        return i

    def _key(self, i: int) -> tuple[tuple, int]:
        parts = []
        while True:
            i = self._ws(i)
            if i < self.n and self.t[i] in "\"'":
                end = self._string(i)
                parts.append(tomllib.loads("k = " + self.t[i:end])["k"])
                i = end
            else:
                m = _BARE_KEY.match(self.t, i)
                if not m:
                    raise _ScanError(f"no key at offset {i}")
                parts.append(m.group())
                i = m.end()
            i = self._ws(i)
            if i < self.n and self.t[i] == ".":
                i += 1
                continue
            return tuple(parts), i

    def _string(self, i: int) -> int:
        """The end of the string starting at ``i``."""
        t = self.t
        for quote in ('"""', "'''"):
            if t.startswith(quote, i):
                j = i + 3
                while True:
                    k = t.find(quote, j)
                    if k < 0:
                        raise _ScanError("unterminated string")
                    if quote == '"""':
                        b = k
                        while b > j and t[b - 1] == "\\":
                            b -= 1
                        if (k - b) % 2:
                            j = k + 1
                            continue
                    end = k + 3
                    while end < self.n and end < k + 5 and t[end] == quote[0]:
                        end += 1
                    return end
        q = t[i]
        j = i + 1
        while j < self.n and t[j] not in "\r\n":
            if q == '"' and t[j] == "\\":
                j += 2
                continue
            if t[j] == q:
                return j + 1
            j += 1
        raise _ScanError("unterminated string")

    def _value(self, i: int) -> _Value:
        t = self.t
        if i >= self.n:
            raise _ScanError("missing value")
        c = t[i]
        if c in "\"'":
            return _Value(i, self._string(i))
        if c == "[":
            elements = []
            bare = True
            j = self._ws(i + 1, newlines=True)
            while True:
                if j >= self.n:
                    raise _ScanError("unterminated array")
                if t[j] == "]":
                    return _Value(i, j + 1, tuple(elements) if bare else None)
                v = self._value(j)
                if v.elements is not None or t[v.start] in "\"'[{":
                    bare = False
                elements.append((v.start, v.end))
                j = self._ws(v.end, newlines=True)
                if j < self.n and t[j] == ",":
                    j = self._ws(j + 1, newlines=True)
                elif j >= self.n or t[j] != "]":
                    raise _ScanError("bad array")
        if c == "{":
            j = self._ws(i + 1)
            while True:
                if j >= self.n:
                    raise _ScanError("unterminated inline table")
                if t[j] == "}":
                    return _Value(i, j + 1)
                _, j = self._key(j)
                if j >= self.n or t[j] != "=":
                    raise _ScanError("bad inline table")
                v = self._value(self._ws(j + 1))
                j = self._ws(v.end)
                if j < self.n and t[j] == ",":
                    j = self._ws(j + 1)
        j = i
        while j < self.n and t[j] not in _BARE_END:
            j += 1
        if j == i:
            raise _ScanError(f"no value at offset {i}")
        # a date-time may hold one space ("1979-05-27 07:32:00"): take the time too
        if j + 1 < self.n and t[j] == " " and re.fullmatch(r"\d{4}-\d\d-\d\d", t[i:j]) and t[j + 1].isdigit():
            j += 1
            while j < self.n and t[j] not in _BARE_END:
                j += 1
        return _Value(i, j)

    def _scan(self) -> None:
        t, i, table = self.t, 0, ()
        while i < self.n:
            i = self._ws(i)
            if i >= self.n:
                break
            c = t[i]
            if c in "\r\n":
                i = self._line_rest(i)
            elif c == "#":
                i = self._line_rest(i)
            elif c == "[":
                many = t.startswith("[[", i)
                path, j = self._key(i + (2 if many else 1))
                close = "]]" if many else "]"
                if not t.startswith(close, j):
                    raise _ScanError(f"bad table header at offset {i}")
                table = (("[[", *path) if many else path)
                i = self._line_rest(j + len(close))
            else:
                path, j = self._key(i)
                if j >= self.n or t[j] != "=":
                    raise _ScanError(f"no '=' at offset {j}")
                v = self._value(self._ws(j + 1))
                self.values[(*table, *path)] = v
                i = self._line_rest(v.end)


# --------------------------------------------------------------------------------------
# The fix
# --------------------------------------------------------------------------------------
def _decimals(literal: str) -> int:
    m = re.fullmatch(r"[+-]?[0-9_]+(?:\.([0-9_]+))?", literal.strip())
    n = len(m.group(1).replace("_", "")) if m and m.group(1) else 0
    return min(max(n, ANGLE_DECIMALS), MAX_ANGLE_DECIMALS)


def _angle_text(x: float, decimals: int) -> str:
    text = f"{x:.{decimals}f}"
    return text[1:] if float(text) == 0.0 and text.startswith("-") else text


def _coordinate_text(x: float) -> str:
    return repr(float(x) + 0.0)


def fix_text(text: str, source: str = "<string>") -> tuple[str, list[Edit]]:
    """(the design ``text`` with its stale derived fields rewritten, the :class:`Edit` of each); the
    text unchanged and no edits where nothing needs it. DesignError (one line) for a design that
    has anything else wrong, or whose fields cannot be rewritten in place."""
    repairs = Repairs()
    _parse_design(text, source, repairs)
    if not repairs.changes:
        return text, []
    data = tomllib.loads(text)
    try:
        spans = _Scanner(text).values
    except (_ScanError, tomllib.TOMLDecodeError, RecursionError) as exc:
        raise DesignError(f"{source}: cannot be rewritten in place (its TOML is beyond what design fix edits: {exc})") \
            from None
    replacements: list[tuple[int, int, str]] = []
    edits: list[Edit] = []
    for c in repairs.changes:
        _, name = c.where.split(".", 1)
        field = f"{c.where}.{c.key}"
        v = spans.get(("hands", name, c.key))
        if c.key == "pipe_center":
            ok = v is not None and v.elements is not None and len(v.elements) == 2
            new_value = [float(x) for x in c.new]
            new = [_coordinate_text(x) for x in new_value]
            if not ok:
                _cannot(field, f"[{new[0]}, {new[1]}]", "pipe_center = [x, y]")
            old = [text[a:b] for a, b in v.elements]
            replacements += [(a, b, s) for (a, b), s in zip(v.elements, new)]
            old_text, new_text = f"[{old[0]}, {old[1]}]", f"[{new[0]}, {new[1]}]"
        else:
            if v is None or v.elements is not None or text[v.start] in "\"'{":
                _cannot(field, _angle_text(c.new, ANGLE_DECIMALS), f"{c.key} = <number>")
            old_text = text[v.start:v.end]
            new_text = _angle_text(c.new, _decimals(old_text))
            if float(new_text) == float(c.old):
                continue  # within its tolerance, and the same number as written
            new_value = float(new_text)
            replacements.append((v.start, v.end, new_text))
        data["hands"][name][c.key] = new_value
        edits.append(Edit(field, old_text, new_text, c.unit, c.note))
    out = text
    for a, b, s in sorted(replacements, reverse=True):
        out = out[:a] + s + out[b:]
    try:
        same = tomllib.loads(out) == data
    except tomllib.TOMLDecodeError:
        same = False
    if not same:
        raise DesignError(f"{source}: the rewritten file does not read back as the design with those fields changed; "
                          "nothing was written (please report it)")
    parse_design(out, source)  # it loads
    return out, edits


def _cannot(field: str, value: str, form: str):
    where = field.rsplit(".", 1)[0]
    raise DesignError(f"{field}: cannot be rewritten in place (design fix edits a line `{form}` of [{where}]); set it "
                      f"to {value} by hand")


def _same_file(a: Path, b: Path) -> bool:
    try:
        return b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


def fix_file(path, out=None) -> list[str]:
    """Fix the design file ``path`` (:func:`fix_text`), rewriting it in place (through a temporary
    file, its permissions kept) or writing the result to ``out``; the lines to print: one per
    field changed (old and new values, units), then what was written, or ``nothing to fix``."""
    from ..outdir import check_file, write_file

    p = Path(path)
    if out is not None:
        check_file(out, "--out")
        if _same_file(p, Path(out)):
            out = None
    text = read_design_file(p)
    new, edits = fix_text(text, str(p))
    lines = [e.line() for e in edits]
    if out is not None:
        write_file(out, new.encode("utf-8"), "--out")
        return lines + [f"wrote {printable(out)}" if edits else f"nothing to fix; wrote {printable(out)} unchanged"]
    if not edits:
        return ["nothing to fix"]
    target = Path(os.path.realpath(p))
    try:
        mode = stat.S_IMODE(os.stat(target).st_mode)
        if not os.access(target, os.W_OK) or not mode & 0o222:
            raise InputError(f"design file {shown_path(p)}: is read-only; give --out G to write the fixed design "
                             "elsewhere")
        _atomic_write(target, new.encode("utf-8"), mode, sync=True)
    except OSError as exc:
        raise InputError(f"design file {shown_path(p)}: cannot be rewritten ({exc.strerror or exc})") from None
    return lines + [f"updated {printable(p)}"]
