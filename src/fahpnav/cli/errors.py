"""The CLI's exit codes and its own input error.

Exit codes: 0 done; 2 the user's input was wrong (an ``InputError``: a scenario, a matrix,
an option, an output path), and only that; 1 anything else: an outside failure
(``ExternalError``: a killed worker, a lost Ray node) or a bug; 130 interrupted (Ctrl-C).
"""

from ..core.errors import ExternalError, InputError

__all__ = ["EXIT_USAGE", "EXIT_FAILURE", "EXIT_INTERRUPTED", "UsageError", "InputError",
           "ExternalError"]

EXIT_USAGE = 2
EXIT_FAILURE = 1
EXIT_INTERRUPTED = 130


class UsageError(InputError):
    """A command-line option that cannot be used: printed as one line, exit code 2."""
