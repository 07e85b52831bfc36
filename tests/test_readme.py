"""Every command the README shows runs as shown (the docs and the behaviour cannot drift apart)."""

import io
import re
import shlex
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


def readme_commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    cmds = []
    for block in re.findall(r"```(?:sh|bash)\n(.*?)```", text, re.S):
        for line in block.splitlines():
            line = line.split("#")[0].strip()
            if line.startswith("pipeclamp ") and not line.startswith(SKIP):
                cmds += _variants(line)
    return cmds


COMMANDS = readme_commands()


def test_the_readme_shows_commands():
    assert len(COMMANDS) >= 15


@pytest.mark.parametrize("command", COMMANDS)
def test_readme_command_runs(command, tmp_path, monkeypatch):
    from pipeclamp.cli import main

    monkeypatch.chdir(tmp_path)
    (tmp_path / "u.csv").write_text("t,u\n0,0\n0.05,0.6\n0.4,0.6\n0.45,-0.4\n0.8,-0.4\n")
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            code = main(shlex.split(command)[1:])
        except SystemExit as exc:
            code = exc.code
    assert code == 0, f"{command}: exit {code}: {err.getvalue()}"
    assert "Traceback" not in err.getvalue()
    for name in re.findall(r"--(?:plot|csv|chart) (\S+)", command):
        assert (tmp_path / name).stat().st_size > 0, name
