"""Design studies: 1,000,000 geometries of the master hand x 100 stroke points through the local Dask
scheduler, beside a plain loop over the same chunks; the other metrics per design.

The big sweep varies l1, l2, l3 and m_rod (10 x 10 x 100 x 100 = 1e6 designs) and evaluates assembly,
swing, the least transmission angle (100 stroke points, refined) and the peak force over the
table1-smooth profile at dt = 0.058 s (101 samples): the issue's "1e6 master-hand geometries x 100
stroke points". Figures: the best of ``REPS`` runs each, all in this one run.

* Dask, local threads (one per core) -- the default engine;
* Dask, local threads, one worker, against a plain loop over the same chunks in one thread: the
  Dask overhead;
* 100,000 minimum-time moves of the C planner (n = 200 intervals), with the assembly checks;
* the designs per second of the other metrics (natural frequency, clamp force and reach on two
  pipes) on a smaller sweep.
"""

from __future__ import annotations

import os
import sys
import time

import pipeclamp
from pipeclamp.study.engine import chunk_size, run
from pipeclamp.study.sweep import plan

REPS = 3
BIG = ["l1=0.10:0.14:10", "l2=0.18:0.22:10", "l3=0.04:0.08:100", "m_rod=3:7:100"]


def best(fn, reps: int = REPS) -> float:
    out = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return min(out)


def main() -> int:
    design = pipeclamp.load_design()
    cores = os.cpu_count() or 1
    print(f"machine: {cores} cores")
    p = plan(design, "master", BIG, metrics=["swing", "min_transmission_angle", "peak_force"], profile="table1-smooth",
             dt=0.058, points=100)
    study = p.study
    size = chunk_size(study, cores)
    print(f"sweep: {study.rows:,} designs x {study.options.points} stroke points, profile of 101 samples, "
          f"chunks of {size:,} designs")
    run(study, chunk=size)  # loads the library
    t_dask = best(lambda: run(study, chunk=size))
    print(f"Dask, local threads ({cores} workers)        {t_dask:7.2f} s  ({study.rows / t_dask:,.0f} designs/s)")
    t_dask1 = best(lambda: run(study, workers=1, chunk=size))
    t_plain = best(lambda: run(study, chunk=size, plain=True))
    print(f"Dask, local threads, 1 worker              {t_dask1:7.2f} s")
    print(f"plain loop over the same chunks, 1 thread  {t_plain:7.2f} s  (Dask overhead {100 * (t_dask1 / t_plain - 1):+.1f} %)")
    q = plan(design, "master", ["l1=0.10:0.14:100", "l2=0.18:0.22:100", "m_rod=3:7:10"], metrics=["min_time"],
             intervals=200)
    run(q.study)
    t = best(lambda: run(q.study))
    t1 = best(lambda: run(q.study, plain=True), reps=1)
    print(f"minimum-time moves (the C planner, n = 200), {q.study.rows:,} designs: {t:6.2f} s "
          f"({q.study.rows / t:,.0f} solves/s; a plain loop, one thread: {t1:.2f} s)")
    q = plan(design, "master", ["l1=0.10:0.14:20", "l2=0.18:0.22:50"], metrics=["natural_frequency"])
    t = best(lambda: run(q.study))
    print(f"natural frequency (401 points + golden section), {q.study.rows:,} designs: {t:6.2f} s "
          f"({q.study.rows / t:,.0f} designs/s)")
    q = plan(design, "master", ["l1=0.10:0.14:20", "l2=0.18:0.22:50"], metrics=["clamp_force", "reach"], pipes="5in,4in")
    t = best(lambda: run(q.study))
    print(f"clamp force on 2 pipes and reach, {q.study.rows:,} designs:            {t:6.2f} s "
          f"({q.study.rows / t:,.0f} designs/s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
