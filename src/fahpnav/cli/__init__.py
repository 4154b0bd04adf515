"""Command-line interface: ``fahpnav <command>``.

Exit codes (``fahpnav.cli.errors``): 2 when the user's input was wrong, and only then: an
``InputError`` (a scenario, a matrix, an option) or an ``OSError`` on a path the user gave,
each one line on stderr naming the problem, never a traceback and never a half-written
output. 1 for anything else: an outside failure (``ExternalError``, one line) or a bug (one
line saying so; ``--debug`` shows the traceback). 130 when interrupted.
"""

from __future__ import annotations

import sys
import traceback

from .errors import (
    EXIT_FAILURE,
    EXIT_INTERRUPTED,
    EXIT_USAGE,
    ExternalError,
    InputError,
    UsageError,
)
from .parser import build_parser

__all__ = ["main", "build_parser", "UsageError", "EXIT_USAGE", "EXIT_FAILURE"]


def _say(text: str) -> None:
    print(f"fahpnav: {text}", file=sys.stderr)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
    debug = "--debug" in argv  # known before parsing, so that a parse error can show it too
    try:
        parser = build_parser()
        if not argv:
            # Bare ``fahpnav``: the help, on stderr, and exit 2 -- nothing that was asked got
            # done (as ``git`` does, and argparse's own "a command is required").
            parser.print_help(sys.stderr)
            return EXIT_USAGE
        args = parser.parse_args(argv)
        if (args.command in COMPILING and not getattr(args, "quiet", False)
                and sys.stderr.isatty()):  # for a person waiting (a log or a test: no)
            _note_first_compile()
        code = args.func(args)
        sys.stdout.flush()  # here, so that a reader gone (``| head``) is caught below
        return code
    except BrokenPipeError as exc:
        if not _stdout_gone():  # another pipe (a child's): an outside failure, said
            _trace(debug)
            _say(f"error: {exc.strerror or exc}")
            return EXIT_FAILURE
        # the reader of stdout has gone (``fahpnav scenarios | head -1``): stop quietly, as
        # other tools do, and let nothing flush into the closed pipe again at exit (the
        # Python documentation's recipe, its exit code)
        _quiet_stdout()
        return EXIT_FAILURE
    except SystemExit as exc:  # --help, --version: argparse is done and has printed
        return exc.code if isinstance(exc.code, int) else 0
    except InputError as exc:
        _trace(debug)
        _say(f"error: {_one_line(exc)}")
        return EXIT_USAGE
    except OSError as exc:
        _trace(debug)
        if exc.filename is not None:  # a path the user gave (an --out, a scenario file)
            _say(f"error: {exc.filename}: {exc.strerror or exc}")
            return EXIT_USAGE
        _say(f"error: {exc.strerror or exc}")
        return EXIT_FAILURE
    except ExternalError as exc:
        _trace(debug)
        _say(f"error: {_one_line(exc)}")
        return EXIT_FAILURE
    except KeyboardInterrupt:
        _trace(debug)
        _say("interrupted")
        return EXIT_INTERRUPTED
    except Exception as exc:  # noqa: BLE001 - a bug: one line, the traceback on request
        _trace(debug)
        if _interrupted(exc):
            _say("interrupted")
            return EXIT_INTERRUPTED
        _say(f"internal error (a bug in fahpnav, please report it): {type(exc).__name__}: "
             f"{_one_line(exc)}" + ("" if debug else "; rerun with --debug for the traceback"))
        return EXIT_FAILURE


#: The commands that run simulations, and so compile the kernels on their first use.
COMPILING = ("run", "compare", "reproduce", "demo", "sweep", "ablate")


def first_compile_pending(cache_dir) -> bool:
    """True where numba's cache beside the package (``cache_dir``, the kernels'
    ``__pycache__``) is writable and holds no compiled kernel yet: the first run after an
    install, which compiles them (numba caches where it can write: beside the package,
    else in the user's cache, where this cannot tell)."""
    import os
    from pathlib import Path

    d = Path(cache_dir)
    where = d if d.exists() else d.parent
    return os.access(where, os.W_OK) and not any(d.glob("kernels.*.nbi"))


def _note_first_compile() -> None:
    """One line on stderr before the first run after an install: it spends about 20 s
    compiling the kernels, said nowhere else (a new user's trial waited 19 s unknowing)."""
    import importlib.util
    from pathlib import Path

    spec = importlib.util.find_spec("fahpnav.core.kernels")
    if spec is None or spec.origin is None:
        return
    if first_compile_pending(Path(spec.origin).parent / "__pycache__"):
        _say("first run after an install: compiling the kernels (about 20 s, once; later "
             "runs load them)")


def _stdout_gone() -> bool:
    """stdout is a pipe whose reader has closed it (poll reports an error on it)."""
    import select

    try:
        poll = select.poll()
        poll.register(sys.stdout.fileno(), select.POLLOUT)
        return any(ev & (select.POLLERR | select.POLLHUP) for _, ev in poll.poll(0))
    except (OSError, ValueError, AttributeError):  # no pollable stdout: assume it is
        return True


def _quiet_stdout() -> None:
    import os

    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError):  # no real stdout (a test's capture): nothing to close
        pass


def _interrupted(exc: BaseException) -> bool:
    """A Ctrl-C that reached us wrapped: numba, interrupted while it compiles or runs,
    raises another error caused by (or raised while handling) the KeyboardInterrupt."""
    seen: set[int] = set()
    e: BaseException | None = exc
    while e is not None and id(e) not in seen:
        if isinstance(e, KeyboardInterrupt):
            return True
        seen.add(id(e))
        e = e.__cause__ or e.__context__
    return False


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _trace(debug: bool) -> None:
    if debug:
        traceback.print_exc()
