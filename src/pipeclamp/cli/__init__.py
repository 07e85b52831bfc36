"""The ``pipeclamp`` command line: one module per command.

* ``hands``: the hands of a design, their loops, strokes and swings;
* ``eval HAND --s S ...``: kinematics and cylinder force at one point;
* ``simulate``: work cycles (inverse dynamics) and forward runs;
* ``optimize``: optimal piston moves and the clamping sequence;
* ``clamp HAND --pipe SIZE``: contact stroke and static clamping force on a pipe; ``--plot``;
* ``sea-state``: slip margins of the grip as the vessel moves, and the pressure they need;
* ``sweep``: a design study (many geometries of a hand, their metrics, on Dask); ``pareto``: the
  non-dominated designs of its results; ``synthesize``: gradient-based geometry optimization;
* ``equations``: the paper's equations checked (the generated report);
* ``codegen --out DIR [--build]``: the C library of a design;
* ``fmu HAND --out FILE.fmu``: a hand as a Functional Mock-up Unit (FMI 2 or 3);
* ``derive``: regenerate the generated tree (runs the SymPy derivation in a
  separate process; this runtime never imports SymPy).

Each command module has ``NAME``, ``add_parser(subparsers)`` and ``run(args) -> exit status``.
Every error prints one line on standard error: bad input exits with status 2, what the design
cannot do (a pipe out of reach, an infeasible move) with 3, a solver failure with 4 (see
:data:`.common.EXIT_HELP`).
"""

from __future__ import annotations

import importlib
import os
import re
import signal
import sys
import warnings

from contextlib import contextmanager

#: The command modules, in the order ``pipeclamp --help`` lists them, and the command each names. They
#: are imported when :func:`main` runs (inside its handling of Ctrl-C), not with this package.
_MODULES = {"hands": "hands", "eval": "evaluate", "simulate": "simulate", "optimize": "optimize", "clamp": "clamp",
            "sea-state": "sea_state", "capture": "capture", "draw": "draw", "sweep": "sweep", "pareto": "pareto",
            "synthesize": "synthesize", "sensitivity": "sensitivity", "tolerance": "tolerance", "equations": "equations",
            "codegen": "codegen", "fmu": "fmu", "derive": "derive", "design": "design", "linearize": "linearize"}
#: The first word of a library message that names a parameter, and the option it is given by.
_ALIASES = {"from": "s_from", "to": "s_to", "command": "valve_command"}  # linearize --command (args.command: the command)
#: Exit status after Ctrl-C (128 + SIGINT) and after SIGTERM or SIGHUP (128 + the signal), as a shell reports them.
EXIT_INTERRUPTED = 130


def _commands() -> tuple:
    """The command modules (each with ``NAME``, ``HELP``, ``add_parser``, ``run``), in the order of ``--help``."""
    return tuple(importlib.import_module(f".{m}", __name__) for m in _MODULES.values())


def __getattr__(name: str):
    if name == "COMMANDS":  # the command modules, imported on first use (PEP 562)
        return _commands()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


class Terminated(BaseException):
    """SIGTERM or SIGHUP arrived: raised where the program is, so that files being written are removed
    (as Ctrl-C's KeyboardInterrupt does), and the command ends with one line."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _terminate(signum, frame):
    raise Terminated(signum)


@contextmanager
def _signals():
    """SIGTERM and SIGHUP raise :class:`Terminated` while a command runs (the handlers before are put back
    after it); Ctrl-C keeps Python's KeyboardInterrupt. Only in the main thread (where signals go)."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {}
    for name in ("SIGTERM", "SIGHUP"):
        num = getattr(signal, name, None)
        if num is not None and signal.getsignal(num) in (signal.SIG_DFL, None):
            old[num] = signal.signal(num, _terminate)
    try:
        yield
    finally:
        for num, handler in old.items():
            signal.signal(num, handler)


@contextmanager
def _quiet_numpy(command: str | None):
    """numpy's floating-point warnings off while a command runs (numbers are checked); without a
    command (``--help``, ``--version``, a misspelt command) numpy is not even loaded."""
    if command is None:
        yield
        return
    import numpy as np

    with np.errstate(all="ignore"):
        yield


def _version() -> str:
    from .. import __version__

    return __version__


def build_parser(command: str | None = "*", commands: tuple | None = None):
    """The command line's parser: every command's (``"*"``, the default), or one command's in full and
    the others by name and line of help alone (``command``; None: none in full), which is what a run
    needs: building a command's options may load what its defaults come from."""
    from .common import Parser

    ap = Parser(prog="pipeclamp", description="Kinematics and dynamics of the clamping manipulator of a drill-pipe racking robot.")
    ap.add_argument("--version", action="version", version=f"pipeclamp {_version()}")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=Parser)
    for cmd in commands or _commands():
        if command in ("*", cmd.NAME):
            cmd.add_parser(sub)
        else:
            sub.add_parser(cmd.NAME, help=cmd.HELP)
    helps = {a.dest: a.help for a in sub._choices_actions}
    for name, p in sub.choices.items():
        p.add_argument("--quiet", action="store_true",
                       help="no progress line on the terminal (it is off anyway when standard error is not a terminal)")
        if p.description is None and helps.get(name):  # --help starts with what the command does
            text = helps[name]
            p.description = text[0].upper() + text[1:] + ("" if text.endswith(".") else ".")
    return ap


def _command(argv) -> str | None:
    """The command a command line names: its first word that is not an option (None: none named)."""
    for tok in argv:
        if tok == "--" or not tok.startswith("-"):
            return tok if tok in _MODULES else None
    return None


def _message(exc: BaseException, args) -> str:
    """The one line for an error: a message that starts with a parameter's name names its option."""
    from .common import option

    text = " ".join(str(exc).split()) or type(exc).__name__
    if text.endswith(", got None"):  # a value not given is not a value
        text = text[: -len(", got None")] + " (not given)"
    # "duration: must be ..." names the option --duration; "profile file 'x.csv' ..." does not (a colon only)
    m = re.match(r"([a-z][a-z0-9_]*)(?=:)", text)
    if m and args is not None:
        dest = _ALIASES.get(m.group(1), m.group(1))
        if dest in vars(args) and dest not in ("hand", "command", "given", "design", "quiet"):
            text = option(dest) + text[m.end():]
    return text


def _infeasible_json(args, message: str) -> None:
    """With --json, a command that ends infeasible (status 3) prints one JSON object, as an
    infeasible ``optimize --json`` does: the command, the hand, ``status: "infeasible"`` and the
    reason (the same line as on standard error); every schema takes it (``$defs/infeasible``)."""
    import json

    hand = getattr(args, "hand", None)
    try:
        print(json.dumps({"command": args.command, "hand": hand if isinstance(hand, str) else None,
                          "status": "infeasible", "message": message}))
    except (OSError, ValueError):  # standard output closed
        pass


def _say(line: str) -> None:
    """One line on standard error, every character that is not printable escaped (:func:`pipeclamp.textsafe.terminal`)."""
    from ..textsafe import terminal

    try:
        print(terminal(line), file=sys.stderr)
    except (OSError, ValueError):  # standard error closed
        pass


def main(argv=None) -> int:
    """Run the command line ``argv`` (default ``sys.argv[1:]``); the exit status. Everything, the imports
    of the command's modules and the building of its parser included, runs inside the handling of
    errors and signals: Ctrl-C at any moment ends with one line and status 130, SIGTERM (SIGHUP) with
    one line and 143 (129), and a file being written is removed."""
    try:
        with _signals():
            argv = list(sys.argv[1:] if argv is None else argv)
            return _main(argv)
    except KeyboardInterrupt:
        _say("pipeclamp: interrupted")
        return EXIT_INTERRUPTED
    except Terminated as exc:
        _say(f"pipeclamp: terminated ({signal.Signals(exc.signum).name})")
        return 128 + exc.signum
    except SystemExit:
        raise
    except BaseException as exc:  # noqa: BLE001 - outside a command (its imports): one line
        if os.environ.get("PIPECLAMP_DEBUG"):
            raise
        from ..errors import internal_error_line

        _say(internal_error_line(exc))
        return 1


def _main(argv: list) -> int:
    from .. import progress
    from ..errors import InfeasibleError, PipeclampError, internal_error_line
    from .common import EXIT_INFEASIBLE, EXIT_INPUT

    command = _command(argv)
    args = None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # numbers are checked; no numpy warning reaches the terminal
        try:
            with _quiet_numpy(command):
                commands = _commands()
                args = build_parser(command, commands).parse_args(argv)
                progress.set_quiet(args.quiet)
                if args.quiet:
                    os.environ["PIPECLAMP_QUIET"] = "1"  # for the derivation's processes too
                runners = {cmd.NAME: cmd.run for cmd in commands}
                return runners[args.command](args)
        except InfeasibleError as exc:
            _say(f"pipeclamp: infeasible: {_message(exc, args)}")
            if getattr(args, "json", False):
                _infeasible_json(args, _message(exc, args))
            return EXIT_INFEASIBLE
        except PipeclampError as exc:
            _say(f"pipeclamp: error: {_message(exc, args)}")
            return EXIT_INPUT
        except BrokenPipeError:
            return 0
        except (OverflowError, MemoryError, RecursionError) as exc:
            _say(f"pipeclamp: error: {_message(exc, args)} (an input too large?)")
            return EXIT_INPUT
        except OSError as exc:
            from ..errors import shown_path

            where = f" {shown_path(exc.filename)}" if exc.filename else ""
            _say(f"pipeclamp: error:{where} {exc.strerror or exc}")
            return EXIT_INPUT
        except Exception as exc:  # noqa: BLE001 - a bug: one line, the traceback on request
            if os.environ.get("PIPECLAMP_DEBUG"):
                raise
            _say(internal_error_line(exc))
            return 1
