"""A progress bar on standard error, for a terminal only (never in a pipe, a file or with --quiet)."""

from __future__ import annotations

import sys
import threading
import time


class ProgressBar:
    """``bar(rows)`` adds finished rows; drawn on ``stream`` when it is a terminal and ``enabled``."""

    def __init__(self, total: int, label: str = "sweep", stream=None, enabled: bool = True, width: int = 30):
        self.stream = stream or sys.stderr
        self.total = max(int(total), 1)
        self.label = label
        self.width = width
        self.done = 0
        self.start = time.monotonic()
        self._lock = threading.Lock()
        isatty = getattr(self.stream, "isatty", None)
        self.on = bool(enabled and isatty is not None and isatty())
        self._drawn = False

    def __call__(self, rows: int) -> None:
        with self._lock:
            self.done = min(self.total, self.done + int(rows))
            if self.on:
                self._draw()

    def _draw(self) -> None:
        frac = self.done / self.total
        fill = int(round(frac * self.width))
        elapsed = time.monotonic() - self.start
        eta = elapsed / frac - elapsed if frac > 0 else float("nan")
        text = (f"\r{self.label} [{'#' * fill}{'.' * (self.width - fill)}] {self.done:,}/{self.total:,} designs "
                f"{elapsed:6.1f} s" + (f", {eta:5.1f} s left" if frac < 1 and eta == eta else "          "))
        self.stream.write(text)
        self.stream.flush()
        self._drawn = True

    def close(self) -> None:
        if self.on and self._drawn:
            self.stream.write("\n")
            self.stream.flush()
