"""Exit codes and what the CLI says: 2 for the user's input and only that, 1 for an outside
failure or a bug (one line; ``--debug`` for the traceback); ``--version``; bare
``fahpnav``; every subcommand's help."""

import errno
import sys

import pytest

import fahpnav
from fahpnav import cli
from fahpnav.cli import errors, parser
from fahpnav.core.ahp import FAHPError
from fahpnav.core.errors import ExternalError, InputError
from fahpnav.io.sweep_store import SweepError, SweepStopped
from fahpnav.planners.config import ConfigError
from fahpnav.sim.generate import GenerateError
from fahpnav.sim.scenario import ScenarioError


@pytest.mark.parametrize("cls", [ScenarioError, FAHPError, ConfigError, SweepError,
                                 GenerateError, errors.UsageError])
def test_every_user_facing_error_is_an_input_error(cls):
    assert issubclass(cls, InputError) and issubclass(cls, ValueError)


def test_a_stopped_sweep_is_an_outside_failure_not_input():
    assert issubclass(SweepStopped, ExternalError) and not issubclass(SweepStopped, InputError)


def _raising(exc):
    def fn(args):
        raise exc
    return fn


def _patch(monkeypatch, exc):
    """Make `fahpnav scenarios` raise ``exc``."""
    monkeypatch.setattr(parser.c, "cmd_scenarios", _raising(exc))


def test_a_bug_is_exit_1_with_one_line_that_says_so(monkeypatch, capsys):
    _patch(monkeypatch, RuntimeError("boom"))
    assert cli.main(["scenarios"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "a bug" in err and "RuntimeError: boom" in err and "--debug" in err


def test_a_plain_value_error_is_a_bug_too(monkeypatch, capsys):
    # before: every ValueError read as the user's fault (exit 2)
    _patch(monkeypatch, ValueError("internal"))
    assert cli.main(["scenarios"]) == 1
    assert "a bug" in capsys.readouterr().err


def _wrapped_interrupt(how: str) -> BaseException:
    """What numba leaves when Ctrl-C comes while it runs (a SystemError caused by the
    interrupt) or while it compiles (another error raised during its handling)."""
    try:
        raise KeyboardInterrupt
    except KeyboardInterrupt as ki:
        if how == "cause":
            err = SystemError("returned a result with an exception set")
            err.__cause__ = ki
            return err
        try:
            raise RuntimeError("no compiled object yet")
        except RuntimeError as err:
            return err


@pytest.mark.parametrize("how", ["cause", "context"])
def test_a_wrapped_ctrl_c_is_an_interrupt_not_a_bug(monkeypatch, capsys, how):
    _patch(monkeypatch, _wrapped_interrupt(how))
    assert cli.main(["scenarios"]) == 130
    assert capsys.readouterr().err.strip() == "fahpnav: interrupted"


def test_debug_shows_the_traceback(monkeypatch, capsys):
    _patch(monkeypatch, RuntimeError("boom"))
    assert cli.main(["--debug", "scenarios"]) == 1
    err = capsys.readouterr().err
    assert "Traceback (most recent call last)" in err and err.rstrip().endswith("boom")
    assert cli.main(["scenarios", "--debug"]) == 1  # also after the subcommand
    assert "Traceback" in capsys.readouterr().err


def test_input_error_is_exit_2_one_line(monkeypatch, capsys):
    _patch(monkeypatch, ScenarioError("f.yaml: robots: expected a list"))
    assert cli.main(["scenarios"]) == 2
    assert capsys.readouterr().err == "fahpnav: error: f.yaml: robots: expected a list\n"


def test_os_error_on_a_path_is_exit_2_naming_it(monkeypatch, capsys):
    _patch(monkeypatch, PermissionError(errno.EACCES, "Permission denied", "/x/out.png"))
    assert cli.main(["scenarios"]) == 2
    assert capsys.readouterr().err == "fahpnav: error: /x/out.png: Permission denied\n"


def test_os_error_without_a_path_and_outside_failures_are_exit_1(monkeypatch, capsys):
    _patch(monkeypatch, OSError(errno.ENOSPC, "No space left on device"))
    assert cli.main(["scenarios"]) == 1
    err = capsys.readouterr().err
    assert "No space left" in err and "bug" not in err
    _patch(monkeypatch, SweepStopped("a worker process died; continue with --resume"))
    assert cli.main(["scenarios"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--resume" in err and "bug" not in err


def test_interrupt_is_130(monkeypatch, capsys):
    _patch(monkeypatch, KeyboardInterrupt())
    assert cli.main(["scenarios"]) == 130
    assert capsys.readouterr().err == "fahpnav: interrupted\n"


def test_version(cli, capsys):
    code, out, _ = cli("--version")
    assert code == 0 and out.strip() == f"fahpnav {fahpnav.__version__}"
    code, out, _ = cli("run", "sim2-2", "--version")  # after the command too (README)
    assert code == 0 and out.strip() == f"fahpnav {fahpnav.__version__}"


@pytest.mark.parametrize("args", [("compare", "sim2-2", "--seed", "1"),
                                  ("run", "sim2-2", "--pl", "orca"),
                                  ("sweep", "sim2-2", "--seed", "2", "--out", "x")])
def test_a_prefix_of_an_option_is_refused_not_taken_for_it(cli, tmp_path, args):
    # argparse's default took `compare --seed 1` for --seeds 1 and `sweep --seed 2` for
    # seeds 0-1, silently (a new user's trial): a different experiment than asked for
    code, out, err = cli(*args, cwd=tmp_path)
    assert code == 2 and out == "" and "unrecognized arguments: " + args[2] in err, err
    assert not any(tmp_path.iterdir())


def test_bare_fahpnav_prints_the_help_and_exits_2(cli):
    code, out, err = cli()
    assert code == 2 and out == ""
    assert "usage: fahpnav" in err and "sweep" in err and "Exit codes" in err


def test_unknown_command_is_one_line(cli):
    code, out, err = cli("rnu")
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "invalid choice: 'rnu'" in err


COMMANDS = ["weights", "scenarios", "validate", "run", "compare", "reproduce", "sweep",
            "ablate", "plot-sweep", "demo", "generate circle", "generate random-swap",
            "generate warehouse"]


@pytest.mark.parametrize("command", COMMANDS)
def test_every_subcommand_has_a_description_and_its_defaults(command, capsys):
    assert cli.main([*command.split(), "--help"]) == 0
    text = capsys.readouterr().out
    head = text.split("\n\n")[1]  # the description, after the usage
    assert not head.startswith(("positional", "options")) and len(head) > 40, text
    assert "--debug" in text and "--quiet" in text
    options = text.split("\noptions:")[1]
    if "--seeds" in options:
        assert "(default: " in options.split("--seeds")[1].split("\n  --")[0], options
    if command not in ("weights", "scenarios", "validate"):  # every command that writes
        assert "--force" in text


def test_help_states_units(capsys):
    cli.main(["run", "--help"])
    run = capsys.readouterr().out
    assert "times in s" in run and "[0, 0.5]" in run
    cli.main(["generate", "circle", "--help"])
    assert "20 px" in capsys.readouterr().out
    cli.main(["generate", "warehouse", "--help"])
    assert "1.1 m" in capsys.readouterr().out


def test_scenarios_table_states_units(cli):
    code, out, _ = cli("scenarios")
    assert code == 0
    rows = {line.split()[0]: line for line in out.splitlines() if line.startswith("sim")}
    assert " px " in rows["sim2-8"] and "760 x 720 px" in rows["sim2-8"]
    assert " m " in rows["sim3-1"] and "R 1.1 m" in rows["sim3-1"]
    assert "times in s" in out


def test_a_reader_gone_from_the_pipe_is_no_error():
    """``fahpnav planners fahp-cgt | head -1``: the reader closes the pipe early; the CLI
    stops without a word (it said "fahpnav: error: Broken pipe")."""
    import shlex
    import subprocess
    import sys

    cmd = f"{shlex.quote(sys.executable)} -m fahpnav.cli planners fahp-cgt | true"
    out = subprocess.run(["bash", "-o", "pipefail", "-c", cmd], capture_output=True,
                         text=True, timeout=120)
    assert out.stderr == ""
    assert out.returncode == 1  # the Python documentation's recipe: quiet, status 1


def test_help_quotes_the_connect_timeout_and_the_demo_default_of_make_demo():
    """Help and README had drifted apart (a new user's trial): the --address refusal time
    is the executor's CONNECT_TIMEOUT, and `fahpnav demo`'s default seeds what `make demo`
    passes."""
    import re
    from pathlib import Path

    from fahpnav.experiments.executors import CONNECT_TIMEOUT

    p = parser.build_parser()
    sub = next(a for a in p._actions if a.dest == "command").choices
    address = next(a for a in sub["sweep"]._actions if a.dest == "address")
    assert f"refused within {CONNECT_TIMEOUT:g} s" in address.help
    make = (Path(__file__).resolve().parents[1] / "Makefile").read_text()
    seeds = int(re.search(r"fahpnav demo .*--seeds (\d+)", make).group(1))
    assert sub["demo"].get_default("seeds") == seeds


def test_a_directory_given_as_a_scenario_and_an_uncreatable_output_are_named(cli, tmp_path):
    """A new user's trial: ``fahpnav run <a directory>`` said "no such file", and an --out
    where no file can be made named the hidden temporary file beside it."""
    code, out, err = cli("run", str(tmp_path), "--out", str(tmp_path / "o"))
    assert code == 2 and err.strip() == f"fahpnav: error: {tmp_path}: is a directory, not a " \
                                         "scenario file"
    assert not (tmp_path / "o").exists()
    from fahpnav.io.files import atomic_write

    where = tmp_path / "missing" / "x.yaml"
    with pytest.raises(OSError) as exc, atomic_write(where) as fh:
        fh.write("x")
    assert exc.value.filename == str(where) and ".tmp" not in str(exc.value)
    (tmp_path / "d").mkdir()  # the rename onto a directory fails: named, nothing left
    with pytest.raises(OSError) as exc, atomic_write(tmp_path / "d") as fh:
        fh.write("x")
    assert exc.value.filename == str(tmp_path / "d") and ".tmp" not in str(exc.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d"]


def test_an_interrupt_before_the_first_write_leaves_no_temporary_file(monkeypatch, tmp_path):
    # a Ctrl-C between the temporary file's creation and the first write (its chmod)
    # left a .tmp beside a sweep's parts (CI, test_ctrl_c_exits_130_with_a_resume_hint)
    import os

    from fahpnav.io.files import atomic_write

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "chmod", interrupted)
    with pytest.raises(KeyboardInterrupt), atomic_write(tmp_path / "x.json") as fh:
        fh.write("x")
    assert list(tmp_path.iterdir()) == []


def test_only_a_gone_stdout_is_quiet(monkeypatch, tmp_path, capsys):
    """A broken pipe of stdout's reader ends quietly; one from elsewhere (a child process's
    pipe) is said as an error (the review: every BrokenPipeError was silenced)."""
    import os

    r, w = os.pipe()
    with open(w, "w") as out, open(tmp_path / "f", "w") as plain:
        monkeypatch.setattr(sys, "stdout", plain)
        assert not cli._stdout_gone()
        monkeypatch.setattr(sys, "stdout", out)
        assert not cli._stdout_gone()  # its reader still there
        os.close(r)
        assert cli._stdout_gone()
        monkeypatch.setattr(sys, "stdout", plain)
        _patch(monkeypatch, BrokenPipeError(32, "Broken pipe"))
        assert cli.main(["scenarios"]) == 1
        assert capsys.readouterr().err == "fahpnav: error: Broken pipe\n"


def test_the_first_compile_is_announced_only_before_it_happens(tmp_path):
    """The first run after an install compiles the kernels for about 20 s: said once, then
    not (a new user's trial waited 19 s without a word)."""
    cache = tmp_path / "__pycache__"
    assert cli.first_compile_pending(cache)  # nothing compiled, and writable
    cache.mkdir()
    (cache / "kernels.clearance_all-208.py311.nbi").write_bytes(b"")
    assert not cli.first_compile_pending(cache)
    (cache / "kernels.clearance_all-208.py311.nbi").unlink()
    cache.chmod(0o500)
    try:  # a cache numba cannot write here goes to the user's: this cannot tell
        import os

        assert cli.first_compile_pending(cache) is (os.geteuid() == 0)
    finally:
        cache.chmod(0o700)
