"""Text made harmless for each language pipeclamp writes it into: the one place of every escaping rule.

Untrusted text (a design file's names and descriptions, the design file's own name, a file name
given on the command line) reaches terminals and generated files. Each target has exactly one
function here, which escapes everything it is given and is used wherever that target is written:

* :func:`terminal`: a message on the terminal (errors, warnings, ``wrote FILE``): every character
  that is not printable (C0 and C1 controls, ESC, DEL, bidirectional overrides such as U+202E and
  other format characters, separators but the space, unpaired surrogates of undecodable file
  names) as a Python escape (``\\x1b``, ``\\u202e``), the rest as it is;
* :func:`c_comment` (inside ``/* ... */``), :func:`c_string` (inside ``"..."``);
* :func:`make_comment` (a Makefile ``#`` comment), :func:`cmake_comment` (a CMake ``#`` comment);
* :func:`markdown` (Markdown text, inline, HTML included), :func:`markdown_code` (a Markdown code span);
* :func:`xml_text` (XML character data and attribute values), :func:`xml_comment` (inside ``<!-- -->``);
* :func:`toml_string` (a TOML basic string, quotes included).

JSON is written by :func:`json.dumps`, which escapes by itself. The derivation (``derive/writers.py``)
wraps these for its templates; it and this runtime share them, pure Python without dependencies.
"""

from __future__ import annotations

import re

# --- the terminal ---------------------------------------------------------------------------------

_TERMINAL_NAMED = {"\t": "\\t", "\n": "\\n", "\r": "\\r"}


def terminal(text) -> str:
    """``text`` for a terminal: every character that is not printable written as its Python escape
    (``\\t``, ``\\n``, ``\\x1b``, ``\\x7f``, ``\\x9b``, ``\\u202e``, ``\\udcff``, ``\\U000e0001``), the rest
    unchanged (a backslash too, so that a file name reads as it is spelt)."""
    s = str(text)
    if s.isprintable():
        return s
    out = []
    for ch in s:
        if ch.isprintable():
            out.append(ch)
        elif ch in _TERMINAL_NAMED:
            out.append(_TERMINAL_NAMED[ch])
        else:
            n = ord(ch)
            out.append(f"\\x{n:02x}" if n < 0x100 else f"\\u{n:04x}" if n < 0x10000 else f"\\U{n:08x}")
    return "".join(out)


# --- C, Makefiles, CMake --------------------------------------------------------------------------

def printable_ascii(text, extra_bad: str = "") -> str:
    """Printable ASCII kept (less ``extra_bad``); every other character as ``<U+XXXX>``."""
    return "".join(ch if " " <= ch <= "~" and ch not in extra_bad else f"<U+{ord(ch):04X}>" for ch in str(text))


def c_comment(text) -> str:
    """Text for the inside of a C block comment, on one line.

    Printable ASCII only (no newline, no backslash: a backslash before a line end would splice the
    next line into the comment); ``*/`` and ``/*`` broken by a space, and ``??`` too (C99 trigraphs,
    ``??/`` is a backslash).
    """
    out: list[str] = []
    for ch in printable_ascii(text, "\\"):
        prev = out[-1] if out else ""
        if (prev, ch) in (("*", "/"), ("/", "*"), ("?", "?")):
            out.append(" ")
        out.append(ch)
    return "".join(out)


def c_string(text) -> str:
    """Text for the inside of a C string literal: ``\\``, ``"`` and ``?`` escaped, every byte outside
    printable ASCII written as a three-digit octal escape of its UTF-8 encoding."""
    out = []
    for b in str(text).encode("utf-8", "surrogatepass"):
        ch = chr(b)
        if ch in '\\"?':
            out.append("\\" + ch)
        elif 0x20 <= b <= 0x7E:
            out.append(ch)
        else:
            out.append(f"\\{b:03o}")
    return "".join(out)


def make_comment(text) -> str:
    """Text for a Makefile comment line: printable ASCII, no backslash (it would continue the
    comment onto the next line), no newline."""
    return printable_ascii(text, "\\")


def cmake_comment(text) -> str:
    """Text for a CMake line comment: printable ASCII, no backslash, no newline, and no ``[`` (a
    bracket right after ``#`` would open a bracket comment)."""
    return printable_ascii(text, "\\[")


# --- Markdown -------------------------------------------------------------------------------------

#: Characters that start inline Markdown (emphasis, code, links, images, tables, math,
#: strikethrough, a backslash escape) or HTML, escaped wherever they stand; the rest of ASCII
#: punctuation is inert mid-line once these are.
MD_SPECIAL = set("\\`*_{}[]|~$")
MD_ENTITY = {"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;"}
#: What makes a line a heading, list item or rule when it starts one (a quote's ``>`` is an entity).
MD_BLOCK_START = re.compile(r"(?:[#+=-]|\d+[.)])")
#: Where GitHub's Markdown makes a link of plain text (its autolink extension): a scheme's ``://``,
#: ``www.``, and an address's ``@``; the character escaped is the one after the match's start.
_MD_AUTOLINK = re.compile(r"(?<=[A-Za-z])(:)(?=//)|(?<![\w.])(?i:www)(\.)|(?<=\w)(@)(?=\w)")


def _inert(s: str, i: int) -> bool:
    """Whether the ``_`` or ``*`` at ``s[i]`` can never open or close emphasis where it stands (CommonMark's
    flanking rules): between two spaces, or an ``_`` between two letters or digits (intraword)."""
    before = s[i - 1] if i > 0 else ""
    after = s[i + 1] if i + 1 < len(s) else ""
    if before.isspace() and after.isspace():
        return True
    return s[i] == "_" and before.isalnum() and after.isalnum()


def md_char(s: str, i: int, autolinks: frozenset = frozenset()) -> str:
    """The character ``s[i]`` as :func:`markdown` writes it (past a leading block marker);
    ``autolinks``: the positions of characters that would make an autolink (escaped)."""
    ch = s[i]
    if ch in "<>" or (ch == "&" and re.match(r"&[A-Za-z0-9#]", s[i:])):
        return MD_ENTITY[ch]
    if i in autolinks:
        return "\\" + ch
    if ch in "_*" and _inert(s, i):
        return ch
    if ch in MD_SPECIAL:
        return "\\" + ch
    return ch if ch.isprintable() else f"&lt;U+{ord(ch):04X}&gt;"


def md_autolinks(s: str) -> frozenset:
    """The positions in ``s`` of the characters :func:`markdown` escapes so that no autolink forms."""
    return frozenset(m.start(m.lastindex) for m in _MD_AUTOLINK.finditer(s))


def md_lead(s: str) -> tuple[str, int]:
    """How ``s`` starts, made inert, and where the rest starts: leading spaces as character references
    (four would start a code block), then a heading, list or rule marker (``# x``, ``- x``, ``1. x``)
    with its last character escaped."""
    k = len(s) - len(s.lstrip(" "))
    spaces = "&#32;" * k
    lead = MD_BLOCK_START.match(s, k)
    if not lead:
        return spaces, k
    end = lead.end()
    return spaces + s[k:end - 1] + "\\" + s[end - 1], end


def markdown(text) -> str:
    """Text for Markdown, inline, safe for any text (design text included), read as the literal
    text it is: every character that Markdown or HTML gives a meaning where it stands escaped
    (backquotes, brackets (links, images), braces, ``|``, ``~``, ``$``, backslashes (one at the end
    too); ``*`` and ``_`` unless they are inert where they stand, such as the ``_`` inside
    ``phi1_ref``; ``<``, ``>`` and an ``&`` that could start an entity as entities), a heading or list
    marker or indentation at the start, spaces at the end, what would make an autolink (``://``, ``www.``, ``a@b``)
    escaped too, control and format characters written as ``<U+XXXX>`` (escaped). The rest stays as
    it is (``( ) . - : ! "``: inert once the brackets are escaped)."""
    s = str(text)
    lead, start = md_lead(s)
    links = md_autolinks(s)
    end = max(start, len(s.rstrip(" ")))  # trailing spaces as references too: two before a line end would break it
    return lead + "".join(md_char(s, i, links) for i in range(start, end)) + "&#32;" * (len(s) - end)


def markdown_code(text) -> str:
    """A Markdown code span holding ``text`` as it is, delimiters included: inside one nothing is markup
    (HTML neither), so nothing is escaped but ``|`` (GitHub's tables split cells at it even there);
    the delimiter is a run of backquotes longer than any inside, padded with a space where the text
    starts or ends with a backquote; control characters and line ends as ``<U+XXXX>``."""
    s = "".join(ch if ch.isprintable() else f"<U+{ord(ch):04X}>" for ch in str(text)).replace("|", "\\|")
    fence = "`" * (max((len(r) for r in re.findall(r"`+", s)), default=0) + 1)
    pad = " " if s.startswith("`") or s.endswith("`") else ""
    return f"{fence}{pad}{s}{pad}{fence}"


# --- XML ------------------------------------------------------------------------------------------

XML_ENTITY = {"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&apos;"}


def xml_text(text) -> str:
    """Text for XML character data or a quoted attribute value: markup characters as entities, a tab
    as a character reference (kept in an attribute), characters XML 1.0 cannot hold (control
    characters) and format characters as ``<U+XXXX>`` (escaped)."""
    out = []
    for ch in str(text):
        if ch in XML_ENTITY:
            out.append(XML_ENTITY[ch])
        elif ch == "\t":
            out.append("&#9;")  # as a reference: an attribute's value would turn a tab into a space
        elif ch >= " " and ch.isprintable():
            out.append(ch)
        else:
            out.append(f"&lt;U+{ord(ch):04X}&gt;")
    return "".join(out)


def xml_comment(text) -> str:
    """Text for the inside of an XML comment (``<!-- ... -->``), where entities mean nothing: printable
    characters as they are, others as ``<U+XXXX>``; no ``--`` (a double hyphen may not stand in a
    comment: each is broken by a space) and no ``-`` at either end (``--->`` or ``<!---`` would
    make one with the delimiters: a space put beside it)."""
    s = "".join(ch if ch == " " or (ch > " " and ch.isprintable()) else f"<U+{ord(ch):04X}>" for ch in str(text))
    while "--" in s:
        s = s.replace("--", "- -")
    if s.startswith("-"):
        s = " " + s
    if s.endswith("-"):
        s += " "
    return s


# --- TOML -----------------------------------------------------------------------------------------

def toml_string(text) -> str:
    """A TOML basic string (quotes included) holding ``text`` exactly: ``"`` and ``\\`` escaped, every
    character that is not printable (controls, DEL, format characters, line ends) as ``\\uXXXX`` or
    ``\\UXXXXXXXX`` (a lone surrogate, which TOML cannot hold, as U+FFFD)."""
    out = []
    for c in str(text):
        if c in '"\\':
            out.append("\\" + c)
        elif c.isprintable():
            out.append(c)
        else:
            n = 0xFFFD if 0xD800 <= ord(c) <= 0xDFFF else ord(c)
            out.append(f"\\u{n:04X}" if n < 0x10000 else f"\\U{n:08X}")
    return '"' + "".join(out) + '"'
