"""``pipeclamp hands``: the hands of a design, their loops, strokes, start angles, swings and the lowest
hydraulic natural frequency of their drives."""

from __future__ import annotations

import json
import math

import numpy as np

from ..design import load_design
from ..errors import printable
from .common import design_arg

NAME = "hands"


def add_parser(sub) -> None:
    h = sub.add_parser(NAME, help="list the hands of a design: loop, stroke (m), start angles (deg), swing (deg), lowest "
                                  "hydraulic natural frequency (Hz)")
    design_arg(h)
    h.add_argument("--json", action="store_true", help="print one JSON object")


def run(args) -> int:
    design = load_design(args.design)
    rows = []
    for h in design:
        sol = h.solve_loop(np.array(h.stroke))
        r = h.solve_loop(np.linspace(*h.stroke, 201)).dp1_ds
        w_h, s_h = h.lowest_natural_frequency()
        rows.append({
            "hand": h.name,
            "loop": h.loop.name,
            "stroke_m": list(h.stroke),
            "phi1_deg": [math.degrees(float(x)) for x in sol.p1],
            "phi2_deg": [math.degrees(float(x)) for x in sol.p2],
            "swing_deg": abs(math.degrees(float(sol.p1[1] - sol.p1[0]))),
            "dphi1_ds_rad_per_m": [float(r.min()), float(r.max())],
            "branch": h.branch,
            "natural_frequency_min_rad_s": w_h,
            "natural_frequency_min_Hz": w_h / (2 * math.pi),
            "natural_frequency_min_at_m": s_h,
        })
    if args.json:
        print(json.dumps({"design": design.source, "hands": rows}, indent=2))
        return 0
    print(f"design: {printable(design.source)}")
    print(f"{'hand':<12} {'loop':<6} {'stroke (m)':<18} {'phi1 (deg)':<18} {'swing (deg)':>11}  {'dphi1/ds (rad/m)':<18}"
          f" {'omega_h min (Hz)':>16}")
    for r in rows:
        print(
            f"{r['hand']:<12} {r['loop']:<6} {r['stroke_m'][0]:.4f} .. {r['stroke_m'][1]:<8.4f} "
            f"{r['phi1_deg'][0]:7.3f} .. {r['phi1_deg'][1]:<7.3f} {r['swing_deg']:11.3f}  "
            f"{r['dphi1_ds_rad_per_m'][0]:.3f} .. {r['dphi1_ds_rad_per_m'][1]:<9.3f}"
            f" {r['natural_frequency_min_Hz']:9.1f} at {r['natural_frequency_min_at_m']:.4f} m"
        )
    return 0
