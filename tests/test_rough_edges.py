"""The rough edges a new user found (issue 19): each checked against something independent of the code
that produces it (the package's metadata, the standard library's float formatting, a Markdown reading
of the text, the dynamic linker, ...)."""

import re
import tomllib
from functools import lru_cache
from importlib.metadata import version

import pytest

import pipeclamp

from conftest import ROOT

GENERATED_C = ROOT / "generated" / "c"


@lru_cache(maxsize=None)
def _fmu_text(fmi: int = 2, kind: str = "both", drive: str = "force", source: str = "<reference design>") -> dict:
    """The text files of the master hand's FMU as `pipeclamp fmu` writes them (no binary: nothing compiled)."""
    from pipeclamp_derive.codegen_fmu import fmu_context, render_fmu

    design = pipeclamp.load_design()
    hand = design.hand("master")
    ctx, files = fmu_context(hand, fmi, kind, drive, [hand.stroke[0], 0.0], source, design.digest)
    return render_fmu(ctx, files)


# ---- 9. one version number -------------------------------------------------------------------
def test_library_pkg_config_cmake_and_fmu_carry_the_package_version():
    package = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert pipeclamp.__version__ == package == version("pipeclamp")
    pc = (GENERATED_C / "pipeclamp.pc.in").read_text()
    assert re.findall(r"^Version: (\S+)$", pc, re.M) == [package]
    cmake = (GENERATED_C / "CMakeLists.txt").read_text()
    assert re.findall(r"^project\(pipeclamp VERSION (\S+) LANGUAGES C\)$", cmake, re.M) == [package]
    for name in ("README.md", "pipeclamp.h", "Makefile", "CMakeLists.txt", "pipeclamp.pc.in"):
        text = (GENERATED_C / name).read_text()
        assert f"ersion {package}" in text, name
        # the derivation's own version only as the generator's, so labelled
        for m in re.finditer(r"pipeclamp_derive \d+\.\d+\.\d+", text):
            assert "generator" in text[max(0, m.start() - 30):m.end() + 30], (name, text[m.start() - 30:m.end() + 30])
    for fmi in (2, 3):
        md = _fmu_text(fmi)["modelDescription.xml"]
        [tool] = re.findall(r'generationTool="([^"]*)"', md)
        assert tool.startswith(f"pipeclamp {package} ") and "generator pipeclamp_derive" in tool
        assert f"pipeclamp {package}" in _fmu_text(fmi)["documentation/index.html"]


# ---- 8. the moment described the same way everywhere ----------------------------------------------
def _markdown_cell_text(cell: str) -> str:
    """A Markdown table cell as a reader sees it: entities and backslash escapes resolved, code spans unquoted."""
    import html

    return html.unescape(re.sub(r"\\([!-/:-@\[-`{-~])", r"\1", cell)).replace("`", "").strip()


def test_moment_is_described_as_the_state_program_describes_it():
    import html
    import json

    manifest = json.loads((ROOT / "generated" / "manifest.json").read_text())
    said = {}
    for name, loop in manifest["loops"].items():
        [state] = [i["meaning"] for i in loop["inputs"] if i["name"] == "moment"]
        [drive] = [i["meaning"] for i in loop["drive"]["inputs"] if i["name"] == "moment"]
        said[f"{name} state program"], said[f"{name} drive"] = state, drive
    text = said["eq1 state program"]
    assert "M > 0 turns the arm toward decreasing phi1, which assists the extension" in text
    drive_h = (GENERATED_C / "pipeclamp_drive.h").read_text()
    said["pipeclamp_drive.h"] = re.search(r"^ \*   in\[1\]  moment +N\*m +(.*)$", drive_h, re.M).group(1)
    readme = (GENERATED_C / "README.md").read_text()
    said["README inputs"] = _markdown_cell_text(re.search(r"^\| `moment` \| [^|]+ \| (.*) \|$", readme, re.M).group(1))
    said["README drive inputs"] = _markdown_cell_text(
        re.search(r"^\| 1 \| `PIPECLAMP_DRIVE_IN_MOMENT` \| [^|]+ \| (.*) \|$", readme, re.M).group(1))
    for fmi in (2, 3):
        md = _fmu_text(fmi)["modelDescription.xml"]
        said[f"FMI {fmi}"] = html.unescape(re.search(r'name="moment"[^>]*description="([^"]*)"', md, re.S).group(1))
    assert {k: v for k, v in said.items() if v != text} == {}
    for name in ("pipeclamp.h", "pipeclamp_drive.h", "README.md"):
        assert "resisting" not in (GENERATED_C / name).read_text(), name
    for fmi in (2, 3):
        for rel, t in _fmu_text(fmi).items():
            assert "resisting moment" not in t, rel


def test_a_positive_moment_assists_the_extension_of_the_reference_hands():
    """What the description says, by virtual work on the Python API: where phi1 falls as s grows, M > 0
    lowers the cylinder force that holds the hand (F ds = claws M dphi1 for the generalized force -M)."""
    import numpy as np

    for hand in pipeclamp.load_design():
        s = np.linspace(*hand.stroke, 7)
        at_rest, loaded = hand.state(s, 0.0, 0.0, 0.0), hand.state(s, 0.0, 0.0, 2.0)
        g = np.asarray(at_rest.dphi1_ds)
        assert np.all(g < 0), hand.name
        assert np.all(np.asarray(loaded.force) < np.asarray(at_rest.force)), hand.name
        np.testing.assert_allclose(np.asarray(loaded.force) - np.asarray(at_rest.force), hand.claws * 2.0 * g, rtol=1e-9)


# ---- 6. the FMU's documentation shows the command that wrote it ------------------------------------
def _codes(page: str) -> list[str]:
    """The text of every <code> element of an HTML page (the standard library's parser)."""
    from html.parser import HTMLParser

    class Codes(HTMLParser):
        def __init__(self):
            super().__init__(convert_charrefs=True)
            self.depth, self.found = 0, []

        def handle_starttag(self, tag, attrs):
            if tag == "code":
                self.depth += 1
                self.found.append("")

        def handle_endtag(self, tag):
            if tag == "code":
                self.depth -= 1

        def handle_data(self, data):
            if self.depth:
                self.found[-1] += data

    p = Codes()
    p.feed(page)
    return p.found


def test_fmu_documentation_shows_the_command_with_its_arguments():
    import shlex

    for fmi, kind, source, design in ((2, "both", "<reference design>", []), (3, "cs", "my <b>design</b> 'x'.toml",
                                                                          ["--design", "my <b>design</b> 'x'.toml"])):
        page = _fmu_text(fmi, kind, "force", source)["documentation/index.html"]
        assert "<b>" not in page
        commands = [shlex.split(c) for c in _codes(page) if c.startswith("pipeclamp fmu")]
        assert commands == [["pipeclamp", "fmu", "master", "--fmi", str(fmi), "--kind", kind, "--drive", "force", *design]]
        assert not re.search(r"pipeclamp fmu\s*(?:</code>)?\s*[;)]", page)


# ---- 2. the C library built where it is: its outputs ignored by git and tolerated by derive --------
def _built_copy(tmp_path):
    """generated/ copied, its C library built in place as its README says (make, and CMake's -B build)."""
    import shutil
    import subprocess

    if shutil.which("make") is None or shutil.which("cc") is None:
        import pytest

        pytest.skip("no make or cc")
    gen = tmp_path / "generated"
    shutil.copytree(ROOT / "generated", gen, ignore=shutil.ignore_patterns("__pycache__"))
    before = {p.relative_to(gen).as_posix() for p in gen.rglob("*") if p.is_symlink() or p.is_file()}
    subprocess.run(["make", "-j2"], cwd=gen / "c", check=True, capture_output=True)
    if shutil.which("cmake"):
        subprocess.run(["cmake", "-S", ".", "-B", "build"], cwd=gen / "c", check=True, capture_output=True)
    made = {p.relative_to(gen).as_posix() for p in gen.rglob("*") if p.is_symlink() or p.is_file()} - before
    return gen, made


@pytest.mark.slow
def test_c_build_outputs_are_ignored_by_git_and_tolerated_by_derive(tmp_path):
    import subprocess
    import sys

    from pipeclamp.outdir import C_BUILD_FILES, OutputFolder

    gen, made = _built_copy(tmp_path)
    top = {m.split("/")[1] for m in made}  # c/NAME or c/build/...
    assert set(C_BUILD_FILES) <= top and len(top - {"build"}) == len(C_BUILD_FILES)
    # git's own reading of .gitignore, for every file the builds made as if they were in generated/
    names = sorted(f"generated/{m}" for m in made)
    p = subprocess.run(["git", "check-ignore", "--no-index", "--stdin"], cwd=ROOT, input="\n".join(names),
                       capture_output=True, text=True)
    assert sorted(p.stdout.split()) == names
    tracked = subprocess.run(["git", "ls-files", "generated/c"], cwd=ROOT, capture_output=True, text=True).stdout.split()
    p = subprocess.run(["git", "check-ignore", "--no-index", "--stdin"], cwd=ROOT, input="\n".join(tracked),
                       capture_output=True, text=True)
    assert p.stdout.split() == []  # no source of the library ignored
    # derive: the folder is accepted, and a derivation into it (not up to date: one file changed) succeeds
    assert OutputFolder(gen).foreign() == []
    (gen / "equations.md").write_text("changed\n")
    d = subprocess.run([sys.executable, "-m", "pipeclamp.cli", "derive", "--out", str(gen)], capture_output=True, text=True)
    assert d.returncode == 0, d.stderr
    assert (gen / "equations.md").read_text() == (ROOT / "generated" / "equations.md").read_text()
    assert all((gen / m).exists() or (gen / m).is_symlink() for m in made)  # left alone


@pytest.mark.slow
def test_only_the_exact_build_outputs_beside_the_library_are_tolerated(tmp_path):
    import os

    from pipeclamp.outdir import C_SONAME, OutputFolder

    gen, _ = _built_copy(tmp_path)
    c = gen / "c"
    planted = {"c/app.o": b"x", "c/notes.txt": b"x", "c/example.txt": b"x", "example": b"x", "pipeclamp.o": b"x"}
    for rel, data in planted.items():
        (gen / rel).write_bytes(data)
    os.symlink("/etc/passwd", c / "libpipeclamp.a.bak")
    (c / "libpipeclamp.so").unlink()
    os.symlink("/etc/passwd", c / "libpipeclamp.so")  # a build output's name, but not the Makefile's link
    (c / "example_drive").unlink()
    os.mkdir(c / "example_drive")  # a folder where the Makefile writes a file
    (c / "example_drive" / "x").write_bytes(b"x")
    foreign = OutputFolder(gen, force=True).foreign()
    assert set(foreign) == {*planted, "c/libpipeclamp.a.bak", "c/libpipeclamp.so", "c/example_drive/x"}, foreign
    assert os.readlink(c / C_SONAME).startswith("libpipeclamp.so.")


# ---- 3. the C README reads as plain text in a terminal -----------------------------------------------
def _rows(readme: str) -> list[list[str]]:
    """The cells of every table row of a Markdown text."""
    return [line[2:-2].split(" | ") for line in readme.splitlines() if line.startswith("| ") and line.endswith(" |")]


def _outside_code(cell: str) -> str:
    return re.sub(r"(`+)(.+?)\1", " ", cell)


def test_c_readme_writes_the_project_s_text_as_it_reads():
    from pipeclamp.state import FIELDS
    from pipeclamp_derive.codegen import STATUS_CODES
    from pipeclamp_derive.drive_io import INPUTS, STATES

    readme = (GENERATED_C / "README.md").read_text()
    expected = {f"`{n}`": m for n, _, m, _ in STATUS_CODES}
    expected.update({f"`PIPECLAMP_DRIVE_X_{n.upper()}`": m for n, _, m in STATES})
    expected.update({f"`PIPECLAMP_DRIVE_IN_{n.upper()}`": m for n, _, m in INPUTS})
    expected.update({f"`PIPECLAMP_OUT_{n.upper()}`": FIELDS[n][1] for n in FIELDS})
    expected.update({f"`{n}`": FIELDS[n][1] for n in ("s", "sdot", "sddot")})
    got = {}
    for cells in _rows(readme):
        if re.fullmatch(r"`PIPECLAMP_(?:OK|E_\w+)`", cells[0]):
            got[cells[0]] = cells[2]  # code, value, meaning, header
        elif len(cells) >= 4 and re.fullmatch(r"`PIPECLAMP_(?:DRIVE_X|DRIVE_IN|OUT)_\w+`", cells[1]):
            got[cells[1]] = cells[-1]
        elif len(cells) == 3 and cells[0] in ("`s`", "`sdot`", "`sddot`"):
            got[cells[0]] = cells[2]
    expected = {k: v for k, v in expected.items() if k in got}
    assert len(expected) == len(got) >= 9 + 7 + 2 + 10 + 3, sorted(set(got) - set(expected))
    assert "`PIPECLAMP_E_STROKE`" in got and "`PIPECLAMP_DRIVE_IN_MOMENT`" in got and "`PIPECLAMP_OUT_FORCE`" in got
    for key, text in expected.items():
        cell = got[key]
        assert cell.replace("`", "") == text, (key, cell)  # what a terminal shows is the text, code quoted
        plain = _outside_code(cell)
        assert not re.search(r"<[A-Za-z/!?]", plain), (key, cell)  # no HTML: placeholders are in code spans
        assert not re.search(r"(?<![A-Za-z0-9])_|_(?![A-Za-z0-9])", plain), (key, cell)  # only intraword _
        assert plain.count("*") <= 1, (key, cell)  # no emphasis: it needs two
        assert "\\" not in cell and "&" not in cell, (key, cell)
    assert "`pipeclamp_<hand>_min_time`" in got["`PIPECLAMP_E_INFEASIBLE`"]
    # and nowhere else an escape the text does not need (the design's name, design text, aside)
    design_line = next(line for line in readme.splitlines() if "digest `" in line and "&lt;" in line)
    rest = readme.replace(design_line, "")
    for escape in ("\\_", "\\*", "&lt;", "&gt;", "\\|", "\\[", "\\]", "&amp;"):
        assert escape not in rest, escape


def test_markdown_writers():
    import pytest

    from pipeclamp_derive.writers import DesignText, UnescapedText, markdown, markdown_code, markdown_text

    with pytest.raises(UnescapedText):
        markdown_text(DesignText("<img src=x>"))
    # design text: still escaped wherever it could be markup, plain where it cannot
    assert markdown("<img src=x> [a](b) _x_ *y* a_b c * d") == "&lt;img src=x&gt; \\[a\\](b) \\_x\\_ \\*y\\* a_b c * d"
    assert markdown("- item") == "\\- item" and markdown("a &amp; b & c") == "a &amp;amp; b & c"
    # a code span holds the text as CommonMark reads it back: the fence, then one space each side stripped if padded
    for text in ("a`b", "``", "x|y", "pipeclamp_<hand>_min_time", "<img src=x>"):
        span = markdown_code(text)
        fence = re.match(r"`+", span).group()
        inner = span[len(fence):-len(fence)]
        assert "`" * len(fence) not in inner and span.endswith(fence)
        if inner.startswith(" ") and inner.endswith(" ") and inner.strip():
            inner = inner[1:-1]
        assert inner.replace("\\|", "|") == text
    assert markdown_text("a limit (pipeclamp_<hand>_min_time), u < 0, > 0, [-1, 1], N*m") == \
        "a limit (`pipeclamp_<hand>_min_time`), u < 0, > 0, [-1, 1], N*m"
    assert markdown_text("see [a](b), a*b*c, > x") == "see \\[a\\](b), a\\*b\\*c, > x"


# ---- 4. the README reads a results CSV with what is installed -------------------------------------------
def test_readme_reads_a_results_csv_with_pyarrow_and_csv(tmp_path):
    import csv  # noqa: F401  (the README's expression uses it)
    import importlib.util

    import numpy as np
    import pyarrow
    import pyarrow.csv

    from pipeclamp.study import results
    from pipeclamp.study.sweep import plan, sweep

    readme = "\n".join(p.read_text() for p in [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))])  # and the docs
    assert "pandas" not in readme
    exprs = re.findall(r"`((?:pyarrow\.csv\.read_csv|list\(csv\.DictReader)\(.*?\)\)?)`", readme.replace("\n", " "))
    assert len(exprs) == 2, exprs
    p = plan(pipeclamp.load_design(), "master", ["l1=0.10:0.14:3", "l2=0.18:0.22:2"], metrics=["swing"])
    cols = sweep(p)
    path = str(tmp_path / "r.csv")
    results.write(cols, path, {"note": "a study", "units": {}})
    back, meta = results.read(path)
    assert meta["note"] == "a study"
    for expr in exprs:
        module = expr.split(".")[0].split("(")[-1]
        assert importlib.util.find_spec(module) is not None, module  # installed: the standard library, pyarrow
        table = eval(expr, {"pyarrow": pyarrow, "csv": csv, "path": path})
        if isinstance(table, list):
            assert len(table) == len(back["row"]) and list(table[0]) == list(back)
            got = {k: np.array([float(r[k]) if r[k] not in ("", "True", "False") else r[k] == "True" for r in table])
                   for k in ("row", "swing_deg")}
        else:
            assert table.column_names == list(back)
            got = {k: table.column(k).to_numpy() for k in ("row", "swing_deg")}
        for k in ("row", "swing_deg"):
            np.testing.assert_array_equal(np.asarray(got[k], float), np.asarray(back[k], float))
        np.testing.assert_array_equal(np.asarray(got["swing_deg"], float), np.asarray(cols["swing_deg"], float))


# ---- 7. every file the README's commands read ships with the repository -----------------------------
def test_readme_commands_read_only_files_the_repository_ships():
    import csv
    import shlex

    readme = "\n".join(p.read_text() for p in [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))])  # and the docs
    inputs = []
    for block in re.findall(r"```(?:sh|bash)\n(.*?)```", readme, re.S):
        for line in block.splitlines():
            words = shlex.split(line.split("#")[0]) if line.startswith("pipeclamp ") else []
            inputs += [b for a, b in zip(words, words[1:])
                       if a in ("--valve-csv", "--force-csv", "--motion-csv", "--design", "--track") and "." in b]
    assert "examples/valve_command.csv" in inputs
    for path in inputs:
        assert (ROOT / path).is_file(), path
    with open(ROOT / "examples" / "valve_command.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    t, u = [float(r["t"]) for r in rows], [float(r["u"]) for r in rows]
    assert list(rows[0]) == ["t", "u"] and t == sorted(set(t)) and all(-1 <= x <= 1 for x in u)
    assert max(u) > 0 > min(u)  # extends, then retracts: the drive both ways


# ---- 5. numbers written as the shortest text that reads back to the same double --------------------------
def test_grid_values_are_the_nearest_doubles_to_the_decimal_grid():
    from fractions import Fraction

    import numpy as np

    from pipeclamp.study.space import grid_values

    for lo, hi, n in ((0.10, 0.14, 21), (0.18, 0.22, 21), (0.04, 0.08, 11), (2e5, 4e5, 9), (-0.3, 0.7, 7),
                      (1.5, 2.5, 3), (0.1, 0.1, 1), (1e-3, 3.3e-3, 1001)):
        got = grid_values(lo, hi, n, np.arange(n))
        a, b = Fraction(str(lo)), Fraction(str(hi))  # the decimals as typed; float(Fraction) rounds correctly
        want = [float(a + (b - a) * k / (n - 1)) if n > 1 else lo for k in range(n)]
        assert [float(x) for x in got] == want, (lo, hi, n)
        assert got[0] == lo and got[-1] == hi


def _floats_round_trip(text: str) -> list[str]:
    """The numbers with a point or an exponent in ``text`` that are not the shortest text of their double."""
    return [t for t in re.findall(r"(?<![\w.])-?\d+\.\d*(?:[eE][-+]?\d+)?|(?<![\w.])-?\d+[eE][-+]?\d+", text)
            if repr(float(t)) != t]


def test_export_design_writes_the_row_as_it_was_asked_for(tmp_path):
    import tomllib

    from pipeclamp.study import results
    from pipeclamp.study.export import design_file, export_design
    from pipeclamp.study.sweep import metadata, plan, sweep

    design = pipeclamp.load_design()
    args = ["l1=0.10:0.14:21", "l2=0.18:0.22:21", "l3=0.04:0.08:11"]
    p = plan(design, "master", args, metrics=["swing"])
    text = design_file(export_design(p, 1234), 1234, "master")  # the README's row
    assert _floats_round_trip(text) == []
    master = tomllib.loads(text)["hands"]["master"]
    for name, value in (("l1", "0.11"), ("l2", "0.194"), ("l3", "0.048")):  # 1234 = 5*231 + 7*11 + 2
        assert re.search(rf"^{name} = {re.escape(value)}$", text, re.M), name
    assert (master["l1"], master["l2"], master["l3"]) == (0.11, 0.194, 0.048)
    # the sweep's results files hold the same numbers, written the same way
    cols = sweep(p)
    path = tmp_path / "r.csv"
    results.write(cols, str(path), metadata(p))
    body = path.read_text().split("\n", 1)[1]
    assert _floats_round_trip(body) == []
    assert [r.split(",")[1:4] for r in body.splitlines()[1:]][1234] == ["0.11", "0.194", "0.048"]
