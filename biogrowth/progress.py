"""Progress of long work: a one-line bar on stderr, drawn only on a terminal."""
from __future__ import annotations

import math
import sys
import time


class Progress:
    """A one-line progress bar on stderr, drawn only when the stream is a terminal."""

    def __init__(self, total, label="sweep", stream=None, enabled=None, width=28, interval=0.1):
        self.stream = sys.stderr if stream is None else stream
        if enabled is None:
            try:
                enabled = bool(self.stream.isatty())
            except (AttributeError, ValueError):
                enabled = False
        self.enabled, self.total, self.label, self.width, self.interval = enabled, total, label, width, interval
        self.done = self.failed = 0
        self.start = time.perf_counter()
        self._drawn = 0.0
        self._any = False

    def update(self, failed=False):
        self.done += 1
        self.failed += bool(failed)
        self.draw(force=self.done >= self.total)

    def line(self) -> str:
        frac = self.done / self.total if self.total else 1.0
        full = int(round(frac * self.width))
        elapsed = time.perf_counter() - self.start
        eta = elapsed / self.done * (self.total - self.done) if self.done else float("nan")
        text = (f"{self.label} [{'#' * full}{'.' * (self.width - full)}] {self.done}/{self.total}"
                f" {100 * frac:3.0f}%  {_clock(elapsed)}")
        if self.done < self.total and self.done:
            text += f"  eta {_clock(eta)}"
        if self.failed:
            text += f"  {self.failed} failed"
        return text

    def draw(self, force=False):
        if not self.enabled or not self.total:
            return
        now = time.perf_counter()
        if not force and now - self._drawn < self.interval:
            return
        self._drawn = now
        self.stream.write("\r" + self.line() + "\x1b[K")
        self.stream.flush()
        self._any = True

    def close(self):
        if self.enabled and self._any:
            self.stream.write("\n")
            self.stream.flush()


def _clock(seconds) -> str:
    if not math.isfinite(seconds):
        return "?"
    m, s = divmod(int(round(seconds)), 60)
    h, m = divmod(m, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"
