"""No code from a design file: its text reaches generated C, Makefiles, CMake and Markdown escaped."""

import json
import shutil
import subprocess

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hostile import EXAMPLE, cli, hostile_design

CC = shutil.which("cc")
needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler")


def _symbols(lib) -> str:
    return subprocess.run(["nm", str(lib)], capture_output=True, text=True).stdout


@needs_cc
@pytest.mark.slow
def test_description_closing_the_comment_adds_no_constructor(tmp_path):
    marker = tmp_path / "MARKER"
    design = hostile_design("c_constructor.toml", tmp_path, marker)
    out = tmp_path / "out"
    p = cli("codegen", "--design", design, "--out", out, "--build")
    assert p.returncode == 0, p.stderr
    header = (out / "pipeclamp.h").read_text()
    assert "* / __attribute__((constructor))" in header and "/ *" in header
    assert "payload_ctor" not in _symbols(out / "libpipeclamp.so")
    subprocess.run([str(out / "example")], capture_output=True)
    # the runtime compiles the same sources into its cache and loads them
    p = cli("eval", "swing", "--s", "0.3", "--design", design, "--json", env={"PIPECLAMP_CACHE": str(tmp_path / "cache")})
    assert p.returncode == 0, p.stderr
    assert not marker.exists()


@needs_cc
@pytest.mark.slow
def test_trigraphs_in_a_description_do_not_splice_lines(tmp_path):
    design = hostile_design("c_trigraph.toml", tmp_path, tmp_path / "MARKER")
    p = cli("codegen", "--design", design, "--out", tmp_path / "out", "--build")  # -Wall -Werror: no trigraph warning
    assert p.returncode == 0, p.stderr
    assert "??" not in (tmp_path / "out" / "pipeclamp.h").read_text()


def _file_named(tmp_path, name):
    path = tmp_path / name
    path.write_text(EXAMPLE.read_text())
    return path


@needs_cc
@pytest.mark.skipif(shutil.which("make") is None, reason="no make")
@pytest.mark.slow
def test_design_file_name_cannot_run_commands_in_make(tmp_path):
    design = _file_named(tmp_path, "d\n$(shell touch MARKER)\nall:\n\ttouch MARKER2\n\\\n.toml")
    out = tmp_path / "out"
    p = cli("codegen", "--design", design, "--out", out)
    assert p.returncode == 0, p.stderr
    first = (out / "Makefile").read_text().splitlines()[0]
    assert first.startswith("# Makefile") and "<U+000A>" in first and "\\" not in first
    m = subprocess.run(["make", "-s", "libpipeclamp.a"], cwd=out, capture_output=True, text=True)
    assert m.returncode == 0, m.stderr
    assert not (out / "MARKER").exists() and not (out / "MARKER2").exists()


@needs_cc
@pytest.mark.skipif(shutil.which("cmake") is None, reason="no cmake")
@pytest.mark.slow
def test_design_file_name_cannot_run_commands_in_cmake(tmp_path):
    design = _file_named(tmp_path, "d\nexecute_process(COMMAND touch MARKER)\n#[[\n.toml")
    out = tmp_path / "out"
    assert cli("codegen", "--design", design, "--out", out).returncode == 0
    first = (out / "CMakeLists.txt").read_text().splitlines()[0]
    assert "execute_process" in first and first.startswith("# ") and "[" not in first
    c = subprocess.run(["cmake", "-S", str(out), "-B", str(tmp_path / "build")], capture_output=True, text=True)
    assert c.returncode == 0, c.stderr
    assert not (out / "MARKER").exists() and not (tmp_path / "build" / "MARKER").exists()


@pytest.mark.slow
def test_design_file_name_in_the_markdown_report_is_text(tmp_path):
    design = _file_named(tmp_path, "<img src=x onerror=alert(1)> [a](javascript:x).toml")
    out = tmp_path / "gen"
    p = cli("derive", "--design", design, "--out", out)
    assert p.returncode == 0, p.stderr
    md = (out / "equations.md").read_text()
    # no HTML, and no link: the brackets escaped, the parenthesis after them then plain text
    assert "<img" not in md and "&lt;img src=x onerror=alert(1)&gt; \\[a\\](javascript:x)" in md
    report = json.loads((out / "equations.json").read_text())
    assert report["design"]["source"].startswith("<img")  # JSON holds the text as it is, escaped by JSON


# ---- the writers, property by property ---------------------------------------------------------
texts = st.text(alphabet=st.characters(codec="utf-8"), max_size=60)


@needs_cc
@settings(max_examples=25, deadline=None)
@given(texts)
@pytest.mark.slow
def test_c_comment_writer_never_leaves_the_comment(tmp_path_factory, text):
    from pipeclamp_derive.writers import c_comment

    folder = tmp_path_factory.mktemp("cc")
    src = folder / "x.c"
    src.write_text(f"/* {c_comment(text)} */\nint pipeclamp_only_symbol;\n")
    p = subprocess.run([CC, "-std=c99", "-Wall", "-Wextra", "-Werror", "-c", str(src), "-o", str(folder / "x.o")],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    names = [line.split()[-1] for line in _symbols(folder / "x.o").splitlines() if line.strip()]
    assert names == ["pipeclamp_only_symbol"]


@needs_cc
@settings(max_examples=15, deadline=None)
@given(texts)
@pytest.mark.slow
def test_c_string_writer_round_trips(tmp_path_factory, text):
    from pipeclamp_derive.writers import c_string

    folder = tmp_path_factory.mktemp("cs")
    src = folder / "x.c"
    src.write_text('#include <stdio.h>\nint main(void) { fputs("' + c_string(text) + '", stdout); return 0; }\n')
    p = subprocess.run([CC, "-std=c99", "-Wall", "-Werror", str(src), "-o", str(folder / "x")], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    out = subprocess.run([str(folder / "x")], capture_output=True).stdout
    assert out == text.encode("utf-8").split(b"\0")[0]


@given(texts)
@settings(deadline=None)  # its first example imports the derivation's writers
def test_line_comment_writers_stay_on_one_line(text):
    from pipeclamp_derive.writers import cmake_comment, make_comment, markdown, xml_text

    for w in (make_comment, cmake_comment):
        out = w(text)
        assert out.isprintable() and out.isascii() and "\\" not in out
    assert "[" not in cmake_comment(text)
    md = markdown(text)
    assert "<" not in md and ">" not in md and "\n" not in md
    x = xml_text(text)
    assert "<" not in x and "&" not in x.replace("&amp;", "").replace("&lt;", "").replace("&gt;", "").replace(
        "&quot;", "").replace("&apos;", "").replace("&#9;", "")


def test_a_template_cannot_render_design_text_without_a_writer(tmp_path):
    from pipeclamp_derive.writers import DesignText, UnescapedText, environment

    (tmp_path / "t.j2").write_text("/* {{ x }} */\n")
    env = environment(strict=True, folder=tmp_path)
    with pytest.raises(UnescapedText):
        env.get_template("t.j2").render(x=DesignText("*/ int evil; /*"))
    with pytest.raises(UnescapedText):
        env.get_template("t.j2").render(x="text (with parentheses)")
    assert env.get_template("t.j2").render(x="plain_token.1") == "/* plain_token.1 */\n"
    (tmp_path / "u.j2").write_text("/* {{ x|c_comment }} */\n")
    assert env.get_template("u.j2").render(x=DesignText("*/ int evil; /*")) == "/* * / int evil; / * */\n"
