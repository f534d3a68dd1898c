"""A dependency-free text progress bar (stderr), used when ``progress=True``."""

from __future__ import annotations

import sys
import time


class ProgressBar:
    """Callable ``bar(done, total)``; prints at most ~10 updates per second."""

    def __init__(self, label: str = "simulating", width: int = 30, stream=None):
        self.label = label
        self.width = width
        self.stream = stream if stream is not None else sys.stderr
        self.start = time.perf_counter()
        self._last = 0.0

    def __call__(self, done: int, total: int) -> None:
        now = time.perf_counter()
        if done < total and now - self._last < 0.1:
            return
        self._last = now
        frac = done / total if total else 1.0
        filled = int(round(frac * self.width))
        bar = "#" * filled + "-" * (self.width - filled)
        elapsed = now - self.start
        eta = elapsed / frac - elapsed if frac > 0 else float("nan")
        self.stream.write(f"\r{self.label} [{bar}] {100 * frac:5.1f}%  {elapsed:6.1f}s elapsed, ~{eta:5.1f}s left")
        if done >= total:
            self.stream.write("\n")
        self.stream.flush()
