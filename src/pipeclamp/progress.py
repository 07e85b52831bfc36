"""Feedback on long work: a progress line on the terminal (tqdm, on standard error).

Shown only where it helps: when standard error is a terminal, unless the command was given
``--quiet`` (or ``PIPECLAMP_QUIET`` is set), and only for work that lasts longer than
:data:`DELAY` seconds (``PIPECLAMP_PROGRESS_DELAY``). Nothing here changes a result; with no terminal it does nothing at all.

* :func:`working` (a block of unknown length: a spinner with the elapsed time);
* :func:`steps` (an iterable of known length: a bar);
* :func:`bar` (a bar of a known total that the caller advances, from any thread).
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
import time

#: Seconds before anything is shown (``PIPECLAMP_PROGRESS_DELAY`` changes it).
DELAY = 2.0


def _delay() -> float:
    try:
        return max(0.0, float(os.environ.get("PIPECLAMP_PROGRESS_DELAY", DELAY)))
    except ValueError:
        return DELAY
_quiet = False


def set_quiet(quiet: bool) -> None:
    """Silence (or not) every progress line of this process (the CLI's ``--quiet``)."""
    global _quiet
    _quiet = bool(quiet)


def enabled() -> bool:
    """Whether progress is shown: standard error is a terminal and nobody asked for quiet."""
    if _quiet or os.environ.get("PIPECLAMP_QUIET"):
        return False
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


@contextlib.contextmanager
def working(label: str):
    """A spinner with the elapsed time for the block's work, shown after :data:`DELAY` seconds."""
    if not enabled():
        yield
        return
    from tqdm import tqdm

    done = threading.Event()
    delay = _delay()

    def spin():
        bar = None
        start = time.monotonic()
        while not done.wait(0.2):
            if bar is None and time.monotonic() - start >= delay:
                bar = tqdm(desc=f"pipeclamp: {label}", total=None, file=sys.stderr, leave=False,
                           bar_format="{desc} {elapsed}")
            if bar is not None:
                bar.update(0)
                bar.refresh()
        if bar is not None:
            bar.close()

    thread = threading.Thread(target=spin, daemon=True)
    thread.start()
    try:
        yield
    finally:
        done.set()
        thread.join()


def steps(iterable, label: str, total: int | None = None):
    """``iterable`` with a progress bar (after :data:`DELAY` seconds), or as it is without a terminal."""
    if not enabled():
        return iterable
    from tqdm import tqdm

    return tqdm(iterable, desc=f"pipeclamp: {label}", total=total, file=sys.stderr, leave=False, delay=_delay())


def bar(total: int, label: str, unit: str = "it"):
    """A bar of ``total`` ``unit`` (advance it with ``update(n)``, end it with ``close()``), shown after
    :data:`DELAY` seconds; None without a terminal."""
    if not enabled():
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=f"pipeclamp: {label}", unit=unit, unit_scale=True, file=sys.stderr, leave=False,
                delay=_delay())
