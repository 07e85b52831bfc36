"""Every command the README and the documentation's pages (docs/**/*.md) show runs as shown (the docs and
the behaviour cannot drift apart)."""

import io
import re
import shlex
import shutil
from contextlib import redirect_stderr, redirect_stdout

import pytest

from conftest import ROOT

#: Commands left to other tests: the set-up lines, and the full regeneration (tests/test_generated.py).
SKIP = ("pip ", "python ", "pipeclamp derive")


def _variants(line: str) -> list[str]:
    """The command without its optional ``[...]`` parts, and with each whose words are all literal options."""
    optional = re.findall(r"\[([^\]]*)\]", line)
    bare = re.sub(r"\s*\[[^\]]*\]", "", line)
    out = [bare]
    for part in optional:
        if part and all(w.startswith("--") or w.islower() for w in part.split()) and "|" not in part:
            out.append(f"{bare} {part}")
    return out


def documentation_pages() -> list:
    """The README and the documentation's Markdown pages (the site's generated pages are made from the code)."""
    return [ROOT / "README.md", *sorted(p for p in (ROOT / "docs").rglob("*.md") if "hooks" not in p.parts)]


def readme_blocks() -> list[list[str]]:
    blocks = []
    text = "\n".join(p.read_text() for p in documentation_pages())
    for block in re.findall(r"```(?:sh|bash)\n(.*?)```", text, re.S):
        cmds = []
        for line in block.splitlines():
            line = line.split("#")[0].strip()
            if line.startswith("pipeclamp ") and not line.startswith(SKIP):
                cmds += _variants(line)
        blocks.append(cmds)
    return blocks


def _before(block: list[str], command: str) -> list[str]:
    """The commands before ``command`` in its block that write (``--out FILE``) a file it reads: a block
    may show a pipeline (a sweep's results, then their Pareto front)."""
    words = set(shlex.split(command)[1:])
    earlier = block[: block.index(command)]
    return [c for c in earlier if set(re.findall(r"--out (\S+)", c)) & words]


BLOCKS = readme_blocks()
COMMANDS = list(dict.fromkeys(c for b in BLOCKS for c in b))  # each command once, wherever it is shown
PREREQUISITES = {}
for _block in BLOCKS:
    for _c in _block:
        PREREQUISITES.setdefault(_c, _before(_block, _c))
#: What makes a command take a second or more (an FMU build, a sweep, a synthesis, a multibody model, a figure).
SLOW = ("pipeclamp fmu ", "pipeclamp sweep ", "pipeclamp pareto ", "pipeclamp synthesize ", "--model multibody", "--plot ",
        "--chart ")


def test_the_readme_shows_commands():
    assert len(COMMANDS) >= 15
    readme = "\n".join(c for b in re.findall(r"```(?:sh|bash)\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
                       for c in b.splitlines())
    assert sum(line.startswith("pipeclamp ") for line in readme.splitlines()) >= 10  # the README's tour is tested too


def test_the_readme_stays_short_with_two_setup_commands():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 200
    setup = text.split("## Set-up")[1].split("\n## ")[0]
    assert re.findall(r"```sh\n(.*?)\n```", setup, re.S) == ['pip install . && pipeclamp equations',
                                                           'pip install -e ".[test]" && python -m pytest']


@pytest.mark.parametrize("command", [pytest.param(c, marks=pytest.mark.slow) if any(w in c for w in SLOW) else c
                                     for c in COMMANDS])
def test_readme_command_runs(command, tmp_path, monkeypatch):
    from pipeclamp.cli import main

    monkeypatch.chdir(tmp_path)
    shutil.copytree(ROOT / "examples", tmp_path / "examples")  # as from the repository's root: the files it ships
    for cmd in [*PREREQUISITES[command], command]:
        out, err = io.StringIO(), io.StringIO()
        with redirect_stdout(out), redirect_stderr(err):
            try:
                code = main(shlex.split(cmd)[1:])
            except SystemExit as exc:
                code = exc.code
        assert code == 0, f"{cmd}: exit {code}: {err.getvalue()}"
    assert "Traceback" not in err.getvalue()
    for name in re.findall(r"--(?:plot|csv|chart) (\S+)", command):
        assert (tmp_path / name).stat().st_size > 0, name
