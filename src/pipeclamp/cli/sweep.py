"""``pipeclamp sweep``: a design study: many geometries of one hand, their metrics, on Dask."""

from __future__ import annotations

import math
import re
import time

from ..errors import InputError
from .common import check_figure, design_arg, figure_arg, hand_arg, load_design, print_json

NAME = "sweep"
#: What the command does (its line in ``pipeclamp --help``).
HELP = ('a design study: sweep numeric design fields of a hand, evaluate metrics per design (C batch '
        'entries on Dask), write the results to Parquet or CSV')


def _peak_force(a) -> bool:
    return a.profile is not None or any("peak_force" in m or _FORCE.search(m.partition("=")[2]) for m in a.metric or []) \
        or any("peak_force" in c for c in a.constraint or [])


#: the per-point quantity force in an expression (not clamp_force)
_FORCE = re.compile(r"(?<![A-Za-z0-9_.])force(?![A-Za-z0-9_\[])")


def uses_force(metrics, constraints=(), defaults: bool = True) -> bool:
    """Whether metrics (``--metric``; none and ``defaults``: the sweep's defaults, which take peak_force
    with ``--profile``) or constraints use the cylinder force along the motion profile, so that
    ``--profile`` does something."""
    return (defaults and not metrics) or any("peak_force" in m or _FORCE.search(m.partition("=")[2]) for m in metrics or ()) \
        or any("peak_force" in c or _FORCE.search(c) for c in constraints or ())


def _min_time(a) -> bool:
    return any("min_time" in m for m in a.metric or []) or any("min_time" in c for c in a.constraint or [])


RULES = (
    ("count", lambda a: a.sample in ("sobol", "lhs"), "--sample sobol or lhs"),
    ("seed", lambda a: a.sample in ("sobol", "lhs"), "--sample sobol or lhs"),
    ("dt", _peak_force, "--profile (peak_force)"),
    ("ramp", lambda a: _peak_force(a) and (a.profile or "table1-smooth").startswith("table1-smooth"),
     "a table1-smooth or table1-smooth5 --profile (peak_force; table1 has no ramps)"),
    ("moment", lambda a: _peak_force(a) or _min_time(a), "--profile (peak_force) or --metric min_time"),
    ("metric", lambda a: a.export_design is None, "a sweep, not with --export-design"),
    ("constraint", lambda a: a.export_design is None, "a sweep, not with --export-design"),
    ("pipes", lambda a: a.export_design is None, "a sweep, not with --export-design"),
    ("profile", lambda a: a.export_design is None, "a sweep, not with --export-design"),
    ("profile", lambda a: uses_force(a.metric, a.constraint), "a metric of the force (peak_force, or force in "
                                                              "--metric NAME=EXPR)"),
    ("scheduler", lambda a: a.export_design is None, "a sweep, not with --export-design"),
    ("workers", lambda a: a.export_design is None and a.scheduler is None, "the local scheduler (no --scheduler)"),
    ("chunk", lambda a: a.export_design is None, "a sweep, not with --export-design"),
    ("plot", lambda a: a.export_design is None, "a sweep, not with --export-design"),
    ("json", lambda a: a.export_design is None, "a sweep, not with --export-design"),
    ("intervals", lambda a: _min_time(a), "--metric min_time"),
    *((k, lambda a: _min_time(a), "--metric min_time") for k in ("force_max", "force_min", "speed_max", "speed_min",
                                                                   "accel_max")),
)
#: Rows printed when the results go to no file.
SHOWN_ROWS = 20


def add_parser(sub) -> None:
    from ..study.metrics import METRICS, PROFILES

    p = sub.add_parser(NAME, help=HELP)
    design_arg(p)
    hand_arg(p, "the hand whose fields vary (master, positioning, adjusting, ...)")
    p.add_argument("--vary", action="append", metavar="NAME=LOW:HIGH:COUNT",
                   help="a numeric field and its range in the field's SI unit (deg for start angles and a V's angles): "
                        "l1, stroke.0, stroke.1, m_rod, cylinder.bore, cylinder.rod, valve.rated_flow, p1_start, "
                        "claw.radius, pipe_center.0, hydraulics.supply_pressure, ...; COUNT values with --sample grid, "
                        "none with sobol or lhs; repeat for more fields")
    p.add_argument("--sample", choices=("grid", "sobol", "lhs"), default="grid",
                   help="grid: every combination of the COUNT values (default); sobol, lhs: --count points of a scrambled "
                        "Sobol sequence or a Latin hypercube (scipy.stats.qmc) over the ranges")
    p.add_argument("--count", type=int, metavar="N", help="number of designs for --sample sobol or lhs")
    p.add_argument("--seed", type=int, default=0, help="seed of the sobol or lhs samples (default 0)")
    p.add_argument("--metric", action="append", metavar="NAME[=EXPR]",
                   help=f"a metric per design ({', '.join(METRICS)}), or one of your own, NAME=EXPR: an expression over "
                        "the stroke's quantities (s, phi1, phi2, dphi1_ds, transmission_angle, mechanical_advantage, "
                        "omega_h; force along --profile) reduced by min, max, mean, range or at(EXPR, s=X), the metrics "
                        "and clamp_force[SIZE], with + - * / ^, abs, sqrt, comparisons, numbers with units (40 deg, "
                        "2 kN), e.g. 'ta=min(transmission_angle)'; its column NAME_<unit> (docs/studies.md); repeat "
                        "for more; default swing and min_transmission_angle, with peak_force for --profile and "
                        "clamp_force, reach for --pipes")
    p.add_argument("--constraint", action="append", metavar="EXPR",
                   help="a constraint on metrics in their units, e.g. 'min_transmission_angle >= 40 and swing > 20' "
                        "(comparisons <, <=, >, >=, ==, != joined by and, or, not, parentheses; a number may carry a "
                        "unit of the metric's dimension, 'swing >= 0.33 rad', 'clamp_force[5in] > 45 kN'); adds the column "
                        "feasible; repeat for more (all must hold)")
    p.add_argument("--pipes", metavar="SIZES",
                   help="pipe sizes for clamp_force (the least over them) and reach: catalogue names or outside "
                        "diameters in m, comma-separated (5in,3-1/2in), or all")
    p.add_argument("--profile", choices=PROFILES,
                   help="the motion profile of peak_force (default table1-smooth): the largest |cylinder force| over its "
                        "samples, as simulate HAND --profile gives it")
    p.add_argument("--dt", type=float, default=1e-3, metavar="S", help="time step of the profile's samples, s (default 0.001)")
    p.add_argument("--ramp", type=float, default=0.05, metavar="S",
                   help="duration of each speed ramp of the table1-smooth profiles, s (default 0.05)")
    p.add_argument("--moment", type=float, default=0.0, metavar="NM",
                   help="moment M on each arm during the profile and min_time's move, N*m (default 0; Eq. 9's sign, "
                        "see simulate --help)")
    p.add_argument("--points", type=int, default=101, metavar="N",
                   help="points of the stroke grid per design (default 101): dead points, dphi1/ds and the transmission "
                        "angle are checked on it (the closure exactly)")
    p.add_argument("--intervals", type=int, default=100, metavar="N",
                   help="intervals of the minimum-time move over the stroke for min_time (default 100, as pipeclamp "
                        "optimize)")
    for opt, metavar, text in (("--force-max", "N", "extending force limit of min_time, N (default: supply pressure x "
                                                     "bore area)"),
                               ("--force-min", "N", "retracting force limit of min_time, N, negative (default: -supply "
                                                    "pressure x annulus area)"),
                               ("--speed-max", "M_S", "extending speed limit of min_time, m/s (default: pump flow / bore "
                                                      "area)"),
                               ("--speed-min", "M_S", "retracting speed limit of min_time, m/s, negative (default: -pump "
                                                      "flow / annulus area)"),
                               ("--accel-max", "M_S2", "acceleration limit of min_time, m/s^2 (default: none)")):
        p.add_argument(opt, type=float, metavar=metavar, help=text + "; the same for every design, as pipeclamp optimize")
    p.add_argument("--out", metavar="FILE",
                   help="write the results to FILE.parquet or FILE.csv (units in the column names, the design file and "
                        "the arguments in the metadata); with --export-design: the design file FILE.toml")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on the dask.distributed scheduler at ADDRESS (tcp://HOST:PORT, tls://HOST:PORT, HOST:PORT "
                        "or a scheduler file; connecting waits at most 5 s); default: Dask's local threads on this machine")
    p.add_argument("--workers", type=int, metavar="N", help="threads of the local scheduler (default: the cores)")
    p.add_argument("--chunk", type=int, metavar="N",
                   help="designs per task (default: about four tasks per worker, 10,000 to 100,000; at most 10,000 "
                        "with clamp_force or reach); at least the designs / 500 (a sweep has at most 500 tasks)")
    figure_arg(p, "the metrics of the designs against the first varied field (the second as colour)")
    p.add_argument("--export-design", type=int, metavar="ROW",
                   help="write row ROW of this sweep (the same --design, --hand, --vary, --sample, --count, --seed, "
                        "--points) as a design file to --out FILE.toml instead of sweeping")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")


def _plan(args):
    from ..study.sweep import design_text, plan

    design = load_design(args.design)
    text, source = design_text(design, args.design)
    return design, plan(design, args.hand, args.vary, args.sample, args.count, args.seed, args.metric,
                        args.constraint, args.pipes or (), args.profile, args.dt, args.ramp, args.moment, args.points,
                        text=text, source=source, intervals=args.intervals, limits=_limits(args))


def _limits(args) -> dict:
    """The min_time limits given on the command line (the moment too, with --metric min_time)."""
    out = {k: getattr(args, k, None) for k in ("force_max", "force_min", "speed_max", "speed_min", "accel_max")}
    if _min_time(args) and "moment" in getattr(args, "given", ()):
        out["moment"] = args.moment
    return out


def run(args) -> int:
    from .common import check_rules

    check_rules(args, RULES)
    if args.export_design is not None:
        return _export(args)
    from ..study.results import check_path, write
    from ..study.sweep import metadata, sweep
    from .output import wrote

    if args.out is not None:
        from ..outdir import check_file

        check_path(args.out)
        check_file(args.out, "--out")
    check_figure(args)
    if args.workers is not None and not 1 <= args.workers <= 256:
        raise InputError(f"--workers: must be 1 to 256, got {args.workers}")
    if args.chunk is not None and not 1 <= args.chunk <= 1_000_000:
        raise InputError(f"--chunk: must be 1 to 1000000 designs, got {args.chunk}")
    design, p = _plan(args)
    from ..study.progress import ProgressBar

    bar = ProgressBar(p.study.rows)
    t0 = time.perf_counter()
    try:
        cols = sweep(p, args.scheduler, args.workers, args.chunk, bar)
    finally:
        bar.close()
    elapsed = time.perf_counter() - t0
    meta = metadata(p, command_line(args))
    if args.out is not None:
        write(cols, args.out, meta)
        wrote(args.out, args)
    if args.plot is not None:
        from ..study.plots import sweep_plot

        sweep_plot(cols, p, args.plot, dpi=args.dpi)
        wrote(args.plot, args)
    summary = _summary(cols, p, elapsed, args.out)
    if args.json:
        print_json(summary, indent=2)
        return 0
    _print(summary, cols, args.out is None)
    return 0


def command_line(args) -> list[str]:
    """The arguments of this sweep as a command line (``pipeclamp`` left out) that runs it again."""
    out = [NAME, args.hand]
    if args.design is not None:
        out += ["--design", str(args.design)]
    for v in args.vary or []:
        out += ["--vary", v]
    out += ["--sample", args.sample]
    if args.sample != "grid":
        out += ["--count", str(args.count), "--seed", str(args.seed)]
    for m in args.metric or []:
        out += ["--metric", m]
    for c in args.constraint or []:
        out += ["--constraint", c]
    if args.pipes:
        out += ["--pipes", args.pipes]
    if _peak_force(args):
        out += ["--profile", args.profile or "table1-smooth", f"--dt={args.dt!r}", f"--ramp={args.ramp!r}",
                f"--moment={args.moment!r}"]
    out += ["--points", str(args.points)]
    if "intervals" in args.given:
        out += ["--intervals", str(args.intervals)]
    for k, v in _limits(args).items():
        if v is not None and k != "moment":
            out.append(f"--{k.replace('_', '-')}={v!r}")
    if _min_time(args) and not _peak_force(args) and "moment" in args.given:
        out.append(f"--moment={args.moment!r}")
    return out


def _export(args) -> int:
    from ..outdir import write_file
    from ..study.export import design_file, export_design

    if args.out is None or not str(args.out).lower().endswith(".toml"):
        raise InputError("--export-design: give the design file to write, --out FILE.toml")
    _, p = _plan(args)
    d = export_design(p, args.export_design)
    write_file(args.out, design_file(d, args.export_design, args.hand).encode(), "--out")
    from .output import wrote

    wrote(f"{args.out} (row {args.export_design})", args)
    return 0


def _summary(cols, p, elapsed: float, out) -> dict:
    import numpy as np

    n = len(cols["row"])
    ok = np.asarray(cols["assembles"], dtype=bool)
    feasible = np.asarray(cols.get("feasible", ok), dtype=bool)
    reasons: dict = {}
    for r in cols["reason"][~ok]:
        reasons[str(r)] = reasons.get(str(r), 0) + 1
    metrics = {}
    skip = {"row", "assembles", "reason", "feasible", "notes"} | set(p.field_columns)
    for k, v in cols.items():
        if k in skip or not np.issubdtype(np.asarray(v).dtype, np.floating) or k not in p.units:
            continue
        x = np.where(feasible, v, np.nan)
        good = np.isfinite(x)
        if not good.any():
            metrics[k] = None
            continue
        i, j = int(np.nanargmin(x)), int(np.nanargmax(x))
        metrics[k] = {"min": float(x[i]), "row_min": int(cols["row"][i]), "max": float(x[j]),
                      "row_max": int(cols["row"][j]), "unit": p.units.get(k, "")}
    return {"hand": p.study.hand, "rows": n, "assembled": int(ok.sum()), "min_time_alike": _alike(cols, p, feasible),
            "feasible": int(feasible.sum()) if "feasible" in cols else None, "not_assembled": reasons,
            "metrics": metrics, "elapsed_s": elapsed, "designs_per_s": n / elapsed if elapsed > 0 else None,
            "out": None if out is None else str(out)}


def _alike(cols, p, rows):
    """Where min_time is the same in every row (two or more): what binds it, as one line (None otherwise)."""
    import numpy as np

    if "min_time_s" not in cols:
        return None
    x = np.asarray(cols["min_time_s"], dtype=float)[rows]
    x = x[np.isfinite(x)]
    if x.size < 2 or np.max(x) - np.min(x) > 1e-9 * np.max(x):
        return None
    from ..study.metrics import limits_of
    from ..study.rows import Rows
    from ..study.engine import study_design
    from ..study.fields import hand_fields

    design = study_design(p.study)
    base = Rows(design, p.study.hand, hand_fields(design, p.study.hand), {}, 1, 2)
    lim = limits_of(base, p.study.options.limits)[0]
    length = float(base["stroke.1"][0] - base["stroke.0"][0])
    cruise = length / lim[2]
    a = lim[4]
    if math.isfinite(a) and lim[2] ** 2 / a < length and abs(x[0] - (cruise + lim[2] / a)) <= 1e-3 * x[0]:
        what = (f"the speed and acceleration limits bind every row alike: stroke / speed_max + speed_max / accel_max = "
                f"{cruise + lim[2] / a:.6g} s")
    elif math.isfinite(a) and abs(x[0] - 2 * math.sqrt(length / a)) <= 1e-3 * x[0]:
        what = f"the acceleration limit binds every row alike: 2 sqrt(stroke / accel_max) = {2 * math.sqrt(length / a):.6g} s"
    elif abs(x[0] - cruise) <= 0.02 * x[0]:
        given = dict(p.study.options.limits).get("speed_max") is not None
        what = (f"the speed limit binds every row alike: stroke {length:.6g} m / speed_max {lim[2]:.6g} m/s = "
                f"{cruise:.6g} s; " + ("the varied fields do not change it (--speed-max is given)" if given else
                                      "give --speed-max or vary pump_flow, the stroke or the bore"))
    else:
        what = "one limit binds every row alike: the varied fields do not change it"
    return {"duration_s": float(x[0]), "line": f"min_time: {x[0]:.6g} s in every row: {what}"}


def _print(summary, cols, show_rows: bool) -> None:
    s = summary
    line = f"hand {s['hand']}: {s['rows']:,} designs, {s['assembled']:,} assemble"
    if s["feasible"] is not None:
        line += f", {s['feasible']:,} feasible"
    print(line + f" ({s['elapsed_s']:.2f} s)")
    for reason, k in sorted(s["not_assembled"].items(), key=lambda kv: -kv[1]):
        print(f"  {k:,} do not: {reason}")
    if s.get("min_time_alike"):
        print("  " + s["min_time_alike"]["line"])
    scope = "feasible" if s["feasible"] is not None else "assembled"
    for k, m in s["metrics"].items():
        if m is None:
            print(f"  {k}: no {scope} design has it")
        else:
            from .output import readable

            lo, unit = readable(m["min"], m["unit"])
            hi, _ = readable(m["max"], m["unit"])
            unit = f" {unit}" if unit and unit != "1" else ""
            print(f"  {k}: {lo:.6g}{unit} (row {m['row_min']}) .. {hi:.6g}{unit} (row {m['row_max']}) over the {scope} designs")
    if not s["out"] and show_rows:  # (the results file: its "wrote" line)
        keys = [k for k in cols if k not in ("notes",)]
        n = len(cols["row"])
        print("\t".join(keys))
        for i in range(min(n, SHOWN_ROWS)):
            print("\t".join(_fmt(cols[k][i]) for k in keys))
        if n > SHOWN_ROWS:
            print(f"... {n - SHOWN_ROWS:,} more rows (write them with --out FILE.parquet)")


def _fmt(x) -> str:
    import numpy as np

    if isinstance(x, (bool, np.bool_)):
        return "true" if x else "false"
    if isinstance(x, (float, np.floating)):
        return "" if math.isnan(x) else f"{float(x):.6g}"
    return str(x)
