"""Text in every target language (issue 25): pipeclamp.textsafe holds each language's escaping, the
derivation's writers and the command line's messages use it. Each writer is checked against an
independent reader of its language: Python's XML parser for XML comments, a CommonMark renderer
(mistune) for Markdown, tomllib for TOML, the terminal rule (str.isprintable) for messages."""

from __future__ import annotations

import html
import re
import shutil
import tomllib
import xml.etree.ElementTree as ET
import zipfile

import mistune
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hostile import cli_inline
from pipeclamp import textsafe

#: Any text a design file or a command line can carry (lone surrogates: undecodable file names).
texts = st.text(alphabet=st.characters(codec="utf-8"), max_size=60)
hostile_bits = st.sampled_from(["--", "-", "---", "*/", "/*", "[x](y)", "![i](http://e/i.png)", "<b>", "</p>", "&amp;",
                                "\\", "`", "``", "\x1b[31m", "\x7f", "\u202e", "\u200b", "\x9b", "\n", "\t", "    ",
                                "# ", "1. ", "> ", "http://e.com", "www.e.com", "a@b.co", "$x$", "~~s~~", "|", "_a_",
                                "*em*", "?""?/", "]]>", "'", '"'])
mixed = st.lists(hostile_bits | texts, max_size=6).map("".join)


# --- the terminal ---------------------------------------------------------------------------------

@given(mixed | st.text(max_size=40))
@settings(max_examples=60, deadline=None)
def test_terminal_text_is_printable_and_printable_text_unchanged(text):
    out = textsafe.terminal(text)
    assert out.isprintable()
    if text.isprintable():
        assert out == text
    assert all(ch in out for ch in text if ch.isprintable())


@pytest.mark.parametrize("ch, shown", [("\x1b", "\\x1b"), ("\x7f", "\\x7f"), ("\x9b", "\\x9b"), ("\u202e", "\\u202e"),
                                       ("\u2066", "\\u2066"), ("\u200b", "\\u200b"), ("\n", "\\n"), ("\x00", "\\x00"),
                                       ("\udcff", "\\udcff"), ("\U000e0041", "\\U000e0041")])
def test_terminal_escapes_each_kind(ch, shown):
    assert textsafe.terminal(f"a{ch}b") == f"a{shown}b"


NAMES = ["esc\x1b[2Jx", "del\x7fx", "rlo\u202etxt.gpj", "c1\x9bx", "nl\nx", "zw\u200bx"]


@pytest.mark.parametrize("name", NAMES)
def test_messages_show_file_names_escaped(tmp_path, name):
    # an error naming the file
    code, out, err = cli_inline(["eval", "master", "--s", "0.2", "--design", tmp_path / (name + ".toml")])
    assert code == 2 and err.count("\n") == 1 and err[:-1].isprintable(), err
    # argparse's own errors
    code, out, err = cli_inline(["hands", "--" + name])
    assert code == 2 and err.count("\n") == 1 and err[:-1].isprintable(), err
    # the line announcing a file written
    target = tmp_path / (name + ".csv")
    code, out, err = cli_inline(["optimize", "master", "--csv", target])
    assert code == 0 and target.exists(), err
    line = [x for x in out.splitlines() if x.startswith("wrote ")]
    assert line and line[0].isprintable() and textsafe.terminal(str(target)) in line[0]


def test_warnings_are_escaped(capsys):
    from pipeclamp.cache import warn

    warn("a \x1b[31m\u202e warning of this test")
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err[:-1].isprintable() and "\\x1b" in err and "\\u202e" in err


# --- XML comments ---------------------------------------------------------------------------------

def _xml_chars(text: str) -> str:
    """``text`` as xml_comment shows it, but for the spaces that break its hyphens."""
    return "".join(ch if ch == " " or (ch > " " and ch.isprintable()) else f"<U+{ord(ch):04X}>" for ch in text)


@pytest.mark.slow
@given(mixed)
@settings(max_examples=120, deadline=None)
def test_xml_comments_are_well_formed_and_keep_the_text(text):
    body = textsafe.xml_comment(text)
    for doc in (f"<r><!--{body}--></r>", f'<r><!-- x "{body}" y --></r>', f"<r><!--{body}{body}--></r>"):
        ET.fromstring(doc)  # raises on a double hyphen, a trailing hyphen, a control character
    assert "--" not in body and not body.endswith("-") and not body.startswith("-")
    assert body.replace(" ", "") == _xml_chars(text).replace(" ", "")


@pytest.mark.slow
@given(mixed)
@settings(max_examples=200, deadline=None)
def test_xml_text_round_trips_through_the_parser(text):
    value = ET.fromstring(f'<r a="{textsafe.xml_text(text)}">{textsafe.xml_text(text)}</r>')
    shown = "".join(ch if ch == "\t" or (ch >= " " and ch.isprintable()) else f"<U+{ord(ch):04X}>" for ch in text)
    assert (value.text or "") == shown and value.get("a") == shown


def test_the_derivation_writers_are_the_runtime_s():
    from pipeclamp_derive import writers

    for name in ("c_comment", "c_string", "make_comment", "cmake_comment", "markdown", "markdown_code", "xml_text",
                 "xml_comment"):
        for text in ("a--b-", "*/ x /*", "[x](y)\\", "\x1b\u202e", "    # h"):
            out = getattr(writers, name)(text)
            assert isinstance(out, writers.Written) and out == getattr(textsafe, name)(text), name


def test_xml_comment_templates_use_the_comment_writer():
    """Every substitution inside an XML comment of a template goes through xml_comment."""
    from pipeclamp_derive.writers import TEMPLATES

    for t in TEMPLATES.glob("*.xml.j2"):
        for comment in re.findall(r"<!--(.*?)-->", t.read_text(), re.S):
            for expr in re.findall(r"\{\{(.*?)\}\}", comment):
                plain = re.fullmatch(r"\s*[\w.]+\s*", expr)  # a number or a plain token of the derivation
                assert "|xml_comment" in expr or plain, (t.name, expr)


# --- Markdown -------------------------------------------------------------------------------------

_RENDER = mistune.create_markdown(escape=False, plugins=["strikethrough", "table", "url"])
#: What no literal text may render to: links, images, code, emphasis, headings, lists, quotes, rules,
#: line breaks, HTML of its own.
_MARKUP = re.compile(r"<(?!/?p>)[a-z/!?]", re.I)


def _literal(markdown_text: str) -> str:
    out = _RENDER(markdown_text).strip()
    assert out.startswith("<p>") and out.endswith("</p>") and not _MARKUP.search(out[3:-4]), (markdown_text, out)
    return html.unescape(out[3:-4])


def _markdown_shown(text: str) -> str:
    return "".join(ch if ch.isprintable() else f"<U+{ord(ch):04X}>" for ch in text)


@pytest.mark.parametrize("text", ["[x](y)", "![x](y)", "![alt](http://e.com/i.png) and [a](javascript:alert(1))",
                                  "<script>alert(1)</script>", "<img src=x onerror=alert(1)>", "ends in \\",
                                  "ends in \\\\", "a\\", "`code`", "*em* _em_ **strong**", "# heading", "- item",
                                  "1. item", "> quote", "    indented code", "\tx", "---", "===", "~~strike~~",
                                  "$x^2$", "a | b", "<http://e.com>", "http://e.com", "www.e.com", "a@b.com",
                                  "&amp; &lt; &#42;", "x  ", "[x]: http://e.com", "[x][y]", "\\*not em\\*",
                                  "line\nbreak", "<!-- c -->", "]]>"])
def test_markdown_is_read_as_the_literal_text(text):
    assert _literal(textsafe.markdown(text)) == _markdown_shown(text)


@given(mixed)
@settings(max_examples=60, deadline=None)
def test_fuzzed_markdown_is_read_as_the_literal_text(text):
    if not text.strip(" "):
        return
    assert _literal(textsafe.markdown(text)) == _markdown_shown(text)
    assert _literal("x " + textsafe.markdown(text) + " x") == "x " + _markdown_shown(text) + " x"


def test_a_template_renders_design_text_in_markdown_literally():
    """As ``README.md.j2`` renders a loop's description: its own paragraph after a blank line."""
    from pipeclamp_derive.writers import DesignText, environment

    env = environment(strict=False)
    for text in ("![x](http://e/i.png)", "    code block?", "ends in \\", "<b>bold</b>", "# not a heading"):
        out = env.from_string("### Loop\n\n{{ d|markdown }}\n\n| a | b |\n|---|---|\n| {{ d|markdown }} | x |\n").render(
            d=DesignText(text))
        html_out = _RENDER(out)
        assert "<img" not in html_out and "<a " not in html_out and "<pre" not in html_out and "<b>" not in html_out
        assert html_out.count("<h3>") == 1 and "<h1>" not in html_out


# --- TOML -----------------------------------------------------------------------------------------

@pytest.mark.slow
@given(texts | mixed)
@settings(max_examples=120, deadline=None)
def test_toml_strings_round_trip(text):
    value = tomllib.loads(f"x = {textsafe.toml_string(text)}\n")["x"]
    assert value == "".join("\ufffd" if 0xD800 <= ord(c) <= 0xDFFF else c for c in text)


# --- the FMU end to end ---------------------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None, reason="needs a C compiler")
def test_an_fmu_of_a_design_named_with_hyphens_is_well_formed(tmp_path):
    from hostile import EXAMPLE

    design = tmp_path / "my--design-.toml"
    design.write_text(EXAMPLE.read_text())
    code, out, err = cli_inline(["fmu", "swing", "--design", design, "--out", tmp_path / "m.fmu"])
    assert code == 0, err
    with zipfile.ZipFile(tmp_path / "m.fmu") as z:
        text = z.read("modelDescription.xml").decode()
    ET.fromstring(text.encode())
    assert '"my- -design-.toml"' in text
    from fmpy.validation import validate_fmu  # FMPy's own check of the model description

    assert validate_fmu(str(tmp_path / "m.fmu")) == []


@pytest.mark.slow
def test_a_hostile_loop_description_is_literal_text_in_the_generated_readme(tmp_path):
    """``codegen`` of a design whose loop type's description holds an image, a link, HTML, an autolink,
    a comment's end and a trailing backslash: the C library's README shows it as text, its header's
    comment stays a comment."""
    from hostile import DESIGNS

    text = "![img](http://e/i.png) [x](y) <b>h</b> www.e.com */ x ends in \\"
    design = tmp_path / "d.toml"
    source = (DESIGNS / "markdown_html.toml").read_text().replace("@MARKER@", str(tmp_path / "marker"))
    lines = [f"description = {textsafe.toml_string(text)}" if line.startswith("description = ") else line
             for line in source.splitlines()]
    design.write_text("\n".join(lines) + "\n")
    code, out, err = cli_inline(["codegen", "--design", design, "--out", tmp_path / "c"])
    assert code == 0, err
    readme = (tmp_path / "c" / "README.md").read_text()
    rendered = _RENDER(readme)
    assert not re.search(r"<(a|img|b)\b", rendered), rendered
    paragraphs = [html.unescape(p) for p in re.findall(r"<p>(.*?)</p>", rendered, re.S)]
    assert text in paragraphs
    header = (tmp_path / "c" / "pipeclamp.h").read_text()
    line = next(x for x in header.splitlines() if "ends in" in x)
    assert line.startswith("/*") and "*/" not in line[2:] and "\\" not in line
    assert not (tmp_path / "marker").exists()
