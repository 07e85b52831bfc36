"""Hostile input files (issue 25): design files, force, valve, motion and track tables, results files
and output folders' ownership records are read by one reader (pipeclamp.infile), which reads only
regular files: a FIFO never blocks, a device (``/dev/zero`` through a link) is never read, the
size limits hold for what is read. Each case: status 2, one line naming the file, nothing written."""

from __future__ import annotations

import json
import os
import threading
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hostile import cli_inline
from pipeclamp.errors import DesignError, InputError
from pipeclamp.infile import open_input, read_bytes, read_text
from pipeclamp.outdir import OWNED, OutputFolder

#: Each input option of the command line (a command line with @ where the file goes, what its line names).
INPUTS = {
    "design": (["eval", "master", "--s", "0.2", "--design", "@"], "design file"),
    "force": (["simulate", "master", "--drive", "force", "--duration", "1", "--force-csv", "@"], "force file"),
    "valve": (["simulate", "master", "--drive", "valve", "--valve-csv", "@"], "valve command file"),
    "motion": (["sea-state", "master", "--motion-csv", "@"], "motion file"),
    "track_csv": (["simulate", "master", "--drive", "valve", "--track", "@"], "profile file"),
    "track_json": (["simulate", "master", "--drive", "valve", "--track", "@"], "--track"),
    "results": (["pareto", "@", "--minimize", "swing"], "the results file"),
    "results_parquet": (["pareto", "@", "--minimize", "swing"], "the results file"),
    "fix": (["design", "fix", "@"], "design file"),
}
SUFFIX = {"design": ".toml", "fix": ".toml", "track_json": ".json", "results_parquet": ".parquet"}


class Rescuer:
    """Unblocks a reader stuck on the FIFOs of a test after ``after`` seconds (writing to each), so that
    a regression fails the test instead of hanging it; ``used`` says whether it had to."""

    def __init__(self, fifos, after: float = 20.0):
        self.fifos, self.after, self.used, self.done = list(fifos), after, False, threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        if self.done.wait(self.after):
            return
        while not self.done.is_set():
            for f in self.fifos:
                try:
                    fd = os.open(f, os.O_WRONLY | os.O_NONBLOCK)
                except OSError:
                    continue
                self.used = True
                os.close(fd)
            time.sleep(0.05)

    def stop(self) -> bool:
        self.done.set()
        self.thread.join()
        return self.used


def _case(tmp_path: Path, kind: str, target: str) -> tuple[list, str, Path]:
    args, what = INPUTS[kind]
    path = tmp_path / f"{kind}{SUFFIX.get(kind, '.csv')}"
    if target == "fifo":
        os.mkfifo(path)
    elif target == "folder":
        path.mkdir()
    else:
        os.symlink(target, path)
    return [str(path) if a == "@" else a for a in args], what, path


def _listing(folder: Path) -> list:
    return sorted(os.listdir(folder))


@pytest.mark.parametrize("kind", sorted(INPUTS))
@pytest.mark.parametrize("target", ["fifo", "/dev/zero", "/dev/null", "folder"])
def test_only_regular_files_are_read(tmp_path, monkeypatch, kind, target):
    monkeypatch.chdir(tmp_path)
    args, what, path = _case(tmp_path, kind, target)
    before = _listing(tmp_path)
    rescuer = Rescuer([path] if target == "fifo" else [])
    t0 = time.monotonic()
    code, out, err = cli_inline(args)
    assert not rescuer.stop(), f"{args} blocked on the FIFO"
    assert time.monotonic() - t0 < 15
    assert code == 2 and err.count("\n") == 1 and out == "", (args, err)
    assert err.startswith(f"pipeclamp: error: {what} ") and path.name in err, err  # the kind of file, not an option
    expect = {"fifo": "is a FIFO", "folder": "is a folder, not a file"}.get(target, "is a character device")
    assert expect in err, err
    assert _listing(tmp_path) == before


def test_the_reader_never_opens_a_device_and_holds_its_limit(tmp_path):
    os.symlink("/dev/zero", tmp_path / "z.csv")
    with pytest.raises(InputError, match="is a character device, not a regular file"):
        read_bytes(tmp_path / "z.csv", "valve command file", 1 << 20)
    (tmp_path / "big.csv").write_bytes(b"t,u\n" + b"0,0\n" * 1000)
    with pytest.raises(InputError, match="larger than 100 bytes, the most a CSV input may be"):
        read_bytes(tmp_path / "big.csv", "valve command file", 100, noun="a CSV input")
    with pytest.raises(DesignError, match="cannot be read"):
        read_text(tmp_path / "missing.toml", "design file", 100, DesignError)
    with pytest.raises(InputError, match="give a file name"):
        open_input("", "design file")
    with pytest.raises(InputError, match="cannot hold a NUL character"):
        open_input(str(tmp_path / "a\0b.csv"), "design file")
    (tmp_path / "bad.toml").write_bytes(b"ok\xff")
    with pytest.raises(InputError, match=r"not valid UTF-8 \(byte 0xff at offset 2\)"):
        read_text(tmp_path / "bad.toml", "design file", 100)
    with open_input(tmp_path / "big.csv", "x", 1 << 20) as f:  # blocking again once checked
        assert os.get_blocking(f.fileno()) and f.read(4) == b"t,u\n"


def test_a_file_that_grows_past_the_limit_while_read_is_refused(tmp_path, monkeypatch):
    p = tmp_path / "grow.csv"
    p.write_bytes(b"x" * 10)
    import pipeclamp.infile as infile

    real = os.fdopen

    def grow(fd, *a, **kw):
        f = real(fd, *a, **kw)
        with open(p, "ab") as g:
            g.write(b"y" * 1000)
        return f

    monkeypatch.setattr(infile.os, "fdopen", grow)
    with pytest.raises(InputError, match="larger than 100 bytes"):
        read_bytes(p, "file", 100)


# --- ownership records ----------------------------------------------------------------------------

GARBAGE = {
    "binary": b"\xff\xfe\x00\x01garbage",
    "not_json": b"{files: [",
    "a_list": b'["a", "b"]',
    "no_files": b'{"note": "x"}',
    "files_not_a_list": b'{"files": "Makefile"}',
    "names_not_strings": b'{"files": [1, null]}',
    "empty_name": b'{"files": [""]}',
    "outside": b'{"files": ["../../etc/passwd"]}',
    "absolute": b'{"files": ["/etc/passwd"]}',
    "dot_parts": b'{"files": ["a/./b", "c//d"]}',
    "nan": b'{"files": NaN}',
    "deep": b"[" * 100_000,
    "empty": b"",
}


@pytest.mark.parametrize("kind", sorted(GARBAGE))
def test_a_damaged_ownership_record_is_refused_in_one_line(tmp_path, kind):
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / OWNED).write_bytes(GARBAGE[kind])
    (folder / "Makefile").write_text("mine\n")
    with pytest.raises(InputError) as err:
        OutputFolder(folder, force=True)
    line = str(err.value)
    assert "\n" not in line and OWNED in line and line.startswith("--out"), line
    code, out, cerr = cli_inline(["codegen", "--out", folder, "--force"])
    assert code == 2 and cerr.count("\n") == 1 and OWNED in cerr and "internal error" not in cerr, cerr
    assert (folder / OWNED).read_bytes() == GARBAGE[kind] and (folder / "Makefile").read_text() == "mine\n"
    assert _listing(folder) == sorted([OWNED, "Makefile"])


@pytest.mark.parametrize("kind", ["fifo", "folder", "link"])
def test_an_ownership_record_that_is_not_a_file_is_refused(tmp_path, kind):
    folder = tmp_path / "out"
    folder.mkdir()
    rec = folder / OWNED
    {"fifo": lambda: os.mkfifo(rec), "folder": rec.mkdir, "link": lambda: os.symlink("/dev/zero", rec)}[kind]()
    rescuer = Rescuer([rec] if kind == "fifo" else [])
    with pytest.raises(InputError) as err:
        OutputFolder(folder)
    assert not rescuer.stop()
    assert "\n" not in str(err.value) and OWNED in str(err.value)


def test_a_good_record_still_works(tmp_path):
    with OutputFolder(tmp_path / "o") as out:
        out.write("a.txt", b"1")
    assert json.loads((tmp_path / "o" / OWNED).read_text())["files"] == ["a.txt"]
    with OutputFolder(tmp_path / "o") as out:
        out.write("a.txt", b"2")
    assert (tmp_path / "o" / "a.txt").read_bytes() == b"2"


@pytest.mark.slow
@given(st.binary(max_size=200) | st.recursive(st.none() | st.booleans() | st.integers() | st.text(max_size=5),
                                                lambda c: st.lists(c, max_size=3) | st.dictionaries(
                                                    st.sampled_from(["files", "note", "x"]), c, max_size=3),
                                                max_leaves=8).map(lambda v: json.dumps(v).encode()))
@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_fuzzed_ownership_records_are_taken_or_refused_in_one_line(tmp_path, data):
    folder = tmp_path / "fz"
    folder.mkdir(exist_ok=True)
    (folder / OWNED).write_bytes(data)
    try:
        out = OutputFolder(folder, force=True)
    except InputError as exc:
        assert "\n" not in str(exc) and OWNED in str(exc)
        return
    assert all(isinstance(f, str) for f in out.owned)


# --- option values: --opt=-- ------------------------------------------------------------------------

def _choice_options():
    from pipeclamp.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    for name, parser in sub.choices.items():
        for action in parser._actions:
            if action.option_strings and action.choices:
                yield name, max(action.option_strings, key=len), list(action.choices)


@pytest.mark.slow
def test_every_option_of_fixed_choices_refuses_a_double_dash():
    """``--opt=--`` is the value ``--`` (argparse would take it for no value at all, or an empty list):
    each option with choices refuses it, and a misspelt value, in its one line with the choices."""
    cases = list(_choice_options())
    assert {("simulate", "--profile"), ("simulate", "--drive")} <= {(c, o) for c, o, _ in cases}
    for command, opt, choices in cases:
        first = choices[0]
        misspelt = first[:-1] + ("x" if first[-1] != "x" else "y") if isinstance(first, str) and len(first) > 3 else None
        for value, near in (("--", None), (misspelt, first)):
            if value is None:
                continue
            code, out, err = cli_inline([command, f"{opt}={value}"])
            assert code == 2 and out == "" and err.count("\n") == 1, (command, opt, err)
            assert f"argument {opt}" in err, err
            assert ("invalid choice" in err and repr(first) in err) or f"value: {value!r}" in err, err  # e.g. an int
            if near is not None:
                assert f"did you mean {near!r}?" in err, err


def test_a_double_dash_value_of_other_options_is_a_value():
    code, out, err = cli_inline(["simulate", "master", "--dt=--"])
    assert code == 2 and "argument --dt: invalid float value: '--'" in err and err.count("\n") == 1
    for args in (["sweep", "master", "--metric=--"], ["synthesize", "master", "--objective=--"]):  # names or NAME=EXPR
        code, out, err = cli_inline(args)
        assert code == 2 and err.count("\n") == 1 and "'--'" in err and "internal" not in err, err
