"""The non-dominated designs of a study: its Pareto front over some metrics.

Row p dominates row q when it is no worse in every objective and better in one (each objective
minimized or maximized). The front is the rows no row dominates, among the candidates: the
feasible rows (``feasible``, else ``assembles``) whose objectives all have values. Two
objectives: sorted by the first, a row is on the front iff its second beats every row before it
(O(n log n)); more: each candidate, in lexicographic order, against the front so far (no later row
can dominate an earlier one in that order).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError, shown
from .metrics import METRICS, metric_columns


def resolve(columns, name: str, option: str, meta=None) -> str:
    """The column of a metric (``min_time`` -> ``min_time_s``, a metric of your own by its NAME, from the
    metadata) or the column itself; InputError otherwise."""
    if name in columns and name not in ("row", "reason", "notes"):
        return name
    own = (meta or {}).get("own_metrics") if isinstance(meta, dict) else None
    for m in own if isinstance(own, list) else ():
        if isinstance(m, dict) and m.get("name") == name and m.get("column") in columns:
            return m["column"]
    if name in METRICS and name not in ("assembles", "reach"):
        col = metric_columns(name)[0][0]
        if col in columns:
            return col
    numeric = [k for k, v in columns.items() if np.asarray(v).dtype.kind == "f"][:40]
    raise InputError(f"{option}: {shown(name)} is not a metric of these results (numeric columns: {', '.join(numeric)})")


def check_results(columns, meta, objectives=(), option: str = "the results file") -> None:
    """InputError (one line, naming the column) unless ``columns`` and ``meta`` are a sweep's results a
    front can be taken of: a ``row`` column of distinct whole numbers >= 0, ``assembles`` (and
    ``feasible``) of true/false, every objective column numbers (no text), column names printable,
    the metadata's ``units`` text by column."""
    from ..errors import printable

    n = None
    for name, v in columns.items():
        if not isinstance(name, str) or not name or printable(name) != name or any(ord(c) < 32 or ord(c) == 127
                                                                                   for c in name):
            raise InputError(f"{option}: the column name {shown(name)} is not printable text")
        v = np.asarray(v)
        if v.ndim != 1 or (n is not None and len(v) != n):
            raise InputError(f"{option}: column {shown(name)} does not have one value per row")
        n = len(v)
    if "row" not in columns:
        raise InputError(f"{option}: no 'row' column: not results of pipeclamp sweep")
    row = np.asarray(columns["row"])
    if row.dtype.kind == "f":
        whole = np.isfinite(row) & (row == np.round(row)) & (np.abs(row) < 2 ** 53)
        if not whole.all():
            raise InputError(f"{option}: column 'row' has values that are not whole numbers (first at position "
                             f"{int(np.argmin(whole))})")
        columns["row"] = row = row.astype(np.int64)
    if row.dtype.kind not in "iu":
        raise InputError(f"{option}: column 'row' has values that are not whole numbers")
    if row.size and (row.min() < 0 or np.unique(row).size != row.size):
        raise InputError(f"{option}: column 'row' has negative or repeated row numbers")
    for key in ("assembles", "feasible"):
        if key in columns and np.asarray(columns[key]).dtype.kind != "b":
            raise InputError(f"{option}: column {shown(key)} must be true or false in every row")
    for col in objectives:
        v = np.asarray(columns[col])
        if v.dtype.kind not in "fiu":
            raise InputError(f"{option}: column {shown(col)} holds text, not numbers: it cannot be an objective")
    units = meta.get("units", {}) if isinstance(meta, dict) else None
    if units is not None and (not isinstance(units, dict) or not all(isinstance(k, str) and isinstance(u, str)
                                                                      for k, u in units.items())):
        raise InputError(f"{option}: its metadata's 'units' must map column names to unit text")
    import json

    try:
        json.dumps(meta, allow_nan=False)
    except (ValueError, TypeError):
        raise InputError(f"{option}: its metadata holds a number that is not finite (NaN or infinity)") from None


def left_out(columns, objectives) -> dict:
    """How many rows are not candidates, and why: not assembled, infeasible (a constraint fails),
    and per objective column the feasible rows without a value (a pipe out of reach, ...)."""
    ok = np.asarray(columns["assembles"], dtype=bool) if "assembles" in columns else np.ones(len(columns["row"]), bool)
    out = {"not_assembled": int(np.count_nonzero(~ok))}
    if "feasible" in columns:
        feas = np.asarray(columns["feasible"], dtype=bool)
        out["infeasible"] = int(np.count_nonzero(ok & ~feas))
        ok = ok & feas
    missing = {}
    for col in objectives:
        has = np.isfinite(np.asarray(columns[col], dtype=float))
        missing[col] = int(np.count_nonzero(ok & ~has))
        ok = ok & has
    out["without_value"] = missing
    return out


def candidates(columns) -> np.ndarray:
    """The rows that may be on the front: feasible (or, without constraints, assembled)."""
    key = "feasible" if "feasible" in columns else "assembles"
    if key not in columns:
        raise InputError("the results have neither a feasible nor an assembles column: not results of pipeclamp sweep")
    return np.array(columns[key], dtype=bool)  # a copy: callers narrow it


def front(values: np.ndarray) -> np.ndarray:
    """Indices of the non-dominated rows of ``values`` (n x k, every objective to be minimized, finite)."""
    values = np.asarray(values, dtype=float)
    n, k = values.shape
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    order = np.lexsort(values.T[::-1])
    v = values[order]
    if k == 1:
        return np.sort(order[v[:, 0] == v[0, 0]])
    if k == 2:
        f1, f2 = v[:, 0], v[:, 1]
        start = np.searchsorted(f1, f1, side="left")  # the first row of each row's group of equal f1
        prefix = np.minimum.accumulate(f2)
        before = np.where(start > 0, prefix[np.maximum(start - 1, 0)], np.inf)
        dominated = (before <= f2) | (f2[start] < f2)
        return np.sort(order[~dominated])
    keep: list[int] = []
    block = np.empty((0, k))
    for i in range(n):
        p = v[i]
        if block.size and np.any(np.all(block <= p, axis=1) & np.any(block < p, axis=1)):
            continue
        keep.append(i)
        block = np.vstack([block, p])
    return np.sort(order[np.array(keep, dtype=np.int64)])


def pareto(columns, minimize=(), maximize=(), meta=None) -> tuple[np.ndarray, list[str], list[int]]:
    """(the front's row positions in ``columns``, the objective columns, their signs: +1 minimized, -1
    maximized) of a study's results (``meta``: its metadata, for the metrics of your own by name)."""
    objectives = [(resolve(columns, m, "--minimize", meta), 1) for m in minimize or ()]
    objectives += [(resolve(columns, m, "--maximize", meta), -1) for m in maximize or ()]
    if not objectives:
        raise InputError("pareto: give the objectives, --minimize METRIC and/or --maximize METRIC")
    names = [c for c, _ in objectives]
    if len(set(names)) != len(names):
        raise InputError("pareto: an objective is given twice")
    for c in names:
        if np.asarray(columns[c]).dtype.kind not in "fiu":
            raise InputError(f"pareto: column {shown(c)} holds text, not numbers: it cannot be an objective")
    ok = candidates(columns)
    vals = np.column_stack([np.asarray(columns[c], dtype=float) * s for c, s in objectives])
    ok &= np.all(np.isfinite(vals), axis=1)
    idx = np.nonzero(ok)[0]
    return idx[front(vals[idx])], names, [s for _, s in objectives]
