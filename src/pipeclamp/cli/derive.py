"""``pipeclamp derive``: regenerate the generated tree.

What SymPy derives (a loop type's functions, the paper check) comes from the derived artifacts
(:mod:`pipeclamp_derive.artifacts`): from the cache or the packaged tree, or derived in worker
processes. This process never imports SymPy: a change of a design's numbers costs CasADi's and the
templates' work only, and a tree already up to date is said so in one line.
"""

from __future__ import annotations

from ..errors import printable
from .common import design_arg

NAME = "derive"
#: What the command does (its line in ``pipeclamp --help``).
HELP = ('regenerate CasADi functions, C library and reports from a design (derives with SymPy only what '
        'no cache holds)')


def add_parser(sub) -> None:
    d = sub.add_parser(NAME, help=HELP)
    design_arg(d)
    d.add_argument("--out", metavar="DIR", default="generated",
                   help="output folder (default: ./generated): new, empty, or one pipeclamp wrote before")
    d.add_argument("--force", action="store_true",
                   help="write into a folder that holds files pipeclamp did not write (they are left alone)")


def run(args) -> int:
    from ..design import load_design
    from ..outdir import OutputFolder

    design = load_design(args.design)  # a bad design: its one line, before anything is touched
    from pipeclamp_derive.tree import up_to_date

    if up_to_date(args.out, design):
        print(printable(f"pipeclamp: {args.out} is up to date (design {design.source}, digest {design.digest}): "
                            "nothing to derive"))
        return 0
    from pipeclamp_derive.build import generate

    with OutputFolder(args.out, force=args.force) as out:
        files = generate(design, out)
    from .output import wrote

    for f in files:
        wrote(out.path / f, args)
    return 0
