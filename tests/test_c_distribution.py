"""The generated C folder as a deliverable: its README, make install / CMake install, and programs
built against the installed library (C, C++, pkg-config, find_package, add_subdirectory), their
numbers checked against the Python API on CasADi's virtual machine (an independent path)."""

import os
import re
import shutil
import stat
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

import pipeclamp

from pipeclamp.compiled import FULL_OUTPUTS, reset_backends

from conftest import ROOT

GENERATED_C = ROOT / "generated" / "c"
README = GENERATED_C / "README.md"
pytestmark = pytest.mark.skipif(shutil.which("cc") is None or shutil.which("make") is None, reason="no cc or make")
needs_pkg_config = pytest.mark.skipif(shutil.which("pkg-config") is None, reason="no pkg-config")
needs_cxx = pytest.mark.skipif(shutil.which("c++") is None, reason="no C++ compiler")
needs_cmake = pytest.mark.skipif(shutil.which("cmake") is None, reason="no cmake")
HEADERS = ("pipeclamp.h", "pipeclamp_drive.h", "pipeclamp_sweep.h")
#: The shared library's file and SONAME: the package's version and its major (issue 19).
SHARED = f"libpipeclamp.so.{pipeclamp.__version__}"
SONAME = f"libpipeclamp.so.{pipeclamp.__version__.split('.')[0]}"


def _run(cmd, cwd=None, env=None, shell=False):
    p = subprocess.run(cmd, cwd=cwd, env={**os.environ, **(env or {})}, capture_output=True, text=True, shell=shell)
    assert p.returncode == 0, f"{cmd}: {p.stdout}\n{p.stderr}"
    return p.stdout


def _blocks(text: str) -> list[tuple[str, str]]:
    """The fenced code blocks of a Markdown text: (language, code), in order."""
    return re.findall(r"^```(\w*)\n(.*?)^```", text, re.S | re.M)


def _block_after(blocks, lang: str, then: str) -> tuple[str, str]:
    """The first block in ``lang`` and the block right after it, which must be in ``then``."""
    i = next(k for k, (lg, _) in enumerate(blocks) if lg == lang)
    assert blocks[i + 1][0] == then
    return blocks[i][1], blocks[i + 1][1]


def _commands(sh: str) -> list[str]:
    """The command lines of a shell block, comments and `export` lines left out."""
    lines = [line.split(" #")[0].strip() for line in sh.splitlines()]
    return [line for line in lines if line and not line.startswith(("#", "export "))]


@contextmanager
def casadi_backend():
    old = os.environ.get("PIPECLAMP_BACKEND")
    os.environ["PIPECLAMP_BACKEND"] = "casadi"
    reset_backends()
    try:
        yield
    finally:
        if old is None:
            del os.environ["PIPECLAMP_BACKEND"]
        else:
            os.environ["PIPECLAMP_BACKEND"] = old
        reset_backends()


def _snippet_line(line: str) -> dict[str, float]:
    """`s = X m: phi1 = Y rad, dphi1 = Z rad/s, force = F N` as numbers."""
    m = re.fullmatch(r"s = (\S+) m: phi1 = (\S+) rad, dphi1 = (\S+) rad/s, force = (\S+) N", line.strip())
    assert m, line
    return dict(zip(("s", "phi1", "dphi1", "force"), map(float, m.groups())))


def _check_snippet_output(line: str, snippet: str, design) -> None:
    """The snippet's printed numbers (6 decimals) against the Python API on CasADi at its inputs."""
    hand = design.hand(re.search(r"pipeclamp_(\w+)_eval\(", snippet).group(1))
    number = r"(-?[\d.]+(?:e-?\d+)?)"
    call = re.search(rf"eval\(s, {number}, {number}, {number}[,)]", snippet)  # C: the call, C++: its wrapper's
    sdot, sddot, moment = (float(x) for x in call.groups())
    got = _snippet_line(line)
    with casadi_backend():
        st = hand.state(0.5 * (hand.stroke[0] + hand.stroke[1]), sdot, sddot, moment)
    assert got["s"] == pytest.approx(0.5 * (hand.stroke[0] + hand.stroke[1]), abs=6e-7)
    for name in ("phi1", "dphi1", "force"):
        assert got[name] == pytest.approx(float(getattr(st, name)), abs=6e-7), name


# ---- the folder built with make, installed into a prefix and into a staging folder ----------
@pytest.fixture(scope="module")
def made(tmp_path_factory):
    src = tmp_path_factory.mktemp("made") / "c"
    shutil.copytree(GENERATED_C, src)
    _run(["make", "-j2"], cwd=src)
    return src


@pytest.fixture(scope="module")
def prefix(made, tmp_path_factory):
    """`make install PREFIX=...`: a real prefix."""
    pfx = tmp_path_factory.mktemp("prefix")
    _run(["make", "install", f"PREFIX={pfx}"], cwd=made)
    return pfx


STAGED_PREFIX = "/opt/pipeclamp-test"


@pytest.fixture(scope="module")
def staged(made, tmp_path_factory):
    """`make install PREFIX=/opt/... DESTDIR=...`: staged, the prefix itself untouched."""
    stage = tmp_path_factory.mktemp("stage")
    _run(["make", "install", f"PREFIX={STAGED_PREFIX}", f"DESTDIR={stage}"], cwd=made)
    return stage


def _tree(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*") if p.is_file()}


@pytest.mark.slow
def test_make_install_honours_prefix_and_destdir(staged):
    assert not Path(STAGED_PREFIX).exists()
    p = STAGED_PREFIX.lstrip("/")
    libs = {f"{p}/lib/{f}" for f in ("libpipeclamp.a", "libpipeclamp.so", SONAME, SHARED)}
    cmake = {f"{p}/lib/cmake/pipeclamp/{f}" for f in ("pipeclampConfig.cmake", "pipeclampConfigVersion.cmake")}
    assert _tree(staged) == {*(f"{p}/include/pipeclamp/{h}" for h in HEADERS), *libs, f"{p}/lib/pkgconfig/pipeclamp.pc", *cmake}
    # the library once, its SONAME and the development name as links to it, relative (valid once unstaged)
    assert os.readlink(staged / p / "lib" / SONAME) == SHARED and os.readlink(staged / p / "lib/libpipeclamp.so") == SONAME
    assert not (staged / p / "lib" / SHARED).is_symlink()
    config = (staged / p / "lib/cmake/pipeclamp/pipeclampConfig.cmake").read_text()
    assert f'"{STAGED_PREFIX}/lib/{SHARED}"' in config and f'"{STAGED_PREFIX}/include/pipeclamp"' in config
    assert "@" not in config and str(staged) not in config
    for h in HEADERS:
        assert (staged / p / "include/pipeclamp" / h).read_bytes() == (GENERATED_C / h).read_bytes()
    pc = (staged / p / "lib/pkgconfig/pipeclamp.pc").read_text()
    assert f"prefix={STAGED_PREFIX}\n" in pc and f"libdir={STAGED_PREFIX}/lib\n" in pc
    assert f"includedir={STAGED_PREFIX}/include/pipeclamp\n" in pc and "@" not in pc and str(staged) not in pc
    assert stat.S_IMODE((staged / p / "lib" / SHARED).stat().st_mode) == 0o755


@pytest.mark.slow
def test_make_uninstall_removes_what_install_put(made, tmp_path):
    _run(["make", "install", "PREFIX=/usr", f"DESTDIR={tmp_path}"], cwd=made)
    assert len(_tree(tmp_path)) == len(HEADERS) + 7  # 2 libraries, 2 links, pkg-config, 2 CMake files
    _run(["make", "uninstall", "PREFIX=/usr", f"DESTDIR={tmp_path}"], cwd=made)
    assert _tree(tmp_path) == set() and not (tmp_path / "usr/include/pipeclamp").exists()


@pytest.mark.slow
def test_make_check_runs_both_examples(made):
    out = _run(["make", "check"], cwd=made)
    assert "peak |force|" in out and "max |tracking error|" in out


# ---- the examples' output ------------------------------------------------------------------
NEGATIVE_ZERO = re.compile(r"(?<![\w.])-0(?:\.0*)?(?:e[+-]?\d+)?(?![\d.])")


def _table(out: str) -> tuple[str, list[str]]:
    """The header line of a printed table and its data rows (lines of numbers only)."""
    lines = out.splitlines()
    i = next(k for k, line in enumerate(lines) if line.lstrip().startswith("t (s)"))
    rows = []
    for line in lines[i + 1:]:
        try:
            [float(x) for x in line.split()]
        except ValueError:
            break
        rows.append(line)
    return lines[i], rows


@pytest.mark.parametrize("example", ["example", "example_drive"])
@pytest.mark.slow
def test_example_table_headings_align_with_their_columns(made, example):
    header, rows = _table(_run([str(made / example)]))
    assert len(rows) >= 5
    ends = [m.end() for m in re.finditer(r"\S+", rows[0])]
    for row in rows:
        assert [m.end() for m in re.finditer(r"\S+", row)] == ends, row  # right-aligned columns
    assert len(header) == ends[-1]
    start = 0
    for end in ends:  # every heading ends where its column does, with a space before it
        cell = header[start:end]
        assert cell.strip() and cell[-1] != " " and (start == 0 or cell[0] == " "), (header, cell)
        start = end


@pytest.mark.parametrize("example", ["example", "example_drive"])
@pytest.mark.slow
def test_examples_print_no_negative_zero(made, example):
    out = _run([str(made / example)])
    assert NEGATIVE_ZERO.findall(out) == []
    assert NEGATIVE_ZERO.findall("-0.000000 -0 -0.0000 -0.000e+00") == ["-0.000000", "-0", "-0.0000", "-0.000e+00"]
    assert NEGATIVE_ZERO.findall("-0.0001 -0.101780 -1.0 -2.846e-08 10.0") == []


@pytest.mark.slow
def test_library_has_no_state_no_allocation_no_io(made):
    """The README's thread-safety claim: no writable data at all, and nothing used beyond libm and the
    memory functions a C compiler calls for its own copies and clears (GCC emits memcpy, memset,
    memmove and memcmp even for freestanding code): no allocation, no input or output."""
    nm = _run(["nm", str(made / "libpipeclamp.a")])
    kinds = {line.split()[-2] for line in nm.splitlines() if len(line.split()) >= 2 and ":" not in line}
    assert kinds <= {"T", "t", "U", "r", "R"}, kinds  # code, read-only data, undefined: no D/B/C (data, bss)
    defined = {line.split()[-1] for line in nm.splitlines() if len(line.split()) == 3}
    undefined = {line.split()[-1] for line in nm.splitlines() if len(line.split()) == 2 and line.split()[0] == "U"}
    libm = _run(["cc", "-print-file-name=libm.so.6"]).strip()
    if not os.path.isabs(libm):
        pytest.skip("no libm.so.6 to compare with")
    exported = {line.split()[-1].split("@")[0] for line in _run(["nm", "-D", "--defined-only", libm]).splitlines()}
    compiler_calls = {"memcpy", "memset", "memmove", "memcmp"}
    assert undefined - defined - compiler_calls <= exported, undefined - defined - compiler_calls - exported


# ---- the README ----------------------------------------------------------------------------
def test_readme_lists_exactly_the_folders_files():
    text = README.read_text()
    section = text.split("## Files")[1].split("\n## ")[0]
    listed = {name for row in section.splitlines() if row.startswith("| `") for name in
              re.findall(r"`([^`]+)`", row.split(" | ")[0])}
    assert listed == {p.name for p in GENERATED_C.iterdir() if p.is_file()}


def _header_codes() -> dict[str, int]:
    codes = {}
    for h in HEADERS:
        for name, value in re.findall(r"^#define (PIPECLAMP_(?:OK|E_\w+)) \(?(-?\d+)\)?$", (GENERATED_C / h).read_text(), re.M):
            codes[name] = int(value)
    return codes


def test_readme_status_codes_are_the_headers():
    from pipeclamp import compiled
    from pipeclamp.optimize.planner import CODES

    table = dict(re.findall(r"^\| `(PIPECLAMP_\w+)` \| (-?\d+) \|", README.read_text(), re.M))
    assert {k: int(v) for k, v in table.items()} == _header_codes()
    assert {v: k for k, v in _header_codes().items() if v} == {k: v for k, v in CODES.items() if k}
    for name in ("E_NOT_FINITE", "E_STROKE", "E_NO_CLOSURE", "E_PARAM", "E_RANGE"):
        assert getattr(compiled, name) == _header_codes()[f"PIPECLAMP_{name}"]


def test_readme_lists_every_function_of_the_headers_and_no_other():
    text = README.read_text()
    declared = set()
    for h in HEADERS:
        declared |= set(re.findall(r"^(?:int|void) (pipeclamp_\w+)\(", (GENERATED_C / h).read_text(), re.M))
    assert len(declared) > 50
    named = set(re.findall(r"`(pipeclamp_\w+)`", text.split("## Functions")[1]))
    assert declared - named == set()
    assert named - declared <= {"pipeclamp_limits"}, named - declared


def test_readme_output_units_are_the_headers():
    header = (GENERATED_C / "pipeclamp.h").read_text()
    in_header = re.findall(r"^ \*   out\[(\d+)\] (\w+) +(\S+)", header, re.M)
    in_readme = re.findall(r"^\| (\d+) \| `PIPECLAMP_OUT_\w+` \| `(\w+)` \| ([^|]+) \|", README.read_text(), re.M)
    assert len(in_header) == 10
    assert [(i, n, u.replace("\\", "")) for i, n, u in in_readme] == [(i, n, u) for i, n, u in in_header]


@pytest.mark.slow
def test_codegen_writes_the_same_readme_and_build_files_escaping_the_design_name(tmp_path):
    """`pipeclamp codegen` renders the folder from the same templates; the design's file name reaches
    the README only through the Markdown writer."""
    from pipeclamp.design import reference_design_text
    from pipeclamp_derive.writers import cmake_comment, make_comment, markdown

    name = "<img src=x onerror=alert(1)> [a](javascript:x) _*`.toml"
    design = tmp_path / name
    design.write_text(reference_design_text())
    out = tmp_path / "out"
    p = subprocess.run([sys.executable, "-m", "pipeclamp.cli", "codegen", "--design", str(design), "--out", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    readme = (out / "README.md").read_text()
    assert "<img" not in readme and markdown(name) in readme
    ref = "<reference design>"
    assert readme.replace(markdown(name), markdown(ref)) == README.read_text()
    for f, writer in (("Makefile", make_comment), ("CMakeLists.txt", cmake_comment), ("pipeclamp.pc.in", str)):
        assert (out / f).read_text().replace(writer(name), writer(ref)) == (GENERATED_C / f).read_text(), f


# ---- the README's snippets, built as the README says -----------------------------------------
BLOCKS = _blocks(README.read_text())
C_SNIPPET, C_BUILD = _block_after(BLOCKS, "c", "sh")
CPP_SNIPPET, CPP_BUILD = _block_after(BLOCKS, "cpp", "sh")


@pytest.mark.slow
def test_readme_c_snippet_builds_in_the_folder_as_shown(made, design, tmp_path):
    folder = tmp_path / "c"
    shutil.copytree(made, folder)
    (folder / "app.c").write_text(C_SNIPPET)
    line = _commands(C_BUILD)[0]
    assert line.startswith("make libpipeclamp.a && cc ")
    _run(line, cwd=folder, shell=True)
    _check_snippet_output(_run([str(folder / "app")]), C_SNIPPET, design)
    strict = ["cc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-fsyntax-only", "-I", str(folder), "app.c"]
    _run(strict, cwd=folder)


@needs_pkg_config
@pytest.mark.slow
def test_readme_c_snippet_builds_against_the_installed_library(prefix, design, tmp_path):
    (tmp_path / "app.c").write_text(C_SNIPPET)
    env = {"PKG_CONFIG_PATH": str(prefix / "lib" / "pkgconfig")}
    lines = [line for line in _commands(C_BUILD) if "pkg-config" in line]
    assert len(lines) == 2 and "libpipeclamp.a" in lines[1]  # shared, then static
    outputs = []
    for k, line in enumerate(lines):
        (tmp_path / "app").unlink(missing_ok=True)
        _run(line, cwd=tmp_path, env=env, shell=True)
        if shutil.which("ldd"):
            assert ("libpipeclamp.so" in _run(["ldd", str(tmp_path / "app")])) == (k == 0)
        outputs.append(_run([str(tmp_path / "app")]))  # the shared one found through its rpath
    assert outputs[0] == outputs[1]
    _check_snippet_output(outputs[0], C_SNIPPET, design)


@needs_pkg_config
@needs_cxx
@pytest.mark.slow
def test_readme_cpp_snippet_builds_and_reports_the_status(prefix, design, tmp_path):
    (tmp_path / "app.cpp").write_text(CPP_SNIPPET)
    [line] = _commands(CPP_BUILD)
    _run(line + " -Wall -Wextra -Werror -pedantic", cwd=tmp_path, env={"PKG_CONFIG_PATH": str(prefix / "lib" / "pkgconfig")},
         shell=True)
    first, second = _run([str(tmp_path / "app")]).splitlines()
    _check_snippet_output(first, CPP_SNIPPET, design)
    assert second == "pipeclamp_master_eval failed: -2 (PIPECLAMP_E_STROKE is -2)"


@needs_pkg_config
@needs_cxx
@pytest.mark.slow
def test_both_headers_link_from_cpp_through_a_staged_pkg_config(staged, design, tmp_path):
    """pipeclamp_drive.h from C++ (its extern "C" block: otherwise the names would not link), found through
    pkg-config in a staging folder (PKG_CONFIG_SYSROOT_DIR), against the Python API's omega_h."""
    src = tmp_path / "drive.cpp"
    src.write_text(
        '#include <cstdio>\n#include "pipeclamp_drive.h"\n'
        "int main() {\n"
        "  double params[PIPECLAMP_MASTER_DRIVE_N_PARAMS], om[PIPECLAMP_DRIVE_OMEGA_N];\n"
        "  const double s = PIPECLAMP_MASTER_S_MIN + 0.3 * (PIPECLAMP_MASTER_S_MAX - PIPECLAMP_MASTER_S_MIN);\n"
        "  pipeclamp_master_drive_params(params);\n"
        "  if (pipeclamp_master_drive_omega_h(params, s, om) != PIPECLAMP_OK) return 1;\n"
        '  std::printf("%.17g %.17g\\n", s, om[PIPECLAMP_DRIVE_OMEGA_OMEGA_H]);\n'
        "  return 0;\n}\n")
    env = {"PKG_CONFIG_PATH": str(staged / STAGED_PREFIX.lstrip("/") / "lib/pkgconfig"), "PKG_CONFIG_SYSROOT_DIR": str(staged)}
    flags = _run(["pkg-config", "--cflags", "--libs", "pipeclamp"], env=env).split()
    assert f"-I{staged}{STAGED_PREFIX}/include/pipeclamp" in flags and "-lpipeclamp" in flags
    _run(["c++", "-std=c++11", "-Wall", "-Wextra", "-Werror", str(src), *flags, "-o", str(tmp_path / "drive")])
    s, omega = map(float, _run([str(tmp_path / "drive")], env={"LD_LIBRARY_PATH": f"{staged}{STAGED_PREFIX}/lib"}).split())
    with casadi_backend():
        ref = float(design.hand("master").natural_frequency(s))
    assert omega == pytest.approx(ref, rel=1e-12)


# ---- CMake: install, find_package, add_subdirectory ---------------------------------------------
def _consumer_source(design) -> str:
    """A C program printing every hand's full outputs at five points with all digits."""
    lines = ['#include <stdio.h>', '#include "pipeclamp.h"', "int main(void) {", "  double out[PIPECLAMP_FULL_N];",
             "  int i, k;"]
    for h in design:
        up = h.name.upper()
        lines += [
            "  for (i = 0; i < 5; ++i) {",
            f"    double s = PIPECLAMP_{up}_S_MIN + (PIPECLAMP_{up}_S_MAX - PIPECLAMP_{up}_S_MIN) * i / 4.0;",
            "    double sdot = 0.03 - 0.01 * i, sddot = 0.2 * i - 0.3, moment = 1.5 - i;",
            f"    if (pipeclamp_{h.name}_eval_full(s, sdot, sddot, moment, out) != PIPECLAMP_OK) return 1;",
            f'    printf("{h.name} %.17g %.17g %.17g %.17g", s, sdot, sddot, moment);',
            '    for (k = 0; k < PIPECLAMP_FULL_N; ++k) printf(" %.17g", out[k]);',
            '    printf("\\n");',
            "  }",
        ]
    return "\n".join(lines + ["  return 0;", "}", ""])


def _check_consumer_output(out: str, design) -> None:
    rows: dict[str, list[list[float]]] = {}
    for line in out.splitlines():
        name, *values = line.split()
        rows.setdefault(name, []).append([float(v) for v in values])
    assert sorted(rows) == sorted(h.name for h in design)
    with casadi_backend():
        for name, values in rows.items():
            a = np.array(values)
            st = design.hand(name).state(a[:, 0], a[:, 1], a[:, 2], a[:, 3])
            for k, field in enumerate(FULL_OUTPUTS):
                ref = np.asarray(getattr(st, field))
                scale = max(float(np.max(np.abs(ref))), 1e-300)
                assert float(np.max(np.abs(a[:, 4 + k] - ref))) <= 1e-12 * scale, (name, field)


CMAKE_BLOCKS = [code for lang, code in BLOCKS if lang == "cmake"]


def _cmake(*args, cwd=None):
    return _run(["cmake", *args], cwd=cwd)


@pytest.fixture(scope="module")
def cmake_prefix(tmp_path_factory):
    """The folder built with CMake and installed with `cmake --install --prefix` (a prefix given at install time)."""
    work = tmp_path_factory.mktemp("cmake")
    _cmake("-S", str(GENERATED_C), "-B", str(work / "build"))
    _cmake("--build", str(work / "build"), "-j2")
    _cmake("--install", str(work / "build"), "--prefix", str(work / "prefix"))
    return work


@needs_cmake
@pytest.mark.slow
def test_cmake_runs_the_examples_with_ctest(cmake_prefix):
    out = _run(["ctest", "--output-on-failure"], cwd=cmake_prefix / "build")
    assert "100% tests passed" in out and "example_drive" in out


@needs_cmake
@pytest.mark.slow
def test_cmake_install_layout(cmake_prefix):
    pfx = cmake_prefix / "prefix"
    files = _tree(pfx)
    [config] = [f for f in files if f.endswith("/cmake/pipeclamp/pipeclampConfig.cmake")]
    libdir = config.split("/cmake/")[0]
    for f in (*(f"include/pipeclamp/{h}" for h in HEADERS), f"{libdir}/libpipeclamp.a",
              f"{libdir}/libpipeclamp.so", f"{libdir}/pkgconfig/pipeclamp.pc",
              f"{libdir}/cmake/pipeclamp/pipeclampConfigVersion.cmake", f"{libdir}/cmake/pipeclamp/pipeclampTargets.cmake"):
        assert f in files, f
    pc = (pfx / libdir / "pkgconfig/pipeclamp.pc").read_text()
    assert f"prefix={pfx}\n" in pc and f"libdir={pfx}/{libdir}\n" in pc and f"includedir={pfx}/include/pipeclamp\n" in pc
    assert "@" not in pc


def _consumer(root: Path, cmakelists: str, design) -> Path:
    root.mkdir()
    (root / "CMakeLists.txt").write_text(cmakelists)
    (root / "app.c").write_text(_consumer_source(design))
    return root


@needs_cmake
@pytest.mark.slow
def test_find_package_consumer_links_pipeclamp_pipeclamp(cmake_prefix, design, tmp_path):
    """The README's consumer project, verbatim, against the installed package."""
    project = CMAKE_BLOCKS[0]
    assert "find_package(pipeclamp CONFIG REQUIRED)" in project and "pipeclamp::pipeclamp)" in project
    root = _consumer(tmp_path / "app", project, design)
    _cmake("-S", str(root), "-B", str(root / "build"), f"-DCMAKE_PREFIX_PATH={cmake_prefix / 'prefix'}")
    _cmake("--build", str(root / "build"))
    _check_consumer_output(_run([str(root / "build" / "app")]), design)
    # the version file refuses a version this package is not
    bad = _consumer(tmp_path / "bad", project.replace("find_package(pipeclamp CONFIG", "find_package(pipeclamp 99 CONFIG"),
                    design)
    p = subprocess.run(["cmake", "-S", str(bad), "-B", str(bad / "build"), f"-DCMAKE_PREFIX_PATH={cmake_prefix / 'prefix'}"],
                       capture_output=True, text=True)
    assert p.returncode != 0 and "The version found is not compatible" in p.stderr


@needs_cmake
@pytest.mark.slow
def test_add_subdirectory_consumer_has_the_same_target(design, tmp_path):
    """The README's add_subdirectory lines, verbatim, with this folder copied into a project."""
    lines = CMAKE_BLOCKS[1]
    assert "add_subdirectory(pipeclamp)" in lines and "pipeclamp::pipeclamp)" in lines
    link = [line for line in lines.splitlines() if line.startswith("target_link_libraries")]
    body = "\n".join(line for line in lines.splitlines() if not line.startswith("target_link_libraries"))
    project = ("cmake_minimum_required(VERSION 3.10)\nproject(app C)\n" + body + "\nadd_executable(app app.c)\n"
               + "\n".join(link) + "\n")
    root = _consumer(tmp_path / "app", project, design)
    shutil.copytree(GENERATED_C, root / "pipeclamp")
    _cmake("-S", str(root), "-B", str(root / "build"))
    _cmake("--build", str(root / "build"), "-j2")
    _check_consumer_output(_run([str(root / "build" / "app")]), design)
    assert not (root / "build" / "pipeclamp" / "pipeclamp_example").exists()  # not the top project: no examples


# ---- the shared library's SONAME, the project README's pkg-config line, make's CMake package (issue 19) ----
def _dynamic(path: Path) -> str:
    """The dynamic section of an ELF file, as binutils reads it."""
    tool = shutil.which("readelf") or shutil.which("objdump")
    if tool is None:
        pytest.skip("no readelf or objdump")
    return _run([tool, "-d" if tool.endswith("readelf") else "-p", str(path)])


@pytest.mark.slow
def test_the_shared_library_has_a_soname_and_the_usual_links(made):
    assert re.search(rf"SONAME\W+(?:Library soname: \[)?{re.escape(SONAME)}\b", _dynamic(made / SHARED))
    assert os.readlink(made / SONAME) == SHARED and os.readlink(made / "libpipeclamp.so") == SONAME


def _project_readme_c_block() -> str:
    section = (ROOT / "docs" / "tasks" / "c-library.md").read_text()  # the project's C page (once the README's section)
    return next(code for lang, code in _blocks(section) if lang == "sh")


@needs_pkg_config
@pytest.mark.slow
def test_project_readme_pkg_config_line_builds_a_program_that_starts(prefix, design, tmp_path):
    """The project README's line, verbatim, against `make install PREFIX=...`: the program starts with no
    LD_LIBRARY_PATH (its rpath), records the SONAME, and without the rpath it would not start."""
    sh = _project_readme_c_block()
    assert "export PKG_CONFIG_PATH=/opt/pipeclamp/lib/pkgconfig" in sh and "make install PREFIX=/opt/pipeclamp" in sh
    [line] = [c for c in _commands(sh) if c.startswith("cc ") and "pkg-config" in c]
    (tmp_path / "app.c").write_text(C_SNIPPET)
    env = {k: v for k, v in os.environ.items() if k != "LD_LIBRARY_PATH"}
    env["PKG_CONFIG_PATH"] = str(prefix / "lib" / "pkgconfig")
    p = subprocess.run(line, cwd=tmp_path, env=env, shell=True, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    run = subprocess.run([str(tmp_path / "app")], env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    _check_snippet_output(run.stdout, C_SNIPPET, design)
    dynamic = _dynamic(tmp_path / "app")
    assert re.search(rf"NEEDED\W+(?:Shared library: \[)?{re.escape(SONAME)}\b", dynamic), dynamic
    # the same line without its rpath: what the README warns of
    bare = line.replace(" -Wl,-rpath,$(pkg-config --variable=libdir pipeclamp)", "").replace("-o app", "-o bare")
    assert "rpath" not in bare
    subprocess.run(bare, cwd=tmp_path, env=env, shell=True, check=True, capture_output=True)
    fail = subprocess.run([str(tmp_path / "bare")], env=env, capture_output=True, text=True)
    assert fail.returncode != 0 and f"{SONAME}: cannot open shared object file" in fail.stderr


@needs_cmake
@pytest.mark.slow
def test_find_package_consumer_against_make_install(prefix, design, tmp_path):
    """`make install` installs the CMake package too: the README's consumer project, verbatim, finds it,
    links the shared library (run with no LD_LIBRARY_PATH: CMake's rpath) and the static one."""
    project = CMAKE_BLOCKS[0]
    for target in ("pipeclamp::pipeclamp", "pipeclamp::pipeclamp_static"):
        root = _consumer(tmp_path / target.split("::")[1], project.replace("pipeclamp::pipeclamp)", f"{target})"), design)
        _cmake("-S", str(root), "-B", str(root / "build"), f"-DCMAKE_PREFIX_PATH={prefix}")
        _cmake("--build", str(root / "build"))
        env = {k: v for k, v in os.environ.items() if k != "LD_LIBRARY_PATH"}
        out = subprocess.run([str(root / "build" / "app")], env=env, capture_output=True, text=True, check=True).stdout
        _check_consumer_output(out, design)
        assert (SONAME in _dynamic(root / "build" / "app")) == (target == "pipeclamp::pipeclamp")
    for request, ok in ((pipeclamp.__version__, True), ("0.0", True), ("99", False), ("0.99", False)):
        root = _consumer(tmp_path / f"v{request}", project.replace("find_package(pipeclamp CONFIG",
                                                                    f"find_package(pipeclamp {request} CONFIG"), design)
        p = subprocess.run(["cmake", "-S", str(root), "-B", str(root / "build"), f"-DCMAKE_PREFIX_PATH={prefix}"],
                           capture_output=True, text=True)
        assert (p.returncode == 0) == ok, (request, p.stderr)
