"""The arrays behind the figures of :mod:`pipeclamp.contact.plots`, as named columns with their
units (``{name: (unit, values)}``), for ``--csv FILE`` (:func:`pipeclamp.csvio.write_table`):
``eval HAND`` over the stroke, ``hands`` (the mechanism's quality) and ``sea-state`` (the slip
margins over time)."""

from __future__ import annotations

import numpy as np

#: Points over a stroke, as the figures draw it.
POINTS = 201


def stroke_table(hand, points: int = POINTS) -> dict:
    """``eval HAND --csv``: against the piston coordinate s (m), the arm and coupler angles (deg),
    the velocity ratios dphi/ds (rad/m), the transmission angle (deg, acute) and the mechanical
    advantage on the pipe touched at s (1; empty where none is touched): the figure's traces."""
    from .mechanism import quality

    q = quality(hand, points)
    st = hand.state(q.s, sdot=1.0)  # at 1 m/s the angular rates are the velocity ratios dphi/ds
    return {"s": ("m", q.s), "phi1": ("deg", np.degrees(st.phi1)), "phi2": ("deg", np.degrees(st.phi2)),
            "dphi1_ds": ("rad/m", np.asarray(st.dphi1, dtype=float)),
            "dphi2_ds": ("rad/m", np.asarray(st.dphi2, dtype=float)),
            "transmission_angle": ("deg", q.transmission_angle), "mechanical_advantage": ("1", q.mechanical_advantage),
            "pipe_od": ("m", q.od)}


def quality_table(hands, points: int = POINTS) -> dict:
    """``hands --csv``: each hand's rows one after the other (a column ``hand``): s (m), the rod
    travel from the stroke start (m), the transmission angle (deg), the mechanical advantage (1) and
    the distance to the toggle point (m), the traces of ``hands --plot``."""
    from .mechanism import quality

    cols = {k: (u, []) for k, u in (("hand", ""), ("s", "m"), ("travel", "m"), ("transmission_angle", "deg"),
                                    ("mechanical_advantage", "1"), ("toggle_distance", "m"))}
    for h in hands:
        q = quality(h, points)
        n = len(q.s)
        for k, v in (("hand", [h.name] * n), ("s", q.s), ("travel", q.s - h.stroke[0]),
                     ("transmission_angle", q.transmission_angle), ("mechanical_advantage", q.mechanical_advantage),
                     ("toggle_distance", q.toggle_distance)):
            cols[k][1].extend(v)
    return cols


def sea_state_table(results, motion, height: float, duration: float | None = None, dt: float | None = None) -> dict:
    """``sea-state --csv``: over the motion's time grid (as ``sea-state --plot`` draws it) the
    vessel's roll and pitch (deg) and the slip margin of each reachable pipe (grip / load friction
    carries, 1: :meth:`pipeclamp.contact.vessel.SlipResult.margins`)."""
    samples = motion.sample(duration, dt)
    cols = {"t": ("s", samples["t"]), "roll": ("deg", np.degrees(samples["roll"])),
            "pitch": ("deg", np.degrees(samples["pitch"]))}
    for r in results:
        if r.reachable:
            cols[f"slip_margin[{r.pipe.name}]"] = ("1", r.margins(samples, height))
    return cols
