"""Writers: design-file text made harmless for each language that generated files are written in.

A design file is untrusted input. Whatever of its text reaches a generated file (a loop's
description, names, the design file's own name) goes through exactly one writer per target
language, which escapes everything it is given. The rules are the runtime's, :mod:`pipeclamp.textsafe`
(one module of every language's escaping, shared with the command line's messages); here they are
wrapped as :class:`Written` text for the templates:

* :func:`c_comment` (inside ``/* ... */``), :func:`c_string` (inside ``"..."``);
* :func:`make_comment` (a Makefile ``#`` comment), :func:`cmake_comment` (a CMake ``#`` comment);
* :func:`markdown` (Markdown text, HTML included); :func:`markdown_code` (a Markdown code span); and for
  the project's own text, never design text, :func:`markdown_text` (plain where nothing needs escaping);
* :func:`xml_text` (XML character data and attribute values), :func:`xml_comment` (inside ``<!-- -->``).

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

from pipeclamp import textsafe

TEMPLATES = Path(__file__).parent / "templates"

#: Strings that may be rendered in code templates without a writer: identifiers, numbers, digests,
#: versions, lists of them (no quote, bracket, parenthesis, operator or comment delimiter).
PLAIN_TOKEN = re.compile(r"[A-Za-z0-9_.+\-, ]*\Z")


class DesignText(str):
    """Text from a design file. Rendered only through a writer (a template refuses it otherwise)."""


class Written(str):
    """Text a writer produced for its target language."""


def c_comment(text) -> Written:
    """:func:`pipeclamp.textsafe.c_comment`: text for the inside of a C block comment, on one line."""
    return Written(textsafe.c_comment(text))


def c_string(text) -> Written:
    """:func:`pipeclamp.textsafe.c_string`: text for the inside of a C string literal."""
    return Written(textsafe.c_string(text))


def make_comment(text) -> Written:
    """:func:`pipeclamp.textsafe.make_comment`: text for a Makefile comment line."""
    return Written(textsafe.make_comment(text))


def cmake_comment(text) -> Written:
    """:func:`pipeclamp.textsafe.cmake_comment`: text for a CMake line comment."""
    return Written(textsafe.cmake_comment(text))


def markdown(text) -> Written:
    """:func:`pipeclamp.textsafe.markdown`: text for Markdown, inline, read as the literal text it is."""
    return Written(textsafe.markdown(text))


def markdown_code(text) -> Written:
    """:func:`pipeclamp.textsafe.markdown_code`: a Markdown code span holding ``text`` as it is."""
    return Written(textsafe.markdown_code(text))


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
    lead, i = textsafe.md_lead(s)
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
    return textsafe.md_char(s, i)


def xml_text(text) -> Written:
    """:func:`pipeclamp.textsafe.xml_text`: text for XML character data or a quoted attribute value."""
    return Written(textsafe.xml_text(text))


def xml_comment(text) -> Written:
    """:func:`pipeclamp.textsafe.xml_comment`: text for the inside of an XML comment (no ``--``)."""
    return Written(textsafe.xml_comment(text))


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
    "markdown": markdown, "markdown_code": markdown_code, "markdown_text": markdown_text, "xml_text": xml_text, "xml_comment": xml_comment, "c_identifier": c_identifier, "c_expression": c_expression,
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
