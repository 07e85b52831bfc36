"""FMU export: the time to write an FMU (derivation, compilation; cold and warm cache), and the time FMPy
takes to simulate it (Model Exchange with CVode, Co-Simulation at a 1 ms communication step).

Cold: a new, empty cache folder, so every object is compiled; warm: the same FMU again (the
objects and the library come from the cache, the derivation runs again). Best of 3 each; the
simulations are 0.5 s of the master hand extending at u = 0.5, best of 5.
"""

from __future__ import annotations

import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import pipeclamp
from pipeclamp.fmu import export_fmu


def best(fn, n):
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main() -> None:
    from fmpy import simulate_fmu

    design = pipeclamp.load_design()
    hand = design.hand("master")
    tmp = Path(tempfile.mkdtemp(prefix="bench-fmu-"))
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {sys.version.split()[0]}")
    for fmi, drive in ((2, "valve"), (3, "valve"), (2, "force")):
        cold = []
        for k in range(3):
            os.environ["PIPECLAMP_CACHE"] = str(tmp / f"cache-{fmi}-{drive}-{k}")
            r = export_fmu(hand, tmp / f"m{fmi}{drive}.fmu", fmi, "both", drive, design)
            cold.append(r.seconds)
        warm_t, r = best(lambda: export_fmu(hand, tmp / f"m{fmi}{drive}.fmu", fmi, "both", drive, design), 3)
        c = min(cold, key=lambda s: s["total"])
        print(f"FMI {fmi} {drive}: cold {c['total']:.2f} s (derive {c['derive']:.2f} s, compile {c['compile']:.2f} s), "
              f"warm {warm_t:.2f} s, {r.size} bytes")
    path = str(tmp / "m2valve.fmu")
    me, _ = best(lambda: simulate_fmu(path, fmi_type="ModelExchange", stop_time=0.5, output_interval=1e-3,
                                      relative_tolerance=1e-8, start_values={"u": 0.5}, output=["s"]), 5)
    cs, _ = best(lambda: simulate_fmu(path, fmi_type="CoSimulation", stop_time=0.5, output_interval=1e-3,
                                      start_values={"u": 0.5}, output=["s"]), 5)
    print(f"FMPy, 0.5 s of motion: Model Exchange (CVode, rtol 1e-8) {me * 1e3:.0f} ms, "
          f"Co-Simulation (1 ms steps, cs_tolerance 1e-7) {cs * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
