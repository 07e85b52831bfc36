"""The cache folder: what pipeclamp derives or compiles on first use, kept for later runs.

Entries are folders ``<cache>/<kind>/<name>-<key>``. The key is a SHA-256 of every byte that goes
into the entry (the loop's whole description, the derive package's sources, the CasADi version,
the compiler and its flags, ...), so different inputs never share an entry: a design cannot leave
an entry that another design then loads. Entries are built in a temporary folder beside their
place (``.tmp-*``) and renamed into it, so a reader never sees half an entry; a temporary folder
left by a killed process is ignored, and removed once it is a day old.

The folder is ``$PIPECLAMP_CACHE``, else ``$XDG_CACHE_HOME/pipeclamp`` or ``~/.cache/pipeclamp``.

What the cache trusts (whoever can write a cache entry can make the next run load a library of
theirs, so an entry is used only if nobody but the user could have written it):

- **Ownership and modes**, checked with ``lstat`` before every use, as ssh checks its keys: the
  cache folder, each kind folder, each entry and every file and folder in it must be the user's
  (the effective uid's) and writable by nobody else (no group or other write bit); every folder
  above the cache folder must be the user's or root's and not writable by others unless it is
  sticky (like ``/tmp``). The folders the cache makes (the cache folder, missing folders above it,
  kind folders, entries) get mode 0700, and what a build writes loses its group and other write
  bits. (A cache folder made group-writable by an older pipeclamp under umask 002 is refused
  until ``chmod go-w`` is run on it.)
- **An authenticated record**: each entry's ``entry.json`` holds its full key, kind, name and the
  SHA-256 of every file in it, with an HMAC-SHA256 of that content under a per-user secret kept
  outside the cache: ``$PIPECLAMP_CACHE_KEY_FILE``, else ``$XDG_CONFIG_HOME/pipeclamp/cache-key``
  or ``~/.config/pipeclamp/cache-key``, made on first use with mode 0600 (its folder 0700). So
  whoever can write the cache but cannot read the user's key cannot forge a record, and an entry
  copied from another user's (or a shared) cache is foreign: a cache is one user's. The key file
  must be a regular file of the user's that nobody else may read or write; any other key file is
  never used, nor replaced (remove it, and the next run makes a new one).
- **No link below the cache folder is followed.** A symbolic link or a file where a kind folder
  belongs is removed (the link itself, never what it points to) and a folder made in its place,
  with one warning; an entry that is a link or a file, that holds one, or that fails any check
  above or its record is rebuilt, with one warning, and never loaded. Files are hashed through
  descriptors opened without following links. The cache folder itself may be a link (the user
  chose it): it is followed once, and the folder it leads to is checked as above and used by its
  own path.

When the cache folder (or a kind folder) is not the user's, or others may write it or a folder
above it, or the key file is unusable, the cache is not used: one warning says why, and the run
builds what it needs in a private temporary folder (mode 0700, removed at exit) and succeeds.

The checks are made when an entry is looked up; the caller then opens its files by name, so a
process with the user's own rights could still change them in between (that needs no cache).
"""

from __future__ import annotations

import atexit
import hashlib
import hmac
import importlib.util
import json
import os
import secrets
import shutil
import stat
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path

from .errors import GeneratedCodeError

#: Version of the layout of cache entries; part of every key.
CACHE_FORMAT = 3
RECORD = "entry.json"
#: Environment variable naming the file of the per-user secret that authenticates records.
KEY_FILE_ENV = "PIPECLAMP_CACHE_KEY_FILE"
#: Age (s) after which a temporary folder of a build (``.tmp-*``, ``.old-*``) is taken as abandoned.
STALE_AFTER = 24 * 3600
_MAX_RECORD = 16 << 20

_lock = threading.Lock()
_key_lock = threading.Lock()
_warned: set[str] = set()
_keys: dict[str, tuple[bytes, str | None]] = {}
_fallback: list[Path] = []
_MISSING = "is missing"


class _Untrusted(Exception):
    """Something in an entry that the cache does not trust (the message says what)."""


def cache_dir() -> Path:
    env = os.environ.get("PIPECLAMP_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "pipeclamp"


def key_file() -> Path:
    """The file of the per-user secret that authenticates the cache's records."""
    env = os.environ.get(KEY_FILE_ENV)
    if env:
        return Path(env)
    base = os.environ.get("XDG_CONFIG_HOME") or os.path.join(os.path.expanduser("~"), ".config")
    return Path(base) / "pipeclamp" / "cache-key"


def key_of(*parts) -> str:
    """SHA-256 (hex) of ``parts`` (strings or bytes), each length-prefixed so that no two lists collide."""
    h = hashlib.sha256(f"pipeclamp-cache-{CACHE_FORMAT}".encode())
    for part in parts:
        data = part if isinstance(part, bytes) else str(part).encode()
        h.update(len(data).to_bytes(8, "little") + data)
    return h.hexdigest()


@lru_cache(maxsize=None)
def derive_fingerprint() -> str:
    """SHA-256 of the derivation's sources and templates: what derives and generates code."""
    h = hashlib.sha256()
    spec = importlib.util.find_spec("pipeclamp_derive")  # finds the package without importing it
    if spec is None or not spec.submodule_search_locations:
        raise GeneratedCodeError("the derivation (package pipeclamp_derive) is not installed")
    root = Path(list(spec.submodule_search_locations)[0])
    for p in sorted(root.rglob("*")):
        if p.is_file() and p.suffix in (".py", ".j2") and "__pycache__" not in p.parts:
            h.update(p.relative_to(root).as_posix().encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()


def warn(message: str) -> None:
    """One line on standard error, once per message and process."""
    with _lock:
        if message in _warned:
            return
        _warned.add(message)
    from .textsafe import terminal

    print(terminal(f"pipeclamp: warning: {message}"), file=sys.stderr)


# --- what the cache trusts -------------------------------------------------------------------------


def _distrust(st: os.stat_result) -> str | None:
    """Why a file or folder of status ``st`` is not to be trusted (not the user's, writable by others), or None."""
    if st.st_uid != os.geteuid():
        return f"is not yours (owner uid {st.st_uid})"
    if st.st_mode & 0o022:
        who = "others" if st.st_mode & 0o002 else "its group"
        return f"is writable by {who} (mode {stat.S_IMODE(st.st_mode):04o})"
    return None


def _unsafe_parent(real: Path) -> str | None:
    """Why a folder above ``real`` (a path without links) lets others replace what is below it, or None."""
    for parent in real.parents:
        try:
            st = os.lstat(parent)
        except FileNotFoundError:
            continue  # made (mode 0700) with the cache folder, then checked again
        except OSError as exc:
            return f"lies in {parent}, which cannot be examined ({exc.strerror or exc})"
        if st.st_uid not in (0, os.geteuid()):
            return f"lies in {parent}, which is not yours (owner uid {st.st_uid})"
        if st.st_mode & 0o022 and not st.st_mode & stat.S_ISVTX:
            return f"lies in {parent}, which others may write (mode {stat.S_IMODE(st.st_mode):04o})"
    return None


def _root() -> tuple[Path | None, str]:
    """The cache folder as a path without links, made if missing, or None and why it is not trusted."""
    real = Path(os.path.realpath(cache_dir()))  # a link chosen as the cache folder is followed
    try:
        st = os.lstat(real)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        return None, f"cannot be examined ({exc.strerror or exc})"
    if st is None:
        why = _unsafe_parent(real)  # a cache folder is not made where others could replace it
        if why:
            return None, why
        try:
            for folder in [*reversed(real.parents), real]:
                if not os.path.lexists(folder):
                    try:
                        os.mkdir(folder, 0o700)
                    except FileExistsError:
                        pass
            st = os.lstat(real)
        except OSError as exc:
            return None, f"cannot be made ({exc.strerror or exc})"
    if not stat.S_ISDIR(st.st_mode):
        return None, "is not a folder"
    why = _distrust(st) or _unsafe_parent(real)
    return (None, why) if why else (real, "")


def _private_root() -> Path:
    """A temporary cache folder of this process (mode 0700), removed at exit, with a key of its own.

    It becomes this process's cache (``$PIPECLAMP_CACHE`` and ``$PIPECLAMP_CACHE_KEY_FILE`` are set to
    it), so that the processes it starts (a derivation's workers, a compiler run) build where it looks.
    """
    with _lock:
        if not _fallback:
            top = Path(tempfile.mkdtemp(prefix="pipeclamp-cache-"))
            atexit.register(shutil.rmtree, top, True)
            folder, key = top / "cache", top / "cache-key"
            folder.mkdir(mode=0o700)
            try:
                _make_key(key)
            except _Untrusted:
                pass  # then the records are signed with this process's secret alone
            else:
                os.environ[KEY_FILE_ENV] = str(key)
            os.environ["PIPECLAMP_CACHE"] = str(folder)
            _fallback.append(folder)
        return _fallback[0]


def _kind_folder(root: Path, kind: str) -> tuple[Path | None, str]:
    """The folder ``root/kind``, made if missing; a link or file in its place is removed (never followed)."""
    base = root / kind
    for _ in range(8):
        try:
            st = os.lstat(base)
        except FileNotFoundError:
            try:
                os.mkdir(base, 0o700)
            except FileExistsError:
                pass
            except OSError as exc:
                return None, f"cannot be made ({exc.strerror or exc})"
            continue
        except OSError as exc:
            return None, f"cannot be examined ({exc.strerror or exc})"
        if stat.S_ISDIR(st.st_mode):
            why = _distrust(st)
            return (None, why) if why else (base, "")
        what = "a symbolic link" if stat.S_ISLNK(st.st_mode) else "not a folder"
        warn(f"cache folder {base} is {what}; replacing it with a folder")
        try:
            os.unlink(base)  # the link itself, not what it points to
        except FileNotFoundError:
            pass
        except OSError as exc:
            return None, f"is {what} and cannot be removed ({exc.strerror or exc})"
    return None, "keeps changing"


def _secret() -> tuple[bytes, str | None]:
    """The per-user secret of the records and, if the key file is unusable, why (then a secret of this process)."""
    path = key_file()
    with _key_lock:
        if str(path) not in _keys:
            try:
                _keys[str(path)] = (_read_key(path), None)
            except _Untrusted as exc:
                _keys[str(path)] = (secrets.token_bytes(32), str(exc))
        return _keys[str(path)]


def _read_key(path: Path) -> bytes:
    for _ in range(3):
        try:
            fd = os.open(path, os.O_RDONLY | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NONBLOCK", 0))
        except FileNotFoundError:
            _make_key(path)
            continue
        except OSError as exc:
            raise _Untrusted(f"cannot be read ({exc.strerror or exc})") from None
        try:
            st = os.fstat(fd)
            if not stat.S_ISREG(st.st_mode):
                raise _Untrusted("is not a regular file")
            if st.st_uid != os.geteuid():
                raise _Untrusted(f"is not yours (owner uid {st.st_uid})")
            if st.st_mode & 0o077:
                raise _Untrusted(f"may be read or written by others (mode {stat.S_IMODE(st.st_mode):04o})")
            data = os.read(fd, 4096).strip()
        except OSError as exc:
            raise _Untrusted(f"cannot be read ({exc.strerror or exc})") from None
        finally:
            os.close(fd)
        if len(data) < 32:
            raise _Untrusted("holds fewer than 32 bytes")
        return data
    raise _Untrusted("cannot be made")


def _make_key(path: Path) -> None:
    """Write a new secret to ``path`` (mode 0600), unless another process does so first."""
    try:
        path.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(6)}")
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0), 0o600)
        try:
            os.write(fd, secrets.token_hex(32).encode() + b"\n")
            os.fsync(fd)
        finally:
            os.close(fd)
        try:
            os.link(tmp, path)  # fails if another process was first: then its key is the key
        except FileExistsError:
            pass
        except OSError:
            os.replace(tmp, path)  # a file system without hard links
        finally:
            if os.path.lexists(tmp):
                os.unlink(tmp)
    except OSError as exc:
        raise _Untrusted(f"cannot be made ({exc.strerror or exc})") from None


def _mac(secret: bytes, key: str, kind: str, name: str, files: dict) -> str:
    body = json.dumps({"format": CACHE_FORMAT, "key": key, "kind": kind, "name": name, "files": files},
                      sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return hmac.new(secret, body.encode(), hashlib.sha256).hexdigest()


# --- entries ---------------------------------------------------------------------------------------


def _open_file(path: Path, rel: str) -> int:
    """A descriptor of the regular file ``path`` (never through a link), checked like everything in an entry."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
                     | getattr(os, "O_NONBLOCK", 0))
    except OSError:
        if os.path.islink(path):
            raise _Untrusted(f"holds a symbolic link ({rel})") from None
        raise
    try:
        st = os.fstat(fd)
        why = _distrust(st) if stat.S_ISREG(st.st_mode) else "is not a regular file"
        if why:
            raise _Untrusted(f"holds {rel}, which {why}")
    except BaseException:
        os.close(fd)
        raise
    return fd


def _sha256(fd: int) -> str:
    h = hashlib.sha256()
    with os.fdopen(fd, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _files(folder: Path) -> dict[str, str]:
    """SHA-256 of every file in ``folder`` but the record, by relative path; raises _Untrusted for a link,
    a special file, or a file or folder not the user's or writable by others."""
    out: dict[str, str] = {}

    def walk(where: Path, prefix: str) -> None:
        with os.scandir(where) as it:
            items = sorted(it, key=lambda e: e.name)
        for e in items:
            rel = prefix + e.name
            if not prefix and e.name == RECORD:
                continue
            st = e.stat(follow_symlinks=False)
            if stat.S_ISLNK(st.st_mode):
                raise _Untrusted(f"holds a symbolic link ({rel})")
            if stat.S_ISDIR(st.st_mode):
                why = _distrust(st)
                if why:
                    raise _Untrusted(f"holds {rel}, which {why}")
                walk(Path(e.path), rel + "/")
            elif stat.S_ISREG(st.st_mode):
                out[rel] = _sha256(_open_file(Path(e.path), rel))
            else:
                raise _Untrusted(f"holds a special file ({rel})")

    walk(folder, "")
    return out


def _problem(folder: Path, key: str) -> str | None:
    """Why ``folder`` is not a complete, authentic entry for ``key`` (``_MISSING`` if there is nothing), or None."""
    try:
        st = os.lstat(folder)
    except FileNotFoundError:
        return _MISSING
    except OSError as exc:
        return f"cannot be examined ({exc.strerror or exc})"
    if stat.S_ISLNK(st.st_mode):
        return "is a symbolic link"
    if not stat.S_ISDIR(st.st_mode):
        return "is not a folder"
    why = _distrust(st)
    if why:
        return why
    kind, suffix = folder.parent.name, f"-{key[:20]}"
    try:
        fd = _open_file(folder / RECORD, RECORD)
        with os.fdopen(fd, "rb") as f:
            text = f.read(_MAX_RECORD + 1)
        if len(text) > _MAX_RECORD:
            return "is corrupt or foreign"
        record = json.loads(text.decode())
        if not isinstance(record, dict) or not isinstance(record.get("files"), dict):
            return "is corrupt or foreign"
        if (record.get("key") != key or record.get("kind") != kind or not folder.name.endswith(suffix)
                or record.get("name") != folder.name[: -len(suffix)]):
            return "is corrupt or foreign"
        mac = record.get("mac")
        expected = _mac(_secret()[0], key, kind, record["name"], record["files"])
        if not isinstance(mac, str) or not hmac.compare_digest(mac, expected):
            return "is corrupt or foreign"  # a record not written with this user's key
        if _files(folder) != record["files"]:
            return "is corrupt or foreign"
    except _Untrusted as exc:
        return str(exc)
    except (OSError, ValueError, TypeError):
        return "is corrupt or foreign"
    return None


def verify(folder: Path, key: str) -> bool:
    """Whether ``folder`` is a complete, authentic entry for ``key``: a real folder (not a link) of the user's
    that nobody else may write, whose record names the key, its kind and name, carries this user's HMAC,
    and lists every file in it with its digest (and nothing else is there)."""
    return _problem(Path(folder), key) is None


def _plain(text: str, what: str) -> None:
    if not text or text.startswith(".") or os.sep in text or (os.altsep and os.altsep in text) or "\0" in text:
        raise GeneratedCodeError(f"cache {what} {text!r} is not a plain file name")


def _base(kind: str) -> Path:
    """The trusted folder of ``kind``'s entries: in the cache folder, else in this process's private one."""
    _, key_trouble = _secret()
    if key_trouble:
        warn(f"cache key file {key_file()} {key_trouble}; not using the cache: this run builds in a temporary "
             "folder (remove the file and a new key is made)")
    else:
        root, why = _root()
        if root is None:
            warn(f"cache folder {cache_dir()} {why}; not using it: this run builds in a temporary folder")
        else:
            base, why = _kind_folder(root, kind)
            if base is not None:
                return base
            warn(f"cache folder {root / kind} {why}; not using it: this run builds in a temporary folder")
    base, why = _kind_folder(_private_root(), kind)
    if base is None:
        raise GeneratedCodeError(f"a temporary cache folder {_private_root() / kind} {why}")
    return base


def entry(kind: str, name: str, key: str, build: Callable[[Path], None]) -> Path:
    """The verified cache folder of ``kind``/``name`` for ``key``, built by ``build(folder)`` if it is missing
    or fails verification (then with one warning)."""
    _plain(kind, "kind")
    _plain(name, "entry name")
    base = _base(kind)
    folder = base / f"{name}-{key[:20]}"
    problem = _problem(folder, key)
    if problem is None:
        return folder
    if problem != _MISSING:
        warn(f"cache entry {folder} {problem}; rebuilding it")
    _sweep(base)
    tmp = Path(tempfile.mkdtemp(dir=base, prefix=".tmp-"))
    try:
        build(tmp)
        _seal(tmp, kind, name, key)
        _replace(tmp, folder, key)
    finally:
        _remove(tmp)
    problem = _problem(folder, key)
    if problem is not None:
        raise GeneratedCodeError(f"cache entry {folder} could not be written (it {problem})")
    return folder


def _seal(tmp: Path, kind: str, name: str, key: str) -> None:
    """Take group and other write bits from what the build wrote, and write its authenticated record."""
    for where, dirs, files in os.walk(tmp):
        for n in dirs + files:
            p = os.path.join(where, n)
            st = os.lstat(p)
            if not stat.S_ISLNK(st.st_mode) and st.st_mode & 0o022:
                os.chmod(p, stat.S_IMODE(st.st_mode) & ~0o022)
    try:
        files = _files(tmp)
    except _Untrusted as exc:
        raise GeneratedCodeError(f"cache entry {kind}/{name}: the build left what the cache refuses: {exc}") from None
    record = {"key": key, "kind": kind, "name": name, "files": files,
              "mac": _mac(_secret()[0], key, kind, name, files)}
    fd = os.open(tmp / RECORD, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0), 0o600)
    with os.fdopen(fd, "w") as f:
        f.write(json.dumps(record, indent=1, sort_keys=True) + "\n")


def _replace(tmp: Path, folder: Path, key: str) -> None:
    """Move the new entry ``tmp`` into place; keep another process's entry if it is already there and valid.
    What is in the way (a stale entry, a link, a file) is moved aside, never followed, and removed."""
    for _ in range(8):
        try:
            os.rename(tmp, folder)
            return
        except OSError:
            pass
        if _problem(folder, key) is None:  # another process was first
            return
        old = folder.with_name(f".old-{folder.name}-{os.getpid()}-{secrets.token_hex(4)}")
        try:
            os.rename(folder, old)  # renames a link itself
        except FileNotFoundError:
            continue
        _remove(old)
    raise GeneratedCodeError(f"cache entry {folder} could not be put in place")


def _remove(path: Path) -> None:
    """Remove ``path``: a folder with what is in it, a link or a file itself (never what a link points to)."""
    try:
        st = os.lstat(path)
    except OSError:
        return
    if stat.S_ISDIR(st.st_mode):
        shutil.rmtree(path, ignore_errors=True)  # does not follow links inside
    else:
        try:
            os.unlink(path)
        except OSError:
            pass


def _sweep(base: Path) -> None:
    """Remove this user's temporary build folders in ``base`` left a day ago or more (by killed processes)."""
    now = time.time()
    try:
        names = os.listdir(base)
    except OSError:
        return
    for n in names:
        if n.startswith((".tmp-", ".old-")):
            try:
                st = os.lstat(base / n)
            except OSError:
                continue
            if st.st_uid == os.geteuid() and now - st.st_mtime > STALE_AFTER:
                _remove(base / n)
