"""The rough edges a new user found (issue 19): each checked against something independent of the code
that produces it (the package's metadata, the standard library's float formatting, a Markdown reading
of the text, the dynamic linker, ...)."""

import re
import tomllib
from functools import lru_cache
from importlib.metadata import version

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
            assert "generator" in text[max(0, m.start() - 30):m.start()], (name, text[m.start() - 30:m.end()])
    for fmi in (2, 3):
        md = _fmu_text(fmi)["modelDescription.xml"]
        [tool] = re.findall(r'generationTool="([^"]*)"', md)
        assert tool.startswith(f"pipeclamp {package} ") and "generator pipeclamp_derive" in tool
        assert f"pipeclamp {package}" in _fmu_text(fmi)["documentation/index.html"]
