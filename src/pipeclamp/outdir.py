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

Single files (``--plot``, ``--csv``, ``--out FILE``) are written the same way by :func:`write_file`
and :func:`atomic_output`, and every file of either through one writer, :func:`replacing`: only
over a regular file (a FIFO, a device, a socket or a folder at the path is refused), the
permissions of the file it replaces kept, through a temporary file of a short name in the same
folder (a name up to the file system's NAME_MAX can be written), which an error, Ctrl-C or
SIGTERM removes. :func:`check_file` checks an output's path before any work and
:func:`distinct_outputs` that two outputs of one command name different files.
"""

from __future__ import annotations

import io
import json
import os
import signal
import stat
import tempfile
from contextlib import contextmanager
from pathlib import Path, PurePosixPath

from . import __version__
from .errors import InputError, shown, shown_path

OWNED = ".pipeclamp-owned.json"
#: The largest record of owned files read, bytes.
MAX_OWNED_BYTES = 16 << 20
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


#: Prefix and suffix of the temporary files: short, so that a legal long name (up to NAME_MAX) can be written.
TMP_PREFIX, TMP_SUFFIX = ".pc-", ".tmp"
#: What a path that is not a regular file is, by its kind (``stat.S_IFMT``).
_KINDS = {stat.S_IFIFO: "a FIFO (named pipe)", stat.S_IFCHR: "a character device", stat.S_IFBLK: "a block device",
          stat.S_IFSOCK: "a socket", stat.S_IFDIR: "a folder"}
_BLOCKED = {getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, n)}


def not_regular(path) -> str | None:
    """What ``path`` is when it exists (links followed) and is not a regular file (``"a FIFO (named
    pipe)"``, ``"a character device"``, ``"a folder"``, ...); None for a regular file or nothing."""
    try:
        mode = os.stat(path).st_mode
    except (OSError, ValueError):  # nothing there (or a name no file can have)
        return None
    if stat.S_ISREG(mode):
        return None
    return _KINDS.get(stat.S_IFMT(mode), "not a regular file")


def _kept_mode(path: Path) -> int:
    """The permissions a file written at ``path`` gets: those of the regular file it replaces (links
    followed; the permission bits only), else :data:`FILE_MODE`."""
    try:
        st = os.stat(path)
    except OSError:
        return FILE_MODE
    return stat.S_IMODE(st.st_mode) & 0o777 if stat.S_ISREG(st.st_mode) else FILE_MODE


@contextmanager
def _signals_held():
    """Interrupting signals (Ctrl-C, SIGTERM, SIGHUP) held back for the block: a handler of theirs runs
    after it, so that what the block creates is always known to the cleanup that follows."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _BLOCKED)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


@contextmanager
def _replacing(path: Path, mode: int | None = None, sync: bool = False, suffix: str = TMP_SUFFIX):
    """:func:`replacing`, yielding (the temporary file object, its path)."""
    path = Path(path)
    kind = not_regular(path)
    if kind:
        raise OSError(0, f"is {kind}, not a regular file: pipeclamp writes only over regular files")
    mode = _kept_mode(path) if mode is None else mode
    tmp = None
    try:
        with _signals_held():  # a signal's handler runs after tmp is known, inside this try
            fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=TMP_PREFIX, suffix=suffix)
            try:
                os.fchmod(fd, mode)
                f = os.fdopen(fd, "wb")
            except BaseException:
                os.close(fd)
                raise
        with f:
            yield f, tmp
            if sync:
                f.flush()
                os.fsync(f.fileno())
        with _signals_held():
            kind = not_regular(path)
            if kind:
                raise OSError(0, f"is {kind}, not a regular file: pipeclamp writes only over regular files")
            os.chmod(tmp, mode)  # also where another program wrote the file anew
            os.replace(tmp, path)  # replaces a link at path itself, never its target
    except BaseException:
        if tmp is not None:
            _unlink(tmp)
        raise


@contextmanager
def replacing(path: Path, mode: int | None = None, sync: bool = False):
    """The one way pipeclamp writes a file: yields a binary file object of a temporary file in the folder
    of ``path`` (a short name, :data:`TMP_PREFIX`), which replaces ``path`` when the block ends without
    an error and is removed otherwise (an exception, Ctrl-C, SIGTERM under the command line).

    Only a regular file (or nothing, or a link, which is replaced itself, never its target) is
    replaced: anything else at ``path`` (a FIFO, a device, a socket, a folder) raises OSError
    (with a message saying what it is) before and again right before the rename.
    ``mode``: the new file's permissions; None keeps those of the file it replaces (else
    :data:`FILE_MODE`). ``sync``: on the disk before it is renamed into place."""
    with _replacing(path, mode, sync) as (f, _):
        yield f


@contextmanager
def atomic_path(path, option: str):
    """For a library or program that writes a file by its name (an animation's writer): the path of a
    temporary file (with ``path``'s extension) to write, checked and replacing ``path`` as
    :func:`write_file` does when the block ends without an error, removed otherwise."""
    p = check_file(path, option)
    try:
        with _replacing(p, suffix=TMP_SUFFIX + p.suffix) as (_, tmp):
            yield Path(tmp)
    except OSError as exc:
        raise _cannot(option, p, exc) from None


def _atomic_write(path: Path, data: bytes, mode: int | None = None, sync: bool = False) -> None:
    """Write ``data`` to ``path`` through :func:`replacing` (``mode`` None: that of the file replaced)."""
    with replacing(path, mode, sync) as f:
        f.write(data)


def _name_max(folder: Path) -> int:
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):
        return 255


def check_file(path, option: str) -> Path:
    """An output file's path, checked before any work: not empty, not ending in ``/``, not a folder or
    anything else but a regular file (a FIFO, a device, a socket), a name the file system can hold,
    in an existing writable folder."""
    if path is None or str(path) == "":
        raise InputError(f"{option}: give a file name, not an empty string")
    text = os.fspath(path) if not isinstance(path, str) else path
    if "\0" in str(text):
        raise InputError(f"{option} {shown_path(text)}: a file name cannot hold a NUL character")
    p = Path(path)
    if str(text).endswith(("/", os.sep)) or p.name in ("", ".", ".."):
        raise InputError(f"{option} {shown_path(text)}: names a folder, not a file: give a file name")
    kind = not_regular(p)
    if kind == "a folder":
        raise InputError(f"{option} {shown_path(p)}: is a folder, not a file: give a file name")
    if kind:
        raise InputError(f"{option} {shown_path(p)}: is {kind}, not a regular file; pipeclamp writes only over "
                         "regular files: give a file name")
    if not p.parent.is_dir():
        raise InputError(f"{option} {shown_path(p)}: the folder {shown_path(p.parent)} does not exist")
    if len(os.fsencode(p.name)) > _name_max(p.parent):
        raise InputError(f"{option} {shown_path(p)}: the file name is longer than {_name_max(p.parent)} bytes, the "
                         "most the file system takes")
    if not os.access(p.parent, os.W_OK | os.X_OK):
        raise InputError(f"{option} {shown_path(p)}: the folder {shown_path(p.parent)} is not writable")
    return p


def _cannot(option: str, p, exc: OSError) -> InputError:
    return InputError(f"{option} {shown_path(p)}: cannot be written ({exc.strerror or exc})")


def write_file(path, data: bytes, option: str) -> Path:
    """Write one output file (``option`` names it in errors, e.g. ``--plot``) atomically: exactly ``path``,
    the permissions of a file it replaces kept."""
    p = check_file(path, option)
    try:
        _atomic_write(p, data)
    except OSError as exc:
        raise _cannot(option, p, exc) from None
    return p


@contextmanager
def atomic_output(path, option: str, newline: str | None = None):
    """A text file to write, which appears at ``path`` only when the block ends without an error."""
    p = check_file(path, option)
    try:
        with replacing(p) as raw:
            f = io.TextIOWrapper(raw, encoding="utf-8", newline=newline)
            yield f
            f.flush()
            f.detach()
    except OSError as exc:
        raise _cannot(option, p, exc) from None


def distinct_outputs(paths: dict) -> None:
    """Refuse two outputs of one command naming the same file: ``paths`` is {option: path} of the
    outputs given (None for one not given); one would silently replace the other."""
    seen: dict = {}
    for option, path in paths.items():
        if path is None or str(path) == "":
            continue
        key = os.path.realpath(os.path.abspath(os.fspath(path)))
        try:
            st = os.stat(key)
            ident = (st.st_dev, st.st_ino)
        except OSError:
            ident = key
        for other, (k, i) in seen.items():
            if k == key or i == ident:
                raise InputError(f"{other} and {option} name the same file {shown_path(path)}: give each output a "
                                 "file of its own")
        seen[option] = (key, ident)


def _unlink(path) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


def _inside(rel: str) -> bool:
    """Whether ``rel`` names a file inside a folder: a relative POSIX path without ``.``, ``..`` or empty parts."""
    parts = rel.split("/")
    return bool(rel) and "\0" not in rel and not rel.startswith("/") and all(x not in ("", ".", "..") for x in parts)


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
        """The files the folder's record (:data:`OWNED`) names; none without a record. A record that is
        not a regular file, not JSON or not of its shape (``{"files": [names]}``) is refused (one
        line naming it): what pipeclamp may overwrite is never guessed."""
        p = self.path / OWNED
        if not (p.exists() or p.is_symlink()):
            return set()
        what = f"{self.option}: pipeclamp's record of its files"
        bad = f"{what} {shown_path(p)}:"
        if p.is_symlink():
            raise InputError(f"{bad} a symbolic link, not a file; remove it, or give an empty or new folder")
        from .infile import read_text

        text = read_text(p, what, MAX_OWNED_BYTES, noun="such a record")
        try:
            data = json.loads(text)
        except (ValueError, RecursionError):
            data = None
        files = data.get("files") if isinstance(data, dict) else None
        if not isinstance(files, list) or not all(isinstance(f, str) and _inside(f) for f in files):
            raise InputError(f"{bad} damaged (not JSON of the form {{\"files\": [names]}}); remove it, or give an "
                             "empty or new folder")
        return set(files)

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
        kind = not_regular(target)
        if kind:  # a compiler would write into a FIFO or a device
            raise InputError(f"{self.option} {shown_path(self.path)}: {shown(rel)} is {kind}, not a regular file; "
                             "pipeclamp writes only over regular files")
        self.written.add(rel)
        return target

    def close(self) -> None:
        """Record the files the folder owns (those it owned before, and those written now)."""
        files = sorted(self.owned | self.written)
        data = json.dumps({"note": "files written by pipeclamp; it writes nothing else here", "files": files},
                          indent=1) + "\n"
        target = self.path / OWNED
        if target.is_file() and not target.is_symlink() and target.read_bytes() == data.encode():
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
        elif self.written - self.owned:  # interrupted (an error, Ctrl-C, SIGTERM): what was written is ours
            try:
                with _signals_held():
                    self.close()
            except Exception:  # noqa: BLE001 - the first error is the one to report
                pass
