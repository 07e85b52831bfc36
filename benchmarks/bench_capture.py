"""The capture (pipeclamp.capture): wall time per simulated second, for the stand alone, one hand on the
force drive, and the paper's sequence of three hands on their valve drives; and the drawing.

Each row is the best of a few repetitions after a first run that builds the system's functions
(the CasADi integrator is built once per run, so the first repetition's cost is included in each).
"""

from __future__ import annotations

import os
import sys
import time

import pipeclamp
from pipeclamp.capture.run import capture
from pipeclamp.mechanism_view.figure import draw_hand


def best(fn, reps: int = 3):
    fn()
    out, res = [], None
    for _ in range(reps):
        t0 = time.perf_counter()
        res = fn()
        out.append(time.perf_counter() - t0)
    return min(out), res


def main() -> int:
    design = pipeclamp.load_design()
    print(f"machine: {os.cpu_count()} cores")
    rows = [
        ("stand alone, hands open, 1 s", lambda: capture(design, sequence="none", duration=1.0, offset=(0, 0.01))),
        ("master on the force drive, 0.2 s", lambda: capture(design, sequence="master", drive="force", duration=0.2)),
        ("paper's sequence, valve drives", lambda: capture(design)),
    ]
    for name, fn in rows:
        wall, r = best(fn, reps=1 if "sequence" in name else 3)
        sim = float(r.t[-1])
        print(f"{name:40s} {wall:8.3f} s wall for {sim:6.3f} s simulated ({wall / sim:7.2f} s per s), "
              f"{len(r.t)} output steps")
    wall, _ = best(lambda: draw_hand(design.hand("master"), 0.22, "5in"), reps=5)
    print(f"{'draw master, one figure (no file)':40s} {wall * 1e3:8.1f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
