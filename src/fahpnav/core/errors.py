"""The one input-error type: what the user gave (a scenario, a matrix, an option, a path)
cannot be used; and the one type for outside failures.

Every user-facing error type subclasses ``InputError`` (``ScenarioError``, ``FAHPError``,
``ConfigError``, ``SweepError``, ``GenerateError``, the CLI's ``UsageError``), so the CLI
answers it with one line and exit code 2, and answers anything else (a bug) with exit 1.
It subclasses ``ValueError`` so that library callers who catch ``ValueError`` keep working.
"""

from __future__ import annotations

__all__ = ["InputError", "ExternalError", "did_you_mean"]


class InputError(ValueError):
    """The user's input cannot be used; the message names the input and the problem."""


def did_you_mean(word, choices) -> str:
    """``"did you mean 'x'? "`` for the closest of ``choices`` to ``word``, or ``""``: the
    hint a message about an unknown name puts before its list of the valid ones."""
    import difflib

    close = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1)
    return f"did you mean {close[0]!r}? " if close else ""


class ExternalError(RuntimeError):
    """Something outside fahpnav failed while it worked (a worker process killed, a Ray
    node lost): neither the user's input nor a bug. The CLI prints one line, exit code 1."""
