"""Progress of long work on stderr, aware of where stderr goes.

On a terminal: a tqdm bar (count, rate, ETA) redrawn in place. Anywhere else (a CI log, a
file, a pipe): no carriage returns, one plain line per 10% (tqdm's own text), so a log
reads as lines. ``enabled=False`` (the CLI's ``--quiet``) shows nothing. ``delay``: show
nothing until the work has taken that long (a run that ends in a second stays quiet).
"""

from __future__ import annotations

import sys
import time

from tqdm import tqdm

__all__ = ["Bar", "clock"]


class Bar:
    """``Bar(total, label)``, then ``step(what)`` per item done (or ``update(n)`` to set
    the count); ``close()`` at the end (or use it as a context manager). ``done``: items
    finished before this bar started (a resumed sweep): the ETA counts only the others.
    ``unit``: what an item is (``runs``, ``cycles``, ``frames``)."""

    def __init__(self, total: int, label: str, enabled: bool = True, done: int = 0,
                 unit: str = "runs", delay: float = 0.0, stream=None):
        self.total, self.n, self.label, self.unit = int(total), int(done), label, unit
        self.start, self.t0, self.delay = int(done), time.monotonic(), float(delay)
        self.stream = sys.stderr if stream is None else stream
        self.enabled = bool(enabled) and self.total > 0
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.last_decile = (10 * self.n) // max(1, self.total)
        self.what, self.printed = "", self.n  # the last note; the count last printed
        self.bar = None
        if self.enabled and self.tty:
            self.bar = tqdm(total=self.total, initial=self.n, desc=label, unit=f" {unit}",
                            file=self.stream, delay=self.delay, dynamic_ncols=True,
                            leave=True, mininterval=0.2)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def step(self, what: str = "") -> None:
        self.update(self.n + 1, what)

    def update(self, n: int, what: str = "") -> None:
        """The count is now ``n``."""
        n = min(int(n), self.total)
        grew, self.n = n - self.n, n
        self.what = what or self.what
        if not self.enabled or grew <= 0:
            return
        if self.bar is not None:
            if what:
                self.bar.set_postfix_str(what, refresh=False)
            self.bar.update(grew)
            return
        decile = (10 * n) // self.total
        if decile > self.last_decile:
            self.last_decile = decile
            if time.monotonic() - self.t0 >= self.delay:
                self._line(what)

    def _line(self, what: str) -> None:
        elapsed = time.monotonic() - self.t0
        rate = (self.n - self.start) / elapsed if elapsed > 0 else None
        text = tqdm.format_meter(self.n, self.total, elapsed, ncols=0, prefix=self.label,
                                 unit=f" {self.unit}", rate=rate, initial=self.start)
        self.stream.write(text.replace("\r", "") + (f" {what}" if what else "") + "\n")
        self.stream.flush()
        self.printed = self.n

    def finish(self, what: str = "") -> None:
        """The work ended at the count so far, short of ``total`` (a run home before its
        time limit): the bar closes at 100% of what was done, not at "22%" (a new user's
        trial); in a log, a last line says so if any line was printed."""
        if not self.enabled or self.n >= self.total:
            return
        self.total, self.what = max(self.n, 1), what or self.what
        if self.bar is not None:
            self.bar.total = self.total
            if what:
                self.bar.set_postfix_str(what, refresh=False)
            self.bar.refresh()
        elif self.printed > self.start:
            self._line(self.what)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None
        elif (self.enabled and self.printed not in (self.n, self.start)
              and time.monotonic() - self.t0 >= self.delay):
            # a log's last line: where the work ended (a run ends before its time limit,
            # between two tenths of it), once something was printed before it
            self._line(self.what)


def clock(seconds: float) -> str:
    m, s = divmod(int(round(seconds)), 60)
    return f"{m // 60}:{m % 60:02d}:{s:02d}" if m >= 60 else f"{m}:{s:02d}"
