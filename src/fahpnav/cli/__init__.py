"""Command-line interface: ``fahpnav <command>``.

Every user error ends in one line on stderr naming the problem and exit code 2, never a
traceback and never a half-written output.
"""

from __future__ import annotations

import sys

from .errors import EXIT_USAGE, UsageError
from .parser import build_parser

__all__ = ["main", "build_parser", "UsageError", "EXIT_USAGE"]


def main(argv=None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return args.func(args)
    except (UsageError, ValueError, OSError) as exc:
        print(f"fahpnav: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("fahpnav: interrupted", file=sys.stderr)
        return 130


