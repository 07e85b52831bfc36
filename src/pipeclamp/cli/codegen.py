"""``pipeclamp codegen``: the C library of a design (what SymPy derives comes from the derived
artifacts, :mod:`pipeclamp_derive.artifacts`; this process never imports SymPy)."""

from __future__ import annotations

import sys

from ..progress import working
from .common import design_arg, load_design

NAME = "codegen"
#: What the command does (its line in ``pipeclamp --help``).
HELP = ('write the C library of a design: sources, headers (kinematics and force, the hydraulic drive), '
        'Makefile, CMakeLists.txt, examples')


def add_parser(sub) -> None:
    c = sub.add_parser(NAME, help=HELP)
    design_arg(c)
    c.add_argument("--out", metavar="DIR", required=True,
                   help="output folder: new, empty, or one pipeclamp wrote before (its files are replaced, no other)")
    c.add_argument("--force", action="store_true",
                   help="write into a folder that holds files pipeclamp did not write (they are left alone)")
    c.add_argument("--build", action="store_true",
                   help="also compile it (libpipeclamp.a, libpipeclamp.so, example, example_drive; $CC, -std=c99 -Wall -Wextra -Werror -O2) "
                        "and check it against the CasADi functions (relative difference at most 1e-12)")


def run(args) -> int:
    from pipeclamp_derive.codegen import write_c  # no SymPy: what it derives comes from artifacts

    from ..outdir import OutputFolder

    design = load_design(args.design)  # validate before anything is written
    with working("generating the C library"):
        with OutputFolder(args.out, force=args.force) as out:
            files = write_c(design, out)
    from .output import wrote

    for f in files:
        wrote(out.path / f, args)
    if args.build:
        from ..compiled import build_folder, check_folder

        with working("building and checking it"):
            built = build_folder(args.out, force=args.force)
            worst = check_folder(design, args.out)
        for p in built:
            wrote(p, args)
        for name, err in worst.items():
            print(f"check {name}: largest relative difference from the CasADi functions {err:.2e}")
        from ..drive.compiled import check_drive_folder

        drive = check_drive_folder(design, args.out)
        for name, err in drive.items():
            print(f"check {name} drive: largest relative difference from the CasADi functions {err:.2e}")
        if max(worst.values()) > 1e-12 or max(drive.values()) > 1e-12:
            print("pipeclamp: error: the compiled library differs from the CasADi functions by more than 1e-12", file=sys.stderr)
            return 1
    return 0
