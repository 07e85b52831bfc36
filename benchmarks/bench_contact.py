"""The pipe: contact stroke, static clamp (with and without joint friction), the reach and mechanism
quality of a hand, a sea-state sweep over the catalogue, and a forward run through contact.

Best of several repetitions each (after a first call that loads the generated functions), on the
reference design's master hand.
"""

from __future__ import annotations

import os
import sys
import time

import pipeclamp
from pipeclamp.contact import quality, vessel
from pipeclamp.contact.solve import contact
from pipeclamp.forward import forward


def best(fn, reps: int = 7) -> float:
    fn()
    out = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return min(out)


def main() -> int:
    hand = pipeclamp.load_design().hand("master")
    print(f"machine: {os.cpu_count()} cores")
    rows = [
        ("contact stroke of one pipe", lambda: contact(hand, "5in")),
        ("static clamp, virtual work + Newton-Euler", lambda: hand.clamp("5in")),
        ("static clamp with joint friction", lambda: hand.clamp("5in", friction=True)),
        ("reach (the catalogue sizes in the stroke)", lambda: hand.reach()),
        ("mechanism quality, 201 points", lambda: quality(hand)),
        ("sea state, 8 catalogue sizes, one roll cycle", lambda: vessel.slip_margins(hand, pipeclamp.pipes.names())),
    ]
    for label, fn in rows:
        print(f"{label:<46} {best(fn) * 1e3:8.2f} ms")
    t = best(lambda: forward(hand, 3000.0, 0.25, dt=1e-3, pipe="3-1/2in"), reps=3)
    print(f"{'forward run through contact, 0.25 s, 250 steps':<46} {t * 1e3:8.0f} ms")
    t = best(lambda: forward(hand, 3000.0, 0.25, dt=1e-3), reps=3)
    print(f"{'  the same without a pipe (to the stroke end)':<46} {t * 1e3:8.0f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
