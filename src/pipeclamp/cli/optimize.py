"""``pipeclamp optimize``: an optimal piston move of one hand, or the clamping sequence."""

from __future__ import annotations

import sys

from ..errors import InputError
from ..progress import working
from .common import (
    EXIT_INFEASIBLE, EXIT_OK, EXIT_SOLVER, MOMENT_HELP, check_figure, check_rules, design_arg, figure_arg, load_design,
    pipe_arg, print_json,
)

_ONE = "one HAND (not --sequence)"
#: Options that only some combinations use: (option, when it applies, what it needs).
RULES = (
    ("no_friction", lambda a: a.model == "multibody", "--model multibody"),
    ("weights", lambda a: a.objective == "mix", "--objective mix"),
    ("duration", lambda a: a.objective in ("energy", "jerk", "mix"), "--objective energy, jerk or mix"),
    ("overlap", lambda a: a.sequence and not a.in_step, "--sequence (not with --in-step)"),
    ("in_step", lambda a: a.sequence, "--sequence"),
    ("s_from", lambda a: not a.sequence, _ONE),
    ("csv", lambda a: not a.sequence, _ONE),
    ("s_to", lambda a: not a.sequence, _ONE),
    ("method", lambda a: a.objective == "time" and a.model == "equivalent",
     "--objective time on the equivalent model (where the compiled planner applies)"),
    ("pressure_max", lambda a: a.model == "hydraulic", "--model hydraulic"),
    ("force_max", lambda a: a.model != "hydraulic", "--model equivalent or multibody (hydraulic: --pressure-max)"),
    ("force_min", lambda a: a.model != "hydraulic", "--model equivalent or multibody (hydraulic: --pressure-max)"),
    ("jerk_max", lambda a: a.model != "hydraulic", "--model equivalent or multibody"),
    ("sample_dt", lambda a: not a.sequence, _ONE),
)

NAME = "optimize"
#: What the command does (its line in ``pipeclamp --help``).
HELP = 'an optimal piston move of one hand under force, flow and motion limits'


def add_parser(sub) -> None:
    o = sub.add_parser(NAME, help=HELP)
    o.add_argument("hand", nargs="?", help="hand name (or --sequence)")
    o.add_argument("--sequence", action="store_true",
                   help="the clamping sequence in the paper's order: adjusting, positioning, master, each closing in its minimum time")
    o.add_argument("--overlap", type=float, default=0.0, metavar="S",
                   help="with --sequence: how long each hand may start before the one before finishes, s (default 0)")
    o.add_argument("--in-step", action="store_true",
                   help="with --sequence: the hands move together from t = 0 s and end at the same instant, each "
                        "time-scaled to the slowest within its own limits (pipeclamp.optimize.synchronized)")
    o.add_argument("--model", choices=("equivalent", "multibody", "hydraulic"), default="equivalent",
                   help="dynamic model of the force limits (multibody: with joint friction; hydraulic: minimum time "
                        "with the valve's full opening, its spool's rate and the chamber pressures as the limits)")
    o.add_argument("--pressure-max", type=float, metavar="PA",
                   help="with --model hydraulic: highest chamber pressure, Pa, from the supply to the relief pressure "
                        "(default: the relief pressure)")
    o.add_argument("--no-friction", action="store_true", help="multibody model without joint friction")
    o.add_argument("--objective", choices=("time", "energy", "jerk", "mix"), default="time",
                   help="what to minimize: time (the move's duration), energy (the hydraulic energy, integral of "
                        "F*sdot where positive, J), jerk (integral of jerk^2, m^2/s^5), or mix (--weights); energy and "
                        "jerk need --duration")
    o.add_argument("--weights", metavar="TERM=W,...",
                   help="with --objective mix: weights of the terms time, energy, jerk, each scaled by its size on the "
                        "minimum-time move, e.g. time=1,jerk=0.01")
    o.add_argument("--duration", type=float, metavar="S", help="duration of the move for energy and jerk, s")
    o.add_argument("--jerk-max", type=float, metavar="M_S3", help="jerk limit, m/s^3 (default: none)")
    o.add_argument("--from", dest="s_from", type=float, metavar="S0", help="start, m (default: the stroke start)")
    o.add_argument("--to", dest="s_to", type=float, metavar="S1", help="end, m (default: the stroke end)")
    o.add_argument("--force-max", type=float, metavar="N", help="extending force limit, N (default: supply pressure x bore area)")
    o.add_argument("--force-min", type=float, metavar="N",
                   help="retracting force limit, N, negative (default: -supply pressure x annulus area)")
    o.add_argument("--speed-max", type=float, metavar="M_S", help="extending speed limit, m/s (default: pump flow / bore area)")
    o.add_argument("--speed-min", type=float, metavar="M_S",
                   help="retracting speed limit, m/s, negative (default: -pump flow / annulus area)")
    o.add_argument("--accel-max", type=float, metavar="M_S2", help="acceleration limit, m/s^2 (default: none)")
    o.add_argument("--moment", type=float, default=0.0, metavar="NM", help=MOMENT_HELP)
    o.add_argument("--tilt-deg", type=float, default=0.0, metavar="DEG",
                   help="deck heel, deg, within (-45, 45): the links' weight in the hands' plane (gravity along the loop "
                        "frame's -x, docs/gravity.md): equivalent and hydraulic models as a moment table on phi1 (by IPOPT, "
                        "not --method reachability), multibody in every link's equations (default 0: level)")
    pipe_arg(o, "the move ends where the claws touch it (from the stroke start unless --from; not with --to)")
    o.add_argument("--end-arm-speed", type=float, metavar="RAD_S",
                   help="end the move with the arm turning at most this fast, rad/s (a gentle contact), instead of at rest")
    o.add_argument("--intervals", type=int, default=100, metavar="N", help="intervals over the stroke (default 100)")
    o.add_argument("--method", choices=("auto", "reachability", "ipopt"), default="auto",
                   help="minimum time of the equivalent model: reachability (the compiled planner, the default where "
                        "the C library is available), or ipopt (the cross-check)")
    o.add_argument("--json", action="store_true", help="print the result as one JSON object")
    o.add_argument("--csv", metavar="FILE", help="write the move's nodes to FILE: t (s), s (m), sdot (m/s), sddot "
                                               "(m/s^2), the jerk of the interval from the node (m/s^3), force (N)")
    o.add_argument("--sample-dt", type=float, metavar="DT",
                   help="the move on a uniform time grid of step DT, s (a control loop's period): t, s, sdot, sddot, "
                        "jerk and the model's force at each instant, exact on the move's pieces; in the JSON "
                        "('samples'), and written by --csv instead of the nodes")
    figure_arg(o, "the move's figures (simulated on a 10x finer grid, every limit drawn and marked where it binds)")
    from .draw import animation_args

    animation_args(o, "the mechanism moving through the optimal move, the cylinder force beside the time stamp")
    design_arg(o)


def _status_code(status: str) -> int:
    return {"optimal": EXIT_OK, "infeasible": EXIT_INFEASIBLE}.get(status, EXIT_SOLVER)


def _say_why(result) -> None:
    """The one line on standard error of a result that is not a move (with --json too: the JSON
    then goes to standard output as well)."""
    if result.status in ("infeasible", "failed"):
        what = "infeasible" if result.status == "infeasible" else "solver failed"
        print(f"pipeclamp: {what}: {result.message}", file=sys.stderr)


def run(args) -> int:
    import numpy as np

    from .output import MPa, kN, optimize_json, sequence_json, wrote

    check_rules(args, RULES)
    check_figure(args)
    from .draw import check_animation_options

    check_animation_options(args)
    if args.csv is not None:
        from ..outdir import check_file

        check_file(args.csv, "--csv")
    design = load_design(args.design)
    overrides = {k: getattr(args, k) for k in ("force_max", "force_min", "speed_max", "speed_min", "accel_max")}
    overrides = {k: v for k, v in overrides.items() if v is not None}
    model = {} if args.model == "equivalent" else {"model": args.model}
    if args.model == "multibody":
        model["friction"] = not args.no_friction
    if args.pressure_max is not None:
        model["pressure_max"] = args.pressure_max
    if args.model == "hydraulic" and args.objective != "time":
        raise InputError("--model hydraulic: minimizes the time (--objective time)")
    if args.jerk_max is not None:
        model["jerk_max"] = args.jerk_max
    if args.sequence == bool(args.hand):
        raise InputError("optimize: give one HAND or --sequence")
    if args.sequence:
        from ..optimize import sequence

        if args.objective != "time":
            raise InputError("--sequence: minimizes the cycle time (--objective time)")
        if args.animate is not None:
            raise InputError("--animate: one HAND's move (not --sequence)")
        method = {} if args.method == "auto" else {"method": args.method}
        opts = dict(moment=args.moment, tilt_deg=args.tilt_deg, intervals=args.intervals, end_arm_speed=args.end_arm_speed, **model, **method,
                    **overrides, **({"pipe": args.pipe} if args.pipe is not None else {}))
        if args.in_step:
            seq = _in_step(design, opts)
        else:
            seq = sequence(design, args.overlap, **opts)
        if args.plot is not None and seq.status == "optimal":
            from ..optimize.plots import plot_sequence

            plot_sequence(seq, args.plot, dpi=args.dpi)
            wrote(args.plot, args)
        _say_why(seq)
        if args.json:
            print_json(sequence_json(seq.as_dict()))
        elif seq.status not in ("infeasible", "failed"):
            for m, st in zip(seq.moves, seq.starts):
                at = "" if m.contact is None else f", touches {m.contact['pipe']} at {m.contact['arm_speed_at_contact_rad_s']:.4g} rad/s"
                print(f"{m.hand:<12} starts {st:9.4f} s, closes in {m.duration:.6g} s ({m.status}){at}")
            print(f"cycle time {seq.cycle_time:.6g} s (overlap {seq.overlap:g} s)" if not args.in_step else
                  f"cycle time {seq.cycle_time:.6g} s (in step: every hand ends then)")
            print("  moving together: " + ", ".join(f"{a.hand} and {b.hand} {ov:.6g} s"
                                                   for a, b, ov in _overlaps(seq)))
            for d in seq.supplies:
                print(f"shared supply {d['supply']} ({', '.join(d['hands'])}): the moves draw up to "
                      f"{d['peak_demand_m3_per_s'] * 6e4:.4g} L/min of its {d['max_flow_m3_per_s'] * 6e4:.4g} L/min"
                      + ("" if d["within"] else f" at t = {d['peak_time_s']:.4g} s: its pressure falls there and "
                         "the later hand is slowed (a smaller overlap fits)"))
        return _status_code(seq.status)
    hand = design.hand(args.hand)
    extra = dict(model)
    if args.duration is not None:
        extra["duration"] = args.duration
    if args.objective == "mix":
        extra["weights"] = parse_weights(args.weights)
    if args.pipe is not None:
        extra["pipe"] = args.pipe
    if args.method != "auto":
        extra["method"] = args.method
    with working(f"optimizing the move of hand '{hand.name}'"):
        res = hand.optimize(args.objective, s_from=args.s_from, s_to=args.s_to, moment=args.moment,
                            tilt_deg=args.tilt_deg, intervals=args.intervals, end_arm_speed=args.end_arm_speed, **extra, **overrides)
    if args.plot is not None and res.status != "infeasible" and len(res.t) > 1:
        from ..optimize.plots import plot_move

        plot_move(res, args.plot, dpi=args.dpi)
        wrote(args.plot, args)
    if args.animate is not None and res.status != "infeasible" and len(res.t) > 1:
        from ..mechanism_view.animate import animate_runs
        from .draw import animation_kw

        text = [f"F {f / 1e3:8.3f} kN" for f in np.asarray(res.force, dtype=float)]
        animate_runs(args.animate, [hand], [{"hand": hand.name, "t": np.asarray(res.t, dtype=float),
                                             "s": np.asarray(res.s, dtype=float), "text": text}],
                     pipe=args.pipe, title=f"optimal move of hand {hand.name}", **animation_kw(args))
        wrote(args.animate, args)
    samples = None
    if args.sample_dt is not None:
        if not (np.isfinite(args.sample_dt) and args.sample_dt > 0):
            raise InputError(f"--sample-dt: must be a finite number > 0 s, got {args.sample_dt!r}")
        if len(res.t) > 1:
            samples = res.at_rate(args.sample_dt)
    if args.csv is not None and len(res.t):
        if samples is not None:
            res.write_samples_csv(args.csv, samples)
        else:
            res.write_csv(args.csv)
        wrote(args.csv, args)
    _say_why(res)
    if args.json:
        out = res.as_dict()
        if args.sample_dt is not None:
            out["samples"] = None if samples is None else samples.as_dict(args.sample_dt)
        print_json(optimize_json(out))
    elif res.status != "infeasible" and len(res.t):
        from ..optimize.checks import phase_summary

        unit = {"time": "s", "energy": "J", "jerk": "m^2/s^5", "mix": "(scaled)"}[res.objective]
        print(f"{hand.name}: {res.objective}-optimal move {res.s[0]:.6g} -> {res.s[-1]:.6g} m: {res.status}, "
              f"{res.duration:.6g} s, objective {res.objective_value:.6g} {unit} (solved in {res.solve_time * 1e3:.1f} ms)")
        if len(res.t):
            print(f"  peak force {kN(np.max(np.abs(res.force)))}, peak speed {np.max(np.abs(res.sdot)):.6g} m/s "
                  f"({res.method}, {res.model} model, {len(res.t) - 1} intervals)")
            print(f"  phases (binding limit): {phase_summary(res)}; speed limited by {res.speed_limited_by}")
            print("  largest relative violation on a 10x finer grid: "
                  + ", ".join(f"{k} {v:.1e}" for k, v in res.violation.items()))
        if res.drive is not None and len(res.t):
            d = res.drive
            print(f"  valve opening up to {np.max(np.abs(d['u'])):.4g}, peak pressures bore {MPa(np.max(d['p_bore']))}, "
                  f"annulus {MPa(np.max(d['p_annulus']))} (steady flow; limit {MPa(d['pressure_max'])})")
        if res.contact is not None:
            c = res.contact
            print(f"  ends at the contact with {c['pipe']} (s = {c['s_contact']:.6g} m): arm speed "
                  f"{c['arm_speed_at_contact_rad_s']:.6g} rad/s, piston speed {c['piston_speed_at_contact_m_s']:.6g} m/s")
        for note in res.notes:
            print(f"  {note}")
    return _status_code(res.status)


def _in_step(design, opts):
    """The clamping sequence's hands in step (:func:`pipeclamp.optimize.synchronized`), as a
    sequence whose moves all start at 0 s."""
    import math

    from ..design.schema import PAPER_ORDER as order
    from ..optimize.sequence import SequenceResult
    from ..optimize.synchronized import synchronized

    missing = [n for n in order if n not in design.hands]
    if missing:
        raise InputError(f"the sequence needs the hands {', '.join(order)}; the design lacks {', '.join(missing)}")
    sync = synchronized([design.hand(n) for n in order], [None] * len(order), **opts)
    moves = sync.moves
    cycle = sync.end if sync.status == "optimal" else math.nan
    return SequenceResult(tuple(moves), tuple(0.0 for _ in moves), 0.0, cycle, sync.status, sync.message)


def _overlaps(seq):
    """(move, move, s) for every pair of the sequence's moves: how long both move at once."""
    spans = [(m, st, st + m.duration) for m, st in zip(seq.moves, seq.starts)]
    out = []
    for i in range(len(spans)):
        for j in range(i + 1, len(spans)):
            (a, a0, a1), (b, b0, b1) = spans[i], spans[j]
            out.append((a, b, max(0.0, min(a1, b1) - max(a0, b0))))
    return out


def parse_weights(text):
    """``time=1,jerk=0.01`` -> {"time": 1.0, "jerk": 0.01}; InputError naming --weights otherwise."""
    if not text:
        raise InputError("--weights: the mix objective needs weights, e.g. time=1,jerk=0.01")
    out = {}
    for part in text.split(","):
        key, _, val = part.partition("=")
        key = key.strip()
        if key in out:
            raise InputError(f"--weights: the term {key!r} is given twice (give each term once)")
        try:
            out[key] = float(val)
        except ValueError:
            raise InputError(f"--weights: expected TERM=NUMBER, got {part!r}") from None
    return out
