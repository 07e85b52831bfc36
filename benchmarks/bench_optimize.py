"""Solve time of a minimum-time move of the master hand with 100, 300 and 1000 intervals.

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
    return 0


if __name__ == "__main__":
    sys.exit(main())
