"""The cache folder: what pipeclamp derives or compiles on first use, kept for later runs.

Entries are folders ``<cache>/<kind>/<name>-<key>``. The key is a SHA-256 of every byte that goes
into the entry (the loop's whole description, the derive package's sources, the CasADi version,
the compiler and its flags, ...), so different inputs never share an entry: a design cannot leave
an entry that another design then loads. Each entry records, in ``entry.json``, its full key and the
SHA-256 of every file it holds; before anything of it is used the record is checked, and an entry
that is corrupt, truncated or foreign is rebuilt, with one warning. Entries are built in a
temporary folder beside their place and renamed into it, so a reader never sees half an entry.

The folder is ``$PIPECLAMP_CACHE``, else ``$XDG_CACHE_HOME/pipeclamp`` or ``~/.cache/pipeclamp``.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import sys
import tempfile
import threading
from collections.abc import Callable
from functools import lru_cache
import importlib.util
from pathlib import Path

from .errors import GeneratedCodeError

#: Version of the layout of cache entries; part of every key.
CACHE_FORMAT = 2
RECORD = "entry.json"

_lock = threading.Lock()
_warned: set[str] = set()


def cache_dir() -> Path:
    env = os.environ.get("PIPECLAMP_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "pipeclamp"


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


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _files(folder: Path) -> dict[str, str]:
    out = {}
    for p in sorted(folder.rglob("*")):
        if p.is_symlink():
            raise GeneratedCodeError(f"cache entry {folder}: holds a symbolic link ({p.name})")
        if p.is_file() and p.name != RECORD:
            out[p.relative_to(folder).as_posix()] = _sha256(p)
    return out


def verify(folder: Path, key: str) -> bool:
    """Whether ``folder`` is a complete entry for ``key``: its record names the key, and every file it
    lists is there with its recorded digest, and nothing else is."""
    try:
        if folder.is_symlink() or not folder.is_dir():
            return False
        record = json.loads((folder / RECORD).read_text())
        if not isinstance(record, dict) or record.get("key") != key or not isinstance(record.get("files"), dict):
            return False
        return _files(folder) == record["files"]
    except (OSError, ValueError, GeneratedCodeError):
        return False


def warn(message: str) -> None:
    """One line on standard error, once per message and process."""
    with _lock:
        if message in _warned:
            return
        _warned.add(message)
    print(f"pipeclamp: warning: {message}", file=sys.stderr)


def entry(kind: str, name: str, key: str, build: Callable[[Path], None]) -> Path:
    """The verified cache folder of ``kind``/``name`` for ``key``, built by ``build(folder)`` if it is missing
    or fails verification (then with one warning)."""
    base = cache_dir() / kind
    folder = base / f"{name}-{key[:20]}"
    if verify(folder, key):
        return folder
    if folder.exists() or folder.is_symlink():
        warn(f"cache entry {folder} is corrupt or foreign; rebuilding it")
    base.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=base, prefix=".tmp-"))
    try:
        build(tmp)
        record = {"key": key, "kind": kind, "name": name, "files": _files(tmp)}
        (tmp / RECORD).write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
        _replace(tmp, folder, key)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if not verify(folder, key):
        raise GeneratedCodeError(f"cache entry {folder} could not be written")
    return folder


def _replace(tmp: Path, folder: Path, key: str) -> None:
    """Move the new entry ``tmp`` into place; keep another process's entry if it is already there and valid."""
    try:
        os.rename(tmp, folder)
        return
    except OSError:
        pass
    if verify(folder, key):  # another process was first
        return
    old = folder.with_name(f".old-{folder.name}-{os.getpid()}-{threading.get_ident()}")
    try:
        os.rename(folder, old)
    except OSError:
        if folder.is_symlink() or folder.is_file():
            folder.unlink()
    os.rename(tmp, folder)
    if old.is_symlink() or old.is_file():
        old.unlink()
    else:
        shutil.rmtree(old, ignore_errors=True)
