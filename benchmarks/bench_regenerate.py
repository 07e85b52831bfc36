"""Time from a design file to a compiled, tested C library, and a full regeneration.

* ``pipeclamp codegen --design FILE --out DIR --build``: C sources for the three hands,
  compiled with -std=c99 -O2 -Wall -Wextra -Werror, then checked against the CasADi functions;
* ``pipeclamp derive --out DIR``: everything in generated/, the equation report included.
The design is the reference design with one length changed, so that nothing is served
from a cache of the reference design.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import math

import numpy as np

import pipeclamp
from pipeclamp.design import BUILTIN_LOOPS

ROOT = Path(__file__).resolve().parents[1]


def timed(cmd) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    return time.perf_counter() - t0


def edited_design_text() -> str:
    """The reference design with the master's coupler 1 mm longer (start angles recomputed)."""
    text = pipeclamp.design.reference_design_text().replace("l2 = 0.200", "l2 = 0.201", 1)
    sol = BUILTIN_LOOPS["eq1"].solve(np.array([0.2]), {"l1": 0.12, "l2": 0.201, "l3": 0.06}, 1)
    text = text.replace("p1_start = 85.649 ", f"p1_start = {math.degrees(sol.p1[0]):.3f} ")
    return text.replace("p2_start = -17.354 ", f"p2_start = {math.degrees(sol.p2[0]):.3f} ")


def main() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        design = t / "design.toml"
        design.write_text(edited_design_text())
        codegen = [sys.executable, "-m", "pipeclamp.cli", "codegen", "--design", str(design), "--out", str(t / "c"), "--build"]
        derive = [sys.executable, "-m", "pipeclamp.cli", "derive", "--design", str(design), "--out", str(t / "gen")]
        a = min(timed(codegen) for _ in range(3))
        b = min(timed(derive) for _ in range(2))
    print(f"machine: {os.cpu_count()} cores")
    print(f"design file -> compiled, tested C library (3 hands)  {a:6.2f} s")
    print(f"full regeneration of generated/ (with the report)    {b:6.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
