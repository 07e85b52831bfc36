"""The hydraulic drive: the compiled plant (C right-hand side, Jacobian, 1 ms implicit step) and the
Python runs (CVODES forward run, the position controller on Table 1).

The C figures come from one C program over the reference master hand, best of 15 repetitions;
the Python figures are the best of 5 runs in this process (after one warm-up run that builds the
integrators and the compiled library).
"""

from __future__ import annotations

import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pipeclamp
from pipeclamp.drive import simulate_valve, track
from pipeclamp.drive.control import track_profile

ROOT = Path(__file__).resolve().parents[1]
CC = os.environ.get("CC", "cc")

HARNESS = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "pipeclamp_drive.h"

static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }

int main(void) {
  enum { N = 200000, S = 2000, R = 15 };
  double p[PIPECLAMP_MASTER_DRIVE_N_PARAMS], x[PIPECLAMP_DRIVE_N_X], in[2] = {0.3, 0.0}, f[PIPECLAMP_DRIVE_N_X];
  double a[PIPECLAMP_DRIVE_N_X * PIPECLAMP_DRIVE_N_X], best_r = 1e9, best_j = 1e9, best_s = 1e9, acc = 0.0;
  int r;
  long k;
  pipeclamp_master_drive_params(p);
  pipeclamp_master_drive_init(p, PIPECLAMP_MASTER_S_MIN, 0.0, x);
  x[5] = 5e6; x[6] = 4e6; x[1] = 0.05;
  for (r = 0; r < R; ++r) {
    double t0 = now(), t1;
    for (k = 0; k < N; ++k) { x[1] = 0.05 + 1e-9 * (k & 7); pipeclamp_master_drive_rhs(p, x, in, f, NULL); acc += f[1]; }
    t1 = now(); if ((t1 - t0) / N < best_r) best_r = (t1 - t0) / N;
    t0 = now();
    for (k = 0; k < N; ++k) { x[1] = 0.05 + 1e-9 * (k & 7); pipeclamp_master_drive_jacobian(p, x, in, a, NULL); acc += a[8]; }
    t1 = now(); if ((t1 - t0) / N < best_j) best_j = (t1 - t0) / N;
    pipeclamp_master_drive_init(p, PIPECLAMP_MASTER_S_MIN, 0.0, x);
    t0 = now();
    for (k = 0; k < S; ++k) { in[0] = (k / 200) % 2 ? -0.3 : 0.3; pipeclamp_master_drive_step(p, x, in, 1e-3, 10, x, NULL); }
    t1 = now(); if ((t1 - t0) / S < best_s) best_s = (t1 - t0) / S;
    acc += x[0];
  }
  printf("%.1f %.1f %.2f %g\n", best_r * 1e9, best_j * 1e9, best_s * 1e6, acc);
  return 0;
}
"""


def c_figures() -> tuple[float, float, float]:
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        for f in (ROOT / "generated" / "c").iterdir():
            shutil.copy(f, d / f.name)
        (d / "bench.c").write_text(HARNESS)
        srcs = [str(d / n) for n in ("bench.c", "pipeclamp.c", "pipeclamp_drive.c", "pipeclamp_kernels.c")]
        subprocess.run([CC, "-std=c99", "-O2", "-I", str(d), "-o", str(d / "bench"), *srcs, "-lm"], check=True)
        out = subprocess.run([str(d / "bench")], capture_output=True, text=True, check=True).stdout.split()
    return float(out[0]), float(out[1]), float(out[2])


def best(fn, n=5) -> float:
    fn()
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> int:
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {sys.version.split()[0]}")
    rhs, jac, step = c_figures()
    print(f"C, master hand: right-hand side {rhs:.0f} ns, Jacobian {jac:.0f} ns, one 1 ms step (10 substeps) {step:.1f} us")
    d = pipeclamp.load_design()
    h = d.hand("master")
    t_run = best(lambda: simulate_valve(h, 0.5))
    print(f"simulate_valve(master, 0.5): 0.82 s of motion (CVODES) in {t_run * 1e3:.0f} ms")
    prof = track_profile(h, "table1-smooth")
    t_c = best(lambda: track(h, prof, integrator="c"), 3)
    t_ca = best(lambda: track(h, prof, integrator="casadi"), 1)
    print(f"track(master, table1-smooth): {prof.duration:.2f} s of motion at 1 kHz in {t_c * 1e3:.0f} ms "
          f"(compiled step), {t_ca * 1e3:.0f} ms (CasADi step)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
