"""The ``pipeclamp`` command line: one module per command.

* ``hands``: the hands of a design, their loops, strokes and swings;
* ``eval HAND --s S ...``: kinematics and cylinder force at one point;
* ``simulate``: work cycles (inverse dynamics) and forward runs;
* ``optimize``: optimal piston moves and the clamping sequence;
* ``clamp HAND --pipe SIZE``: contact stroke and static clamping force on a pipe; ``--chart``;
* ``sea-state``: slip margins of the grip as the vessel moves, and the pressure they need;
* ``equations``: the paper's equations checked (the generated report);
* ``codegen --out DIR [--build]``: the C library of a design;
* ``derive``: regenerate the generated tree (runs the SymPy derivation in a
  separate process; this runtime never imports SymPy).

Each command module has ``NAME``, ``add_parser(subparsers)`` and ``run(args) -> exit status``.
Errors in the input print one line on standard error and exit with status 2; what the design
cannot do (a pipe out of reach, an infeasible move) exits with status 3.
"""

from __future__ import annotations

import sys

from ..errors import InfeasibleError, PipeclampError
from . import clamp, codegen, derive, equations, evaluate, hands, optimize, sea_state, simulate
from .common import EXIT_INFEASIBLE, EXIT_INPUT, Parser

#: The commands, in the order ``pipeclamp --help`` lists them.
COMMANDS = (hands, evaluate, simulate, optimize, clamp, sea_state, equations, codegen, derive)


def _version() -> str:
    from .. import __version__

    return __version__


def build_parser() -> Parser:
    ap = Parser(prog="pipeclamp", description="Kinematics and dynamics of the clamping manipulator of a drill-pipe racking robot.")
    ap.add_argument("--version", action="version", version=f"pipeclamp {_version()}")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=Parser)
    for cmd in COMMANDS:
        cmd.add_parser(sub)
    return ap


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    runners = {cmd.NAME: cmd.run for cmd in COMMANDS}
    try:
        return runners[args.command](args)
    except InfeasibleError as exc:
        print(f"pipeclamp: infeasible: {exc}", file=sys.stderr)
        return EXIT_INFEASIBLE
    except PipeclampError as exc:
        print(f"pipeclamp: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except BrokenPipeError:
        return 0
