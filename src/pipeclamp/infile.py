"""Reading the files a user names (design files, CSV tables, track files, results files, ownership
records): regular files only, at most a given size, with one-line errors.

A FIFO would block a reader until someone writes to it, and a device (``/dev/zero``, ``/dev/random``,
a terminal) never ends or has effects when opened: neither is ever opened for reading. The path is
checked with :func:`os.stat` before it is opened and the open file again with :func:`os.fstat`
(opened with ``O_NONBLOCK``, so that a FIFO swapped in between cannot block either); a size
limit holds for what is read, also for a file that grows while it is read.

:func:`open_input` gives the open file (a results file read in parts), :func:`read_bytes` and
:func:`read_text` its contents at once.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from .errors import InputError, shown_path

_KINDS = {stat.S_IFIFO: "a FIFO (named pipe)", stat.S_IFCHR: "a character device", stat.S_IFBLK: "a block device",
          stat.S_IFSOCK: "a socket"}
_FLAGS = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOCTTY", 0)


def _refusal(where: str, mode: int) -> str | None:
    """The reason a file of ``mode`` (``st_mode``) is not read, or None for a regular file."""
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return f"{where}: is a folder, not a file"
    kind = _KINDS.get(stat.S_IFMT(mode), "not a regular file")
    return f"{where}: is {kind}, not a regular file; pipeclamp reads only regular files"


def _size_line(where: str, limit: int, noun: str | None) -> str:
    return f"{where}: larger than {limit} bytes, the most {noun or 'such a file'} may be"


def open_input(path, what: str, limit: int | None = None, error: type = InputError, noun: str | None = None):
    """``path`` opened for reading in binary (a file object to close), if it is a regular file of at
    most ``limit`` bytes (None: any size); otherwise ``error`` (one line: ``what`` and the file's name,
    and why). ``noun`` names such files in the size error (``"a design file"``)."""
    if path is None or str(path) == "":
        raise error(f"{what}: give a file name, not an empty string")
    p = Path(path)
    where = f"{what} {shown_path(p)}"
    if "\0" in str(path):
        raise error(f"{where}: a file name cannot hold a NUL character")
    try:
        reason = _refusal(where, os.stat(p).st_mode)
        if reason:
            raise error(reason)
        fd = os.open(p, _FLAGS)
    except OSError as exc:
        raise error(f"{where}: cannot be read ({exc.strerror or exc})") from None
    try:
        st = os.fstat(fd)
        reason = _refusal(where, st.st_mode)
        if reason:
            raise error(reason)
        if limit is not None and st.st_size > limit:
            raise error(_size_line(where, limit, noun))
        os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_bytes(path, what: str, limit: int, error: type = InputError, noun: str | None = None) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` of them (see :func:`open_input`)."""
    with open_input(path, what, limit, error, noun) as f:
        try:
            data = f.read(limit + 1)
        except OSError as exc:
            raise error(f"{what} {shown_path(path)}: cannot be read ({exc.strerror or exc})") from None
    if len(data) > limit:  # it grew while it was read
        raise error(_size_line(f"{what} {shown_path(path)}", limit, noun))
    return data


def read_text(path, what: str, limit: int, error: type = InputError, noun: str | None = None) -> str:
    """The text (UTF-8) of the regular file ``path`` of at most ``limit`` bytes (see :func:`read_bytes`)."""
    data = read_bytes(path, what, limit, error, noun)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{what} {shown_path(path)}: not valid UTF-8 (byte 0x{data[exc.start]:02x} at offset "
                    f"{exc.start})") from None
