"""``pipeclamp clamp``: contact stroke and static clamping force of a hand on a pipe; ``--plot`` (``--chart``):
the figure of one pipe (with HAND and --pipe) or the chart against pipe size."""

from __future__ import annotations

import math

from ..errors import InputError
from .common import check_figure, design_arg, figure_arg, load_design, print_json
from .common import option as spelt

NAME = "clamp"
#: What the command does (its line in ``pipeclamp --help``).
HELP = "where a hand's claws touch a pipe and the static clamping force there"


def add_parser(sub) -> None:
    c = sub.add_parser(NAME, help=HELP)
    c.add_argument("hand", nargs="?", help="hand name (with --plot: only this hand)")
    c.add_argument("--pipe", metavar="SIZE",
                   help="pipe: a catalogue name (2-3/8in ... 6-5/8in, e.g. 5in, 3-1/2in) or an outside diameter in m")
    g = c.add_mutually_exclusive_group()
    g.add_argument("--pressure", type=float, metavar="PA",
                   help="supply pressure on the bore, Pa (default: the hand's supply's, its compensator_pressure if "
                        "it sets one, else the design's supply_pressure; the return pressure acts on the annulus)")
    g.add_argument("--force", type=float, metavar="N", help="cylinder force, N, > 0 (the claws close as the rod extends)")
    c.add_argument("--friction", action="store_true",
                   help="with joint friction (the multibody model's law at the design's static coefficient, resisting "
                        "the closing): reports how much of the clamping force it takes")
    c.add_argument("--seated", action="store_true",
                   help="the pipe's centre free along the hand's symmetry line (a V-block claw): it settles onto both "
                        "faces of each V, at the stroke s (m) where they both touch; reports its shift from "
                        "pipe_center along the line (mm in text, pipe_shift_m in JSON); default: the centre held at "
                        "pipe_center")
    c.add_argument("--stand-length", type=float, default=28.0, metavar="M",
                   help="length of the stand whose weight the grip holds, m, 0.5 to 60 (default 28: a triple stand)")
    c.add_argument("--safety-factor", type=float, default=2.0, metavar="X",
                   help="holding safety factor for the pressure it needs (default 2)")
    figure_arg(c, "a figure: with HAND and --pipe, that pipe's clamping force against the supply pressure and the "
                  "mechanical advantage over the stroke; otherwise the clamping force and contact stroke against pipe "
                  "size for the hands")
    c.add_argument("--chart", metavar="FILE", help="the same as --plot (the old spelling)")
    c.add_argument("--json", action="store_true",
                   help="print one JSON object (SI units, each number's key ending in its unit: clamp_force_N, "
                        "pressure_Pa, transmission_angle_deg, ...; schema pipeclamp/schemas/clamp.schema.json)")
    design_arg(c)


def run(args) -> int:
    from .output import MPa, clamp_json, kN, wrote

    if args.plot is not None and args.chart is not None:
        raise InputError("--chart: the old spelling of --plot; give one of them")
    option = "--chart" if args.chart is not None else "--plot"  # the spelling the user typed, in every message
    check_figure(args, option)
    figure = args.plot if option == "--plot" else args.chart
    if figure is not None and args.pipe is None:
        # the chart alone: the options of one clamp on one pipe do nothing there
        for dest in ("force", "friction", "seated", "stand_length", "safety_factor", "json"):
            if dest in args.given:
                name = spelt(dest)
                raise InputError(f"{name}: has no effect with {option} FILE alone (it sets one clamp on one pipe: give "
                                 f"--pipe SIZE too, or leave {name} out)")
    design = load_design(args.design)
    if figure is not None and args.hand and args.pipe is not None:  # one pipe: the single-pipe figure
        from ..contact.plots import clamp_pipe_plot

        if args.seated:
            raise InputError(f"--seated: not with {option} FILE (the figure holds the pipe's centre at pipe_center; "
                             "leave --seated out, or the figure)")
        if "force" in args.given:
            raise InputError(f"--force: not with {option} FILE (the figure of one pipe is drawn against the supply "
                             "pressure: give --pressure PA, or leave --force out)")

        clamp_pipe_plot(design.hand(args.hand), args.pipe, figure, pressure=args.pressure, stand_length=args.stand_length,
                        safety_factor=args.safety_factor, friction=args.friction, dpi=args.dpi, option=option)
        wrote(figure, args)
    elif figure is not None:
        from ..contact.plots import clamp_chart

        hands = [design.hand(args.hand)] if args.hand else [h for h in design if h.claw is not None]
        if not hands:
            raise InputError(f"{option}: no hand of the design has a claw: no contact features")
        clamp_chart(hands, figure, pressure=args.pressure, dpi=args.dpi)
        wrote(figure, args)
        if args.pipe is None:
            return 0
    if not args.hand or args.pipe is None:
        raise InputError(f"clamp: give HAND and --pipe SIZE (or {option} FILE.png)")
    hand = design.hand(args.hand)
    cl = hand.clamp(args.pipe, pressure=args.pressure, force=args.force, friction=args.friction,
                    seated=args.seated)
    if cl.contact.pipe.mass_per_length is None:  # a diameter, not a catalogue size: no weight to hold
        for dest in ("stand_length", "safety_factor"):
            if dest in args.given:
                raise InputError(f"{spelt(dest)}: has no effect with a pipe outside the catalogue (its weight is "
                                 "unknown); give a catalogue size such as 5in")
    hold = cl.holding(args.stand_length, args.safety_factor)
    out = clamp_json({**cl.as_dict(), **hold})
    out["pressure_source"] = _pressure_source(hand, args)
    if args.json:
        print_json(out)
        return 0
    c = cl.contact
    print(f"hand {hand.name} ({hand.claw.kind} claw), pipe {c.pipe.name} (outside diameter {c.pipe.od:.6g} m), "
          f"design {design.source}")
    tog = "" if cl.toggle_distance is None else f", {cl.toggle_distance * 1e3:.4g} mm of rod travel before the toggle point"
    print(f"  contact at s = {c.s_contact:.6f} m (phi1 = {math.degrees(c.phi1_contact):.4f} deg, "
          f"{c.stroke_left * 1e3:.4g} mm before the stroke end), transmission angle "
          f"{math.degrees(c.transmission_angle):.2f} deg{tog}")
    if cl.seated:
        print(f"  pipe seated on both faces of each V-block, its centre free along the symmetry line: shifted "
              f"{round(cl.pipe_shift, 9) * 1e3 + 0.0:.4g} mm from pipe_center (positive in the rod pin's direction of "
              "motion)")  # to the nanometre: a V designed to seat at pipe_center is off by its apex's rounding (1e-10 m)
    for w in c.warnings:
        print(f"  warning: {w}")
    if cl.pressure is not None:
        ret = hand.hydraulics.return_pressure if hand.hydraulics else 0.0
        src = {"--pressure": "--pressure", "supply_pressure": "the design's supply_pressure",
               "compensator_pressure": "its supply's compensator_pressure"}[out["pressure_source"]]
        print(f"  cylinder force {kN(cl.force)} ({MPa(cl.pressure)} on the bore, {src}; return {MPa(ret)} on the "
              "annulus)")
    else:
        print(f"  cylinder force {kN(cl.force)}")
    faces = []
    for k, (n, f) in enumerate(zip(cl.normal_forces[0], c.faces)):
        faces.append(f"face {k + 1} {kN(n)}" if f["active"] else f"face {k + 1} not in contact (gap {f['gap'] * 1e3:.4g} mm)")
    print(f"  normal force per claw: {', '.join(faces)}")
    print(f"  clamping force {kN(cl.clamp_force)} (both claws), mechanical advantage {cl.mechanical_advantage:.4g}"
          + (f"; joint friction takes {100 * cl.friction_reduction:.2f} % of it" if cl.joint_friction else ""))
    ne = out["clamp_force_newton_euler_N"]
    print(f"  Newton-Euler check: {kN(ne)} (relative difference {abs(ne - cl.clamp_force) / cl.clamp_force:.1e})")
    print(f"  grip (friction {cl.grip_friction:g}): axial {kN(cl.hold_axial)}, torsional {cl.hold_torque:.4g} N*m"
          + (" (rollers roll: no torsional grip)" if not hand.claw.grips_torsion else ""))
    if out["pipe_weight_N"] is not None:
        print(f"  against the weight of a {out['stand_length_m']:g} m stand ({kN(out['pipe_weight_N'])}): slip margin "
              f"{out['slip_margin']:.4g}; a margin of {out['required_margin']:g} needs "
              f"{MPa(out['required_pressure_Pa'])}"
              + ("" if out["within_supply"] in (None, True) else
                 "  (above the supply)" if out["within_relief"] else "  (above the relief pressure: out of reach)"))
    held = "zero by construction: the seated pipe is free along the line" if cl.seated else "taken by what holds its centre"
    print(f"  resultant on the pipe along the symmetry line: {kN(cl.line_force)} ({held})")
    print("  joint reactions per claw: " + ", ".join(f"{k} {kN(v)}" for k, v in cl.reactions.items()))
    print(f"  the pipe's reaction on each arm: moment M = {cl.arm_moment:.4g} N*m (as in Eq. 9, a generalized force -M on "
          "phi1)")
    return 0


def _pressure_source(hand, args) -> str | None:
    """Which pressure is on the bore: "--pressure", the hand's supply's "compensator_pressure" or the
    design's "supply_pressure"; None with --force."""
    if args.force is not None:
        return None
    if args.pressure is not None:
        return "--pressure"
    from ..supply.model import pressure_source

    return pressure_source(hand)
