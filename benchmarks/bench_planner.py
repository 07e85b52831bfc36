"""The jerk-limited planner (``pipeclamp_<hand>_min_time_jerk``, C, gcc -O2) per call over many
random starts, each beside its baseline in one run.

* constant limits (force limits that cannot bind): 10,000 random limit sets and starting states
  (s, sdot, sddot; moves either way, the start toward the end or away from it) at n = 200, the
  force output NULL; median and worst time per call, and the duration against Ruckig's (``pip
  install ruckig``, the test extra) on the same states, with Ruckig's own time per call from Python
  beside the planner's through ctypes;
* binding force limits (20 N each way and random ones, the hydraulic speed limits, random jerk
  limits): 10,000 random moving starts at n = 200; median and worst time per call; IPOPT's
  jerk-limited minimum time (``method="ipopt"``) on a few rest-to-rest cases, its solve time and
  the planner's duration against it;
* TOPP-RA where it applies (no jerk limit: the minimum time with the force limits,
  ``bench_optimize.toppra_time``; ``pip install toppra``, benchmark-only);
* the example control program's longest planning time over its 10,000 re-planning cycles.

Times per call, two statistics (the machine may be shared): *raw*, the first call of each start
(what a control loop sees, OS interruptions and other processes included), and *robust*, each
start's least over REPS = 5 passes over all the starts (interruptions and other processes only add
time, and a burst of them falls on one pass, so the least is the algorithm's own time for that
start; its worst over the starts is the algorithm's worst case).

Usage: ``python benchmarks/bench_planner.py [--starts N] [--hand NAME]``.
"""

from __future__ import annotations

import argparse
import ctypes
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
from pipeclamp.optimize import default_limits, limits_with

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

/* stdin: lines "s0 s1 fmax fmin vmax vmin amax jmax moment v0 a0 vend"; stdout per line: "rc duration first_us best_us":
 * the first pass's time and the least over `reps` passes over all the lines (a burst of other work on the
 * machine falls on one pass, not on every call of a start) */
#define MAXROWS 100000
static double R[MAXROWS][12];

int main(int argc, char **argv) {
  static double t[N + 1], s[N + 1], v[N + 1], a[N + 1], j[N + 1], f[N + 1];
  static double first[MAXROWS], best[MAXROWS], dur[MAXROWS];
  static int code[MAXROWS];
  int reps = argc > 1 ? atoi(argv[1]) : 3, rows = 0, r, i, k;
  while (rows < MAXROWS && scanf("%lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf", &R[rows][0], &R[rows][1], &R[rows][2],
               &R[rows][3], &R[rows][4], &R[rows][5], &R[rows][6], &R[rows][7], &R[rows][8], &R[rows][9], &R[rows][10],
               &R[rows][11]) == 12)
    rows++;
  for (r = 0; r < reps; ++r)
    for (i = 0; i < rows; ++i) {
      pipeclamp_limits L;
      double T = 0.0, t0, dt;
      int rc;
      L.force_max = R[i][2]; L.force_min = R[i][3]; L.speed_max = R[i][4]; L.speed_min = R[i][5];
      L.accel_max = R[i][6]; L.jerk_max = R[i][7]; L.moment = R[i][8]; L.start_speed = R[i][9];
      L.start_accel = R[i][10]; L.end_speed = R[i][11];
      t0 = now();
      rc = pipeclamp_HAND_min_time_jerk(R[i][0], R[i][1], &L, N, &T, t, s, v, a, j, NULL);
      dt = now() - t0;
      if (r == 0) {
        first[i] = best[i] = dt;
        code[i] = rc;
        dur[i] = rc ? 0.0 : T;
      } else if (dt < best[i]) {
        best[i] = dt;
      }
    }
  for (k = 0; k < rows; ++k) printf("%d %.17g %.4f %.4f\n", code[k], dur[k], first[k] * 1e6, best[k] * 1e6);
  (void)f;
  return 0;
}
"""


def build(hand_name: str, n: int, tmp: Path) -> Path:
    for f in (ROOT / "generated" / "c").iterdir():
        shutil.copy(f, tmp / f.name)
    (tmp / "bench.c").write_text(HARNESS.replace("pipeclamp_HAND_", f"pipeclamp_{hand_name}_"))
    sources = ["bench.c", "pipeclamp.c", "pipeclamp_planner.c", *sorted(p.name for p in tmp.glob("pipeclamp_kernels*.c"))]
    subprocess.run([CC, "-std=c99", "-O2", f"-DN={n}", "-o", "bench", *sources, "-lm"], cwd=tmp, check=True)
    return tmp / "bench"


#: Passes over all the starts: each start's least time over them is the algorithm's time for it (the OS's
#: interruptions and the other processes on the cores only add to a call; a burst of them falls on one
#: pass), its time in the first pass the raw one.
REPS = 5


def run(exe: Path, rows: np.ndarray, reps: int = REPS) -> np.ndarray:
    text = "\n".join(" ".join(repr(float(x)) for x in r) for r in rows) + "\n"
    out = subprocess.run([str(exe), str(reps)], input=text, capture_output=True, text=True, check=True).stdout
    return np.array([line.split() for line in out.splitlines()], dtype=float)


def random_starts(rng, hand, count, V, A, J, force, fmin=None):
    """Rows of the harness: random ends either way, a moving start (toward the end or away from it)
    from which the speed can keep within the limits."""
    lo, hi = hand.stroke
    rows = []
    while len(rows) < count:
        s0, s1 = rng.uniform(lo, hi, 2)
        v, acc, jm = (x if np.isscalar(x) else rng.uniform(*x) for x in (V, A, J))
        jm = 10 ** jm if not np.isscalar(J) else jm
        sigma = 1.0 if s1 > s0 else -1.0
        w0 = rng.choice([0.0, rng.uniform(-v, v)])
        a0 = rng.choice([0.0, rng.uniform(-acc, acc)]) if acc < np.inf else 0.0
        if not -v <= w0 + a0 * abs(a0) / (2 * jm) <= v:
            continue
        wf = rng.choice([0.0, 0.0, rng.uniform(0, v)])
        f = force if np.isscalar(force) else 10 ** rng.uniform(*force)
        rows.append([s0, s1, f, -f if fmin is None else fmin, v, -v, acc, jm, 0.0, sigma * w0, sigma * a0, wf])
    return np.array(rows)


def ruckig_durations(rows, stroke):
    """For each row: Ruckig's duration, its time per call (s, from Python), and whether its move is
    one to compare (within the stroke, sampled, and at its own end to rounding)."""
    from ruckig import InputParameter, Result, Ruckig, Trajectory

    otg, traj, inp = Ruckig(1), Trajectory(1), InputParameter(1)
    lo, hi = stroke
    out = []
    for s0, s1, _, _, v, vmin, acc, jm, _, v0, a0, wf in rows:
        sigma = 1.0 if s1 > s0 else -1.0
        inp.current_position, inp.current_velocity, inp.current_acceleration = [s0], [v0], [a0]
        inp.target_position, inp.target_velocity, inp.target_acceleration = [s1], [sigma * wf], [0.0]
        inp.max_velocity, inp.min_velocity, inp.max_acceleration, inp.max_jerk = [v], [vmin], [acc], [jm]
        t0 = time.perf_counter()
        res = otg.calculate(inp, traj)
        dt = time.perf_counter() - t0
        pos = [traj.at_time(t)[0][0] for t in np.linspace(0.0, traj.duration, 200)]
        good = (res == Result.Working and lo + 1e-9 < min(pos) and max(pos) < hi - 1e-9
                and abs(traj.at_time(traj.duration)[0][0] - s1) <= 1e-12 * max(max(pos) - min(pos), 1e-300))
        out.append((traj.duration, dt, good))
    return out


def ctypes_times(hand, rows, n: int = 200) -> np.ndarray:
    """The planner's time per call (s) through ctypes from Python, as Ruckig's is measured."""
    from pipeclamp.optimize.planner import CLimits, jerk_planner

    plan, _ = jerk_planner(hand)
    fn = plan._fn
    arrs = [np.zeros(n + 1) for _ in range(5)]
    ptr = [a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for a in arrs]
    dur = ctypes.c_double()
    out = []
    for s0, s1, fmax, fmin, v, vmin, acc, jm, mom, v0, a0, wf in rows:
        lim = CLimits(fmax, fmin, v, vmin, acc, mom, v0, wf, jm, a0)
        t0 = time.perf_counter()
        fn(*plan._lead, s0, s1, ctypes.byref(lim), n, ctypes.byref(dur), *ptr, None)
        out.append(time.perf_counter() - t0)
    return np.array(out)


def stats(res: np.ndarray, ok: np.ndarray, digits: int = 2) -> str:
    """Median and worst of the first calls (raw) and of each start's least of REPS calls (robust)."""
    raw, best = res[ok, 2], res[ok, 3]
    f = f"{{:.{digits}f}}"
    return (f"raw (one call a start): median {f.format(np.median(raw))} us, worst {f.format(raw.max())} us; "
            f"robust (each start's least of {REPS} passes): median {f.format(np.median(best))} us, "
            f"99.9 % {f.format(np.quantile(best, 0.999))} us, worst {f.format(best.max())} us")


def example_worst() -> str:
    """The example program's own line on its longest planning time (built with the generated C)."""
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        for f in (ROOT / "generated" / "c").iterdir():
            shutil.copy(f, t / f.name)
        sources = ["example.c", "pipeclamp.c", "pipeclamp_planner.c", *sorted(p.name for p in t.glob("pipeclamp_kernels*.c"))]
        subprocess.run([CC, "-std=c99", "-O2", "-o", "example", *sources, "-lm"], cwd=t, check=True)
        out = subprocess.run([str(t / "example")], capture_output=True, text=True, check=True).stdout
    return next((line for line in out.splitlines() if "longest" in line), "(no line on the longest planning time)")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--starts", type=int, default=10_000)
    ap.add_argument("--hand", default="adjusting")
    args = ap.parse_args()
    design = pipeclamp.load_design()
    hand = design.hand(args.hand)
    base = default_limits(hand, hand.hydraulics)
    V = base.speed_max
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; {CC} -O2; hand {hand.name}, "
          f"n = 200, {args.starts} random starts each")
    rng = np.random.default_rng(2026)
    with tempfile.TemporaryDirectory() as tmp:
        exe = build(hand.name, 200, Path(tmp))
        # constant limits
        rows = random_starts(rng, hand, args.starts, (0.2 * V, V), (0.05, 2.0), (0.0, 2.0), 1e9)
        res = run(exe, rows)
        ok = res[:, 0] == 0
        print(f"constant limits: {ok.sum()} planned ({(~ok).sum()} refused: the move would leave the stroke), "
              f"per call {stats(res, ok)}")
        try:
            rk = ruckig_durations(rows, hand.stroke)
        except ImportError:
            print("Ruckig: not installed (pip install ruckig)")
        else:
            rel = [abs(T / r[0] - 1) for T, good, r in zip(res[:, 1], ok, rk) if good and r[2]]
            refused = sum(1 for good, r in zip(ok, rk) if r[2] and not good)
            rt = np.array([r[1] for r in rk]) * 1e6
            ct = ctypes_times(hand, rows) * 1e6
            print(f"  Ruckig on the same states: {len(rel)} moves within the stroke compared, largest relative "
                  f"difference of the duration {max(rel):.1e}; {refused} Ruckig moves within the stroke the planner "
                  f"refused; per call from Python: Ruckig median {np.median(rt):.2f} us, worst {rt.max():.2f} us, "
                  f"the planner through ctypes median {np.median(ct):.2f} us, worst {ct.max():.2f} us")
        # binding force limits
        for label, force in (("20 N each way", 20.0), ("random 10-100 N", (1.0, 2.0))):
            rows = random_starts(rng, hand, args.starts, V, np.inf, (1.0, 3.0), force)
            res = run(exe, rows)
            ok = res[:, 0] == 0
            print(f"force limits {label}, jerk 10-1000 m/s^3: {ok.sum()} planned ({(~ok).sum()} infeasible), per call "
                  f"{stats(res, ok, 1)}")
    # IPOPT on a few force-limited rest-to-rest moves
    gaps, solve = [], []
    for _ in range(6):
        f = 10 ** rng.uniform(1.0, 2.0)
        kw = dict(force_max=f, force_min=-f * rng.uniform(0.5, 1.5), moment=rng.uniform(-0.2, 0.2),
                  jerk_max=10 ** rng.uniform(1, 3), intervals=200)
        sa, sb = hand.stroke if rng.uniform() < 0.5 else hand.stroke[::-1]
        r = hand.optimize("time", s_from=sa, s_to=sb, **kw)
        ip = hand.optimize("time", s_from=sa, s_to=sb, method="ipopt", **kw)
        if r.status == ip.status == "optimal":
            gaps.append(r.duration / ip.duration - 1)
            solve.append(ip.solve_time)
    print(f"IPOPT jerk-limited minimum time (n = 200) on {len(gaps)} force-limited moves: {np.median(solve) * 1e3:.0f} ms "
          f"median solve; the planner's duration {min(gaps) * 100:+.3f} % to {max(gaps) * 100:+.3f} % of IPOPT's")
    # TOPP-RA where it applies: no jerk limit
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_optimize import toppra_time

    lim = limits_with(base, force_max=20.0, force_min=-20.0)
    tp = toppra_time(hand, lim, 200)
    r = hand.optimize("time", limits=lim, intervals=200)
    if tp is None:
        print("TOPP-RA: not installed (pip install toppra)")
    else:
        print(f"no jerk limit, 20 N: TOPP-RA {tp[0]:.2f} ms per solve, duration {tp[2]:.6f} s; the compiled "
              f"minimum-time planner (pipeclamp_{hand.name}_min_time) {r.solve_time * 1e6:.0f} us from Python, "
              f"duration {r.duration:.6f} s")
    if shutil.which(CC):
        print(f"example control program: {example_worst()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
