"""The CLI's own error: a user error, printed as one line with exit code 2."""

EXIT_USAGE = 2


class UsageError(Exception):
    """A user error: printed as one line, exit code 2."""
