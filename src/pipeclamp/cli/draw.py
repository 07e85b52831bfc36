"""``pipeclamp draw HAND``: the hand to scale at a stroke position (``--plot``), or moving over its stroke (``--animate``)."""

from __future__ import annotations

from ..errors import InputError
from .common import check_figure, design_arg, figure_arg, hand_arg, load_design

NAME = "draw"
#: What the command does (its line in ``pipeclamp --help``).
HELP = "a hand drawn to scale at a stroke position (both claws, links, cylinder, pipe), or animated over its stroke"


def add_parser(sub) -> None:
    c = sub.add_parser(NAME, help=HELP)
    hand_arg(c, "hand name")
    c.add_argument("--s", type=float, metavar="S", help="piston coordinate, m, within the stroke (default its start)")
    c.add_argument("--pipe", metavar="SIZE",
                   help="a pipe drawn at the hand's pipe centre: a catalogue name (e.g. 5in) or an outside diameter in m")
    figure_arg(c, "the drawing")
    c.add_argument("--dimensions", action="store_true", help="write the link lengths, s and the pipe's diameter on it")
    c.add_argument("--units", choices=("m", "mm"), default="m", help="length unit of the axes: m or mm")
    animation_args(c, "the hand moving over its stroke")
    c.add_argument("--duration", type=float, metavar="S",
                   help="with --animate: time of the stroke, s, at constant rod speed (default Table 1's extend time, "
                        "else 1 s)")
    design_arg(c)


def animation_args(c, what: str) -> None:
    """``--animate FILE`` (``what``), ``--speed``, ``--fps``, ``--animate-dpi``: the options of every animation."""
    from ..mechanism_view.animate import FPS

    c.add_argument("--animate", metavar="FILE",
                   help=f"write {what} to FILE (.gif by Pillow; .mp4 needs ffmpeg)")
    c.add_argument("--speed", type=float, default=1.0, metavar="X",
                   help="with --animate: playback speed, 1 (real time) or 0.1 (ten times slower), in (0, 100]")
    c.add_argument("--fps", type=int, default=FPS, metavar="N", help="with --animate: frames per second, 1 to 60")
    c.add_argument("--animate-dpi", type=int, metavar="N",
                   help="with --animate: resolution of the frames, dots per inch, 20 to 300 (default 60)")


def animate_runs(args, design, runs) -> None:
    """Write ``runs`` (simulate's or the drive's) as ``--animate FILE`` and name the file."""
    from ..mechanism_view.animate import animate_runs as _animate, run_series
    from .output import wrote

    series = [run_series(r) for r in runs]
    _animate(args.animate, [design.hand(x["hand"]) for x in series], series, pipe=getattr(args, "pipe", None),
             title="simulated run", **animation_kw(args))
    wrote(args.animate, args)


def check_animation_options(args, option: str = "--animate") -> None:
    """The animation's file name, speed, frames per second and resolution, before any work."""
    from ..mechanism_view.animate import check_animation_path, check_speed

    if getattr(args, "animate", None) is None:
        for dest in ("speed", "fps", "animate_dpi"):
            if dest in args.given:
                raise InputError(f"--{dest.replace('_', '-')}: only with {option} FILE")
        return
    check_animation_path(args.animate, option)
    check_speed(args.speed)
    if not 1 <= args.fps <= 60:
        raise InputError(f"--fps: must be a whole number from 1 to 60 frames per second, got {args.fps}")
    if args.animate_dpi is not None and not 20 <= args.animate_dpi <= 300:
        raise InputError(f"--animate-dpi: must be a whole number from 20 to 300 dots per inch, got {args.animate_dpi}")


def animation_kw(args) -> dict:
    from ..mechanism_view.animate import DPI

    return {"speed": args.speed, "fps": args.fps, "dpi": args.animate_dpi or DPI}


def run(args) -> int:
    from ..mechanism_view.figure import draw_hand
    from ..mechanism_view.pose import pose
    from .output import wrote

    check_figure(args)
    check_animation_options(args)
    if args.duration is not None and args.animate is None:
        raise InputError("--duration: only with --animate FILE")
    if args.duration is not None:
        from ..mechanism_view.animate import check_stroke_duration

        check_stroke_duration(args.duration, args.speed, args.fps)
    hand = load_design(args.design).hand(args.hand)
    ps = pose(hand, args.s, args.pipe)
    if args.pipe is not None:  # a pipe the open claws do not fit, or too small to reach: clamp's one line
        from ..contact.solve import contact

        contact(hand, args.pipe)
    if args.plot is not None:
        draw_hand(hand, args.s, args.pipe, path=args.plot, dimensions=args.dimensions, units=args.units, dpi=args.dpi)
        wrote(args.plot, args)
    if args.animate is not None:
        from ..mechanism_view.animate import animate_stroke

        animate_stroke(hand, args.animate, pipe=args.pipe, duration=args.duration, units=args.units,
                       **animation_kw(args))
        wrote(args.animate, args)
    if args.plot is None and args.animate is None:
        if args.dimensions or "units" in args.given:
            raise InputError("--dimensions, --units: only with --plot FILE or --animate FILE")
        print(f"hand {hand.name} at s = {ps.s:.6g} m (loop frame, m):")
        for name, j in ps.joints().items():
            print(f"  {name}: " + ", ".join(f"{k} ({x:.6f}, {y:.6f})" for k, (x, y) in j.items()))
        if ps.pipe_center is not None:
            print(f"  pipe centre ({ps.pipe_center[0]:.6f}, {ps.pipe_center[1]:.6f}), radius {ps.pipe_radius:.6f}")
    return 0
