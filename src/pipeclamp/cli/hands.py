"""``pipeclamp hands``: the hands of a design, their loops, strokes, start angles and swings, the lowest
hydraulic natural frequency of their drives, the mechanism's quality over the stroke (transmission
angle, mechanical advantage, toggle distance) and the pipe sizes each hand's claws reach."""

from __future__ import annotations

import math

from ..errors import printable
from .common import check_figure, design_arg, figure_arg, load_design, print_json

NAME = "hands"
#: What the command does (its line in ``pipeclamp --help``).
HELP = ('list the hands of a design: loop, stroke (m), start angles (deg), swing (deg), lowest hydraulic'
        ' natural frequency (Hz)')


def add_parser(sub) -> None:
    h = sub.add_parser(NAME, help=HELP)
    design_arg(h)
    h.add_argument("--json", action="store_true", help="print one JSON object")
    figure_arg(h, "the transmission angle, mechanical advantage and toggle distance over the stroke")
    h.add_argument("--csv", metavar="FILE",
                   help="write the same arrays to a CSV file (units in the header; one block of rows per hand)")


def run(args) -> int:
    import numpy as np

    from .output import hands_json, wrote

    check_figure(args)
    if args.csv is not None:
        from ..outdir import check_file

        check_file(args.csv, "--csv")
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
            **_quality_fields(h),
        })
    rows = [hands_json(r) for r in rows]
    if args.plot is not None:
        from ..contact.plots import quality_plot

        quality_plot(list(design), args.plot, dpi=args.dpi)
        wrote(args.plot, args)
    if args.csv is not None:
        from ..contact.tables import quality_table
        from ..csvio import write_table

        write_table(args.csv, quality_table(list(design)), "--csv")
        wrote(args.csv, args)
    if args.json:
        print_json({"design": design.source, "hands": rows}, indent=2)
        return 0
    print(f"design: {printable(design.source)}")
    wh = max(4, *(len(r["hand"]) for r in rows)) + 1  # columns as wide as the longest name
    wl = max(4, *(len(r["loop"]) for r in rows)) + 1
    print(f"{'hand':<{wh}} {'loop':<{wl}} {'stroke (m)':<18} {'phi1 (deg)':<18} {'swing (deg)':>11}  "
          f"{'dphi1/ds (rad/m)':<18} {'omega_h min (Hz)':>16}")
    for r in rows:
        print(
            f"{r['hand']:<{wh}} {r['loop']:<{wl}} {r['stroke_m'][0]:.4f} .. {r['stroke_m'][1]:<8.4f} "
            f"{r['phi1_deg'][0]:7.3f} .. {r['phi1_deg'][1]:<7.3f} {r['swing_deg']:11.3f}  "
            f"{r['dphi1_ds_rad_per_m'][0]:.3f} .. {r['dphi1_ds_rad_per_m'][1]:<9.3f}"
            f" {r['natural_frequency_min_Hz']:9.1f} at {r['natural_frequency_min_at_m']:.4f} m"
        )
    print()
    print("mechanism quality over the stroke (transmission angle: the acute angle between arm and coupler, 90 deg best;")
    print("mechanical advantage:", end=" ")
    print("clamp force of both claws / cylinder force on the pipe touched at s; toggle: rod travel to the dead point)")
    print(f"{'hand':<{wh}} {'claw':<8} {'transmission (deg)':<19} {'mech. advantage':<16} {'toggle (mm)':<16} "
          f"{'reach: outside diameter (m)':<28} pipes")
    for r in rows:
        ta = r["transmission_angle_deg_range"]
        ma = r["mechanical_advantage_range"]
        tg = r["toggle_distance_m_range"]
        reach = r["reach"]
        print(
            f"{r['hand']:<{wh}} {(r['claw'] or {}).get('kind', '-'):<8} {ta[0]:6.2f} .. {ta[1]:<9.2f} "
            + (f"{ma[0]:.4f} .. {ma[1]:<6.4f} " if ma else f"{'-':<16} ")
            + (f"{tg[0] * 1e3:6.2f} .. {tg[1] * 1e3:<6.2f} " if tg else f"{'-':<16} ")
            + (f"{reach['od_min_m']:.4f} .. {reach['od_max_m']:<18.4f} {_span(reach['pipes'])}" if reach
               else "no claw: no contact features")
        )
    return 0


def _span(names) -> str:
    return f"{names[0]} .. {names[-1]}" if names else "none of the catalogue"


def _quality_fields(h) -> dict:
    from ..contact import quality

    q = quality(h, 41).as_dict()
    tg = [x for x in q["toggle_distance_m"] if x is not None]
    out = {
        "claw": None if h.claw is None else h.claw.to_table(),
        "pipe_center_m": None if h.pipe_center is None else list(h.pipe_center),
        "transmission_angle_deg_range": q["transmission_angle_range_deg"],
        "mechanical_advantage_range": q["mechanical_advantage_range"],
        "toggle_distance_m_range": [min(tg), max(tg)] if tg else None,
        "toggle": q["toggle"],
        "reach": None if h.claw is None else h.reach().as_dict(),
        "quality": {k: q[k] for k in ("s", "transmission_angle_deg", "mechanical_advantage", "od_m", "toggle_distance_m")},
    }
    return out
