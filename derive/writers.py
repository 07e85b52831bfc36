"""Writers: design-file text made harmless for each language that generated files are written in.

A design file is untrusted input. Whatever of its text reaches a generated file (a loop's
description, names, the design file's own name) goes through exactly one writer per target
language, which escapes everything it is given:

* :func:`c_comment` (inside ``/* ... */``), :func:`c_string` (inside ``"..."``);
* :func:`make_comment` (a Makefile ``#`` comment), :func:`cmake_comment` (a CMake ``#`` comment);
* :func:`markdown` (Markdown text, HTML included); :func:`markdown_code` (a Markdown code span); and for
  the project's own text, never design text, :func:`markdown_text` (plain where nothing needs escaping);
* :func:`xml_text` (XML character data and attribute values).

JSON is written by :func:`json.dumps`, which escapes by itself.

The templates cannot forget a writer: :func:`environment` builds the jinja2 environment in which
every ``{{ ... }}`` is checked as it is rendered. A :class:`DesignText` (how design text enters a
template context) is refused outright, and in code templates (``strict=True``) so is any string
that no writer produced unless it is a plain token (an identifier, a number, a digest, a version).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import jinja2

TEMPLATES = Path(__file__).parent / "templates"

#: Strings that may be rendered in code templates without a writer: identifiers, numbers, digests,
#: versions, lists of them (no quote, bracket, parenthesis, operator or comment delimiter).
PLAIN_TOKEN = re.compile(r"[A-Za-z0-9_.+\-, ]*\Z")


class DesignText(str):
    """Text from a design file. Rendered only through a writer (a template refuses it otherwise)."""


class Written(str):
    """Text a writer produced for its target language."""


def _printable_ascii(text: str, extra_bad: str = "") -> str:
    """Printable ASCII kept (less ``extra_bad``); every other character as ``<U+XXXX>``."""
    out = []
    for ch in str(text):
        if " " <= ch <= "~" and ch not in extra_bad:
            out.append(ch)
        else:
            out.append(f"<U+{ord(ch):04X}>")
    return "".join(out)


def c_comment(text) -> Written:
    """Text for the inside of a C block comment, on one line.

    Printable ASCII only (no newline, no backslash: a backslash before a line end would splice the
    next line into the comment); ``*/`` and ``/*`` broken by a space, and ``??`` too (C99 trigraphs,
    ``??/`` is a backslash).
    """
    out: list[str] = []
    for ch in _printable_ascii(text, "\\"):
        prev = out[-1] if out else ""
        if (prev, ch) in (("*", "/"), ("/", "*"), ("?", "?")):
            out.append(" ")
        out.append(ch)
    return Written("".join(out))


def c_string(text) -> Written:
    """Text for the inside of a C string literal: ``\\``, ``"`` and ``?`` escaped, every byte outside
    printable ASCII written as a three-digit octal escape of its UTF-8 encoding."""
    out = []
    for b in str(text).encode("utf-8"):
        ch = chr(b)
        if ch in '\\"?':
            out.append("\\" + ch)
        elif 0x20 <= b <= 0x7E:
            out.append(ch)
        else:
            out.append(f"\\{b:03o}")
    return Written("".join(out))


def make_comment(text) -> Written:
    """Text for a Makefile comment line: printable ASCII, no backslash (it would continue the
    comment onto the next line), no newline."""
    return Written(_printable_ascii(text, "\\"))


def cmake_comment(text) -> Written:
    """Text for a CMake line comment: printable ASCII, no backslash, no newline, and no ``[`` (a
    bracket right after ``#`` would open a bracket comment)."""
    return Written(_printable_ascii(text, "\\["))


#: Characters that start inline Markdown (emphasis, code, links, tables, math, strikethrough) or
#: HTML, escaped wherever they stand; the rest of ASCII punctuation is inert mid-line once these are.
_MD_SPECIAL = set("\\`*_{}[]|~$")
_MD_ENTITY = {"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;"}
#: What makes a line a heading, list item or rule when it starts one (a quote's ``>`` is an entity).
_MD_BLOCK_START = re.compile(r"[ \t]*(?:[#+=-]|\d+[.)])")


def _inert(s: str, i: int) -> bool:
    """Whether the ``_`` or ``*`` at ``s[i]`` can never open or close emphasis where it stands (CommonMark's
    flanking rules): between two spaces, or an ``_`` between two letters or digits (intraword)."""
    before = s[i - 1] if i > 0 else ""
    after = s[i + 1] if i + 1 < len(s) else ""
    if before.isspace() and after.isspace():
        return True
    return s[i] == "_" and before.isalnum() and after.isalnum()


def _md_char(s: str, i: int) -> str:
    """The character ``s[i]`` as :func:`markdown` writes it (past a leading block marker)."""
    ch = s[i]
    if ch in "<>" or (ch == "&" and re.match(r"&[A-Za-z0-9#]", s[i:])):
        return _MD_ENTITY[ch]
    if ch in "_*" and _inert(s, i):
        return ch
    if ch in _MD_SPECIAL:
        return "\\" + ch
    return ch if ch.isprintable() else f"&lt;U+{ord(ch):04X}&gt;"


def _md_lead(s: str) -> tuple[str, int]:
    """A heading or list marker that ``s`` starts with, escaped (``# x``, ``- x``, ``1. x`` would open a
    block: its last character escaped), and where the rest starts."""
    lead = _MD_BLOCK_START.match(s)
    if not lead:
        return "", 0
    k = lead.end()
    return s[:k - 1] + "\\" + s[k - 1], k


def markdown(text) -> Written:
    """Text for Markdown, inline, safe for any text (design text included): every character that
    Markdown or HTML gives a meaning where it stands escaped (backquotes, brackets, braces, ``|``,
    ``~``, ``$``, backslashes; ``*`` and ``_`` unless they are inert where they stand, such as the
    ``_`` inside ``phi1_ref``; ``<``, ``>`` and an ``&`` that could start an entity as entities), a
    heading or list marker at the start escaped too, control characters written as ``<U+XXXX>``
    (escaped). The rest stays as it is (``( ) . - : "``: inert, with no markup possible)."""
    s = str(text)
    lead, start = _md_lead(s)
    return Written(lead + "".join(_md_char(s, i) for i in range(start, len(s))))


def markdown_code(text) -> Written:
    """A Markdown code span holding ``text`` as it is, delimiters included: inside one nothing is markup
    (HTML neither), so nothing is escaped but ``|`` (GitHub's tables split cells at it even there);
    the delimiter is a run of backquotes longer than any inside, padded with a space where the text
    starts or ends with a backquote; control characters and line ends as ``<U+XXXX>``."""
    s = "".join(ch if ch.isprintable() else f"<U+{ord(ch):04X}>" for ch in str(text)).replace("|", "\\|")
    fence = "`" * (max((len(r) for r in re.findall(r"`+", s)), default=0) + 1)
    pad = " " if s.startswith("`") or s.endswith("`") else ""
    return Written(f"{fence}{pad}{s}{pad}{fence}")


#: A name the project's text writes as code: an identifier with an underscore or a ``<placeholder>``
#: (``pipeclamp_<hand>_min_time``, ``PIPECLAMP_<HAND>_S_MIN``, ``force_max``).
_MD_CODE_NAME = re.compile(r"(?<![\w<>])(?=[\w<>]*[_<])(?:[A-Za-z]\w*|<[A-Za-z]+>)(?:\w|<[A-Za-z]+>)*(?![\w<>])")


def markdown_text(text) -> Written:
    """The project's own text (never design text: that is refused) for Markdown, written as plain as
    Markdown lets it be read in a terminal: names with an underscore or a ``<placeholder>`` as code
    spans (:func:`markdown_code`); kept as they are, where they cannot be markup: a ``<`` that starts
    no tag, comment or autolink (``u < 0``), a ``>`` past the start (``> 0``), brackets when no
    ``](``, ``][`` or ``]:`` could make a link of them, a ``*`` that is the text's only one (emphasis
    needs two: ``N*m``), a ``-`` or ``+`` past the start. For a whole table cell or line (a cell is an
    inline context of its own). Anything else as :func:`markdown` writes it."""
    if isinstance(text, DesignText):
        raise UnescapedText(f"design text {text[:40]!r} given to markdown_text: use markdown")
    s = str(text)
    links = re.search(r"\][(\[:]", s) is not None
    single_star = s.count("*") == 1
    lead, i = _md_lead(s)
    out = [lead]
    for m in _MD_CODE_NAME.finditer(s, i):
        out += [_md_plain(s, k, links, single_star) for k in range(i, m.start())]
        out.append(markdown_code(m.group()))
        i = m.end()
    out += [_md_plain(s, k, links, single_star) for k in range(i, len(s))]
    return Written("".join(out))


def _md_plain(s: str, i: int, links: bool, single_star: bool) -> str:
    """The character ``s[i]`` of the project's text outside its code spans (see :func:`markdown_text`)."""
    ch = s[i]
    nxt = s[i + 1] if i + 1 < len(s) else ""
    if (ch == "<" and not re.match(r"[A-Za-z/!?]", nxt)) or (ch == ">" and i > 0) or (ch in "[]" and not links) \
            or (ch == "*" and single_star):
        return ch
    return _md_char(s, i)


_XML_ENTITY = {"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&apos;"}


def xml_text(text) -> Written:
    """Text for XML character data or a quoted attribute value: markup characters as entities,
    characters XML 1.0 cannot hold (control characters) as ``<U+XXXX>`` (escaped)."""
    out = []
    for ch in str(text):
        if ch in _XML_ENTITY:
            out.append(_XML_ENTITY[ch])
        elif ch in "\t" or (ch >= " " and ch.isprintable()):
            out.append(ch)
        else:
            out.append(f"&lt;U+{ord(ch):04X}&gt;")
    return Written("".join(out))


def c_identifier(text) -> Written:
    """A name used as (part of) a C identifier: it must already be one (the loader makes sure)."""
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", str(text)):
        raise ValueError(f"not a C identifier: {text!r}")
    return Written(str(text))


def c_double(x) -> Written:
    """A double as a C literal: the shortest text that reads back to the same number (``0.2``, not
    ``0.20000000000000001``); always with a point or an exponent, so that C reads a double."""
    value = float(x)
    if not math.isfinite(value):
        raise ValueError(f"not a finite double: {x!r}")
    text = repr(value)
    return Written(text if any(c in text for c in ".eE") else text + ".0")


class UnescapedText(ValueError):
    """A template rendered text without a writer."""


_C_EXPRESSION = re.compile(r"[A-Za-z0-9_ .+\-*/(),\[\]]*\Z")


def c_expression(text) -> Written:
    """A C expression the derivation printed (SymPy's C printer, of the derivation's own symbols): it
    is refused unless it holds nothing but names, numbers, operators, parentheses and brackets (no
    quote, comment, brace, semicolon or preprocessor line), and never design text."""
    if isinstance(text, DesignText) or not _C_EXPRESSION.match(str(text)) or "/*" in str(text) or "//" in str(text):
        raise UnescapedText(f"not a plain C expression: {str(text)[:40]!r}")
    return Written(str(text))


def rendered(text) -> Written:
    """What a template macro rendered (every substitution inside it already went through its writer),
    to use where the macro is called."""
    if isinstance(text, DesignText):
        raise UnescapedText(f"design text {text[:40]!r} rendered without a writer")
    return Written(str(text))


WRITERS = {
    "c_comment": c_comment, "c_string": c_string, "make_comment": make_comment, "cmake_comment": cmake_comment,
    "markdown": markdown, "markdown_code": markdown_code, "markdown_text": markdown_text, "xml_text": xml_text, "c_identifier": c_identifier, "c_expression": c_expression,
    "rendered": rendered, "c_double": c_double,
}


class _TemplateCache(jinja2.BytecodeCache):
    """Compiled templates kept in the verified cache (:mod:`pipeclamp.cache`, kind ``templates``):
    compiling the templates costs more than rendering them. An entry's key covers the template's
    name and source (jinja2's checksum of it), the environment's options, jinja2's and Python's
    versions."""

    def _key(self, bucket) -> tuple[str, str]:
        import sys

        from pipeclamp.cache import key_of

        name = "".join(c if c.isalnum() else "_" for c in bucket.key)[:40]
        return name, key_of("templates", bucket.key, bucket.checksum, jinja2.__version__, sys.version,
                            bucket.environment.trim_blocks, bucket.environment.lstrip_blocks)

    def load_bytecode(self, bucket) -> None:
        from .artifacts import cached_blob

        data = cached_blob("templates", *self._key(bucket))
        if data is not None:
            bucket.bytecode_from_string(data)

    def dump_bytecode(self, bucket) -> None:
        from .artifacts import store_blob

        store_blob("templates", *self._key(bucket), bucket.bytecode_to_string())


def environment(strict: bool, folder: Path = TEMPLATES, trim: bool = True) -> jinja2.Environment:
    """The jinja2 environment of the templates in ``folder``.

    Every rendered value is checked: a :class:`DesignText` must go through a writer; with
    ``strict`` (code: C, Makefile, CMake, XML) any other string must too, unless it is a plain
    token (:data:`PLAIN_TOKEN`). The ``ljust`` filter pads while keeping what a writer produced.
    ``trim``: jinja2's trim_blocks and lstrip_blocks.
    """

    def finalize(value):
        if isinstance(value, Written) or isinstance(value, (bool, int, float)) or value is None:
            return value
        if isinstance(value, DesignText):
            raise UnescapedText(f"design text {value[:40]!r} rendered without a writer")
        if strict and isinstance(value, str) and not PLAIN_TOKEN.match(value):
            raise UnescapedText(f"text {value[:40]!r} rendered without a writer in a code template")
        return value

    def ljust(value, width: int):
        padded = str(value).ljust(width)
        return Written(padded) if isinstance(value, Written) or PLAIN_TOKEN.match(str(value)) else padded

    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(folder),
        bytecode_cache=_TemplateCache(),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        trim_blocks=trim,
        lstrip_blocks=trim,
        autoescape=False,
        finalize=finalize,
    )
    env.filters.update(WRITERS)
    env.filters["ljust"] = ljust
    return env
