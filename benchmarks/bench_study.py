"""Design studies: master-hand geometries through ``pipeclamp sweep``'s engine beside a plain numpy
implementation of the same metrics, in the same run; the other metrics per design.

The issue's sweep: 1,000,000 geometries of the master hand (l1, l2, l3: 100 x 100 x 100, every row
a geometry of its own) x 101 stroke points, with assembly (closure, dead points, dphi1/ds keeping
its sign), ``swing`` and ``min_transmission_angle`` (the least of the grid refined by 40 steps of
golden-section search between the grid points beside it), on Dask's local threads, the default
engine. Beside it :func:`numpy_metrics`: the same metrics of loop eq1 (Eq. 1-2, l1 (cos p1, sin p1)
+ l2 (cos p2, sin p2) = (s, l3)) written in plain numpy from the triangle O-A-B (law of cosines,
no derived code), chunk by chunk in one thread, as a person would write it in an afternoon: it
must give the same results (1e-12) and the sweep must be at least 3 times faster, at 1e5 and 1e6
designs. It is tight where that is easy: closed-form algebra on the grid (the angle compared by its
tangent, the velocity ratio's sign from the triangle's sines and cosines), inverse trigonometry only
for phi1 at the stroke ends and for the least angle found. Every figure is the best of ``REPS`` runs, all measured in this one run; the load average
is printed before and after.

Also: Dask's overhead (one worker against a plain loop over the same chunks), 100,000 minimum-time
moves of the C planner, the natural frequency and the claw metrics' designs per second.
"""

from __future__ import annotations

import math
import os
import resource
import sys
import time

import numpy as np

import pipeclamp
from pipeclamp.study.engine import chunk_size, run
from pipeclamp.study.sweep import plan

REPS = 3
#: 1e6 and 1e5 distinct geometries (no two rows share l1, l2 and l3: nothing computed for one serves another)
BIG = ["l1=0.10:0.14:100", "l2=0.18:0.22:100", "l3=0.04:0.08:100"]
SMALL = ["l1=0.10:0.14:50", "l2=0.18:0.22:40", "l3=0.04:0.08:50"]
POINTS = 101
GOLDEN = (math.sqrt(5) - 1) / 2
ITERATIONS = 40
#: the sweep's thresholds (pipeclamp_sweep.h): a dead point below this |sin|, dphi1/ds zero below this share
SINGULAR, RATIO_ZERO = 1e-6, 1e-9


def _cpu(fn) -> float:
    """The CPU time (user + system, every thread of this process) of one run of ``fn``, s: what a loaded
    machine's wall times hide."""
    r0 = resource.getrusage(resource.RUSAGE_SELF)
    fn()
    r1 = resource.getrusage(resource.RUSAGE_SELF)
    return r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime


def best(fn, reps: int = REPS) -> tuple[float, object]:
    out, value = [], None
    for _ in range(reps):
        t0 = time.perf_counter()
        value = fn()
        out.append(time.perf_counter() - t0)
    return min(out), value


# ---- the plain numpy implementation ------------------------------------------------------------
def _folded(l1, l2, l3, s):
    """(|sin|, |cos|) of the angle between arm and coupler at s, from the triangle O-A-B (law of cosines):
    cos = (|OB|^2 - l1^2 - l2^2) / (2 l1 l2); the folded transmission angle is atan2 of them."""
    c = (s * s + l3 * l3 - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    return np.sqrt(np.maximum(1 - c * c, 0.0)), np.abs(c)


def _tan(l1, l2, l3, s):
    """tan of the folded angle (the angle grows with it; inf at 90 deg)."""
    sn, cs = _folded(l1, l2, l3, s)
    with np.errstate(divide="ignore"):
        return sn / cs


def _phi1(l1, l2, l3, s, sign):
    d = np.sqrt(s * s + l3 * l3)
    return np.arctan2(l3, s) - sign * np.arccos((l1 * l1 + d * d - l2 * l2) / (2 * l1 * d))


def numpy_metrics(l1, l2, l3, s0, s1, sign, points=POINTS):
    """(assembles, swing (rad), least transmission angle (rad), where (m)) of eq1 designs (arrays of n)."""
    n = l1.shape[0]
    k = np.arange(points)
    step = (s1 - s0) / (points - 1)
    s = k[None, :] * step[:, None] + s0[:, None]
    s[:, -1] = s1
    L1, L2, L3, sg = l1[:, None], l2[:, None], l3[:, None], sign[:, None]
    dd = s * s + L3 * L3
    closes = np.all((dd <= (L1 + L2) ** 2) & (dd >= (L1 - L2) ** 2), axis=1)  # |OB| is monotone in s > 0
    sine, cosine = _folded(L1, L2, L3, s)
    alive = np.all(sine >= SINGULAR, axis=1)
    # dphi1/ds = cos p2 / (l1 sin(p2 - p1)) (the loop equation differentiated), p1 = theta - sign*alpha with
    # theta the angle of OB and alpha the triangle's angle at O: cos and sin of p1 without trigonometry
    d = np.sqrt(dd)
    ca = (L1 * L1 + dd - L2 * L2) / (2 * L1 * d)
    sa = np.sqrt(np.maximum(1 - ca * ca, 0.0))
    c1 = (s * ca + sg * L3 * sa) / d
    s1_ = (L3 * ca - sg * s * sa) / d
    c2, s2 = (s - L1 * c1) / L2, (L3 - L1 * s1_) / L2
    ratio = c2 / (L1 * (s2 * c1 - c2 * s1_))
    same_sign = np.all(np.sign(ratio) == np.sign(ratio[:, :1]), axis=1)
    big = np.maximum(np.max(np.abs(ratio), axis=1), 1.0)
    moving = np.min(np.abs(ratio), axis=1) > RATIO_ZERO * big
    ok = closes & alive & same_sign & moving
    p1 = _phi1(l1, l2, l3, np.stack([s0, s1]), sign)
    swing = np.abs(p1[1] - p1[0])
    with np.errstate(divide="ignore"):
        tn = sine / cosine
    j = np.argmin(tn, axis=1)
    rows = np.arange(n)
    least, at = tn[rows, j], s[rows, j]
    lo = np.where(j > 0, (j - 1) * step + s0, s0)
    hi = np.where(j + 2 < points, (j + 1) * step + s0, s1)
    a, b = hi - GOLDEN * (hi - lo), lo + GOLDEN * (hi - lo)
    fa, fb = _tan(l1, l2, l3, a), _tan(l1, l2, l3, b)
    for _ in range(ITERATIONS):
        left = fa < fb
        hi = np.where(left, b, hi)
        lo = np.where(left, lo, a)
        a, b = np.where(left, hi - GOLDEN * (hi - lo), b), np.where(left, a, lo + GOLDEN * (hi - lo))
        new = _tan(l1, l2, l3, np.where(left, a, b))
        fa, fb = np.where(left, new, fb), np.where(left, fa, new)
    for f, x in ((fa, a), (fb, b)):
        better = f < least
        least, at = np.where(better, f, least), np.where(better, x, at)
    nan = np.full(n, np.nan)
    return ok, np.where(ok, swing, nan), np.where(ok, np.arctan(least), nan), np.where(ok, at, nan)


def numpy_sweep(study, chunk: int = 10_000):
    """numpy_metrics over every row of ``study`` (its grid of l1, l2, l3, ...), chunk by chunk."""
    design = pipeclamp.load_design()
    h = design.hand(study.hand)
    s0, s1 = h.stroke
    base = {name: f.value for name, f in __import__("pipeclamp.study.fields", fromlist=["x"]).hand_fields(
        design, study.hand).items()}
    sign = _branch(base["l1"], base["l2"], base["l3"], s0, h.p1_start_deg)
    parts = []
    for a in range(0, study.rows, chunk):
        b = min(a + chunk, study.rows)
        v = study.space.values(a, b, None)
        g = {k: np.asarray(v.get(k, np.full(b - a, base[k])), dtype=float) for k in ("l1", "l2", "l3")}
        n = b - a
        parts.append(numpy_metrics(g["l1"], g["l2"], g["l3"], np.full(n, s0), np.full(n, s1), np.full(n, sign)))
    return [np.concatenate(x) for x in zip(*parts)]


def _branch(l1, l2, l3, s0, p1_deg) -> float:
    """The sign of the solution whose arm angle at the stroke start is the design's p1_start."""
    s = np.array([s0])
    errs = {sg: abs(math.remainder(float(_phi1(l1, l2, l3, s, sg)[0]) - math.radians(p1_deg), 2 * math.pi))
            for sg in (1.0, -1.0)}
    return min(errs, key=errs.get)


def compare(cols, ref) -> float:
    """The largest relative difference of swing and the least transmission angle (and where) between the
    sweep's columns and the numpy implementation's (assembly must agree exactly)."""
    ok, swing, ta, at = ref
    assert np.array_equal(np.asarray(cols["assembles"], dtype=bool), ok), "assembly differs"
    worst = 0.0
    for col, mine, scale in (("swing_deg", swing, math.pi / 180), ("min_transmission_angle_deg", ta, math.pi / 180)):
        x = np.asarray(cols[col], dtype=float) * scale
        worst = max(worst, float(np.nanmax(np.abs(x - mine) / np.abs(mine))))
    return worst


def main() -> int:
    design = pipeclamp.load_design()
    cores = os.cpu_count() or 1
    print(f"machine: {cores} cores, load average {os.getloadavg()[0]:.2f} (1 min) before")
    results = {}
    for label, vary in (("1e5", SMALL), ("1e6", BIG)):
        p = plan(design, "master", vary, metrics=["swing", "min_transmission_angle"], points=POINTS)
        study = p.study
        size = chunk_size(study, cores)
        run(study, chunk=size)  # loads the library
        t_sweep, cols = best(lambda: run(study, chunk=size))
        t_np, ref = best(lambda: numpy_sweep(study), reps=2)
        diff = compare(cols, ref)
        results[label] = (t_sweep, t_np)
        cpu = _cpu(lambda: run(study, chunk=size))
        cpu_np = _cpu(lambda: numpy_sweep(study))
        print(f"{study.rows:>9,} designs x {POINTS} points, swing + min_transmission_angle: sweep (Dask, {cores} threads) "
              f"{t_sweep:6.2f} s ({study.rows / t_sweep:,.0f} designs/s); plain numpy, 1 thread {t_np:6.2f} s; "
              f"sweep {t_np / t_sweep:4.1f}x faster; largest relative difference {diff:.1e}; CPU time: the sweep "
              f"{cpu:.2f} s (both threads), numpy {cpu_np:.2f} s")
    p = plan(design, "master", BIG, metrics=["swing", "min_transmission_angle"], points=POINTS)
    size = chunk_size(p.study, cores)
    t_dask1, _ = best(lambda: run(p.study, workers=1, chunk=size), reps=1)
    t_plain, _ = best(lambda: run(p.study, chunk=size, plain=True), reps=1)
    print(f"Dask, local threads, 1 worker {t_dask1:7.2f} s; a plain loop over the same chunks, 1 thread {t_plain:7.2f} s "
          f"(Dask overhead {100 * (t_dask1 / t_plain - 1):+.1f} %)")
    q = plan(design, "master", ["l1=0.10:0.14:100", "l2=0.18:0.22:100", "m_rod=3:7:10"], metrics=["min_time"],
             intervals=200)
    run(q.study)
    t, _ = best(lambda: run(q.study))
    print(f"minimum-time moves (the C planner, n = 200), {q.study.rows:,} designs: {t:6.2f} s "
          f"({q.study.rows / t:,.0f} solves/s)")
    q = plan(design, "master", ["l1=0.10:0.14:20", "l2=0.18:0.22:50"], metrics=["natural_frequency"])
    t, _ = best(lambda: run(q.study))
    print(f"natural frequency (401 points + golden section), {q.study.rows:,} designs: {t:6.2f} s "
          f"({q.study.rows / t:,.0f} designs/s)")
    q = plan(design, "master", ["l1=0.10:0.14:20", "l2=0.18:0.22:50"], metrics=["clamp_force", "reach"], pipes="5in,4in")
    t, _ = best(lambda: run(q.study))
    print(f"clamp force on 2 pipes and reach, {q.study.rows:,} designs: {t:6.2f} s ({q.study.rows / t:,.0f} designs/s)")
    print(f"load average {os.getloadavg()[0]:.2f} (1 min) after")
    return 0


if __name__ == "__main__":
    sys.exit(main())
