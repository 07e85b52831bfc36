"""``pipeclamp design fix FILE [--out G]``: a design file's derived fields updated after an edit.

The start angles ``p1_start``/``p2_start`` and the pipe's centre ``pipe_center`` follow from the
geometry; after an edit of it (``l2``, ``l3``, the stroke) they may no longer match, and the design
no longer loads. ``fix`` solves them again (the start angles on the hand's declared ``branch``, or
on the branch nearest the old angles; the pipe's centre by ``pipe_distance``, or moved onto the
symmetry line) and rewrites their values in place, every other byte of the file as it was; one line
per change, with the old and new values. See :mod:`pipeclamp.design.fix`.
"""

from __future__ import annotations

import argparse

from .common import Parser

NAME = "design"
#: What the command does (its line in ``pipeclamp --help``).
HELP = ('work on a design file: `design fix FILE` updates the start angles and pipe centres that an edit'
        ' of the geometry made stale')


def add_parser(sub) -> None:
    d = sub.add_parser(NAME, help=HELP)
    actions = d.add_subparsers(dest="design_action", metavar="ACTION", required=True, parser_class=Parser)
    f = actions.add_parser(
        "fix", help="rewrite the start angles (p1_start, p2_start) and pipe centres (pipe_center) that no longer match "
                    "the geometry with the solved values, keeping comments and all other text",
        description="Rewrite the derived fields of a design file that an edit of the geometry made stale: the start "
                    "angles p1_start/p2_start, solved at s = stroke[0] on the hand's branch (the declared one, else "
                    "the one nearest the old angles), and pipe_center, placed by pipe_distance or moved onto the "
                    "symmetry line. Only those values change, on their lines; every other byte of the file stays. "
                    "Prints one line per change (old -> new value, unit), or 'nothing to fix'.")
    f.add_argument("design_file", metavar="FILE", help="the design file (TOML)")
    f.add_argument("--out", metavar="G",
                   help="write the fixed design to G (default: rewrite FILE in place, through a temporary file, "
                        "keeping its permissions)")
    f.add_argument("--quiet", action="store_true", default=argparse.SUPPRESS,
                   help="no progress line on the terminal (it is off anyway when standard error is not a terminal)")


def run(args) -> int:
    from ..design.fix import fix_file

    if args.design_action == "fix":
        for line in fix_file(args.design_file, args.out):
            print(line)
    return 0
