"""``pipeclamp tolerance``: Monte Carlo over manufacturing tolerances: a metric's spread, a constraint's failure probability."""

from __future__ import annotations

import math
import re

from ..errors import InputError, shown
from .common import design_arg, hand_arg, load_design, print_json, study_engine_options

NAME = "tolerance"
#: What the command does (its line in ``pipeclamp --help``).
HELP = ("Monte Carlo over manufacturing tolerances of design fields: the metrics' 1, 50 and 99 percent quantiles and the "
        "probability that a constraint fails, on the sweep's engine")
_TOL = re.compile(r"\A\s*([A-Za-z_][A-Za-z0-9_.]*)\s*=\s*([^\s]+)\s*\Z")


def add_parser(sub) -> None:
    p = sub.add_parser(NAME, help=HELP)
    design_arg(p)
    hand_arg(p, "the hand whose fields have tolerances (master, positioning, adjusting, ...)")
    p.add_argument("--tolerance", action="append", metavar="NAME=VALUE",
                   help="a field's tolerance in its SI unit (l1=0.0002: +-0.2 mm); repeat for more fields")
    p.add_argument("--distribution", choices=("normal", "uniform"), default="normal",
                   help="normal: the tolerance is 3 sigma (default); uniform: every value within +-tolerance alike")
    p.add_argument("--metric", action="append", metavar="NAME[=EXPR]",
                   help="a metric of pipeclamp sweep or one of your own, NAME=EXPR (as sweep --metric); repeat")
    p.add_argument("--constraint", action="append", metavar="EXPR",
                   help="a constraint in sweep's grammar ('min_transmission_angle >= 60'): the probability that it "
                        "fails (a design that does not assemble fails it); repeat (all must hold)")
    p.add_argument("--count", type=int, default=10_000, metavar="N", help="Monte Carlo samples (default 10000)")
    p.add_argument("--seed", type=int, default=0, help="seed of the samples (default 0): the same numbers on any engine")
    study_engine_options(p)
    p.add_argument("--out", metavar="FILE", help="write every sample's row to FILE.parquet or FILE.csv (as sweep --out)")
    p.add_argument("--plot", metavar="FILE.png", help="a histogram of each metric (.png, .pdf or .svg)")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")


def _tolerances(texts) -> dict:
    out = {}
    for t in texts or ():
        m = _TOL.match(str(t))
        if not m:
            raise InputError(f"--tolerance: expected NAME=VALUE (the field's tolerance in its SI unit), got {shown(t)}")
        try:
            value = float(m.group(2))
        except ValueError:
            raise InputError(f"--tolerance {m.group(1)}: {shown(m.group(2))} is not a number") from None
        if m.group(1) in out:
            raise InputError(f"--tolerance: {m.group(1)} is given twice")
        out[m.group(1)] = value
    return out


def run(args) -> int:
    design = load_design(args.design)
    if args.plot is not None:
        from ..plots import check_plot_path

        check_plot_path(args.plot)
    if args.out is not None:
        from ..outdir import check_file
        from ..study.results import check_path

        check_path(args.out)
        check_file(args.out, "--out")
    if args.plot is not None and not args.metric:
        raise InputError("--plot: draws the metrics' histograms; give --metric")
    if args.workers is not None and not 1 <= args.workers <= 256:
        raise InputError(f"--workers: must be 1 to 256, got {args.workers}")
    from ..study.sensitivity import tolerance_study
    from .sweep import uses_force

    if "profile" in args.given and not uses_force(args.metric, args.constraint, defaults=False):
        raise InputError("--profile: only with a metric or constraint of the force (peak_force, or force in --metric "
                         "NAME=EXPR)")
    tolerances = _tolerances(args.tolerance)
    res = tolerance_study(design, args.hand, tolerances, args.metric or [], args.distribution,
                          args.count, args.seed, args.constraint or [], args.scheduler, args.workers, points=args.points,
                          pipes=args.pipes or (), profile=args.profile)
    cols = res["columns"]
    summary = {
        "hand": args.hand, "distribution": args.distribution, "count": args.count, "seed": args.seed,
        "tolerances": [{"field": a.field.column, "nominal": a.field.value, "tolerance": t,  # as given (not high - nominal)
                        "unit": a.field.unit} for a, t in zip(res["plan"].study.space.axes, tolerances.values())],
        "assembled": int(cols["assembles"].sum()),
        "metrics": [{"column": c, "unit": m["unit"], "q01": _num(m["q01"]), "q50": _num(m["q50"]), "q99": _num(m["q99"]),
                     "missing": m["missing"]} for c, m in res["metrics"].items()],
        "failure": res.get("failure"),
    }
    if args.out is not None:
        from ..study.results import write
        from ..study.sweep import metadata
        from .output import wrote

        meta = metadata(res["plan"], ["tolerance", args.hand])
        meta.update({"kind": "pipeclamp tolerance", "tolerances": summary["tolerances"], "distribution": args.distribution})
        write(cols, args.out, meta)
        wrote(args.out, args)
    if args.plot is not None:
        from ..study.plots import tolerance_plot
        from .output import wrote

        tolerance_plot(summary, cols, args.plot)
        wrote(args.plot, args)
    if args.json:
        print_json(summary, indent=2)
        return 0
    print(f"hand {args.hand}: {args.count:,} samples ({args.distribution}, seed {args.seed}), "
          f"{summary['assembled']:,} assemble")
    for m in summary["metrics"]:
        from .output import readable

        unit = readable(None, m["unit"])[1]
        q = [("" if x is None else f"{readable(x, m['unit'])[0]:.6g}") for x in (m["q01"], m["q50"], m["q99"])]
        miss = f" ({m['missing']:,} samples have none)" if m["missing"] else ""
        print(f"  {m['column']}: 1 % {q[0]}, 50 % {q[1]}, 99 % {q[2]} {unit}{miss}")
    f = summary["failure"]
    if f:
        print(f"  fails {' and '.join(f['constraints'])}: {f['failed']:,} of {args.count:,}, probability "
              f"{f['probability']:.4g} (95 % interval {f['low']:.3g} to {f['high']:.3g})")
    return 0


def _num(x):
    x = float(x)
    return None if math.isnan(x) else x
