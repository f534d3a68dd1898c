"""A dependency-free text progress bar (stderr), used when ``progress=True``.

On a terminal the bar redraws itself in place (``\\r``); when the stream is not a terminal (a
log file, a CI job, a pipe) it prints a plain line at every 10 % instead, as tqdm does, so
the log holds a few readable lines and no carriage returns.
"""

from __future__ import annotations

import sys
import time


def _is_tty(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False


class ProgressBar:
    """Callable ``bar(done, total)``; prints at most ~10 updates per second (a terminal) or a
    line per 10 % (anything else)."""

    def __init__(self, label: str = "simulating", width: int = 30, stream=None):
        self.label = label
        self.width = width
        self.stream = stream if stream is not None else sys.stderr
        self.tty = _is_tty(self.stream)
        self.start = time.perf_counter()
        self._last = 0.0
        self._last_decile = -1

    def __call__(self, done: int, total: int) -> None:
        now = time.perf_counter()
        frac = done / total if total else 1.0
        if not self.tty:
            decile = int(frac * 10 + 1e-9)
            if decile == self._last_decile:
                return
            self._last_decile = decile
        elif done < total and now - self._last < 0.1:
            return
        self._last = now
        filled = int(round(frac * self.width))
        bar = "#" * filled + "-" * (self.width - filled)
        elapsed = now - self.start
        eta = elapsed / frac - elapsed if frac > 0 else float("nan")
        left = f"~{eta:5.1f}s left" if eta == eta else "time left unknown"
        text = f"{self.label} [{bar}] {100 * frac:5.1f}%  {elapsed:6.1f}s elapsed, {left}"
        if self.tty:
            self.stream.write(f"\r{text}")
            if done >= total:
                self.stream.write("\n")
        else:
            self.stream.write(text + "\n")
        self.stream.flush()
