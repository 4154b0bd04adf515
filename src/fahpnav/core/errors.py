"""The one input-error type: what the user gave (a scenario, a matrix, an option, a path)
cannot be used; and the one type for outside failures.

Every user-facing error type subclasses ``InputError`` (``ScenarioError``, ``FAHPError``,
``ConfigError``, ``SweepError``, ``GenerateError``, the CLI's ``UsageError``), so the CLI
answers it with one line and exit code 2, and answers anything else (a bug) with exit 1.
It subclasses ``ValueError`` so that library callers who catch ``ValueError`` keep working.
"""

from __future__ import annotations

__all__ = ["InputError", "ExternalError"]


class InputError(ValueError):
    """The user's input cannot be used; the message names the input and the problem."""


class ExternalError(RuntimeError):
    """Something outside fahpnav failed while it worked (a worker process killed, a Ray
    node lost): neither the user's input nor a bug. The CLI prints one line, exit code 1."""
