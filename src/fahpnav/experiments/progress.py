"""Progress of long work on stderr: a bar with an ETA on a terminal, one line per 10% in a
log (so a CI log gets lines, not carriage returns)."""

from __future__ import annotations

import sys
import time

__all__ = ["Bar", "clock"]


class Bar:
    """A minimal progress bar on stderr with an ETA; on a non-terminal (CI logs) one line per
    10%. ``done``: items already finished before this bar started (a resumed sweep); the ETA
    is the time per item measured since then times the items left."""

    def __init__(self, total: int, label: str, enabled: bool = True, done: int = 0):
        self.total, self.n, self.label, self.enabled = total, done, label, enabled
        self.start, self.t0 = done, time.monotonic()
        self.tty = sys.stderr.isatty()

    def eta(self) -> str:
        elapsed = time.monotonic() - self.t0
        if self.n >= self.total:
            return f"in {clock(elapsed)}"
        if self.n == self.start:
            return "ETA -"
        return f"ETA {clock(elapsed / (self.n - self.start) * (self.total - self.n))}"

    def step(self, what: str = "") -> None:
        self.n += 1
        if not self.enabled:
            return
        w = 28
        fill = int(w * self.n / self.total)
        line = (f"{self.label} [{'#' * fill}{'.' * (w - fill)}] {self.n}/{self.total} "
                f"{self.eta():<10} {what:<28}")
        if self.tty:
            sys.stderr.write("\r" + line + ("\n" if self.n == self.total else ""))
        elif (10 * self.n) // self.total > (10 * (self.n - 1)) // self.total:
            sys.stderr.write(line.rstrip() + "\n")
        sys.stderr.flush()


def clock(seconds: float) -> str:
    m, s = divmod(int(round(seconds)), 60)
    return f"{m // 60}:{m % 60:02d}:{s:02d}" if m >= 60 else f"{m}:{s:02d}"
