"""Folders that pipeclamp writes into (``codegen --out``, ``derive --out``): the user's, not ours.

An :class:`OutputFolder` writes only files it owns. It keeps the list of the files it has written
in ``.pipeclamp-owned.json`` inside the folder; a folder that holds anything else (a file, a folder
or a link pipeclamp did not write, apart from Python's ``__pycache__``) is refused with one line,
unless ``force`` is given, and then the foreign files are left alone: pipeclamp never overwrites
or deletes a file it did not write. Every file is written to a temporary name in its folder and
renamed into place, so an interrupted run leaves either the old file or the new one; a symbolic
link planted in the folder is never followed (it is refused, or with ``force`` replaced as a link,
its target untouched).

Beside a C library pipeclamp wrote (a folder of its files holding that library's ``Makefile`` and
``pipeclamp.h``: ``generated/c/``, a ``codegen --out`` folder), what that library's own builds leave
there is not foreign either: exactly the names of :data:`C_BUILD_FILES` (its Makefile's objects,
libraries and examples, the shared library's two links as its Makefile makes them) and the folder
:data:`C_BUILD_FOLDERS` (the CMake build tree its README names). They are never read; a build of
pipeclamp's (``codegen --build``) may replace them as ``make`` would. Any other file is foreign.

Single files (``--plot``, ``--csv``) are written the same way by :func:`write_file`.
"""

from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path, PurePosixPath

from . import __version__
from .errors import InputError, shown, shown_path

OWNED = ".pipeclamp-owned.json"
_UMASK = os.umask(0)
os.umask(_UMASK)
#: Permissions of the files written: those of a plain new file under the process's umask.
FILE_MODE = 0o666 & ~_UMASK
#: Entries of a folder that are nobody's files (Python's byte-code caches).
TRANSIENT = ("__pycache__",)
#: The shared library of the generated C library: its file and its SONAME (``derive/templates/Makefile.j2``).
C_SHARED = f"libpipeclamp.so.{__version__}"
C_SONAME = f"libpipeclamp.so.{__version__.split('.')[0]}"
#: What ``make`` leaves in a generated C library's folder, by exact name: the objects of its sources,
#: the static and shared libraries, the examples. Tolerated there (see the module docstring).
C_BUILD_FILES = ("pipeclamp.o", "pipeclamp_planner.o", "pipeclamp_drive.o", "pipeclamp_sweep.o", "pipeclamp_kernels.o",
                 "pipeclamp_kernels_hands.o", "libpipeclamp.a", C_SHARED, C_SONAME, "libpipeclamp.so", "example",
                 "example_drive")
#: The links among them, as the Makefile makes them (name -> the relative target): tolerated as links only so.
C_BUILD_LINKS = {C_SONAME: C_SHARED, "libpipeclamp.so": C_SONAME}
#: Folders a generated C library's own build makes in its folder: the CMake build tree of its README
#: (``cmake -S . -B build``). Tolerated there as a whole, never entered.
C_BUILD_FOLDERS = ("build",)


def _atomic_write(path: Path, data: bytes, mode: int = FILE_MODE, sync: bool = False) -> None:
    """Write ``data`` to ``path`` through a temporary file in its folder, with permissions ``mode``
    (and on the disk before it is renamed into place, with ``sync``); never follows a link at ``path``."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, mode)
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            if sync:
                f.flush()
                os.fsync(f.fileno())
        os.replace(tmp, path)  # replaces a link at path itself, never its target
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def check_file(path, option: str) -> Path:
    """An output file's path, checked before any work: not empty, not a folder, in an existing folder."""
    if path is None or str(path) == "":
        raise InputError(f"{option}: give a file name, not an empty string")
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{option} {shown_path(p)}: is a folder, not a file")
    if not p.parent.is_dir():
        raise InputError(f"{option} {shown_path(p)}: the folder {shown_path(p.parent)} does not exist")
    if not os.access(p.parent, os.W_OK | os.X_OK):
        raise InputError(f"{option} {shown_path(p)}: the folder {shown_path(p.parent)} is not writable")
    return p


def write_file(path, data: bytes, option: str) -> Path:
    """Write one output file (``option`` names it in errors, e.g. ``--plot``) atomically: exactly ``path``."""
    p = check_file(path, option)
    try:
        _atomic_write(p, data)
    except OSError as exc:
        raise InputError(f"{option} {shown_path(p)}: cannot be written ({exc.strerror or exc})") from None
    return p


@contextmanager
def atomic_output(path, option: str, newline: str | None = None):
    """A text file to write, which appears at ``path`` only when the block ends without an error."""
    p = check_file(path, option)
    try:
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    except OSError as exc:
        raise InputError(f"{option} {shown_path(p)}: cannot be written ({exc.strerror or exc})") from None
    try:
        os.fchmod(fd, FILE_MODE)
        with os.fdopen(fd, "w", newline=newline, encoding="utf-8") as f:
            yield f
        os.replace(tmp, p)
    except OSError as exc:
        _unlink(tmp)
        raise InputError(f"{option} {shown_path(p)}: cannot be written ({exc.strerror or exc})") from None
    except BaseException:
        _unlink(tmp)
        raise


def _unlink(path) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


class OutputFolder:
    """A folder pipeclamp writes generated files into; see the module docstring.

    ``option`` names the folder's option in errors (``--out``). Use :meth:`write` for every file and
    :meth:`close` at the end (it records what the folder owns).
    """

    def __init__(self, path, option: str = "--out", force: bool = False):
        if path is None or str(path) == "":
            raise InputError(f"{option}: give a folder, not an empty string")
        self.path = Path(path)
        self.option = option
        self.force = force
        where = f"{option} {shown_path(self.path)}"
        if self.path.exists() and not self.path.is_dir():
            raise InputError(f"{where}: is a file, not a folder")
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"{where}: cannot be created ({exc.strerror or exc})") from None
        if not os.access(self.path, os.W_OK | os.X_OK):
            raise InputError(f"{where}: is not writable")
        self.owned = self._read_owned()
        self.written: set[str] = set()
        foreign = self.foreign()
        if foreign and not force:
            raise InputError(
                f"{where}: holds {len(foreign)} file(s) pipeclamp did not write (such as {shown(foreign[0])}); "
                "give an empty or new folder, or --force to write beside them"
            )

    def _read_owned(self) -> set[str]:
        p = self.path / OWNED
        if p.is_symlink() or not p.is_file():
            return set()
        try:
            data = json.loads(p.read_text())
        except (OSError, ValueError):
            return set()
        files = data.get("files") if isinstance(data, dict) else None
        return {f for f in files if isinstance(f, str)} if isinstance(files, list) else set()

    def _c_library_folders(self) -> set[Path]:
        """The folders (relative) holding a C library this folder's files include (its Makefile and header)."""
        owned = self.owned | self.written
        return {Path(PurePosixPath(f).parent) for f in owned
                if PurePosixPath(f).name == "Makefile" and str(PurePosixPath(f).parent / "pipeclamp.h").removeprefix("./") in owned}

    def build_output(self, rel: str) -> bool:
        """Whether ``rel`` is one of the C library's own build outputs beside a library of this folder
        (:data:`C_BUILD_FILES`: a regular file, or one of :data:`C_BUILD_LINKS` linking as the Makefile does)."""
        p = PurePosixPath(rel)
        if p.name not in C_BUILD_FILES or Path(p.parent) not in self._c_library_folders():
            return False
        full = self.path / rel
        if full.is_symlink():
            return C_BUILD_LINKS.get(p.name) == os.readlink(full)
        return full.is_file() or not full.exists()

    def foreign(self) -> list[str]:
        """Paths (relative, POSIX) in the folder that it does not own (the C library's build outputs aside)."""
        out = []
        c_folders = self._c_library_folders()
        for dirpath, dirnames, filenames in os.walk(self.path):
            rel_dir = Path(dirpath).relative_to(self.path)
            dirnames[:] = [d for d in dirnames if d not in TRANSIENT]
            for d in list(dirnames):
                if os.path.islink(os.path.join(dirpath, d)):
                    out.append((rel_dir / d).as_posix())
                    dirnames.remove(d)
                elif d in C_BUILD_FOLDERS and rel_dir in c_folders:
                    dirnames.remove(d)  # the CMake build tree: CMake's, never entered
            for f in filenames:
                rel = (rel_dir / f).as_posix()
                if rel == OWNED and rel_dir == Path("."):
                    continue
                full = os.path.join(dirpath, f)
                if (rel not in self.owned or os.path.islink(full)) and not (rel not in self.owned and self.build_output(rel)):
                    out.append(rel)
        return sorted(out)

    def _target(self, rel: str) -> Path:
        parts = PurePosixPath(rel).parts
        if not parts or rel.startswith("/") or any(p in ("..", ".", "") for p in parts):
            raise ValueError(f"not a relative path inside the folder: {rel!r}")
        cur = self.path
        for part in parts[:-1]:
            cur = cur / part
            if cur.is_symlink() or (cur.exists() and not cur.is_dir()):
                raise InputError(f"{self.option} {shown_path(self.path)}: {shown_path(cur)} is not a folder of ours")
            cur.mkdir(exist_ok=True)
        return cur / parts[-1]

    def write(self, rel: str, data: bytes) -> Path:
        """Write ``data`` to the folder's file ``rel`` (a relative POSIX path), atomically, unless it
        already holds exactly these bytes. A file the folder does not own is never touched: that is
        an error, also with ``force``."""
        target = self._target(rel)
        owned = rel in self.owned or rel in self.written
        if not owned and target.is_symlink() and self.build_output(rel):
            target.unlink()  # a link the library's Makefile made: replaced by the file, its target untouched
        if (target.exists() or target.is_symlink()) and not owned and not self.build_output(rel):
            raise InputError(f"{self.option} {shown_path(self.path)}: will not overwrite {shown(rel)}, which pipeclamp did not write")
        self.written.add(rel)
        if target.is_symlink():
            if not self.force:
                raise InputError(f"{self.option} {shown_path(self.path)}: {shown(rel)} is a symbolic link")
        elif target.is_file() and target.read_bytes() == data:
            return target
        try:
            _atomic_write(target, data)
        except OSError as exc:
            raise InputError(f"{self.option} {shown_path(self.path)}: cannot write {shown(rel)} ({exc.strerror or exc})") from None
        return target

    def claim(self, rel: str) -> Path:
        """The path of a file some other program will write (a compiler's output), owned from now on;
        refused like :meth:`write` if a file pipeclamp did not write is there."""
        target = self._target(rel)
        ours = rel in self.owned or rel in self.written or self.build_output(rel)
        if (target.exists() or target.is_symlink()) and not ours:
            raise InputError(f"{self.option} {shown_path(self.path)}: will not overwrite {shown(rel)}, which pipeclamp did not write")
        if target.is_symlink():
            target.unlink()  # a link in a file of ours: remove the link, never write through it
        self.written.add(rel)
        return target

    def close(self) -> None:
        """Record the files the folder owns (those it owned before, and those written now)."""
        files = sorted(self.owned | self.written)
        data = json.dumps({"note": "files written by pipeclamp; it writes nothing else here", "files": files},
                          indent=1) + "\n"
        target = self.path / OWNED
        if target.is_file() and not target.is_symlink() and target.read_text() == data:
            return
        try:
            _atomic_write(target, data.encode())
        except OSError as exc:
            raise InputError(f"{self.option} {shown_path(self.path)}: cannot be written ({exc.strerror or exc})") from None

    def __enter__(self) -> "OutputFolder":
        return self

    def __exit__(self, kind, value, tb) -> None:
        if kind is None:
            self.close()
