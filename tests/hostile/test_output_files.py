"""Hostile output paths (issue 25): every file a command writes goes through one writer
(pipeclamp.outdir), which writes only over regular files, keeps the mode of a file it replaces,
refuses a path ending in / and two outputs naming one file, takes a legal long name, and leaves no
temporary file behind on an error, Ctrl-C or SIGTERM. Each case states its exit status and that
nothing else changed."""

from __future__ import annotations

import os
import signal
import socket
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hostile import cli_inline
from pipeclamp.errors import InputError
from pipeclamp.outdir import OWNED, TMP_PREFIX, OutputFolder, atomic_output, atomic_path, check_file, write_file


def _snapshot(folder: Path) -> dict:
    """Every entry of ``folder`` (recursively, links not followed): its kind, mode and bytes."""
    out = {}
    for p in sorted(folder.rglob("*")):
        st_ = os.lstat(p)
        data = p.read_bytes() if stat.S_ISREG(st_.st_mode) else None
        out[p.relative_to(folder).as_posix()] = (stat.S_IFMT(st_.st_mode), stat.S_IMODE(st_.st_mode), data)
    return out


def _writers(tmp_path):
    """Each way a file is written, as a function of (path, option) that writes b"new"."""
    def by_text(p, option):
        with atomic_output(p, option) as f:
            f.write("new")

    def by_name(p, option):
        with atomic_path(p, option) as tmp:
            tmp.write_bytes(b"new")

    return {"write_file": lambda p, o: write_file(p, b"new", o), "atomic_output": by_text, "atomic_path": by_name}


WRITERS = ("write_file", "atomic_output", "atomic_path")


def _specials(folder: Path) -> dict:
    """Paths that are not regular files, by name: a FIFO, a socket, a folder, links to a character
    device and to a FIFO."""
    os.mkfifo(folder / "fifo")
    s = socket.socket(socket.AF_UNIX)
    s.bind(str(folder / "sock"))
    s.close()
    (folder / "dir").mkdir()
    os.symlink("/dev/null", folder / "null_link")
    os.symlink(folder / "fifo", folder / "fifo_link")
    return {"fifo": "a FIFO", "sock": "a socket", "dir": "a folder", "null_link": "a character device",
            "fifo_link": "a FIFO"}


@pytest.mark.parametrize("writer", WRITERS)
def test_only_regular_files_are_replaced(tmp_path, writer):
    kinds = _specials(tmp_path)
    before = _snapshot(tmp_path)
    write = _writers(tmp_path)[writer]
    for name, kind in kinds.items():
        with pytest.raises(InputError) as err:
            write(tmp_path / name, "--csv")
        line = str(err.value)
        assert "\n" not in line and line.startswith("--csv ") and kind in line, line
    assert _snapshot(tmp_path) == before  # nothing replaced, no temporary file
    if os.geteuid() == 0 or os.access("/dev/null", os.W_OK):
        with pytest.raises(InputError, match="is a character device, not a regular file"):
            write("/dev/null", "--csv")
        assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_a_fifo_swapped_in_after_the_check_is_not_replaced(tmp_path):
    """The check is made again right before the rename."""
    target = tmp_path / "out.csv"
    with pytest.raises(InputError, match="is a FIFO"):
        with atomic_output(target, "--csv") as f:
            f.write("x")
            os.mkfifo(target)
    assert stat.S_ISFIFO(os.lstat(target).st_mode) and os.listdir(tmp_path) == ["out.csv"]


def test_an_output_folder_never_replaces_a_special_file(tmp_path):
    out = OutputFolder(tmp_path / "o")
    out.write("a.txt", b"one")
    out.close()
    os.unlink(tmp_path / "o" / "a.txt")
    os.mkfifo(tmp_path / "o" / "a.txt")  # an owned name now a FIFO: never read (it would block), never replaced
    out = OutputFolder(tmp_path / "o")
    with pytest.raises(InputError, match="is a FIFO"):
        out.write("a.txt", b"two")
    with pytest.raises(InputError, match="is a FIFO"):
        out.claim("a.txt")  # what a compiler would write
    assert stat.S_ISFIFO(os.lstat(tmp_path / "o" / "a.txt").st_mode)
    assert sorted(os.listdir(tmp_path / "o")) == sorted([OWNED, "a.txt"])


@pytest.mark.parametrize("writer", WRITERS)
@pytest.mark.parametrize("mode", [0o600, 0o640, 0o604, 0o755])
def test_the_mode_of_a_replaced_file_is_kept(tmp_path, writer, mode):
    target = tmp_path / "private.csv"
    target.write_bytes(b"old")
    os.chmod(target, mode)
    _writers(tmp_path)[writer](target, "--csv")
    assert target.read_bytes() == b"new" and stat.S_IMODE(os.stat(target).st_mode) == mode
    assert os.listdir(tmp_path) == ["private.csv"]


def test_a_new_file_gets_the_umask_mode_and_a_link_is_replaced_not_followed(tmp_path):
    old = os.umask(0o027)
    try:
        write_file(tmp_path / "new.csv", b"x", "--csv")
    finally:
        os.umask(old)
    # the module computed its mode at import under the process's umask then: a plain new file's
    import pipeclamp.outdir as outdir

    assert stat.S_IMODE(os.stat(tmp_path / "new.csv").st_mode) == outdir.FILE_MODE
    (tmp_path / "target").write_bytes(b"keep")
    os.symlink(tmp_path / "target", tmp_path / "link.csv")
    write_file(tmp_path / "link.csv", b"x", "--csv")
    assert (tmp_path / "target").read_bytes() == b"keep" and not (tmp_path / "link.csv").is_symlink()


@pytest.mark.parametrize("text", ["out/", "out.csv/", "./", "/", ".", "..", "sub/.", "sub/.."])
def test_a_path_naming_a_folder_is_refused(tmp_path, monkeypatch, text):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    before = _snapshot(tmp_path)
    with pytest.raises(InputError, match=r"names a folder, not a file|is a folder, not a file"):
        write_file(text, b"x", "--plot")
    assert _snapshot(tmp_path) == before


def test_a_long_legal_name_is_written_and_a_name_too_long_is_one_line(tmp_path):
    name = "n" * 246 + ".csv"  # 250 bytes, under NAME_MAX (255)
    write_file(tmp_path / name, b"x", "--csv")
    assert os.listdir(tmp_path) == [name]
    name = "n" * 251 + ".csv"  # 255: the longest
    with atomic_output(tmp_path / name, "--csv") as f:
        f.write("x")
    assert (tmp_path / name).read_text() == "x"
    with pytest.raises(InputError, match="longer than 255 bytes") as err:
        write_file(tmp_path / ("n" * 252 + ".csv"), b"x", "--csv")
    assert "\n" not in str(err.value)
    assert len(os.listdir(tmp_path)) == 2


def test_an_error_while_writing_leaves_the_old_file_and_no_temporary_file(tmp_path):
    target = tmp_path / "a.csv"
    target.write_text("old")
    with pytest.raises(ZeroDivisionError):
        with atomic_output(target, "--csv") as f:
            f.write("partial")
            1 / 0
    with pytest.raises(KeyboardInterrupt):
        with atomic_path(target, "--csv") as tmp:
            tmp.write_text("partial")
            raise KeyboardInterrupt
    assert os.listdir(tmp_path) == ["a.csv"] and target.read_text() == "old"


def test_a_name_with_a_nul_character_is_refused(tmp_path):
    with pytest.raises(InputError, match="cannot hold a NUL character"):
        write_file(str(tmp_path / "a\0b.csv"), b"x", "--csv")
    assert os.listdir(tmp_path) == []


def test_an_interrupted_folder_records_what_it_wrote(tmp_path):
    with pytest.raises(KeyboardInterrupt):
        with OutputFolder(tmp_path / "o") as out:
            out.write("a.c", b"1")
            raise KeyboardInterrupt
    with OutputFolder(tmp_path / "o") as out:  # not refused: a.c is pipeclamp's
        assert out.foreign() == []
        out.write("a.c", b"2")
    assert sorted(os.listdir(tmp_path / "o")) == sorted([OWNED, "a.c"])


def test_the_temporary_name_is_short():
    assert len(TMP_PREFIX) + 8 + len(".tmp.mp4") < 32


# --- through the command line -------------------------------------------------------------------

def test_two_outputs_naming_one_file_are_refused_before_any_work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.png").write_bytes(b"keep")
    os.symlink("a.png", tmp_path / "b.png")
    os.link(tmp_path / "a.png", tmp_path / "c.png")
    before = _snapshot(tmp_path)
    for args in (["simulate", "master", "--plot", "a.png", "--csv", "a.png"],
                 ["simulate", "master", "--plot", "a.png", "--csv", "./a.png"],
                 ["simulate", "master", "--plot", str(tmp_path / "a.png"), "--csv", "b.png"],
                 ["simulate", "master", "--csv", "c.png", "--plot", "a.png"],
                 ["simulate", "master", "--csv", "x.png", "--animate", "x.png"],
                 ["optimize", "master", "--plot", "a.png", "--csv", "a.png"],
                 ["sweep", "master", "--plot", "r.png", "--out", "r.png"],
                 ["pareto", "r.csv", "--minimize", "swing", "--plot", "r.png", "--out", "./r.png"]):
        code, out, err = cli_inline(args)
        assert code == 2 and "name the same file" in err and err.count("\n") == 1 and out == "", (args, err)
    assert _snapshot(tmp_path) == before


def test_the_command_line_refuses_special_files_in_one_line(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    kinds = _specials(tmp_path)
    (tmp_path / "dir.png").mkdir()
    os.mkfifo(tmp_path / "fifo.png")
    before = _snapshot(tmp_path)
    for name, kind in kinds.items():
        for args in (["simulate", "master", "--csv", name], ["optimize", "master", "--csv", name],
                     ["hands", "--plot", name + ".png" if name in ("dir", "fifo") else name]):
            code, out, err = cli_inline(args)
            assert code == 2 and err.count("\n") == 1 and "Traceback" not in err, (args, err)
    code, _, err = cli_inline(["simulate", "master", "--csv", "out/"])
    assert code == 2 and "names a folder, not a file" in err
    assert _snapshot(tmp_path) == before


def test_a_long_output_name_through_the_command_line(tmp_path):
    name = "m" * 246 + ".csv"
    code, out, err = cli_inline(["optimize", "master", "--csv", tmp_path / name])
    assert code == 0, err
    assert os.listdir(tmp_path) == [name] and "wrote" in out


@given(st.text(st.characters(blacklist_categories=("Cs",), blacklist_characters="\0/"), min_size=1, max_size=60))
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_fuzzed_output_names_write_exactly_their_file_or_refuse_in_one_line(tmp_path, name):
    folder = tmp_path / "f"
    folder.mkdir(exist_ok=True)
    for p in folder.iterdir():
        p.unlink()
    try:
        p = write_file(folder / name, b"x", "--csv")
    except InputError as exc:
        assert "\n" not in str(exc) and str(exc).startswith("--csv ")
        assert not [e for e in os.listdir(folder) if e.startswith(TMP_PREFIX)]
        return
    assert os.listdir(folder) == [Path(p).name] and (folder / name).read_bytes() == b"x"


@given(st.lists(st.sampled_from(["", ".", "..", "a", "b", "x.csv", "dir", "fifo", "link", "/"]), min_size=1,
                max_size=4))
@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_fuzzed_output_paths_never_touch_what_is_not_theirs(tmp_path_factory, parts):
    folder = tmp_path_factory.mktemp("fz")
    (folder / "dir").mkdir()
    (folder / "dir" / "x.csv").write_bytes(b"old")
    os.mkfifo(folder / "fifo")
    os.symlink("dir", folder / "link")
    before = _snapshot(folder)
    text = str(folder) + "/" + "/".join(parts)
    try:
        p = check_file(text, "--csv")
        write_file(text, b"new", "--csv")
    except InputError as exc:
        assert "\n" not in str(exc)
        assert _snapshot(folder) == before
        return
    after = _snapshot(folder)
    changed = {k for k in set(before) | set(after) if before.get(k) != after.get(k)}
    assert p.read_bytes() == b"new"
    real = os.path.relpath(os.path.realpath(p), os.path.realpath(folder))
    assert changed <= {real, Path(p).relative_to(folder).as_posix()}, (text, changed)
    assert not any(TMP_PREFIX in k for k in after)


# --- signals during a write ---------------------------------------------------------------------

_SLOW_WRITE = r"""
import contextlib, pathlib, sys, time
import pipeclamp.outdir as outdir
real = outdir.atomic_output

@contextlib.contextmanager
def slow(path, option, newline=None):
    with real(path, option, newline) as f:
        f.write("partial")
        f.flush()
        pathlib.Path(sys.argv[1]).write_text("ready")
        time.sleep(60)
        yield f

outdir.atomic_output = slow
from pipeclamp.cli import main
sys.exit(main(sys.argv[2:]))
"""


def _wait_for(path: Path, proc: subprocess.Popen, timeout: float = 120.0) -> None:
    end = time.monotonic() + timeout
    while not path.exists():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < end, "the write never started"
        time.sleep(0.02)


@pytest.mark.slow
@pytest.mark.parametrize("sig, status, word", [(signal.SIGTERM, 143, "terminated"), (signal.SIGINT, 130, "interrupted")])
def test_a_signal_during_a_write_leaves_the_old_file_and_no_temporary_file(tmp_path, sig, status, word):
    target = tmp_path / "out.csv"
    target.write_text("old")
    os.chmod(target, 0o600)
    ready = tmp_path / "ready"
    proc = subprocess.Popen([sys.executable, "-c", _SLOW_WRITE, str(ready), "optimize", "master", "--csv", str(target)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    try:
        _wait_for(ready, proc)
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == status, err
    assert err.strip().splitlines() == [f"pipeclamp: {word}" + (" (SIGTERM)" if sig == signal.SIGTERM else "")], err
    assert sorted(os.listdir(tmp_path)) == ["out.csv", "ready"]
    assert target.read_text() == "old" and stat.S_IMODE(os.stat(target).st_mode) == 0o600


# --- Ctrl-C before the command runs (its imports, its parser) -------------------------------------

_SLOW_IMPORT = r"""
import os, sys, time


class _SlowImport:
    '''Sleeps on the first import of the module $PC_SLOW_IMPORT, after writing the file $PC_READY.'''

    def find_spec(self, name, path=None, target=None):
        if name == os.environ.get("PC_SLOW_IMPORT") and not os.path.exists(os.environ["PC_READY"]):
            open(os.environ["PC_READY"], "w").close()
            time.sleep(60)
        return None


sys.meta_path.insert(0, _SlowImport())
"""


@pytest.mark.parametrize("module, entry", [
    ("numpy", "module"),                       # the numerical libraries a command loads
    ("pipeclamp.cli.common", "module"),        # the parser
    ("pipeclamp.cli.simulate", "module"),      # a command's module
    pytest.param("argparse", "script", marks=pytest.mark.slow),  # the installed `pipeclamp` script
    pytest.param("numpy", "script", marks=pytest.mark.slow),
])
def test_ctrl_c_before_the_command_runs_is_one_line(tmp_path, module, entry):
    """SIGINT while the command line is still importing: status 130, one line, no traceback (a hook
    in sitecustomize holds the import until the signal comes: deterministic)."""
    (tmp_path / "hook").mkdir()
    (tmp_path / "hook" / "sitecustomize.py").write_text(_SLOW_IMPORT)
    ready = tmp_path / "ready"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path / "hook"), os.environ.get("PYTHONPATH", "")]),
           "PC_SLOW_IMPORT": module, "PC_READY": str(ready)}
    if entry == "script":
        import shutil

        script = shutil.which("pipeclamp")
        if script is None:
            pytest.skip("the pipeclamp script is not installed")
        cmd = [script, "simulate", "master", "--csv", str(tmp_path / "out.csv")]
    else:
        cmd = [sys.executable, "-m", "pipeclamp.cli", "simulate", "master", "--csv", str(tmp_path / "out.csv")]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path, env=env)
    try:
        _wait_for(ready, proc)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130 and err.strip().splitlines() == ["pipeclamp: interrupted"], (proc.returncode, err)
    assert out == "" and sorted(os.listdir(tmp_path)) == ["hook", "ready"]
