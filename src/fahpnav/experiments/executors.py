"""Where a sweep's runs execute: in this process, a local process pool, or Ray.

Each executor is a context manager with ``map_unordered(fn, items)``, yielding results as
runs finish. The pools keep at most two runs per CPU submitted at a time, so memory stays
bounded on a large grid and a stop cancels little. Leaving the ``with`` block on an error or
Ctrl-C cancels what has not started and stops the workers; whatever was already yielded has
been stored by the caller. A run's own exception is the caller's business (``sweep.execute``
turns it into a failed row); an exception here means the machinery failed: a worker was
killed, or Ray lost a node.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import itertools
import logging
import os
import signal
import socket
from concurrent.futures.process import BrokenProcessPool

from ..io.sweep_store import SweepError, SweepStopped

__all__ = ["make_executor", "Serial", "LocalPool", "RayPool", "check_reachable"]

_RESUME = "the finished runs are kept: continue with --resume"


def make_executor(kind: str, workers: int | None = None, address: str | None = None):
    """``local`` (``workers`` processes, default one per core; one runs in this process)
    or ``ray`` (join ``address``, e.g. ``auto``, or start a local instance of ``workers``
    CPUs)."""
    if kind == "ray":
        return RayPool(workers, address)
    if kind != "local":
        raise SweepError(f"unknown executor {kind!r}; choose local or ray")
    if address:
        raise SweepError("--address goes with --executor ray")
    n = workers or os.cpu_count() or 1
    return Serial() if n == 1 else LocalPool(n)


class Serial:
    """In this process, one run after the other (``--workers 1``)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def map_unordered(self, fn, items):
        for item in items:
            yield fn(item)


class _Windowed:
    window = 2
    pending: set

    def __enter__(self):
        self.pending = set()
        return self

    def map_unordered(self, fn, items):
        it = iter(items)
        while True:
            for item in itertools.islice(it, max(0, self.window - len(self.pending))):
                self.pending.add(self._submit(fn, item))
            if not self.pending:
                return
            for h in self._ready():
                self.pending.discard(h)
                yield self._result(h)


def _ignore_sigint() -> None:
    # Ctrl-C reaches the whole process group: only the parent handles it (and stops us)
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class LocalPool(_Windowed):
    """``concurrent.futures.ProcessPoolExecutor`` with ``workers`` processes."""

    def __init__(self, workers: int):
        self.pool = cf.ProcessPoolExecutor(workers, initializer=_ignore_sigint)
        self.window = 2 * workers

    def _submit(self, fn, item):
        return self.pool.submit(fn, item)

    def _ready(self):
        return cf.wait(self.pending, return_when=cf.FIRST_COMPLETED)[0]

    def _result(self, h):
        try:
            return h.result()
        except BrokenProcessPool:
            raise SweepStopped(f"a worker process died (killed, or out of memory); {_RESUME}") \
                from None

    def __exit__(self, exc_type, *exc):
        if exc_type is None:
            self.pool.shutdown(wait=True)
            return False
        procs = list((getattr(self.pool, "_processes", None) or {}).values())
        self.pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:  # runs in flight are not waited for: they run again on --resume
            p.terminate()
        for p in procs:
            p.join(10)
        return False


#: How long to wait for a cluster's address to answer before refusing it, seconds. Ray's own
#: connection retries take minutes on an address where nothing listens.
CONNECT_TIMEOUT = 10.0


def check_reachable(address: str, timeout: float = CONNECT_TIMEOUT) -> None:
    """Refuse (``SweepError``, one line) a Ray address ``[ray://]HOST:PORT`` where nothing
    accepts a TCP connection within ``timeout`` seconds: before ``ray.init`` hangs on it."""
    hostport = address.split("://", 1)[-1].rstrip("/")
    host, sep, port = hostport.rpartition(":")
    if not sep or not port.isdigit() or not host:
        raise SweepError(f"--address {address!r}: expected HOST:PORT (e.g. 10.0.0.5:6379) "
                         "or auto")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout).close()
    except OSError as exc:
        reason = "timed out" if isinstance(exc, TimeoutError) else (exc.strerror or str(exc))
        raise SweepError(f"--address {address}: cannot reach the Ray cluster there "
                         f"({reason}); is `ray start --head` running on it?") from None


class RayPool(_Windowed):
    """Ray tasks of one CPU each: on the cluster at ``address`` (``auto``: the one this
    machine belongs to), or on a local instance started here with ``workers`` CPUs. A Ray
    that is already initialised in this process (a test's ``ray.init``) is used as it is."""

    def __init__(self, workers: int | None, address: str | None):
        try:
            import ray
        except ImportError:
            raise SweepError("--executor ray needs Ray: pip install 'fahpnav[ray]'") from None
        self.ray = ray
        self.owned = not ray.is_initialized()
        if self.owned and address and address != "auto":
            check_reachable(address)
        if self.owned:
            kw = {"address": address} if address else {"num_cpus": workers}
            try:
                ray.init(**kw, include_dashboard=False, logging_level=logging.WARNING)
            except (ConnectionError, RuntimeError, ValueError) as exc:
                where = f"the Ray cluster at {address}" if address else "a local Ray instance"
                raise SweepError(f"cannot reach {where}: {str(exc).strip().splitlines()[0]}") \
                    from None
        self.window = 2 * max(1, int(ray.cluster_resources().get("CPU", 1)))
        self.remote: dict = {}

    def _submit(self, fn, item):
        if fn not in self.remote:
            self.remote[fn] = self.ray.remote(num_cpus=1)(fn)
        return self.remote[fn].remote(item)

    def _ready(self):
        return self.ray.wait(list(self.pending), num_returns=1)[0]

    def _result(self, h):
        try:
            return self.ray.get(h)
        except self.ray.exceptions.RayError as exc:
            raise SweepStopped(f"a Ray task failed ({type(exc).__name__}); {_RESUME}") from None

    def __exit__(self, exc_type, *exc):
        try:
            if exc_type is not None:
                for ref in self.pending:
                    with contextlib.suppress(Exception):  # already finished, or gone
                        self.ray.cancel(ref, force=True)
        finally:
            if self.owned:
                self.ray.shutdown()
        return False
