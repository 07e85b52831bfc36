"""``pipeclamp sea-state``: slip margins of a hand's grip as the vessel moves, per pipe size."""

from __future__ import annotations

from .. import pipes as _pipes
from ..errors import InputError
from .common import EXIT_INFEASIBLE, EXIT_OK, check_figure, design_arg, figure_arg, hand_arg, load_design, print_json

NAME = "sea-state"
#: What the command does (its line in ``pipeclamp --help``).
HELP = ('slip margins of the grip as the vessel rolls, pitches and heaves, and the pressure a margin '
        'needs, per pipe size')


def add_parser(sub) -> None:
    from ..contact import vessel as V

    s = sub.add_parser(NAME, help=HELP)
    hand_arg(s, "the hand that holds the pipe", default="master")
    s.add_argument("--roll-deg", type=float, metavar="A", help="roll amplitude, deg (athwartships)")
    s.add_argument("--roll-period", type=float, metavar="T", help="roll period, s")
    s.add_argument("--pitch-deg", type=float, metavar="A", help="pitch amplitude, deg")
    s.add_argument("--pitch-period", type=float, metavar="T", help="pitch period, s")
    s.add_argument("--heave-m", type=float, metavar="A", help="heave amplitude, m")
    s.add_argument("--heave-period", type=float, metavar="T", help="heave period, s")
    s.add_argument("--motion-csv", metavar="FILE",
                   help="the motion as a time series: CSV columns t (s) and any of roll_deg, pitch_deg, heave_m")
    s.add_argument("--static-tilt-deg", type=float, default=V.STATIC_TILT_DEG, metavar="DEG",
                   help="static heel of the static condition, deg, within (-45, 45): splits the stand's weight into the axial and the "
                        "in-plane load (along the loop frame's -x, docs/gravity.md); the claws' faces carry the "
                        "in-plane load by their normal forces as the geometry allows (a face lifts off rather than "
                        "pull), friction the axial load, so the static margin depends on it "
                        f"(default {V.STATIC_TILT_DEG:g})")
    s.add_argument("--height", type=float, default=V.DEFAULT_HEIGHT, metavar="M",
                   help="height of the pipe's centre of mass above the vessel's roll and pitch axes, m, within "
                        f"+-{V.MAX_HEIGHT:g} (default {V.DEFAULT_HEIGHT:g})")
    s.add_argument("--stand-length", type=float, default=_pipes.STAND_LENGTH, metavar="M",
                   help=f"stand length, m, {_pipes.STAND_LENGTH_RANGE[0]:g} to {_pipes.STAND_LENGTH_RANGE[1]:g} "
                        f"(default {_pipes.STAND_LENGTH:g}: a triple stand)")
    s.add_argument("--pressure", type=float, metavar="PA", help="supply pressure, Pa (default: the design's)")
    s.add_argument("--margin", type=float, default=V.DEFAULT_MARGIN, metavar="X",
                   help=f"required slip margin for the pressure reported, > 0 and at most {V.MAX_MARGIN:g} "
                        f"(default {V.DEFAULT_MARGIN:g})")
    s.add_argument("--duration", type=float, metavar="S",
                   help="time span of a harmonic motion, s (default: one period of the longest; not with --motion-csv)")
    s.add_argument("--friction", action="store_true", help="with joint friction in the clamp")
    g = s.add_mutually_exclusive_group()
    g.add_argument("--pipe", metavar="SIZE", help="one catalogue size, e.g. 5in (default: every catalogue size)")
    g.add_argument("--pipes", metavar="SIZES", help="several sizes, comma-separated, e.g. 5in,3-1/2in (as sweep takes them)")
    g.add_argument("--all-pipes", action="store_true", help="every catalogue size (the default)")
    s.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    figure_arg(s, "the slip margin of each pipe over the motion's time span (a roll cycle by default) and the vessel's "
                  "roll and pitch")
    s.add_argument("--csv", metavar="FILE",
                   help="write the same time series to a CSV file (units in the header): t, roll, pitch, the slip "
                        "margin of each reachable pipe")
    design_arg(s)


def run(args) -> int:
    from ..contact import vessel as V

    check_figure(args)
    if args.csv is not None:
        from ..outdir import check_file

        check_file(args.csv, "--csv")
    design = load_design(args.design)
    hand = design.hand(args.hand)
    harmonic = (args.roll_deg, args.roll_period, args.pitch_deg, args.pitch_period, args.heave_m, args.heave_period)
    if args.motion_csv:
        if any(x is not None for x in harmonic):
            raise InputError("--motion-csv: not with --roll-*, --pitch-*, --heave-* (give one or the other)")
        if args.duration is not None:
            raise InputError("--duration: has no effect with --motion-csv (the file's times set the time span)")
        motion = V.VesselMotion.from_csv(args.motion_csv)
    else:
        motion = V.VesselMotion.harmonic(*harmonic)
    if args.pipes is not None:
        pipes = [p.strip() for p in args.pipes.split(",") if p.strip()]
        if not pipes:
            raise InputError("--pipes: give one size or more, comma-separated (e.g. 5in,3-1/2in)")
    else:
        pipes = [args.pipe] if args.pipe else _pipes.names()
    res = V.slip_margins(hand, pipes, motion, args.pressure, args.height, args.stand_length, args.static_tilt_deg,
                         args.margin, args.friction, args.duration)
    ok = [r for r in res if r.reachable]
    status = EXIT_OK if ok or not args.pipe else EXIT_INFEASIBLE
    sup = args.pressure if args.pressure is not None else design.hydraulics.supply_pressure
    if args.plot is not None:
        from ..contact.plots import sea_state_plot
        from .output import wrote

        sea_state_plot(hand, res, motion, args.height, args.margin, args.plot, duration=args.duration, dpi=args.dpi)
        wrote(args.plot, args)
    if args.csv is not None:
        from ..contact.tables import sea_state_table
        from ..csvio import write_table
        from .output import wrote

        write_table(args.csv, sea_state_table(res, motion, args.height, args.duration), "--csv")
        wrote(args.csv, args)
    if args.json:
        from .output import sea_state_json

        print_json(sea_state_json({"hand": hand.name, "motion": motion.describe(), "static_tilt_deg": args.static_tilt_deg,
                                   "height": args.height, "stand_length": args.stand_length, "margin": args.margin,
                                   "pressure": sup}, res))
        if status != EXIT_OK:  # the JSON on standard output, the one line on standard error, as optimize --json
            print(f"pipeclamp: infeasible: {res[0].message}", file=__import__("sys").stderr)
        return status
    from .output import MPa, kN

    print(f"hand {hand.name} at {MPa(sup)}; motion: {motion.describe()}; static heel {args.static_tilt_deg:g} deg")
    print(f"stand {args.stand_length:g} m, centre of mass {args.height:g} m above the roll/pitch axes; in the heel "
          "and in motion the faces' normal forces carry the in-plane load, friction the axial load and the rest")
    print(f"{'pipe':<9} {'weight':>10} {'grip':>10} {'static':>7} {'dynamic':>8} {'at t (s)':>9} "
          f"{'to friction':>11} {'p for margin %g' % args.margin:>16}")
    for r in res:
        if not r.reachable:
            print(f"{r.pipe.name:<9} out of reach: {r.message}")
            continue
        d = r.dynamic
        flag = "" if r.within_supply in (None, True) else \
            "  (above the supply)" if r.within_relief in (None, True) else "  (above the relief pressure: out of reach)"
        print(f"{r.pipe.name:<9} {kN(r.mass * _pipes.GRAVITY):>10} {kN(r.capacity):>10} {r.static['margin']:7.3f} "
              f"{d['min_margin']:8.3f} {d['time']:9.4g} {kN(d['demand']):>11} {MPa(r.required_pressure):>16}{flag}")
        if r.message:
            print(f"  warning: {r.message}")
    if status != EXIT_OK:
        print(f"pipeclamp: infeasible: {res[0].message}", file=__import__("sys").stderr)
    return status
