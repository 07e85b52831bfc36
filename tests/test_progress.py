"""Feedback on long work: a progress line on a terminal's standard error, none with --quiet or without one."""

import fcntl
import os
import pty
import struct
import subprocess
import sys
import termios

import pytest

from conftest import ROOT


def _run_with_terminal(args, cache):
    """``pipeclamp ARGS`` with standard error on a pseudo-terminal; (exit status, what it showed)."""
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # a terminal of 100 columns
    env = {**os.environ, "PIPECLAMP_CACHE": str(cache), "PIPECLAMP_PROGRESS_DELAY": "0"}
    env.pop("PIPECLAMP_QUIET", None)
    proc = subprocess.Popen([sys.executable, "-m", "pipeclamp.cli", *args], stdout=subprocess.PIPE, stderr=slave,
                            env=env)
    os.close(slave)
    shown = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:
            break
        if not chunk:
            break
        shown += chunk
    proc.wait()
    os.close(master)
    return proc.returncode, shown.decode(errors="replace")


@pytest.mark.parametrize("quiet", [False, pytest.param(True, marks=pytest.mark.slow)])
def test_first_use_of_a_loop_type_shows_progress_unless_quiet(tmp_path, quiet):
    args = ["eval", "swing", "--s", "0.3", "--json", "--design", str(ROOT / "examples" / "swing_cylinder.toml")]
    code, shown = _run_with_terminal(args + (["--quiet"] if quiet else []), tmp_path / "cache")
    assert code == 0
    if quiet:
        assert "pipeclamp:" not in shown
    else:
        assert "pipeclamp: generating the C of loop 'swing_cylinder' (first use, then cached)" in shown


@pytest.mark.slow
def test_no_progress_without_a_terminal(tmp_path):
    env = {**os.environ, "PIPECLAMP_CACHE": str(tmp_path / "cache")}
    p = subprocess.run([sys.executable, "-m", "pipeclamp.cli", "eval", "swing", "--s", "0.3", "--design",
                        str(ROOT / "examples" / "swing_cylinder.toml")], capture_output=True, text=True, env=env)
    assert p.returncode == 0 and p.stderr == ""
