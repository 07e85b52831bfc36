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
    proc = subprocess.run(cmd, capture_output=True, text=True)
    print(proc.stdout, end="")
    if proc.returncode != 0:
        lines = proc.stderr.strip().splitlines()
        print(lines[-1] if lines else "pipeclamp: error: derive failed", file=sys.stderr)
    return proc.returncode
