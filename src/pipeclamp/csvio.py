"""Reading numeric columns from CSV files with a header, with one-line errors."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from .errors import InputError, shown_path
from .infile import read_text

#: Largest CSV file read, bytes, and most rows.
MAX_CSV_BYTES = 64 << 20
MAX_CSV_ROWS = 1_000_000


def read_columns(path, required: tuple[str, ...], optional: tuple[str, ...] = (), what: str = "file") -> dict:
    """{column: float array} of the ``required`` and present ``optional`` columns of a CSV file.

    Raises InputError (naming ``what`` and the file) when the file cannot be read, a required
    column is missing, or a value is not a finite number.
    """
    p = Path(path)
    where = f"{what} {shown_path(p)}"
    text = read_text(p, what, MAX_CSV_BYTES, noun="a CSV input")  # a regular file only: never a FIFO or a device
    try:
        rows = []
        reader = csv.DictReader(io.StringIO(text, newline=""))
        header = reader.fieldnames or []
        seen = set()
        for name in header:
            if name in seen:
                raise InputError(f"{where}: the header names the column {name!r} twice (each column once)")
            seen.add(name)
        for row in reader:
            rows.append(row)
            if None in row:  # more values than the header names
                raise InputError(f"{where}: row {reader.line_num} has {len(header) + len(row[None])} values, more than "
                                 f"the {len(header)} columns of the header")
            if any(v is None for v in row.values()):
                raise InputError(f"{where}: row {reader.line_num} has fewer values than the {len(header)} columns of "
                                 "the header")
            if len(rows) > MAX_CSV_ROWS:
                raise InputError(f"{where}: more than {MAX_CSV_ROWS} rows, the most a CSV input may have")
    except csv.Error as exc:
        raise InputError(f"{where}: not a valid CSV file ({exc})") from None
    if not rows or not set(required) <= set(rows[0]):
        extra = f" (and optionally {', '.join(optional)})" if optional else ""
        raise InputError(f"{where}: needs a header with the columns {', '.join(required)}{extra}")
    cols = {}
    for name in required + optional:
        if name not in rows[0]:
            continue
        try:
            cols[name] = np.array([float(r[name]) for r in rows])
        except (TypeError, ValueError):
            raise InputError(f"{where}: column {name} holds a value that is not a number") from None
        if not np.all(np.isfinite(cols[name])):
            raise InputError(f"{where}: column {name} holds a value that is not finite")
    return cols


def time_series(t, values, what: str, name: str) -> tuple[np.ndarray, np.ndarray]:
    """A time series checked: ``t`` (s) and ``values`` of one length (at least 2), finite, t from 0 s or
    later and increasing strictly. ``what`` names the series and ``name`` its values in errors."""
    from .numeric import real_array

    t = real_array(t, f"{what}: t", "s", finite=False)
    v = real_array(values, f"{what}: {name}", "its unit", finite=False)
    if t.ndim != 1 or t.shape != v.shape or len(t) < 2:
        raise InputError(f"{what}: needs matching t and {name} columns with at least 2 samples")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
        raise InputError(f"{what}: every t and {name} must be a finite number")
    if t[0] < 0 or np.any(np.diff(t) <= 0):
        raise InputError(f"{what}: t must start at 0 s or later and increase strictly")
    return t, v


def write_table(path, columns: dict, option: str = "--csv") -> None:
    """Named columns into one CSV file (through :func:`pipeclamp.outdir.atomic_output`: ``path`` is
    whole or untouched): ``columns`` maps a name to ``(unit, values)``, the header reads
    ``name (unit)`` as ``simulate --csv`` writes it; numbers round-trip (``repr``), a NaN is an
    empty cell, text values are written as they are."""
    from .outdir import atomic_output

    names = list(columns)
    values = [list(columns[k][1]) for k in names]
    rows = max((len(v) for v in values), default=0)
    with atomic_output(path, option, newline="") as f:
        w = csv.writer(f)
        w.writerow([f"{k} ({columns[k][0]})" if columns[k][0] else k for k in names])
        for i in range(rows):
            w.writerow([_cell(v[i]) if i < len(v) else "" for v in values])


def _cell(x) -> str:
    if isinstance(x, str):
        return x
    x = float(x)
    return "" if x != x else repr(x)
