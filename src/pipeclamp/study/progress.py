"""The progress of a study on the terminal: a bar of the designs done (:func:`pipeclamp.progress.bar`),
shown on standard error only when it is a terminal and the command was not given ``--quiet``."""

from __future__ import annotations

import threading

from .. import progress


class ProgressBar:
    """``bar(rows)`` adds finished rows (from any thread); :meth:`close` ends the bar."""

    def __init__(self, total: int, label: str = "sweep"):
        self._bar = progress.bar(max(int(total), 1), label, " designs")
        self._lock = threading.Lock()

    def __call__(self, rows: int) -> None:
        if self._bar is not None:
            with self._lock:
                self._bar.update(int(rows))

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
