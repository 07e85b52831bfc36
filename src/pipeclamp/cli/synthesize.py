"""``pipeclamp synthesize``: the best geometry of a hand by gradient-based optimization (IPOPT)."""

from __future__ import annotations

import math

from ..errors import InputError
from .common import MOMENT_HELP, design_arg, print_json

def _uses(a, *metrics) -> bool:
    """Whether the objective or a constraint uses one of ``metrics``."""
    return a.objective in metrics or any(m in c for c in a.constraint or [] for m in metrics)


#: Options that only some objectives (or constraints) use: (option, when it applies, what it needs).
RULES = (
    ("count", lambda a: a.sample in ("sobol", "lhs"), "--sample sobol or lhs"),
    ("seed", lambda a: a.sample in ("sobol", "lhs"), "--sample sobol or lhs (a grid has no random samples)"),
    ("profile", lambda a: _uses(a, "peak_force"), "--objective peak_force or a peak_force constraint"),
    ("dt", lambda a: _uses(a, "peak_force"), "--objective peak_force or a peak_force constraint (the profile's step)"),
    ("ramp", lambda a: _uses(a, "peak_force") and (a.profile or "table1-smooth").startswith("table1-smooth"),
     "--objective peak_force or a peak_force constraint with a table1-smooth or table1-smooth5 --profile (the "
     "profile's ramps; table1 has none)"),
    ("moment", lambda a: _uses(a, "peak_force", "min_time"), "--objective peak_force or min_time (or their constraints)"),
    ("pipes", lambda a: _uses(a, "clamp_force", "reach"), "--objective clamp_force (or a clamp_force or reach constraint)"),
    *((k, lambda a: _uses(a, "min_time"), "--objective min_time (or a min_time constraint)") for k in (
        "force_max", "force_min", "speed_max", "speed_min", "accel_max")),
)

NAME = "synthesize"
#: What the command does (its line in ``pipeclamp --help``).
HELP = ("optimize a hand's geometry (IPOPT on the derived parametric functions, exact gradients), multi-"
        'start from the best points of a sweep; never worse than the sweep')


def add_parser(sub) -> None:
    from ..study.metrics import PROFILES
    from ..study.synthesize import OBJECTIVES

    p = sub.add_parser(NAME, help=HELP)
    p.add_argument("hand", help="the hand to design")
    design_arg(p)
    p.add_argument("--objective", required=True, metavar="METRIC",
                   help=f"what to optimize: min_transmission_angle, swing, clamp_force, natural_frequency (maximized), "
                        f"peak_force, min_time (minimized), or the NAME of a --metric of your own ({', '.join(OBJECTIVES)})")
    p.add_argument("--metric", action="append", metavar="NAME=EXPR",
                   help="a metric of your own (as sweep --metric NAME=EXPR; not mechanical_advantage), built as a CasADi "
                        "expression of the unknowns (exact derivatives): for --constraint and --objective; repeat")
    p.add_argument("--sense", choices=("maximize", "minimize"),
                   help="with --objective a metric of your own: maximize it (default) or minimize it")
    p.add_argument("--vary", action="append", metavar="NAME=LOW:HIGH:COUNT",
                   help="an unknown field and its bounds in its SI unit (as pipeclamp sweep --vary); COUNT values for the "
                        "starting sweep's grid (none with --sample sobol or lhs)")
    p.add_argument("--constraint", action="append", metavar="EXPR",
                   help="a constraint: comparisons of metrics with numbers joined by 'and' "
                        "(e.g. 'swing >= 20 and min_transmission_angle >= 45', in the metrics' units, or a number with a unit "
                        "of the metric's dimension: 'swing >= 0.35 rad'); repeat for more")
    p.add_argument("--sample", choices=("grid", "sobol", "lhs"), default="grid", help="the starting sweep's samples")
    p.add_argument("--count", type=int, metavar="N", help="designs of the starting sweep with --sample sobol or lhs")
    p.add_argument("--seed", type=int, default=0, help="seed of sobol or lhs samples (default 0)")
    p.add_argument("--starts", type=int, default=5, metavar="K",
                   help="local optimizations, from the K best feasible designs of the sweep (default 5)")
    p.add_argument("--pipes", metavar="SIZES", help="pipe sizes for clamp_force (comma-separated, as pipeclamp sweep)")
    p.add_argument("--profile", choices=PROFILES, help="the motion profile of peak_force (default table1-smooth)")
    p.add_argument("--dt", type=float, default=1e-3, metavar="S", help="time step of the profile's samples, s")
    p.add_argument("--ramp", type=float, default=0.05, metavar="S", help="speed ramps of table1-smooth profiles, s")
    p.add_argument("--moment", type=float, default=0.0, metavar="NM", help=MOMENT_HELP + "; during the profile and min_time's move")
    p.add_argument("--points", type=int, default=101, metavar="N", help="points of the stroke grid (default 101)")
    for opt, metavar, text in (("--force-max", "N", "extending force limit of min_time, N"),
                               ("--force-min", "N", "retracting force limit of min_time, N, negative"),
                               ("--speed-max", "M_S", "extending speed limit of min_time, m/s"),
                               ("--speed-min", "M_S", "retracting speed limit of min_time, m/s, negative"),
                               ("--accel-max", "M_S2", "acceleration limit of min_time, m/s^2")):
        p.add_argument(opt, type=float, metavar=metavar,
                       help=text + " (default: the design's, as pipeclamp optimize: the supply's pressure on the areas; "
                                   "the pump's flow or the valve's full opening; no acceleration limit)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run the starting sweep on the dask.distributed scheduler at ADDRESS "
                   "(tcp://HOST:PORT, tls://HOST:PORT, HOST:PORT or a scheduler file; connecting waits at most 5 s)")
    p.add_argument("--out", metavar="FILE.toml", help="write the best design as a design file")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")


def run(args) -> int:
    from ..design import load_design
    from ..study.fields import hand_fields, row_design
    from ..study.progress import ProgressBar
    from ..study.sweep import design_text, plan
    from ..study.synthesize import synthesize

    if args.out is not None:
        from ..outdir import check_file

        if not str(args.out).lower().endswith(".toml"):
            raise InputError(f"--out: the design file must end in .toml, got {args.out!r}")
        check_file(args.out, "--out")
    from .common import check_rules

    if args.objective == "clamp_force_seated" or any("clamp_force_seated" in c for c in args.constraint or []):
        raise InputError("--objective/--constraint: synthesize has no clamp_force_seated (its seat's stroke is not written "
                         "as an expression of the fields); use clamp_force, or sweep with --metric clamp_force_seated")
    check_rules(args, RULES)
    if not 1 <= args.starts <= 100:
        raise InputError(f"--starts: must be 1 to 100, got {args.starts}")
    design = load_design(args.design)
    text, source = design_text(design, args.design)
    from ..study.synthesize import OBJECTIVES

    own = [m.split("=", 1)[0].strip() for m in args.metric or [] if "=" in m]
    for m in args.metric or []:
        if "=" not in m:
            raise InputError(f"--metric: expected NAME=EXPR (a metric of your own), got {m!r}")
    if args.sense is not None and args.objective not in own:
        raise InputError("--sense: only with --objective the NAME of a --metric of your own (the others have theirs)")
    metrics = ([] if args.objective in own else [args.objective]) + list(args.metric or [])
    p = plan(design, args.hand, args.vary, args.sample, args.count, args.seed, metrics, args.constraint,
             args.pipes or (), args.profile, args.dt, args.ramp, args.moment, args.points, text=text, source=source,
             limits={k: getattr(args, k) for k in ("force_max", "force_min", "speed_max", "speed_min", "accel_max")})
    if args.objective in own:
        p.sense = 1 if args.sense == "minimize" else -1
    elif args.objective not in OBJECTIVES:
        raise InputError(f"--objective: must be one of {', '.join(OBJECTIVES)} or the NAME of a --metric NAME=EXPR, "
                         f"got {args.objective!r}")
    bar = ProgressBar(p.study.rows, label="the starting sweep")
    try:
        res = synthesize(p, args.objective, args.starts, args.scheduler, bar)
    finally:
        bar.close()
    fields = hand_fields(design, args.hand)
    values = {name: float(res.columns[f.column]) for name, f in fields.items() if f.column in res.columns}
    if args.out is not None:
        from ..outdir import write_file

        d = row_design(design, args.hand, fields, values)
        write_file(args.out, (f"# The design of hand {args.hand} synthesized by pipeclamp synthesize "
                              f"(objective {args.objective}).\n" + d.to_toml()).encode(), "--out")
        from .output import wrote

        wrote(args.out, args)
    out = {
        "hand": args.hand,
        "objective": args.objective,
        "column": res.column,
        "sense": "minimize" if res.sense > 0 else "maximize",
        "unit": p.units.get(res.column, ""),  # of value, best_sweep_value and each start's start and value
        "value": res.value,
        "best_sweep_value": res.sweep_value,
        "best_sweep_row": res.sweep_row,
        "improved": res.improved,
        "design": {fields[k].column: v for k, v in values.items()},
        "metrics": {k: _num(v) for k, v in res.columns.items() if k not in ("row", "assembles", "reason", "notes",
                                                                             "feasible") and k not in
                    {f.column for f in fields.values()}},
        "starts": res.starts,
        "active_bounds": _active_bounds(p, values),
        "active_constraints": _active_constraints(p, res.columns),
        "out": None if args.out is None else str(args.out),
    }
    if args.json:
        print_json(out, indent=2)
        return 0
    print(f"hand {args.hand}: {res.column} = {res.value:.8g} ({out['sense']}d; the best of the sweep's "
          f"{p.study.rows:,} designs: {res.sweep_value:.8g} at row {res.sweep_row})")
    for k, v in out["design"].items():
        print(f"  {k} = {v!r}")
    bounds = out["active_bounds"]
    print("  active bounds: " + (", ".join(f"{b['field']} at its {b['bound']} bound {b['value']:.6g}" for b in bounds)
                                 if bounds else "none (every varied field inside its range)"))
    if p.constraints:
        act = out["active_constraints"]
        print("  active constraints: " + (", ".join(f"{a['metric']} {a['op']} {a['bound']:.6g}" for a in act) if act
                                          else "none"))
    shown = {k: v for k, v in out["metrics"].items() if v is not None and not k.endswith("_at_m") and k != "peak_force_time_s"}
    print("  metrics of the optimum: " + ", ".join(f"{k} = {v:.6g}" for k, v in shown.items()))
    for s in res.starts:
        val = s.get("value")
        print(f"  start at row {s['row']} ({s['start']:.6g}): {s['status']}"
              + (f", {val:.8g}" if val is not None else ", not a valid design"))
    return 0


#: A field within this share of its range from a bound, a metric within this share of a constraint's number: active.
ACTIVE = 1e-6


def _active_bounds(p, values) -> list:
    """The varied fields of the optimum at a bound of their --vary range (the bounds IPOPT holds)."""
    out = []
    for a in p.study.space.axes:
        if not a.high > a.low or a.name not in values:
            continue
        v, tol = values[a.name], ACTIVE * (a.high - a.low)
        for bound, edge in (("lower", a.low), ("upper", a.high)):
            if abs(v - edge) <= tol:
                out.append({"field": a.field.column, "bound": bound, "value": float(edge)})
    return out


def _active_constraints(p, columns) -> list:
    """The comparisons of the constraints that hold with equality at the optimum (within ACTIVE)."""
    from ..study.synthesize import _comparisons

    out = []
    for cons in p.constraints:
        try:
            parts = _comparisons(cons)
        except (AttributeError, TypeError):
            continue
        for c in parts:
            x = _num(columns.get(c.metric))
            if x is not None and abs(x - c.value) <= ACTIVE * max(abs(c.value), 1e-12):
                out.append({"metric": c.metric, "op": c.op, "bound": c.value, "value": x})
    return out


def _num(x):
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return None if math.isnan(x) else x
