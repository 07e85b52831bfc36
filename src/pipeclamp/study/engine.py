"""Running a study on Dask: chunks of rows as tasks, on local threads or a dask.distributed cluster.

A :class:`Study` is everything a chunk needs (the design file's text, the hand, the design space,
the metrics' options), small and picklable, so the same task runs in a local thread or on a
worker of a cluster. :func:`run_chunk` evaluates rows ``start`` to ``stop - 1``: one call of the
C batch entry for the kinematic metrics (ctypes releases the GIL, so threads run in parallel),
array operations for the rest, no Python per design.

* ``scheduler=None``: Dask's local threaded scheduler, one thread per core;
* ``scheduler="tcp://HOST:PORT"``: an existing dask.distributed cluster (its workers need
  pipeclamp installed and a C compiler, or its cache); the same chunks give the same numbers.

The rows come back in their order whatever order the chunks finish in, so a study's results do
not depend on the engine.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..design import parse_design
from .fields import hand_fields
from .metrics import Options, evaluate
from .space import Space

#: Rows per task: between these, about four tasks per worker. At most 25,000: a chunk's arrays then stay
#: in the processor's caches (on the benchmark's machine 20 % less time per row than chunks of 100,000).
CHUNK_MIN, CHUNK_MAX = 10_000, 25_000
#: Rows per task at most for the claw metrics (each row evaluates a grid of 401 points per array).
CHUNK_CLAWS = 10_000


@dataclass(frozen=True)
class Study:
    """A study: the design file's ``text`` (and ``source``, its name), the ``hand``, the ``space``
    of rows and the metrics' ``options``."""

    text: str
    source: str
    hand: str
    space: Space
    options: Options

    @property
    def rows(self) -> int:
        return self.space.rows


@lru_cache(maxsize=8)
def _design(text: str, source: str):
    return parse_design(text, source)


def study_design(study: Study):
    """The study's design (parsed once per process)."""
    return _design(study.text, study.source)


def run_chunk(study: Study, start: int, stop: int, unit=None) -> dict[str, np.ndarray]:
    """The result columns of rows ``start`` to ``stop - 1`` (``unit``: their lhs samples)."""
    design = study_design(study)
    fields = hand_fields(design, study.hand)
    values = study.space.values(start, stop, None if unit is None else _Slice(unit, start))
    cols = evaluate(design, study.hand, fields, values, stop - start, study.options)
    return {"row": np.arange(start, stop, dtype=np.int64), **cols}


class _Slice:
    """The lhs samples of one chunk, indexed as the whole sample would be."""

    def __init__(self, unit, start):
        self.unit, self.start = unit, start

    def __getitem__(self, key):
        return self.unit[key.start - self.start:key.stop - self.start]


def chunk_size(study: Study, workers: int, chunk: int | None = None) -> int:
    """Rows per task: ``chunk`` if given, else about four tasks per worker within
    [CHUNK_MIN, CHUNK_MAX] (at most CHUNK_CLAWS with the claw metrics)."""
    if chunk is not None:
        return chunk
    size = min(max(math.ceil(study.rows / (4 * max(workers, 1))), CHUNK_MIN), CHUNK_MAX)
    if {"clamp_force", "clamp_force_seated", "reach"} & set(study.options.metrics):
        size = min(size, CHUNK_CLAWS)
    return size


def chunks(study: Study, size: int) -> list[tuple[int, int]]:
    n = study.rows
    return [(a, min(a + size, n)) for a in range(0, n, size)]


def concat(parts: list[dict]) -> dict[str, np.ndarray]:
    """The columns of chunks, in row order."""
    keys = list(parts[0])
    return {k: np.concatenate([p[k] for p in parts]) for k in keys}


def run(study: Study, scheduler: str | None = None, workers: int | None = None, chunk: int | None = None,
        progress=None, plain: bool = False) -> dict[str, np.ndarray]:
    """Every row of ``study``: on Dask's local threads (``scheduler`` None) or the dask.distributed
    scheduler at ``scheduler``; ``plain``: a plain loop over the same chunks (no Dask, for
    comparison); ``progress(done_rows)`` is called as chunks finish."""
    workers = workers or os.cpu_count() or 1
    size = chunk_size(study, workers, chunk)
    parts = chunks(study, size)
    unit = study.space.unit_samples()

    def unit_of(a, b):
        return None if unit is None else unit[a:b]

    def tick(rows):
        if progress is not None:
            progress(rows)

    if plain:
        results = []
        for a, b in parts:
            results.append(run_chunk(study, a, b, unit_of(a, b)))
            tick(b - a)
        return concat(results)
    if scheduler is None:
        import dask
        from dask.callbacks import Callback

        class Ticks(Callback):
            def _posttask(self, key, result, dsk, state, worker_id):
                if isinstance(result, dict) and "row" in result:
                    tick(len(result["row"]))

        tasks = [dask.delayed(run_chunk, pure=True)(study, a, b, unit_of(a, b)) for a, b in parts]
        with Ticks():
            results = dask.compute(*tasks, scheduler="threads", num_workers=workers)
        return concat(list(results))
    return _distributed(study, scheduler, parts, unit_of, tick)


def _distributed(study, address, parts, unit_of, tick):
    from distributed import as_completed

    from .address import connect

    client = connect(address)  # the form checked before connecting
    try:
        shared = client.scatter(study, broadcast=True)
        futures = [client.submit(run_chunk, shared, a, b, unit_of(a, b), pure=False) for a, b in parts]
        where = {f.key: i for i, f in enumerate(futures)}
        results = [None] * len(futures)
        with client.as_current():
            for fut, res in as_completed(futures, with_results=True):
                results[where[fut.key]] = res
                tick(len(res["row"]))
        return concat(results)
    finally:
        client.close()
