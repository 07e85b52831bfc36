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


def resolve(columns, name: str, option: str) -> str:
    """The column of a metric (``min_time`` -> ``min_time_s``) or the column itself; InputError otherwise."""
    if name in columns and name not in ("row", "reason", "notes"):
        return name
    if name in METRICS and name not in ("assembles", "reach"):
        col = metric_columns(name)[0][0]
        if col in columns:
            return col
    numeric = [k for k, v in columns.items() if np.asarray(v).dtype.kind == "f"]
    raise InputError(f"{option}: {shown(name)} is not a metric of these results (numeric columns: {', '.join(numeric)})")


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


def pareto(columns, minimize=(), maximize=()) -> tuple[np.ndarray, list[str], list[int]]:
    """(the front's row positions in ``columns``, the objective columns, their signs: +1 minimized, -1
    maximized) of a study's results."""
    objectives = [(resolve(columns, m, "--minimize"), 1) for m in minimize or ()]
    objectives += [(resolve(columns, m, "--maximize"), -1) for m in maximize or ()]
    if not objectives:
        raise InputError("pareto: give the objectives, --minimize METRIC and/or --maximize METRIC")
    names = [c for c, _ in objectives]
    if len(set(names)) != len(names):
        raise InputError("pareto: an objective is given twice")
    ok = candidates(columns)
    vals = np.column_stack([np.asarray(columns[c], dtype=float) * s for c, s in objectives])
    ok &= np.all(np.isfinite(vals), axis=1)
    idx = np.nonzero(ok)[0]
    return idx[front(vals[idx])], names, [s for _, s in objectives]
