"""``pipeclamp sensitivity``: which design fields matter for a metric: global indices (SALib), or local derivatives."""

from __future__ import annotations

from ..errors import InputError
from .common import design_arg, hand_arg, load_design, print_json, study_engine_options

NAME = "sensitivity"
#: What the command does (its line in ``pipeclamp --help``).
HELP = ("which design fields matter: global sensitivity indices of metrics (Sobol or Morris, SALib) over ranges of "
        "fields, evaluated on the sweep's engine; or --local, the exact derivatives at the design")


def add_parser(sub) -> None:
    p = sub.add_parser(NAME, help=HELP)
    design_arg(p)
    hand_arg(p, "the hand whose fields vary (master, positioning, adjusting, ...)")
    p.add_argument("--vary", action="append", metavar="NAME=LOW:HIGH",
                   help="a numeric field and its range in the field's SI unit (deg for start angles); repeat, two or more; "
                        "with --local the fields (NAME; a range is not used)")
    p.add_argument("--metric", action="append", metavar="NAME[=EXPR]",
                   help="a metric of pipeclamp sweep (swing, min_transmission_angle, peak_force, clamp_force, ...) or one "
                        "of your own, NAME=EXPR (as sweep --metric); repeat")
    p.add_argument("--method", choices=("sobol", "morris"), default="sobol",
                   help="sobol: first-order and total indices with 95 %% confidence intervals (N (k + 2) designs); "
                        "morris: mu* and sigma of the elementary effects (N (k + 1) designs); default sobol")
    p.add_argument("--count", type=int, default=256, metavar="N",
                   help="base samples N, 2 or more (a power of 2 for sobol; trajectories for morris); default 256")
    p.add_argument("--seed", type=int, default=0, help="seed of SALib's samples and bootstrap (default 0)")
    p.add_argument("--local", action="store_true",
                   help="the exact derivatives (CasADi) of each metric with respect to the --vary fields at the design, "
                        "in the metric's unit per the field's unit: swing, min_transmission_angle, peak_force, "
                        "natural_frequency, clamp_force and clamp_force_seated (with --pipes) and NAME=EXPR of your own")
    study_engine_options(p)
    p.add_argument("--out", metavar="FILE", help="write the indices to FILE.parquet or FILE.csv (one row per metric and field)")
    p.add_argument("--plot", metavar="FILE.png", help="a bar chart of the indices per metric (.png, .pdf or .svg)")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")


def run(args) -> int:
    design = load_design(args.design)
    if not args.metric:
        raise InputError("--metric: give the metrics to analyze (repeat for more)")
    if args.plot is not None:
        from ..plots import check_plot_path

        check_plot_path(args.plot)
    if args.out is not None:
        from ..outdir import check_file
        from ..study.results import check_path

        check_path(args.out)
        check_file(args.out, "--out")
    if args.workers is not None and not 1 <= args.workers <= 256:
        raise InputError(f"--workers: must be 1 to 256, got {args.workers}")
    from .sweep import uses_force

    if "profile" in args.given and not uses_force(args.metric):
        raise InputError("--profile: only with a metric of the force (peak_force, or force in --metric NAME=EXPR)")
    sweep_args = {"points": args.points, "pipes": args.pipes or (), "profile": args.profile}
    if args.local:
        unused = [d for d in ("method", "count", "seed", "scheduler", "workers", "out", "plot") if d in args.given]
        if unused:  # the exact derivatives at the design: no sample, no cluster, no indices to write or draw
            raise InputError(f"--{unused[0]}: not with --local (the exact derivatives at the design take --vary NAME, "
                             "--metric, --points, --pipes and --profile)")
        return _local(args, design, sweep_args)
    from ..study.sensitivity import global_indices

    res = global_indices(design, args.hand, args.vary, args.metric, args.method, args.count, args.seed, args.scheduler,
                         args.workers, **sweep_args)
    summary = {"hand": args.hand, "method": args.method, "count": args.count, "seed": args.seed,
               "designs": int(res["samples"].shape[0]),
               "fields": [{"name": n, "low": b[0], "high": b[1]} for n, b in zip(res["problem"]["names"],
                                                                              res["problem"]["bounds"])],
               "metrics": [{"column": c, "unit": m["unit"], "indices": m["indices"]} for c, m in res["metrics"].items()]}
    if args.out is not None:
        _write(res, args)
    if args.plot is not None:
        from ..study.plots import sensitivity_plot
        from .output import wrote

        sensitivity_plot(summary, args.plot)
        wrote(args.plot, args)
    if args.json:
        print_json(summary, indent=2)
        return 0
    print(f"hand {args.hand}: {args.method} indices of {summary['designs']:,} designs ({args.count} base samples)")
    for m in summary["metrics"]:
        print(f"  {m['column']}:")
        for i in m["indices"]:
            if args.method == "sobol":
                print(f"    {i['field']:<24} S1 {i['S1']:8.4f} +- {i['S1_conf']:.4f}   ST {i['ST']:8.4f} +- {i['ST_conf']:.4f}")
            else:
                from .output import readable

                unit = readable(None, m["unit"])[1]
                mu, conf, sigma = (readable(i[k], m["unit"])[0] for k in ("mu_star", "mu_star_conf", "sigma"))
                print(f"    {i['field']:<24} mu* {mu:10.4g} +- {conf:.3g} {unit}   sigma {sigma:.4g} {unit}")
    return 0


def _write(res, args) -> None:
    import numpy as np

    from ..study.results import write
    from .output import wrote

    cols = {"metric": [], "field": []}
    keys = ("S1", "S1_conf", "ST", "ST_conf") if res["method"] == "sobol" else ("mu_star", "mu_star_conf", "sigma")
    for k in keys:
        cols[k] = []
    for c, m in res["metrics"].items():
        for i in m["indices"]:
            cols["metric"].append(c)
            cols["field"].append(i["field"])
            for k in keys:
                cols[k].append(i[k])
    arrays = {k: np.array(v, dtype=object if k in ("metric", "field") else float) for k, v in cols.items()}
    write(arrays, args.out, {"kind": "pipeclamp sensitivity", "hand": args.hand, "method": res["method"],
                             "count": res["count"], "seed": res["seed"], "problem": res["problem"],
                             "units": {c: m["unit"] for c, m in res["metrics"].items()}})
    wrote(args.out, args)


def _per(unit: str, field_unit: str) -> str:
    """The unit of d metric / d field: the metric's ``unit`` per the field's (``field_unit`` "" or "1":
    the metric's)."""
    if field_unit in ("", "1"):
        return unit
    return f"{unit}/{field_unit}" if unit not in ("", "1") else f"1/{field_unit}"


def _local(args, design, sweep_args) -> int:
    from ..study.sensitivity import local

    names = [v.split("=", 1)[0] for v in args.vary or ()]
    out = []
    for m in args.metric:
        r = local(design, args.hand, m, names, **sweep_args)
        out.append({"column": r["metric"], "unit": r["unit"], "value": r["value"],
                    "derivatives": [{"field": k, "field_unit": r["units"][k], "value": v,
                                     "unit": _per(r["unit"], r["units"][k])}
                                    for k, v in r["derivatives"].items()]})
    summary = {"hand": args.hand, "local": True, "metrics": out}
    if args.json:
        print_json(summary, indent=2)
        return 0
    from .output import readable

    print(f"hand {args.hand}: exact derivatives at the design")
    for m in out:
        value, unit = readable(m["value"], m["unit"])
        print(f"  {m['column']} = {value:.8g} {unit}")
        for d in m["derivatives"]:  # d(metric)/d(field): the metric's unit scaled, per the field's SI unit
            dv = readable(d["value"], m["unit"])[0]
            print(f"    d/d{d['field']:<20} {dv: .8g} {unit}/{d['field_unit']}" if d["field_unit"] else
                  f"    d/d{d['field']:<20} {dv: .8g} {unit}")
    return 0

