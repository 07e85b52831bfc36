"""Error types of pipeclamp.

Every error carries a one-line message that names the offending field and, where
there is one, the valid range. The CLI prints the message alone and exits with a
non-zero status; it never shows a traceback for these.
"""

from __future__ import annotations


class PipeclampError(ValueError):
    """Base class: a one-line, user-facing message."""


class DesignError(PipeclampError):
    """A design file (or a loop description in it) is invalid."""


class InputError(PipeclampError):
    """A run-time input (piston coordinate, speed, moment, ...) is invalid."""


class GeneratedCodeError(PipeclampError):
    """The generated functions are missing, stale, or could not be produced."""


def shown(value, limit: int = 60) -> str:
    """``repr(value)`` for a one-line message: control characters escaped, at most ``limit`` characters."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 5] + "...." + text[-1]


def shown_path(path) -> str:
    """A file or folder name for a one-line message (quoted, control characters escaped, at most 200 characters)."""
    return shown(str(path), 200)


def printable(text) -> str:
    """``text`` for the terminal: characters that are not printable (controls, ESC, DEL, bidirectional
    overrides, other format characters) written as Python escapes (:func:`pipeclamp.textsafe.terminal`)."""
    from .textsafe import terminal

    return terminal(text)


class InfeasibleError(PipeclampError):
    """What was asked cannot be done with this design (a pipe the claws cannot reach, ...): the
    command line exits with status 3."""


def internal_error_line(exc: BaseException, where: str = "") -> str:
    """The one line for an unexpected error (a bug): its type and message, and how to see the traceback."""
    text = " ".join(str(exc).split())
    return (f"pipeclamp: internal error{where}: {type(exc).__name__}: {text} "
            "(please report it; PIPECLAMP_DEBUG=1 shows the traceback)")
