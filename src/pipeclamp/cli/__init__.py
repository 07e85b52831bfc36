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

import os
import re
import sys
import warnings

from contextlib import contextmanager

from .. import progress
from ..errors import InfeasibleError, PipeclampError, internal_error_line
from . import (clamp, codegen, derive, design, draw, equations, evaluate, fmu, hands, optimize, pareto, sea_state,
               simulate, sweep, synthesize)
from .common import EXIT_INFEASIBLE, EXIT_INPUT, Parser, option

#: The commands, in the order ``pipeclamp --help`` lists them.
COMMANDS = (hands, evaluate, simulate, optimize, clamp, sea_state, draw, sweep, pareto, synthesize, equations, codegen,
            fmu, derive, design)
#: The first word of a library message that names a parameter, and the option it is given by.
_ALIASES = {"from": "s_from", "to": "s_to"}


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


def build_parser(command: str | None = "*") -> Parser:
    """The command line's parser: every command's (``"*"``, the default), or one command's in full and
    the others by name and line of help alone (``command``; None: none in full), which is what a run
    needs: building a command's options may load what its defaults come from."""
    ap = Parser(prog="pipeclamp", description="Kinematics and dynamics of the clamping manipulator of a drill-pipe racking robot.")
    ap.add_argument("--version", action="version", version=f"pipeclamp {_version()}")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=Parser)
    for cmd in COMMANDS:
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
    names = {cmd.NAME for cmd in COMMANDS}
    for tok in argv:
        if tok == "--" or not tok.startswith("-"):
            return tok if tok in names else None
    return None


def _message(exc: BaseException, args) -> str:
    """The one line for an error: a message that starts with a parameter's name names its option."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    if text.endswith(", got None"):  # a value not given is not a value
        text = text[: -len(", got None")] + " (not given)"
    m = re.match(r"([a-z][a-z0-9_]*)(?=[: ])", text)
    if m and args is not None:
        dest = _ALIASES.get(m.group(1), m.group(1))
        if dest in vars(args) and dest not in ("hand", "command", "given", "design", "quiet"):
            text = option(dest) + text[m.end():]
    return text


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    command = _command(argv)
    args = None
    with warnings.catch_warnings(), _quiet_numpy(command):
        warnings.simplefilter("ignore")  # numbers are checked; no numpy warning reaches the terminal
        try:
            args = build_parser(command).parse_args(argv)
            progress.set_quiet(args.quiet)
            if args.quiet:
                os.environ["PIPECLAMP_QUIET"] = "1"  # for the derivation's processes too
            runners = {cmd.NAME: cmd.run for cmd in COMMANDS}
            return runners[args.command](args)
        except InfeasibleError as exc:
            print(f"pipeclamp: infeasible: {_message(exc, args)}", file=sys.stderr)
            return EXIT_INFEASIBLE
        except PipeclampError as exc:
            print(f"pipeclamp: error: {_message(exc, args)}", file=sys.stderr)
            return EXIT_INPUT
        except BrokenPipeError:
            return 0
        except KeyboardInterrupt:
            print("pipeclamp: interrupted", file=sys.stderr)
            return 130
        except (OverflowError, MemoryError, RecursionError) as exc:
            print(f"pipeclamp: error: {_message(exc, args)} (an input too large?)", file=sys.stderr)
            return EXIT_INPUT
        except OSError as exc:
            where = f" {exc.filename!r}" if exc.filename else ""
            print(f"pipeclamp: error:{where} {exc.strerror or exc}", file=sys.stderr)
            return EXIT_INPUT
        except Exception as exc:  # noqa: BLE001 - a bug: one line, the traceback on request
            if os.environ.get("PIPECLAMP_DEBUG"):
                raise
            print(internal_error_line(exc), file=sys.stderr)
            return 1
