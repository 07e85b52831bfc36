"""A study's results on disk: Parquet (pyarrow) or CSV, with what reproduces them in the metadata.

Columns: ``row`` (the sample's number), the varied fields and the fields the study computes for
each row (start angles, pipe centre), ``assembles`` and ``reason``, the metrics, ``feasible``
(with constraints) and ``notes``; each column's SI unit is in its name (``l1_m``, ``swing_deg``,
``peak_force_N``) and in the metadata's ``units``. A missing value is null (Parquet) or empty (CSV),
never NaN.

The metadata (Parquet: the schema's ``pipeclamp`` entry; CSV: the first line, ``# pipeclamp: ``
and one line of JSON, which :func:`read` takes back and ``pyarrow.csv.read_csv(path,
pyarrow.csv.ReadOptions(skip_rows=1))`` or ``csv.DictReader`` over the lines that do not start with ``#``
skip) records the design
file's text and name, the hand, the sweep's arguments, the samples' description, the units and
the versions of pipeclamp, numpy and scipy: running ``pipeclamp sweep`` again with those
arguments on that design gives the same rows.
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
from pathlib import Path

import numpy as np

from ..errors import InputError, shown, shown_path
from ..infile import open_input
from ..outdir import atomic_output, write_file

FORMATS = (".parquet", ".csv")
#: The largest results file read back, bytes.
MAX_READ = 4 << 30
_META = "pipeclamp"


def check_path(path, option: str = "--out") -> str:
    suffix = Path(str(path)).suffix.lower()
    if suffix not in FORMATS:
        raise InputError(f"{option}: the results file must end in .parquet or .csv, got {shown_path(path)}")
    return suffix


def check_columns(columns) -> dict[str, np.ndarray]:
    """The results' columns as arrays: a dict of non-empty, printable text names (no line breaks) to
    one-dimensional arrays of one length, of numbers, booleans or text (no
    complex numbers, dates or objects of other kinds); InputError naming the column otherwise."""
    if not isinstance(columns, dict) or not columns:
        raise InputError(f"columns: expected a dict of column names to arrays, got {type(columns).__name__}"
                         + (" (empty)" if isinstance(columns, dict) else ""))
    out, n = {}, None
    for k, v in columns.items():
        if not isinstance(k, str) or not k or not k.isprintable():
            raise InputError(f"columns: a column's name must be printable text, got {k!r}")
        try:
            a = np.asarray(v)
        except (TypeError, ValueError):
            raise InputError(f"columns: column {k!r} is not an array of one length") from None
        if a.ndim != 1:
            raise InputError(f"columns: column {k!r} must be one-dimensional, got shape {a.shape}")
        if a.dtype.kind not in "biufUO":
            raise InputError(f"columns: column {k!r} holds {a.dtype.name} values (numbers, booleans or text only)")
        if a.dtype.kind == "O" and not all(isinstance(x, (str, bool, int, float, np.generic)) and
                                           not isinstance(x, (complex, np.complexfloating)) for x in a):
            raise InputError(f"columns: column {k!r} holds values that are not numbers, booleans or text")
        if n is None:
            n = len(a)
        elif len(a) != n:
            raise InputError(f"columns: column {k!r} has {len(a)} values, the first column {n}")
        out[k] = a
    return out


def write(columns: dict[str, np.ndarray], path, metadata: dict, option: str = "--out") -> None:
    """Write the results (``columns`` in order) to ``path`` (``.parquet`` or ``.csv``) atomically;
    InputError (one line) for columns or metadata that cannot be written (:func:`check_columns`)."""
    suffix = check_path(path, option)
    columns = check_columns(columns)
    if not isinstance(metadata, dict):
        raise InputError(f"metadata: expected a dict, got {type(metadata).__name__}")
    try:
        meta = json.dumps(metadata, allow_nan=False, sort_keys=True)
    except (TypeError, ValueError) as exc:
        raise InputError(f"metadata: cannot be written as JSON ({exc})") from None
    if suffix == ".parquet":
        import pyarrow as pa
        import pyarrow.parquet as pq

        arrays = {}
        for k, v in columns.items():
            v = np.asarray(v)
            if v.dtype.kind == "f":
                arrays[k] = pa.array(v, from_pandas=True)  # NaN -> null
            elif v.dtype.kind in "OU":
                arrays[k] = pa.array(v.astype(object), type=pa.string()).dictionary_encode()  # few distinct texts
            else:
                arrays[k] = pa.array(v)
        table = pa.table(arrays).replace_schema_metadata({_META: meta})
        buf = io.BytesIO()
        pq.write_table(table, buf)
        write_file(path, buf.getvalue(), option)
        return
    with atomic_output(path, option, newline="") as f:
        f.write(f"# {_META}: {meta}\n")
        w = csv.writer(f)
        keys = list(columns)
        w.writerow(keys)
        cols = [np.asarray(columns[k]) for k in keys]
        n = len(cols[0]) if cols else 0
        for i in range(n):
            w.writerow([_cell(c[i]) for c in cols])


def _cell(x) -> str:
    if isinstance(x, (bool, np.bool_)):
        return "true" if x else "false"
    if isinstance(x, (float, np.floating)):
        return "" if math.isnan(x) else repr(float(x))
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    return str(x)


def read(path, option: str = "the results file") -> tuple[dict[str, np.ndarray], dict]:
    """(columns, metadata) of a results file written by :func:`write`."""
    suffix = check_path(path, option)
    p = Path(path)
    with open_input(p, option, MAX_READ, noun="a results file") as f:  # a regular file only, never a FIFO or a device
        return _read(f, p, suffix, option)


def _read(f, p: Path, suffix: str, option: str) -> tuple[dict[str, np.ndarray], dict]:
    if suffix == ".parquet":
        import pyarrow.parquet as pq

        try:
            table = pq.read_table(f)
        except Exception as exc:  # noqa: BLE001 - pyarrow raises many kinds for a damaged file
            raise InputError(f"{option} {shown_path(p)}: not a Parquet file of results ({type(exc).__name__})") from None
        raw = (table.schema.metadata or {}).get(_META.encode())
        meta = _meta(raw.decode() if raw else None, p, option)
        cols = {}
        for name in table.column_names:
            col = table.column(name)
            kind = str(col.type)
            if kind in ("double", "float"):
                cols[name] = col.to_numpy(zero_copy_only=False).astype(float)
            elif kind == "bool":
                cols[name] = np.array(col.to_pylist(), dtype=bool)
            elif kind.startswith("int"):
                cols[name] = col.to_numpy(zero_copy_only=False)
            else:
                cols[name] = np.array(col.to_pylist(), dtype=object)
        return cols, meta
    try:
        with io.TextIOWrapper(f, encoding="utf-8", newline="") as f:
            first = f.readline()
            if not first.startswith(f"# {_META}: "):
                raise InputError(f"{option} {shown_path(p)}: not a CSV file of results (no '# {_META}:' line)")
            meta = _meta(first[len(f"# {_META}: "):], p, option)
            rows = list(csv.reader(f))
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{option} {shown_path(p)}: cannot be read ({getattr(exc, 'strerror', None) or exc})") from None
    if not rows:
        raise InputError(f"{option} {shown_path(p)}: no header row")
    head, body = rows[0], rows[1:]
    cols = {}
    for j, name in enumerate(head):
        vals = [r[j] if j < len(r) else "" for r in body]
        try:
            cols[name] = _parse_column(name, vals)
        except InputError as exc:
            raise InputError(f"{option} {shown_path(p)}: {exc}") from None
    return cols, meta


def _parse_column(name: str, vals: list[str]) -> np.ndarray:
    if name == "row":
        if not all(re.fullmatch(r"[0-9]{1,15}", v) for v in vals):
            bad = next(v for v in vals if not re.fullmatch(r"[0-9]{1,15}", v))
            raise InputError(f"column 'row': {shown(bad)} is not a row number (a whole number >= 0)")
        return np.array([int(v) for v in vals], dtype=np.int64)
    if all(v in ("true", "false") for v in vals) and vals:
        return np.array([v == "true" for v in vals], dtype=bool)
    try:
        return np.array([float(v) if v != "" else np.nan for v in vals], dtype=float)
    except ValueError:
        return np.array(vals, dtype=object)


def _meta(text, p, option) -> dict:
    try:
        meta = json.loads(text) if text else None
    except ValueError:
        meta = None
    if not isinstance(meta, dict):
        raise InputError(f"{option} {shown_path(p)}: its pipeclamp metadata is missing or damaged")
    return meta
