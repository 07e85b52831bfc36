"""The capture envelope: many starting states of the stand, which are captured, and the peak impact force.

:func:`envelope` evaluates :func:`~.run.capture` on the grid of starting offsets (X, Y) and
velocities (VX, VY) given as ranges (``lo:hi:n`` each, m and m/s), one task per starting state on
Dask: its local process pool (one process per core; the CasADi integration holds the interpreter),
or a dask.distributed cluster at ``scheduler`` (``tcp://HOST:PORT``), as the study engine runs.
A task takes the design as its TOML text, so it is small and picklable. The rows come back in grid
order whatever order the tasks finish in.

Each row: the starting state, ``captured``, ``time_to_clamp_s`` (NaN where not captured),
``peak_contact_force_N`` (the largest normal force of any claw: the impact), ``final_clamp_force_N``
and ``energy_residual_J``. :func:`write_parquet` writes them with pyarrow, :func:`envelope_figure`
maps them: one panel per starting velocity, the offsets captured as dots, the others as crosses,
the colour the peak impact force.
"""

from __future__ import annotations

import math
import os

import numpy as np

from ..errors import InputError

#: The columns of an envelope, in order, and their units.
COLUMNS = {"offset_x_m": "m", "offset_y_m": "m", "velocity_x_m_per_s": "m/s", "velocity_y_m_per_s": "m/s", "captured": "1",
           "time_to_clamp_s": "s", "peak_contact_force_N": "N", "final_clamp_force_N": "N", "energy_residual_J": "J"}
#: Most starting states of one envelope.
MAX_ROWS = 2000


def parse_range(text, option: str) -> list[tuple[float, float, int]]:
    """``lo:hi:n,lo:hi:n`` (the X and the Y range; ``v`` alone is the single value v)."""
    parts = str(text).split(",")
    if len(parts) != 2:
        raise InputError(f"{option}: give the X and the Y range, XLO:XHI:NX,YLO:YHI:NY (or single values), got {text!r}")
    out = []
    for p in parts:
        f = p.split(":")
        try:
            if len(f) == 1:
                v = float(f[0])
                lo, hi, n = v, v, 1
            elif len(f) == 3:
                lo, hi, n = float(f[0]), float(f[1]), int(f[2])
            else:
                raise ValueError
        except ValueError:
            raise InputError(f"{option}: {p!r} is not LO:HI:N (N a whole number) or a single value") from None
        if not (math.isfinite(lo) and math.isfinite(hi)) or n < 1 or (n == 1 and lo != hi) or (n > 1 and hi <= lo):
            raise InputError(f"{option}: {p!r}: need finite LO < HI and N >= 2, or a single value")
        out.append((lo, hi, n))
    return out


def grid(offset_range, velocity_range) -> np.ndarray:
    """The starting states (rows X, Y, VX, VY) of the ranges, in order (X slowest)."""
    count = math.prod(n for _, _, n in (*offset_range, *velocity_range))
    if count > MAX_ROWS:  # before the grid is built (1e12 states would not fit in memory)
        raise InputError(f"--offset-range, --velocity-range: {count} starting states, more than {MAX_ROWS}")
    axes = [np.linspace(lo, hi, n) for lo, hi, n in (*offset_range, *velocity_range)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 4)


def _one(text: str, source: str, row, kw: dict) -> dict:
    from ..design import parse_design
    from .run import capture

    design = parse_design(text, source)
    r = capture(design, offset=(row[0], row[1]), velocity=(row[2], row[3]), **kw)
    sm = r.summary()
    peak = max((c["peak_contact_force_N"] for h in sm["hands"].values() for c in h["claws"]), default=0.0)
    return {"offset_x_m": float(row[0]), "offset_y_m": float(row[1]), "velocity_x_m_per_s": float(row[2]),
            "velocity_y_m_per_s": float(row[3]), "captured": bool(sm["captured"]),
            "time_to_clamp_s": float("nan") if sm["time_to_clamp_s"] is None else sm["time_to_clamp_s"],
            "peak_contact_force_N": float(peak),
            "final_clamp_force_N": float("nan") if sm["final_clamp_force_N"] is None else sm["final_clamp_force_N"],
            "energy_residual_J": r.energy["residual_J"]}


def envelope(design, offset_range, velocity_range, scheduler: str | None = None, workers: int | None = None,
             plain: bool = False, **kw) -> dict[str, np.ndarray]:
    """The envelope's columns (:data:`COLUMNS`) over the grid of the ranges (module docstring); ``kw``
    go to :func:`~.run.capture` (pipe, sequence, drive, duration, ...); ``plain``: a plain loop."""
    rows = grid(offset_range, velocity_range)
    text, source = design.to_toml(), design.source or "design"
    kw = dict(kw)
    if plain:
        out = [_one(text, source, r, kw) for r in rows]
    elif scheduler is None:
        import dask

        tasks = [dask.delayed(_one, pure=True)(text, source, tuple(r), kw) for r in rows]
        n = workers or os.cpu_count() or 1
        out = list(dask.compute(*tasks, scheduler="processes" if n > 1 and len(rows) > 1 else "sync",
                                num_workers=n))
    else:
        from ..study.address import connect

        client = connect(scheduler)  # the form checked before connecting (as the studies do)
        with client:
            futures = [client.submit(_one, text, source, tuple(r), kw, pure=False) for r in rows]
            out = client.gather(futures)
    return {k: np.array([o[k] for o in out]) for k in COLUMNS}


def write_parquet(cols: dict, path, option: str = "--out"):
    """Write the envelope to a Parquet file (units in the schema's metadata); the path written."""
    import io

    import pyarrow as pa
    import pyarrow.parquet as pq

    from ..outdir import check_file, write_file

    p = check_file(path, option)
    table = pa.table({k: pa.array(v) for k, v in cols.items()})
    table = table.replace_schema_metadata({f"unit:{k}": u for k, u in COLUMNS.items()})
    buf = io.BytesIO()
    pq.write_table(table, buf)
    return write_file(p, buf.getvalue(), option)


def write_csv(cols: dict, path, option: str = "--out"):
    """Write the envelope to a CSV file, the columns of :data:`COLUMNS` with their units in the header
    (``name (unit)``, as ``simulate --csv``); ``captured`` as 1 or 0."""
    from ..csvio import write_table

    write_table(path, {k: (u, np.asarray(cols[k], dtype=float)) for k, u in COLUMNS.items()}, option)
    return path


def write_rows(cols: dict, path, option: str = "--out"):
    """The envelope to ``path``, Parquet or CSV by its extension (``.parquet``, ``.csv``)."""
    if str(path).lower().endswith(".csv"):
        return write_csv(cols, path, option)
    return write_parquet(cols, path, option)


def envelope_figure(cols: dict, path=None, dpi: int | None = None, title: str = "capture envelope"):
    """The envelope's map (module docstring); written to ``path`` where given, else the Figure."""
    from .. import figstyle as fs
    from ..plots import DPI, new_figure, save_figure

    v = np.column_stack([cols["velocity_x_m_per_s"], cols["velocity_y_m_per_s"]])
    speeds = np.unique(v, axis=0)
    n = len(speeds)
    ncol = min(n, 3)
    nrow = int(math.ceil(n / ncol))
    fig = new_figure(figsize=(fs.DOUBLE, 2.6 * nrow + 0.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(nrow, ncol)).ravel()
    peak = cols["peak_contact_force_N"] / 1e3
    vmax = float(np.max(peak)) if len(peak) and np.max(peak) > 0 else 1.0
    sc = None
    for ax, sp in zip(axes, speeds):
        k = np.all(v == sp, axis=1)
        cap = cols["captured"][k]
        x, y = cols["offset_x_m"][k] * 1e3, cols["offset_y_m"][k] * 1e3
        sc = ax.scatter(x[cap], y[cap], c=peak[k][cap], vmin=0, vmax=vmax, marker="o", s=40, label="captured")
        sc = ax.scatter(x[~cap], y[~cap], c=peak[k][~cap], vmin=0, vmax=vmax, marker="x", s=40, label="not captured")
        ax.set_title(f"start velocity ({sp[0]:g}, {sp[1]:g}) m/s", fontsize=fs.TITLE_FONT)
        ax.set_xlabel("offset X (mm)")
        ax.set_ylabel("offset Y (mm)")
        ax.grid(True, alpha=fs.GRID_ALPHA)
        ax.legend(fontsize=6)
    for ax in axes[n:]:
        ax.set_visible(False)
    if sc is not None:
        fig.colorbar(sc, ax=axes[:n].tolist(), label="peak contact force (kN)")
    fig.suptitle(title, fontsize=fs.SUPTITLE_FONT)
    if path is not None:
        return save_figure(fig, path, dpi=dpi or DPI)
    return fig
