"""``pipeclamp derive``: regenerate the generated tree (SymPy, in a separate process)."""

from __future__ import annotations

import subprocess
import sys

from .common import design_arg

NAME = "derive"


def add_parser(sub) -> None:
    d = sub.add_parser(NAME, help="regenerate CasADi functions and reports from a design (needs SymPy)")
    design_arg(d)
    d.add_argument("--out", metavar="DIR", default="generated",
                   help="output folder (default: ./generated): new, empty, or one pipeclamp wrote before")
    d.add_argument("--force", action="store_true",
                   help="write into a folder that holds files pipeclamp did not write (they are left alone)")


def run(args) -> int:
    cmd = [sys.executable, "-m", "pipeclamp_derive", "all", "--out", args.out] + (["--force"] if args.force else [])
    if args.design:
        cmd += ["--design", args.design]
    from ..progress import enabled

    # on a terminal the derivation shows its progress there (and one line on an error); else its one
    # line is passed on
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=None if enabled() else subprocess.PIPE, text=True)
    print(proc.stdout, end="")
    if proc.returncode != 0 and proc.stderr is not None:
        lines = proc.stderr.strip().splitlines()
        print(lines[-1] if lines else "pipeclamp: error: derive failed", file=sys.stderr)
    return proc.returncode
