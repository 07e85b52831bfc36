"""``pipeclamp linearize``: the drive's linear state-space model about a steady operating point."""

from __future__ import annotations

import argparse
import math

from .common import MOMENT_HELP, check_figure, design_arg, figure_arg, load_design, print_json

NAME = "linearize"
#: What the command does (its line in ``pipeclamp --help``).
HELP = "the drive's linear state-space model (A, B, C, D), poles, zeros and natural frequency at one operating point"


def add_parser(sub) -> None:
    p = sub.add_parser(NAME, help=HELP)
    p.add_argument("hand", help="hand name: master, positioning, adjusting, or another hand of the design")
    p.add_argument("--s", type=float, required=True, metavar="S", help="piston-rod coordinate s, m (within the stroke)")
    p.add_argument("--sdot", type=float, default=0.0, metavar="V",
                   help="steady piston-rod speed, m/s (default 0: at rest); the valve command is found")
    p.add_argument("--command", dest="valve_command", type=float, default=None, metavar="U",
                   help="valve command, 1 in [-1, 1], instead of --sdot: its steady speed is found")
    p.add_argument("--moment", type=float, default=0.0, metavar="NM", help=MOMENT_HELP)
    p.add_argument("--tilt-deg", type=float, default=0.0, metavar="DEG",
                   help="deck heel, deg, within (-45, 45): the links' weight in the hands' plane (gravity along the loop "
                        "frame's -x, docs/gravity.md) in the operating point and in A (default 0: level)")
    p.add_argument("--drive", choices=("valve", "force"), default="valve",
                   help="valve: the hydraulic drive (default); force: the equivalent model with the cylinder force "
                        "(N) as input")
    figure_arg(p, "the frequency response from the valve command to the rod position and the bore pressure "
                  "(magnitude dB, phase deg, frequency Hz; --bode FILE: the same)")
    p.add_argument("--bode", metavar="FILE", help=argparse.SUPPRESS)  # the first spelling of --plot
    design_arg(p)
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units)")


def run(args) -> int:
    from ..drive.linearize import bode_figure
    from ..errors import InputError
    from .output import wrote

    design = load_design(args.design)
    hand = design.hand(args.hand)
    figure = "--plot"  # the option as the user typed it
    if args.bode is not None:
        if args.plot is not None:
            raise InputError("--bode: the first spelling of --plot; give one of them")
        figure, args.plot = "--bode", args.bode
    check_figure(args, figure)
    if args.plot is not None and args.drive != "valve":
        raise InputError(f"{figure}: the frequency response from the valve command needs --drive valve")
    m = hand.linearize(args.s, sdot=args.sdot, command=args.valve_command, moment=args.moment, drive=args.drive,
                       tilt_deg=args.tilt_deg)
    if args.plot is not None:
        bode_figure(m, args.plot, dpi=args.dpi)
        wrote(args.plot, args)
    if args.json:
        print_json(m.as_dict())
        return 0
    print(f"hand {hand.name}: the {m.drive} drive linearized at s = {m.x0[0]:.6g} m, sdot = {m.x0[1]:.6g} m/s"
          + (f", valve command {m.u0[0]:.4g}" if m.drive == "valve" else f", force {m.u0[0] / 1e3:.4g} kN"))
    print("  states: " + ", ".join(f"{n} ({u})" for n, u in m.states))
    print("  inputs: " + ", ".join(f"{n} ({u})" for n, u in m.inputs) + "; outputs: "
          + ", ".join(f"{n} ({u})" for n, u in m.outputs))
    print("  poles, 1/s: " + ", ".join(_complex(z) for z in m.poles))
    if m.omega_h is not None:
        print(f"  hydraulic natural frequency {m.omega_h / (2 * math.pi):.5g} Hz ({m.omega_h:.5g} rad/s), damping "
              f"ratio {m.zeta:.4g}; the formula omega_h(s) gives {m.omega_h_formula / (2 * math.pi):.5g} Hz")
    elif m.omega_h_formula is not None:
        print(f"  no oscillating hydraulic pole pair here (the formula omega_h(s) gives "
              f"{m.omega_h_formula / (2 * math.pi):.5g} Hz)")
    for n in m.notes:
        print(f"  note: {n}")
    return 0


def _complex(z) -> str:
    """A pole as text: ``-12.3+45.6j``, a real one without its zero imaginary part, and no ``-0``."""
    re_, im = float(z.real) + 0.0, float(z.imag) + 0.0  # + 0.0 turns -0.0 into 0.0
    return f"{re_:.5g}" if im == 0 else f"{re_:.5g}{im:+.5g}j"
