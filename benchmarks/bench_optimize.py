"""Solve times: a minimum-time move of the master hand with 100, 300 and 1000 intervals (how
solve time grows with them), an energy- and a jerk-optimal move, and the clamping sequence.

Force limits of 20 N each way (so that the acceleration phases matter), the hydraulic speed
limits; best of 5 solves each, beside the phase-plane reference's time and the agreement.
"""

from __future__ import annotations

import os
import sys
import time

import pipeclamp
from pipeclamp.optimize import default_limits, limits_with, minimum_time, phase_plane_minimum_time


def main() -> int:
    hand = pipeclamp.load_design().hand("master")
    lim = limits_with(default_limits(hand, hand.hydraulics), force_max=20.0, force_min=-20.0)
    t0 = time.perf_counter()
    ref, _, _ = phase_plane_minimum_time(hand, limits=lim)
    t_pp = time.perf_counter() - t0
    print(f"machine: {os.cpu_count()} cores; phase-plane reference {ref:.6f} s (computed in {t_pp * 1e3:.0f} ms)")
    for n in (100, 300, 1000):
        best = min(minimum_time(hand, limits=lim, intervals=n).solve_time for _ in range(5))
        r = minimum_time(hand, limits=lim, intervals=n)
        print(f"{n:5d} intervals: solve {best * 1e3:7.1f} ms, duration {r.duration:.6f} s "
              f"({(r.duration / ref - 1) * 100:+.3f} % from the phase plane), {r.status}")
    for objective in ("energy", "jerk"):
        r = min((hand.optimize(objective, duration=4.0, limits=lim) for _ in range(3)), key=lambda x: x.solve_time)
        print(f"{objective}-optimal move, 4 s, 100 intervals: solve {r.solve_time * 1e3:7.1f} ms, {r.status}")
    from pipeclamp.optimize import sequence

    design = pipeclamp.load_design()
    t0 = time.perf_counter()
    seq = sequence(design, overlap=0.1)
    print(f"clamping sequence (3 minimum-time moves): {(time.perf_counter() - t0) * 1e3:.1f} ms, "
          f"cycle {seq.cycle_time:.4f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
