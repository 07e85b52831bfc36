"""A cache others cannot plant in: records carry the user's HMAC, folders and files must be the user's and
writable by nobody else, and no link below the cache folder is followed. Every bad case is rebuilt (or the
run builds in a private folder) with one warning, and succeeds."""

import hashlib
import json
import os
import shutil
import stat
import subprocess
import sys
import textwrap

import pytest

from pipeclamp import cache as C

from hostile import EXAMPLE, cli

needs_cc = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
as_root = pytest.mark.skipif(os.geteuid() != 0, reason="giving a file to another user needs root")
OTHER_UID = 54321
KEY = C.key_of("test-kind", "genuine inputs")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A fresh cache folder and key file, and a module with nothing remembered (warnings, keys)."""
    root = tmp_path / "cache"
    monkeypatch.setenv("PIPECLAMP_CACHE", str(root))
    monkeypatch.setenv(C.KEY_FILE_ENV, str(tmp_path / "config" / "cache-key"))
    monkeypatch.setattr(C, "_warned", set())
    monkeypatch.setattr(C, "_keys", {})
    monkeypatch.setattr(C, "_fallback", [])
    return root


class Builder:
    """A build function that writes one genuine file and counts its calls."""

    def __init__(self, content=b"genuine"):
        self.calls, self.content = 0, content

    def __call__(self, tmp):
        self.calls += 1
        (tmp / "lib.so").write_bytes(self.content)
        (tmp / "sub").mkdir()
        (tmp / "sub" / "data.txt").write_text("data")


def _warnings(capsys):
    return [w for w in capsys.readouterr().err.splitlines() if w.strip()]


def _fresh(cache, kind="test-kind", capsys=None):
    b = Builder()
    folder = C.entry(kind, "demo", KEY, b)
    assert b.calls == 1 and (folder / "lib.so").read_bytes() == b"genuine"
    if capsys:
        assert _warnings(capsys) == []
    return folder


def _again(kind="test-kind"):
    b = Builder()
    folder = C.entry(kind, "demo", KEY, b)
    assert (folder / "lib.so").read_bytes() == b"genuine"
    return folder, b.calls


def _plain_record(folder, **changes):
    """Rewrite the record so that its plain SHA-256 digests match what is in the folder now."""
    rec = json.loads((folder / C.RECORD).read_text())
    rec["files"] = {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
                    for p in sorted(folder.rglob("*")) if p.is_file() and p.name != C.RECORD}
    rec.update(changes)
    rec = {k: v for k, v in rec.items() if v is not None}
    (folder / C.RECORD).write_text(json.dumps(rec))


def _tree(folder):
    """Every path below ``folder`` with its bytes (files) or None (folders): to show nothing changed."""
    return {p.relative_to(folder).as_posix(): (p.read_bytes() if p.is_file() else None)
            for p in sorted(folder.rglob("*"))}


# --- the record is authenticated -------------------------------------------------------------------


@pytest.mark.parametrize("mac", ["kept", "removed", "another key"])
def test_a_tampered_library_with_a_matching_plain_record_is_rebuilt_not_loaded(cache, capsys, mac):
    folder = _fresh(cache, capsys=capsys)
    (folder / "lib.so").write_bytes(b"planted code")
    other = C._mac(b"k" * 32, KEY, "test-kind", "demo", {}) if mac == "another key" else None
    _plain_record(folder, **({"mac": None} if mac == "removed" else {"mac": other} if other else {}))
    assert not C.verify(folder, KEY)
    again, calls = _again()
    assert again == folder and calls == 1
    assert _warnings(capsys) == [f"pipeclamp: warning: cache entry {folder} is corrupt or foreign; rebuilding it"]
    assert C.verify(folder, KEY) and _again()[1] == 0 and _warnings(capsys) == []


def test_an_entry_made_under_another_users_key_is_foreign(cache, capsys, tmp_path, monkeypatch):
    folder = _fresh(cache)
    monkeypatch.setenv(C.KEY_FILE_ENV, str(tmp_path / "someone-else" / "cache-key"))
    monkeypatch.setattr(C, "_keys", {})
    assert not C.verify(folder, KEY)
    assert _again()[1] == 1
    assert len(_warnings(capsys)) == 1


def test_a_record_names_its_own_kind_and_place(cache, capsys):
    folder = _fresh(cache, capsys=capsys)
    moved = cache / "other-kind" / folder.name
    moved.parent.mkdir(mode=0o700)
    shutil.copytree(folder, moved)
    assert C.verify(folder, KEY) and not C.verify(moved, KEY)


# --- ownership and modes ---------------------------------------------------------------------------


@pytest.mark.parametrize("what, mode, says", [
    ("entry", 0o777, "cache entry {e} is writable by others (mode 0777); rebuilding it"),
    ("entry", 0o770, "cache entry {e} is writable by its group (mode 0770); rebuilding it"),
    ("lib.so", 0o666, "cache entry {e} holds lib.so, which is writable by others (mode 0666); rebuilding it"),
    ("sub", 0o777, "cache entry {e} holds sub, which is writable by others (mode 0777); rebuilding it"),
    ("entry.json", 0o664,
     "cache entry {e} holds entry.json, which is writable by its group (mode 0664); rebuilding it"),
])
def test_an_entry_others_may_write_is_rebuilt_with_one_warning(cache, capsys, what, mode, says):
    folder = _fresh(cache, capsys=capsys)
    os.chmod(folder if what == "entry" else folder / what, mode)
    assert not C.verify(folder, KEY)
    again, calls = _again()
    assert again == folder and calls == 1
    assert _warnings(capsys) == ["pipeclamp: warning: " + says.format(e=folder)]
    assert stat.S_IMODE(os.lstat(folder).st_mode) == 0o700
    assert _again()[1] == 0 and _warnings(capsys) == []


@as_root
@pytest.mark.parametrize("what", ["entry", "lib.so", "entry.json"])
def test_an_entry_not_the_users_is_rebuilt_with_one_warning(cache, capsys, what):
    folder = _fresh(cache, capsys=capsys)
    os.chown(folder if what == "entry" else folder / what, OTHER_UID, OTHER_UID)
    assert _again()[1] == 1
    where = f"cache entry {folder} " + ("" if what == "entry" else f"holds {what}, which ")
    assert _warnings(capsys) == [f"pipeclamp: warning: {where}is not yours (owner uid {OTHER_UID}); rebuilding it"]
    assert os.lstat(folder).st_uid == os.geteuid() and _again()[1] == 0


def test_what_a_build_writes_loses_group_and_other_write(cache, capsys):
    old = os.umask(0o000)
    try:
        folder = _fresh(cache, capsys=capsys)
    finally:
        os.umask(old)
    for p in [cache, cache / "test-kind", folder, *folder.rglob("*")]:
        assert not os.lstat(p).st_mode & 0o022, p
    assert stat.S_IMODE(os.lstat(cache).st_mode) == 0o700


def _uses_a_private_folder(cache, capsys, why, kind="test-kind"):
    """The entry is built outside ``cache``, with one warning naming ``why``, and works."""
    folder, calls = _again(kind)
    assert calls == 1 and cache not in folder.parents
    assert stat.S_IMODE(os.lstat(folder.parents[1]).st_mode) == 0o700
    warnings = _warnings(capsys)
    assert len(warnings) == 1 and why in warnings[0], warnings
    assert "not using it: this run builds in a temporary folder" in warnings[0] or "not using the cache" in warnings[0]
    assert _again(kind) == (folder, 0) and _warnings(capsys) == []  # once per process
    return folder


@pytest.mark.parametrize("mode", [0o777, 0o775, 0o757])
def test_a_cache_folder_others_may_write_is_not_used(cache, capsys, mode):
    _fresh(cache)
    before = _tree(cache)
    os.chmod(cache, mode)
    who = "others" if mode & 0o002 else "its group"
    _uses_a_private_folder(cache, capsys, f"cache folder {cache} is writable by {who} (mode {mode:04o})")
    assert _tree(cache) == before


def test_a_kind_folder_others_may_write_is_not_used(cache, capsys):
    _fresh(cache)
    os.chmod(cache / "test-kind", 0o777)
    _uses_a_private_folder(cache, capsys, f"cache folder {cache / 'test-kind'} is writable by others (mode 0777)")


def test_a_cache_folder_in_a_folder_others_may_write_is_not_used_unless_sticky(cache, capsys, tmp_path, monkeypatch):
    shared = tmp_path / "shared"
    shared.mkdir()
    os.chmod(shared, 0o777)
    monkeypatch.setenv("PIPECLAMP_CACHE", str(shared / "mine"))
    _uses_a_private_folder(shared / "mine", capsys, f"lies in {shared}, which others may write (mode 0777)")
    assert not (shared / "mine").exists()  # not made where others could replace it
    C._warned.clear()
    C._fallback.clear()
    monkeypatch.setenv("PIPECLAMP_CACHE", str(shared / "mine"))  # the fallback became the process's cache
    os.chmod(shared, 0o1777)  # like /tmp: nobody else may rename or remove what is ours
    folder, calls = _again()
    assert (shared / "mine") in folder.parents and _warnings(capsys) == []


@as_root
@pytest.mark.parametrize("what", ["cache", "kind"])
def test_a_cache_folder_not_the_users_is_not_used(cache, capsys, what):
    _fresh(cache)
    target = cache if what == "cache" else cache / "test-kind"
    os.chown(target, OTHER_UID, OTHER_UID)
    _uses_a_private_folder(cache, capsys, f"cache folder {target} is not yours (owner uid {OTHER_UID})")


# --- no link below the cache folder is followed ----------------------------------------------------


@pytest.mark.parametrize("kind", ["loops", "c-src", "c-lib", "fmu-obj", "fmu-bin"])
@pytest.mark.parametrize("planted", ["file", "link to a folder", "dangling link"])
def test_a_file_or_link_where_a_kind_folder_belongs_is_replaced(cache, capsys, tmp_path, kind, planted):
    cache.mkdir(mode=0o700)
    other = tmp_path / "other"
    other.mkdir()
    (other / "keep.txt").write_text("the other folder's own file")
    base = cache / kind
    if planted == "file":
        base.write_text("planted")
    elif planted == "link to a folder":
        base.symlink_to(other, target_is_directory=True)
    else:
        base.symlink_to(tmp_path / "nowhere")
    before = _tree(other)
    folder, calls = _again(kind)
    assert calls == 1 and folder.parent == base
    assert not base.is_symlink() and base.is_dir() and stat.S_IMODE(os.lstat(base).st_mode) == 0o700
    assert _tree(other) == before and not (tmp_path / "nowhere").exists()
    what = "not a folder" if planted == "file" else "a symbolic link"
    assert _warnings(capsys) == [f"pipeclamp: warning: cache folder {base} is {what}; replacing it with a folder"]
    assert _again(kind) == (folder, 0)


def test_a_kind_folder_linked_to_a_folder_with_a_valid_entry_is_not_used(cache, capsys, tmp_path):
    """Even an entry this user made (a valid record) is not loaded through a link."""
    genuine = _fresh(cache)
    other = tmp_path / "elsewhere" / "test-kind"
    shutil.copytree(cache / "test-kind", other, symlinks=True)
    assert C.verify(other / genuine.name, KEY)  # a valid entry, seen in its own place
    shutil.rmtree(cache / "test-kind")
    (cache / "test-kind").symlink_to(other, target_is_directory=True)
    before = _tree(other)
    folder, calls = _again()
    assert calls == 1 and folder == genuine and _tree(other) == before
    assert len(_warnings(capsys)) == 1


@pytest.mark.parametrize("planted", ["link to a valid entry", "link to a folder", "file"])
def test_a_link_or_file_at_an_entry_is_rebuilt_and_what_it_points_to_is_unchanged(cache, capsys, tmp_path, planted):
    folder = _fresh(cache)
    other = tmp_path / "other"
    if planted == "link to a valid entry":
        shutil.copytree(folder, other)  # a genuine entry of this user's, with a valid record
    else:
        other.mkdir()
        (other / "keep.txt").write_text("the other folder's own file")
    before = _tree(other)
    shutil.rmtree(folder)
    if planted == "file":
        folder.write_text("planted")
    else:
        folder.symlink_to(other, target_is_directory=True)
    again, calls = _again()
    assert again == folder and calls == 1 and not folder.is_symlink() and folder.is_dir()
    assert _tree(other) == before
    what = "is not a folder" if planted == "file" else "is a symbolic link"
    assert _warnings(capsys) == [f"pipeclamp: warning: cache entry {folder} {what}; rebuilding it"]
    assert not [p for p in (cache / "test-kind").iterdir() if p.name.startswith(".")]


@pytest.mark.parametrize("inside", ["lib.so", "sub", "extra"])
def test_a_link_inside_an_entry_is_rebuilt(cache, capsys, tmp_path, inside):
    folder = _fresh(cache)
    target = tmp_path / "elsewhere"
    target.mkdir()
    (target / "lib.so").write_bytes(b"planted code")
    p = folder / inside
    if p.is_dir():
        shutil.rmtree(p)
    elif p.exists():
        p.unlink()
    p.symlink_to(target / "lib.so" if inside == "lib.so" else target)
    assert _again()[1] == 1
    says = f"cache entry {folder} holds a symbolic link ({inside}); rebuilding it"
    assert _warnings(capsys) == [f"pipeclamp: warning: {says}"]
    assert (target / "lib.so").read_bytes() == b"planted code"


def test_a_cache_folder_that_is_a_link_is_followed_to_a_folder_of_the_users(cache, capsys, tmp_path):
    real = tmp_path / "real-cache"
    real.mkdir(mode=0o700)
    cache.symlink_to(real, target_is_directory=True)
    folder, calls = _again()
    assert calls == 1 and real.resolve() in folder.parents and _warnings(capsys) == []
    assert _again() == (folder, 0)
    os.chmod(real, 0o777)  # the folder it leads to is checked like any cache folder
    C._warned.clear()
    folder2, calls = _again()
    assert real.resolve() not in folder2.parents
    assert [f"cache folder {cache} is writable by others (mode 0777)" in w for w in _warnings(capsys)] == [True]


def test_a_missing_cache_folder_is_made_private(cache, monkeypatch):
    nested = cache / "a" / "b"
    monkeypatch.setenv("PIPECLAMP_CACHE", str(nested))
    folder, calls = _again()
    assert calls == 1 and nested in folder.parents and stat.S_IMODE(os.lstat(nested).st_mode) == 0o700


def test_names_are_plain(cache):
    from pipeclamp.errors import GeneratedCodeError

    for kind, name in [("../x", "n"), ("k", "a/b"), ("k", ".tmp-x"), ("", "n"), ("k", "..")]:
        with pytest.raises(GeneratedCodeError, match="is not a plain file name"):
            C.entry(kind, name, KEY, Builder())


# --- the key file ----------------------------------------------------------------------------------


def test_the_key_file_is_made_on_first_use_with_mode_0600(cache, tmp_path):
    _fresh(cache)
    key = tmp_path / "config" / "cache-key"
    assert stat.S_IMODE(os.lstat(key).st_mode) == 0o600
    assert stat.S_IMODE(os.lstat(key.parent).st_mode) == 0o700
    assert len(key.read_text().strip()) == 64
    assert not [p for p in key.parent.iterdir() if p.name != "cache-key"]


def test_the_default_key_file_is_in_the_config_folder(monkeypatch, tmp_path):
    monkeypatch.delenv(C.KEY_FILE_ENV, raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "xdg"))
    assert C.key_file() == tmp_path / "xdg" / "pipeclamp" / "cache-key"
    monkeypatch.delenv("XDG_CONFIG_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert C.key_file() == tmp_path / "home" / ".config" / "pipeclamp" / "cache-key"


@pytest.mark.parametrize("bad, says", [
    ("mode 0644", "may be read or written by others (mode 0644)"),
    ("mode 0660", "may be read or written by others (mode 0660)"),
    ("short", "holds fewer than 32 bytes"),
    ("folder", "is not a regular file"),
    pytest.param("not yours", f"is not yours (owner uid {OTHER_UID})", marks=as_root),
])
def test_a_bad_key_file_is_never_used(cache, capsys, tmp_path, bad, says):
    genuine = _fresh(cache)
    key = tmp_path / "config" / "cache-key"
    if bad.startswith("mode"):
        os.chmod(key, int(bad[-4:], 8))
    elif bad == "short":
        key.write_text("0123456789\n")
    elif bad == "folder":
        key.unlink()
        key.mkdir()
    else:
        os.chown(key, OTHER_UID, OTHER_UID)
    content = _tree(key.parent)
    C._keys.clear()
    before = _tree(cache)
    folder = _uses_a_private_folder(cache, capsys, f"cache key file {key} {says}")
    assert folder != genuine and _tree(cache) == before  # the cache is not touched
    assert _tree(key.parent) == content  # nor the key file (the user decides what to do with it)


# --- temporary folders and processes ---------------------------------------------------------------


def test_temporary_folders_left_by_killed_processes_break_nothing(cache, capsys):
    base = cache / "test-kind"
    base.mkdir(parents=True, mode=0o700)
    os.chmod(cache, 0o700)
    old, young = base / ".tmp-old", base / ".tmp-young"
    for t in (old, young):
        t.mkdir()
        (t / "lib.so").write_bytes(b"half")
    (base / ".tmp-file").write_text("x")
    (base / ".tmp-link").symlink_to(cache)
    for p in (old, base / ".tmp-link"):
        os.utime(p, (1, 1), follow_symlinks=False)
    folder, calls = _again()
    assert calls == 1 and _warnings(capsys) == []
    left = sorted(p.name for p in base.iterdir() if p.name.startswith("."))
    assert left == [".tmp-file", ".tmp-young"]  # abandoned a day ago: removed; newer: perhaps another build's
    assert cache.is_dir() and _again() == (folder, 0)


_RACE = textwrap.dedent("""
    import sys, time
    from pipeclamp import cache
    def build(tmp):
        time.sleep(0.5)
        (tmp / "lib.so").write_bytes(b"genuine")
    print(cache.entry("race", "demo", sys.argv[1], build))
""")


@pytest.mark.slow
def test_two_processes_building_one_entry_leave_one_valid_entry(cache, tmp_path):
    env = {**os.environ, "PIPECLAMP_CACHE": str(cache), C.KEY_FILE_ENV: str(tmp_path / "config" / "cache-key")}
    procs = [subprocess.Popen([sys.executable, "-c", _RACE, KEY], env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(3)]
    results = [p.communicate(timeout=60) for p in procs]
    assert [p.returncode for p in procs] == [0, 0, 0], results
    assert all(err == "" for _, err in results), results
    folders = {out.strip() for out, _ in results}
    assert len(folders) == 1
    assert C.verify(folders.pop(), KEY)
    assert [p.name for p in (cache / "race").iterdir()] == [f"demo-{KEY[:20]}"]


def test_threads_building_entries_of_one_kind_at_once(cache, capsys):
    from concurrent.futures import ThreadPoolExecutor

    keys = [C.key_of("thread", i) for i in range(8)]
    with ThreadPoolExecutor(8) as pool:
        folders = list(pool.map(lambda k: C.entry("threads", "demo", k, Builder()), keys))
    assert all(C.verify(f, k) for f, k in zip(folders, keys)) and _warnings(capsys) == []


# --- end to end ------------------------------------------------------------------------------------


@needs_cc
def test_a_tampered_compiled_library_is_rebuilt_not_loaded(cache, capsys, tmp_path):
    from pipeclamp.compiled import build_library

    src = tmp_path / "src"
    src.mkdir()
    (src / "pipeclamp.c").write_text("int answer(void) { return 42; }\n")
    lib = build_library(src)
    genuine = lib.read_bytes()
    evil = tmp_path / "evil"
    evil.mkdir()
    (evil / "evil.c").write_text("int answer(void) { return 666; }\n")
    subprocess.run(["cc", "-shared", "-fPIC", "-o", str(evil / "evil.so"), str(evil / "evil.c")], check=True)
    lib.write_bytes((evil / "evil.so").read_bytes())
    _plain_record(lib.parent)
    capsys.readouterr()
    assert build_library(src) == lib
    assert lib.read_bytes() == genuine
    assert _warnings(capsys) == [f"pipeclamp: warning: cache entry {lib.parent} is corrupt or foreign; rebuilding it"]
    probe = "import ctypes, sys; print(ctypes.CDLL(sys.argv[1]).answer())"
    out = subprocess.run([sys.executable, "-c", probe, str(lib)], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "42"


def _run(folder, key_file):
    return cli("simulate", "swing", "--drive", "force", "--force", "5", "--duration", "0.02", "--dt", "0.005", "--json",
               "--design", EXAMPLE, env={"PIPECLAMP_CACHE": str(folder), C.KEY_FILE_ENV: str(key_file)})


@pytest.fixture(scope="module")
def run_cache(tmp_path_factory):
    """A cache of its own, holding the example's loop derived and compiled once, and the run's result."""
    top = tmp_path_factory.mktemp("trust")
    folder, key_file = top / "cache", top / "config" / "cache-key"
    p = _run(folder, key_file)
    assert p.returncode == 0 and p.stderr == "", p.stderr
    return folder, key_file, json.loads(p.stdout)


@needs_cc
@pytest.mark.parametrize("kind, planted", [("c-lib", "link"), ("loops", "file"), (".", "group-writable")])
@pytest.mark.slow
def test_a_run_with_a_planted_cache_folder_succeeds(run_cache, tmp_path, kind, planted):
    folder, key_file, result = run_cache
    other = tmp_path / "other"
    shutil.copytree(folder / "c-lib", other)  # a folder of valid entries, reached through a link
    before = _tree(other)
    base = folder / kind
    if planted == "link":
        shutil.rmtree(base)
        base.symlink_to(other, target_is_directory=True)
    elif planted == "file":
        shutil.rmtree(base)
        base.write_text("planted")
    else:
        os.chmod(folder, 0o770)
    try:
        p = _run(folder, key_file)
    finally:
        os.chmod(folder, 0o700)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout) == result
    warnings = p.stderr.strip().splitlines()
    assert len(warnings) == 1, p.stderr
    if planted == "group-writable":
        assert f"cache folder {folder} is writable by its group (mode 0770); not using it" in warnings[0]
    else:
        what = "a symbolic link" if planted == "link" else "not a folder"
        assert warnings[0] == f"pipeclamp: warning: cache folder {base} is {what}; replacing it with a folder"
        assert base.is_dir() and not base.is_symlink()
    assert _tree(other) == before
    again = _run(folder, key_file)
    assert again.returncode == 0 and again.stderr == ""
