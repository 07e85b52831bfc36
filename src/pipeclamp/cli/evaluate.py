"""``pipeclamp eval``: kinematics and cylinder force of one hand at one piston state."""

from __future__ import annotations

import math

from ..errors import printable
from ..errors import InputError
from .common import MOMENT_HELP, check_figure, check_rules, design_arg, figure_arg, load_design, print_json
from .common import option as spelt

#: Options that only some combinations use: (option, when it applies, what it needs).
RULES = (("no_friction", lambda a: a.model == "multibody", "--model multibody"),)

NAME = "eval"
#: What the command does (its line in ``pipeclamp --help``).
HELP = 'kinematics and cylinder force of one hand at one piston state'


def add_parser(sub) -> None:
    e = sub.add_parser(NAME, help=HELP)
    e.add_argument("hand", help="hand name: master, positioning, adjusting, or another hand of the design")
    e.add_argument("--s", type=float, metavar="S",
                   help="piston-rod coordinate s, m (within the hand's stroke; required unless --plot: with it, marked "
                        "on the figure)")
    e.add_argument("--sdot", type=float, default=0.0, metavar="V", help="piston-rod speed ds/dt, m/s (default 0)")
    e.add_argument("--sddot", type=float, default=0.0, metavar="A", help="piston-rod acceleration, m/s^2 (default 0)")
    e.add_argument("--moment", type=float, default=0.0, metavar="NM", help=MOMENT_HELP)
    e.add_argument("--model", choices=("equivalent", "multibody"), default="equivalent",
                   help="dynamic model: the paper's equivalent model (default) or the multibody model with joint "
                        "reactions (N, per claw) and friction power (W)")
    e.add_argument("--no-friction", action="store_true", help="multibody model without joint friction")
    e.add_argument("--tilt-deg", type=float, default=0.0, metavar="DEG",
                   help="deck heel, deg, within (-45, 45): the links' weight in the hands' plane, gravity along the "
                        "loop frame's -x (docs/gravity.md), changes the force (default 0: level)")
    design_arg(e)
    e.add_argument("--json", action="store_true", help="print one JSON object (SI units, angles in rad)")
    figure_arg(e, "the hand over its stroke against s: arm and coupler angles, velocity ratios dphi/ds, the transmission "
                  "angle (acute, 0-90 deg) and the mechanical advantage")
    e.add_argument("--csv", metavar="FILE",
                   help="write the arrays over the stroke to a CSV file (units in the header): s, the arm and coupler "
                        "angles, the velocity ratios, the transmission angle, the mechanical advantage")


def run(args) -> int:
    from ..model import check_inputs
    from ..state import FIELDS, STATE_FIELDS

    check_rules(args, RULES)
    check_figure(args)
    if args.csv is not None:
        from ..outdir import check_file

        check_file(args.csv, "--csv")
    if args.s is None:
        if args.plot is None and args.csv is None:
            raise InputError("eval: give --s S (m, the piston-rod coordinate), or --plot FILE or --csv FILE for the "
                             "whole stroke")
        for dest in ("sdot", "sddot", "moment", "model", "no_friction", "tilt_deg", "json"):
            if dest in args.given:
                name = spelt(dest)
                raise InputError(f"{name}: has no effect with --plot/--csv FILE alone (it sets one state: give --s S too, "
                                 f"or leave {name} out)")
    design = load_design(args.design)
    hand = design.hand(args.hand)
    if args.s is not None:
        check_inputs(hand, args.s, args.sdot, args.sddot, args.moment)  # before any code is compiled or derived
    if args.plot is not None:
        from ..contact.plots import stroke_plot
        from .output import wrote

        stroke_plot(hand, args.plot, s_mark=args.s, dpi=args.dpi)
        wrote(args.plot, args)
    if args.csv is not None:
        from ..contact.tables import stroke_table
        from ..csvio import write_table
        from .output import wrote

        write_table(args.csv, stroke_table(hand), "--csv")
        wrote(args.csv, args)
    if args.s is None:
        return 0
    st = hand.state(args.s, sdot=args.sdot, sddot=args.sddot, moment=args.moment, model=args.model,
                    friction=not args.no_friction, tilt_deg=args.tilt_deg)
    out = st.as_dict()
    if args.json:
        print_json(out)
        return 0
    print(f"hand {hand.name} (loop {hand.loop.name}), design {printable(design.source)}")
    meaning = {name: FIELDS[name][1] for name in STATE_FIELDS}
    if args.tilt_deg:  # the heel is in the force only: the paper's F stays the level deck's
        meaning["force"] += f", deck heel {args.tilt_deg:g} deg included"
        meaning["force_paper"] += ", on a level deck (the heel is in force only)"
    for name, unit in STATE_FIELDS.items():
        v = out[name]
        extra = f"  ({math.degrees(v):.4f} deg)" if unit == "rad" else ""
        print(f"  {name:<12} {v:>16.9g} {unit:<8} {meaning[name]}{extra}")
    if "reactions" in out:
        print(f"  reactions per claw, N ({'with' if not args.no_friction else 'without'} joint friction):")
        for k, v in out["reactions"].items():
            print(f"    {k:<12} {v:>14.9g} N")
        print(f"  {'friction_power':<12} {out['friction_power']:>16.9g} W        power of the joint friction, whole hand")
    return 0
