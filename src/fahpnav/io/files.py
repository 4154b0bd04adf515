"""Output files at the edge: atomic (and optionally durable) writes, JSON of numpy data."""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path

__all__ = ["atomic_write", "write_json", "jsonable"]


@contextlib.contextmanager
def _named(path):
    """An ``OSError`` inside names ``path``, the file asked for, not the temporary file
    beside it that the error was about."""
    try:
        yield
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from None


@contextlib.contextmanager
def atomic_write(path, mode="w", durable: bool = False):
    """Write to a temporary file beside ``path`` and rename it into place on success.

    ``durable``: also fsync the file before the rename and the directory after it, so that
    once this returns the file survives a crash or power loss (the sweep's per-run parts).
    """
    path = Path(path)
    tmp, fh = None, None
    try:  # from the file's creation on: a Ctrl-C during the chmod left it behind (CI)
        with _named(path):
            fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.",
                                       suffix=".tmp")
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; outputs get ordinary permissions
        with os.fdopen(fd, mode) as fh:
            yield fh
            if durable:
                fh.flush()
                os.fsync(fh.fileno())
        with _named(path):  # a directory there, say
            os.replace(tmp, path)
        if durable:
            dfd = os.open(path.parent, os.O_RDONLY)
            try:
                os.fsync(dfd)
            finally:
                os.close(dfd)
    except BaseException:
        if tmp is not None:
            if fh is None:  # not yet the file object's to close
                with contextlib.suppress(OSError):
                    os.close(fd)
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        raise


def jsonable(obj):
    """Plain JSON types: numpy arrays and scalars converted, non-finite floats as None."""
    import numpy as np

    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    return obj


def write_json(path, obj) -> None:
    with atomic_write(path) as fh:
        json.dump(obj, fh, indent=2, allow_nan=False)
        fh.write("\n")
