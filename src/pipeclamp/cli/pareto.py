"""``pipeclamp pareto``: the non-dominated designs of a sweep's results."""

from __future__ import annotations

import math

from ..errors import InfeasibleError
from .common import check_figure, figure_arg, print_json

NAME = "pareto"
#: What the command does (its line in ``pipeclamp --help``).
HELP = "the non-dominated designs (Pareto front) of a sweep's results file"
#: Rows printed at most (all go to --out or --json).
SHOWN_ROWS = 50


def add_parser(sub) -> None:
    p = sub.add_parser(NAME, help=HELP)
    p.add_argument("results", help="results of pipeclamp sweep: FILE.parquet or FILE.csv")
    p.add_argument("--minimize", action="append", metavar="METRIC",
                   help="an objective to minimize: a metric (min_time, peak_force, ...) or a column (peak_force_N); repeat")
    p.add_argument("--maximize", action="append", metavar="METRIC",
                   help="an objective to maximize (clamp_force, min_transmission_angle, swing, ...); repeat")
    figure_arg(p, "the candidates and the front (the first two objectives)")
    p.add_argument("--out", metavar="FILE", help="write the front's rows (every column) to FILE.parquet or FILE.csv")
    p.add_argument("--json", action="store_true", help="print the front as one JSON object")


def run(args) -> int:
    import numpy as np

    from ..study.pareto import candidates, check_results, left_out, pareto
    from ..study.results import check_path, read, write
    from .output import wrote

    check_figure(args)
    if args.out is not None:
        check_path(args.out)
    cols, meta = read(args.results)
    from ..errors import shown_path

    check_results(cols, meta, option=f"the results file {shown_path(args.results)}")
    idx, names, signs = pareto(cols, args.minimize, args.maximize, meta)
    skipped = left_out(cols, names)
    n_cand = int(np.count_nonzero(candidates(cols)))
    n_with = len(cols["row"]) - skipped["not_assembled"] - skipped.get("infeasible", 0) - sum(
        skipped["without_value"].values())
    if n_cand == 0:
        raise InfeasibleError("pareto: no design of the results is feasible (or assembles): there is no front")
    order = idx[np.lexsort([np.asarray(cols[c], dtype=float)[idx] * s for c, s in zip(names, signs)][::-1])] \
        if idx.size else idx
    units = meta.get("units", {}) if isinstance(meta.get("units"), dict) else {}
    if args.plot is not None:
        from ..study.plots import pareto_plot

        pareto_plot(cols, idx, names, signs, units, args.plot, dpi=args.dpi)
        wrote(args.plot, args)
    if args.out is not None:
        write({k: np.asarray(v)[order] for k, v in cols.items()}, args.out,
              {**meta, "pareto": {"minimize": list(args.minimize or []), "maximize": list(args.maximize or [])}})
        wrote(args.out, args)
    fields = [c for c in cols if c not in names and c not in ("row", "assembles", "reason", "feasible", "notes")
              and c in units and np.asarray(cols[c]).dtype.kind == "f"]
    rows = [{"row": int(cols["row"][i]), **{c: _num(cols[c][i]) for c in names}, **{c: _num(cols[c][i]) for c in fields}}
            for i in order]
    if args.json:
        print_json({"results": str(args.results), "objectives": [{"column": c, "sense": "minimize" if s > 0 else
                                                                  "maximize"} for c, s in zip(names, signs)],
                    "candidates": n_cand, "compared": n_with, "left_out": skipped, "front": rows}, indent=2)
        return 0
    print(f"{len(rows)} non-dominated of {n_with:,} candidate designs ("
          + ", ".join(f"{'min' if s > 0 else 'max'} {c}" for c, s in zip(names, signs)) + ")")
    print(_left_out_line(skipped, len(cols["row"])))
    keys = ["row", *names, *fields]
    print("\t".join(keys))
    for r in rows[:SHOWN_ROWS]:
        print("\t".join("" if r[k] is None else (str(r[k]) if k == "row" else f"{r[k]:.6g}") for k in keys))
    if len(rows) > SHOWN_ROWS:
        print(f"... {len(rows) - SHOWN_ROWS} more (--out FILE or --json for all)")
    return 0


def _left_out_line(skipped: dict, n: int) -> str:
    """One line: how many of the n rows were left out, and why."""
    parts = []
    if skipped["not_assembled"]:
        parts.append(f"{skipped['not_assembled']:,} do not assemble")
    if skipped.get("infeasible"):
        parts.append(f"{skipped['infeasible']:,} fail a constraint")
    for col, k in skipped["without_value"].items():
        if k:
            parts.append(f"{k:,} have no {col} (see their notes: a pipe out of reach, the planner refused, ...)")
    total = skipped["not_assembled"] + skipped.get("infeasible", 0) + sum(skipped["without_value"].values())
    return f"left out {total:,} of {n:,} rows" + (": " + "; ".join(parts) if parts else "")


def _num(x):
    x = float(x)
    return None if math.isnan(x) else x
