"""Solve times of the optimal-motion problems, each beside its baselines in one run.

* the compiled planner (``pipeclamp_master_min_time``, C, gcc -O2) at n = 200 and 2,000: a
  rest-to-rest move, and a re-plan from a moving start (which adds the feasibility pass); beside
  the IPOPT path (``method="ipopt"``) and TOPP-RA (from Python, if ``pip install toppra`` works; a
  benchmark-only package, never a dependency of pipeclamp) on the same move and grid size;
* the Python call of the planner (``hand.optimize("time")``: the planner, the 10x check, the phases);
* the minimum time by IPOPT with 100, 300 and 1,000 intervals, beside the phase-plane reference;
* energy-, jerk- and mix-optimal moves of 100 intervals (their solvers built once per interval
  count), a jerk-limited minimum time, the multibody model's minimum time with friction (the two
  problems of issue 9), its least energy with friction (4 s, the three hands), the hydraulic
  model's minimum time, and the clamping sequence.

Force limits of 20 N each way (so that the acceleration phases matter), the hydraulic speed
limits; the best of several repetitions each, after a first call that builds what is cached.
"""

from __future__ import annotations

import logging
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import pipeclamp
from pipeclamp.optimize import default_limits, limits_with, minimum_time, phase_plane_minimum_time, sequence

ROOT = Path(__file__).resolve().parents[1]
CC = os.environ.get("CC", "cc")

HARNESS = r"""
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "pipeclamp.h"

static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }

static double bench(size_t n, double s0, double s1, const pipeclamp_limits *L, double *T) {
  double *t = malloc((n + 1) * sizeof *t), *s = malloc((n + 1) * sizeof *s), *v = malloc((n + 1) * sizeof *v);
  double *a = malloc((n + 1) * sizeof *a), *f = malloc((n + 1) * sizeof *f), best = 1e9;
  int r, k, reps = n > 1000 ? 200 : 2000, rc = 0;
  for (r = 0; r < 15; ++r) {
    double t0 = now(), dt;
    for (k = 0; k < reps; ++k) rc |= pipeclamp_master_min_time(s0, s1, L, n, T, t, s, v, a, f);
    dt = (now() - t0) / reps;
    if (dt < best) best = dt;
  }
  free(t); free(s); free(v); free(a); free(f);
  return rc ? -1.0 : best;
}

int main(void) {
  pipeclamp_limits L = {FMAX, FMIN, VMAX, VMIN, INFINITY, 0.0, 0.0, 0.0};
  double T, T2, T3, us200, us2000, usre;
  const double s0 = PIPECLAMP_MASTER_S_MIN, s1 = PIPECLAMP_MASTER_S_MAX;
  us200 = bench(200, s0, s1, &L, &T);
  us2000 = bench(2000, s0, s1, &L, &T2);
  L.start_speed = 0.5 * VMAX; /* re-planning mid-move */
  usre = bench(200, s0 + 0.3 * (s1 - s0), s1, &L, &T3);
  printf("%.4f %.9f %.4f %.9f %.4f %.9f\n", us200 * 1e6, T, us2000 * 1e6, T2, usre * 1e6, T3);
  return 0;
}
"""


def c_planner(lim) -> tuple[float, float, float, float, float]:
    """(us at n = 200, duration, us at n = 2000, duration, us re-planning at n = 200) from C."""
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        for f in (ROOT / "generated" / "c").iterdir():
            shutil.copy(f, t / f.name)
        (t / "bench.c").write_text(HARNESS)
        defs = [f"-DFMAX={lim.force_max!r}", f"-DFMIN={lim.force_min!r}", f"-DVMAX={lim.speed_max!r}",
                f"-DVMIN={lim.speed_min!r}"]
        subprocess.run([CC, "-std=c99", "-O2", *defs, "-o", "bench", "bench.c", "pipeclamp.c", "pipeclamp_planner.c",
                        "pipeclamp_kernels.c", "-lm"], cwd=t, check=True)
        out = subprocess.run([str(t / "bench")], capture_output=True, text=True, check=True).stdout.split()
    us200, T200, us2000, T2000, usre, _ = (float(x) for x in out)
    return us200, T200, us2000, T2000, usre


def toppra_time(hand, lim, n: int):
    """(ms per solve, ms with its set-up, duration) of TOPP-RA on the same move, or None."""
    try:
        import toppra as ta
        import toppra.algorithm as algo
        import toppra.constraint as constraint
    except ImportError:
        return None
    logging.disable(logging.WARNING)
    s0, s1 = hand.stroke
    path = ta.SplineInterpolator([0.0, 1.0], np.array([[s0], [s1]]))

    def inv_dyn(q, qd, qdd):
        return np.array([hand.state(float(np.clip(q[0], s0, s1)), float(qd[0]), float(qdd[0])).force])

    cons = [constraint.JointVelocityConstraint(np.array([[lim.speed_min, lim.speed_max]])),
            constraint.JointTorqueConstraint(inv_dyn, np.array([[lim.force_min, lim.force_max]]), np.zeros(1))]
    grid = np.linspace(0.0, 1.0, n + 1)
    best_solve, best_all, duration = 1e9, 1e9, None
    for _ in range(7):
        t0 = time.perf_counter()
        inst = algo.TOPPRA(cons, path, gridpoints=grid, solver_wrapper="seidel")
        t1 = time.perf_counter()
        inst.compute_parameterization(0, 0)
        t2 = time.perf_counter()
        best_solve, best_all = min(best_solve, t2 - t1), min(best_all, t2 - t0)
    duration = inst.compute_trajectory(0, 0).duration
    return best_solve * 1e3, best_all * 1e3, duration


def best(f, reps=5):
    f()
    out = min((f() for _ in range(reps)), key=lambda r: r.solve_time)
    return out


def main() -> int:
    design = pipeclamp.load_design()
    hand = design.hand("master")
    lim = limits_with(default_limits(hand, hand.hydraulics), force_max=20.0, force_min=-20.0)
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; {CC} -O2")
    conv = minimum_time(hand, limits=lim, intervals=20_000).duration  # the largest grid allowed
    print(f"master hand, 20 N each way, the pump's speed limits; converged minimum time {conv:.6f} s (n = 20,000)")
    if shutil.which(CC):
        us200, T200, us2000, T2000, usre = c_planner(lim)
        print(f"C planner, n = 200:    {us200:7.2f} us per call, duration {T200:.6f} s ({(T200 / conv - 1) * 100:+.4f} %)")
        print(f"C planner, n = 2,000:  {us2000:7.2f} us per call, duration {T2000:.6f} s ({(T2000 / conv - 1) * 100:+.5f} %)")
        print(f"C planner, n = 200, re-planning from a moving start: {usre:.2f} us per call")
    r = best(lambda: minimum_time(hand, limits=lim, intervals=200, method="ipopt"))
    print(f"IPOPT path, n = 200:   {r.solve_time * 1e3:7.2f} ms, duration {r.duration:.6f} s")
    tp = toppra_time(hand, lim, 200)
    if tp is None:
        print("TOPP-RA: not installed (pip install toppra)")
    else:
        print(f"TOPP-RA, 201 grid points: {tp[0]:.2f} ms per solve ({tp[1]:.2f} ms with its set-up), "
              f"duration {tp[2]:.6f} s ({(tp[2] / conv - 1) * 100:+.3f} %)")
    t0 = time.perf_counter()
    for _ in range(20):
        hand.optimize("time", limits=lim, intervals=200)
    print(f"hand.optimize('time') through the planner, n = 200, with the 10x check: "
          f"{(time.perf_counter() - t0) / 20 * 1e3:.2f} ms per call")
    t0 = time.perf_counter()
    ref, _, _ = phase_plane_minimum_time(hand, limits=lim)
    t_pp = time.perf_counter() - t0
    print(f"phase-plane reference {ref:.6f} s (computed in {t_pp * 1e3:.0f} ms)")
    for n in (100, 300, 1000):
        r = best(lambda: minimum_time(hand, limits=lim, intervals=n, method="ipopt"))
        print(f"IPOPT, {n:5d} intervals: solve {r.solve_time * 1e3:7.1f} ms, duration {r.duration:.6f} s "
              f"({(r.duration / ref - 1) * 100:+.3f} % from the phase plane), {r.status}")
    for objective, extra in (("energy", dict(duration=4.0)), ("jerk", dict(duration=4.0)),
                             ("mix", dict(weights={"time": 1.0, "jerk": 0.01})), ("time", dict(jerk_max=0.05))):
        r = best(lambda: hand.optimize(objective, limits=lim, **extra), reps=3)
        what = "time, jerk_max 0.05" if objective == "time" else objective
        print(f"{what}-optimal move, 100 intervals: {r.solve_time * 1e3:7.1f} ms, {r.status}")
    for name, kw in (("master", dict(force_max=400.0, force_min=-300.0, speed_max=0.1)),
                     ("positioning", dict(force_max=60.0, force_min=-40.0, speed_max=0.3))):
        h = design.hand(name)
        r = best(lambda: h.optimize("time", model="multibody", **kw), reps=2)
        print(f"multibody minimum time with friction, {name} {kw}: {r.solve_time:.2f} s, {r.status}, "
              f"{r.duration:.6f} s")
    for name in ("master", "positioning", "adjusting"):
        h = design.hand(name)
        walls = []
        for _ in range(2):  # the first call builds the solvers
            t0 = time.perf_counter()
            r = h.optimize("energy", model="multibody", duration=4.0)
            walls.append(time.perf_counter() - t0)
        print(f"multibody least energy with friction, {name}, 4 s, default limits: {walls[0]:.2f} s first call, "
              f"{walls[1]:.2f} s again, {r.status}, {r.objective_value:.6g} J")
    for name in ("master", "positioning", "adjusting"):
        h = design.hand(name)
        r = best(lambda: h.optimize("time", model="hydraulic"), reps=3)
        print(f"hydraulic-model minimum time, {name}, 100 intervals: {r.solve_time * 1e3:.1f} ms, {r.status}, "
              f"{r.duration:.6f} s")
    sequence(design, overlap=0.1)
    t0 = time.perf_counter()
    seq = sequence(design, overlap=0.1)
    print(f"clamping sequence (3 minimum-time moves): {(time.perf_counter() - t0) * 1e3:.1f} ms, "
          f"cycle {seq.cycle_time:.4f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
