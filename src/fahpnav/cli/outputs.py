"""The one output policy of every command that writes (``--out``).

* Checked before any work: an ``--out`` directory that exists and is not empty, or an
  ``--out`` file that exists, is refused (exit 2) unless ``--force``; with ``--force`` the
  command writes into it, replacing the files of the same name and leaving the others (a
  sweep or an ablation also removes its own previous files: sweep.json, parts/, ...).
  ``sweep`` and ``ablate`` continue their own directory with ``--resume``. A directory
  where a file is expected, or the reverse, is refused even with ``--force``; so is a
  place that cannot be created or written.
* Created only when about to write, and removed again if the command fails or is
  interrupted after creating it: no failure leaves an empty directory or a half-written
  output behind (a sweep keeps a directory that holds a finished run, for ``--resume``).
"""

from __future__ import annotations

import contextlib
import os
import shutil
from collections.abc import Callable
from pathlib import Path

from .errors import UsageError

__all__ = ["OutDir", "OutFile"]


def _creatable(path: Path, option: str, what: str) -> None:
    """The nearest existing ancestor of ``path`` is a writable directory."""
    parent = path.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise UsageError(f"{option} {path}: cannot create output {what}: {parent} is a file")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UsageError(f"{option} {path}: cannot create output {what}: {parent} is not "
                         "writable")


class OutDir:
    """An output directory under the policy above; ``make()`` creates it, ``guard()``
    removes it on failure if this command created it."""

    def __init__(self, path, *, force: bool = False, resume: bool = False,
                 option: str = "--out", resumable: bool = False):
        self.path, self.option = Path(path), option
        self.existed = self.path.exists()
        p = self.path
        if p.exists() and not p.is_dir():
            raise UsageError(f"{option} {p}: is a file, not a directory")
        if p.is_dir():
            if not os.access(p, os.W_OK | os.X_OK):
                raise UsageError(f"{option} {p}: output directory is not writable")
            if any(p.iterdir()) and not (force or resume):
                what = ("add --resume to continue in it or --force to start anew" if resumable
                        else "add --force to write into it")
                raise UsageError(f"{option} {p}: output directory is not empty; {what}, or "
                                 "choose another")
        else:
            _creatable(p, option, "directory")
        self.before = {q.name for q in p.iterdir()} if p.is_dir() else set()

    def stale(self, written) -> str | None:
        """A note naming what an earlier command left in the directory beside ``written``
        (--force replaces only the files of the same name: a compare with --video, then one
        without, left the old videos beside the new table; a new user's trial), or None."""
        old = sorted(self.before - set(written))
        if not old:
            return None
        shown = ", ".join(old[:5]) + (f" and {len(old) - 5} more" if len(old) > 5 else "")
        return (f"fahpnav: note: {self.path} also holds {len(old)} older file"
                f"{'s' * (len(old) > 1)}, not from this run: {shown}")

    def make(self) -> Path:
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:  # what the access test above cannot tell (/proc as root)
            raise UsageError(f"{self.option} {self.path}: cannot create output directory: "
                             f"{exc.strerror or exc}") from None
        return self.path

    @contextlib.contextmanager
    def guard(self, keep: Callable[[Path], bool] | None = None):
        """On any failure inside, remove the directory if it did not exist before (and
        ``keep(path)`` is not true: a sweep with a finished run in it)."""
        try:
            yield self
        except BaseException:
            if not self.existed and self.path.is_dir() and not (keep and keep(self.path)):
                shutil.rmtree(self.path, ignore_errors=True)
            raise


class OutFile:
    """An output file under the policy above (written atomically by the command)."""

    def __init__(self, path, *, force: bool = False, option: str = "--out"):
        self.path = p = Path(path)
        if p.is_dir():
            raise UsageError(f"{option} {p}: is a directory, not a file")
        if p.exists() and not force:
            raise UsageError(f"{option} {p}: file exists; add --force to replace it")
        if not p.exists():
            if not p.parent.is_dir():
                raise UsageError(f"{option} {p}: no such directory {p.parent}")
            if not os.access(p.parent, os.W_OK | os.X_OK):
                raise UsageError(f"{option} {p}: directory {p.parent} is not writable")
