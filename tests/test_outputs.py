"""The one output policy (``fahpnav.cli.outputs``): an --out that is a non-empty directory or
an existing file is refused unless --force; no failure leaves an empty directory or a
half-written output; animations (GIF, MP4) and progress on stderr."""

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fahpnav import cli
from fahpnav.io.scenarios import scenario_yaml
from fahpnav.sim import generate


def _full(tmp_path):
    d = tmp_path / "full"
    d.mkdir()
    (d / "keep.txt").write_text("mine\n")
    return d


@pytest.mark.parametrize("args", [
    ["run", "sim2-2"],
    ["compare", "sim2-2", "--seeds", "1", "--planners", "fahp-cgt"],
    ["reproduce", "--seeds", "1"],
    ["demo", "--seeds", "1"],
    ["sweep", "sim2-2"],
    ["ablate", "sim2-2", "--seeds", "1"],
])
def test_a_non_empty_out_is_refused_without_force(cli, tmp_path, args):
    full = _full(tmp_path)
    code, out, err = cli(*args, "--out", str(full))
    assert code == 2 and out == "", err
    assert len(err.strip().splitlines()) == 1 and "is not empty" in err and "--force" in err
    assert sorted(p.name for p in full.iterdir()) == ["keep.txt"]
    if args[0] in ("sweep", "ablate"):
        assert "--resume" in err


@pytest.mark.parametrize("args", [["run", "sim2-2"], ["reproduce", "--seeds", "1"],
                                  ["sweep", "sim2-2"]])
def test_a_file_where_a_directory_goes_is_refused_even_with_force(cli, tmp_path, args):
    f = tmp_path / "f"
    f.write_text("x")
    code, _, err = cli(*args, "--out", str(f), "--force")
    assert code == 2 and "is a file, not a directory" in err
    assert f.read_text() == "x"


def test_force_writes_into_a_non_empty_directory(cli, tmp_path):
    full = _full(tmp_path)
    code, _, err = cli("run", "sim2-2", "--noise", "0", "--out", str(full), "--force")
    assert code == 0, err
    assert {"keep.txt", "result.json", "trajectory.png"} <= {p.name for p in full.iterdir()}
    # what was there before and is not this run's is kept, and named (a compare's old
    # videos beside a new table misled a new user)
    assert "also holds 1 older file, not from this run: keep.txt" in err
    assert (full / "keep.txt").read_text() == "mine\n"


def test_an_empty_existing_directory_is_fine_without_force(cli, tmp_path):
    (tmp_path / "e").mkdir()
    code, _, err = cli("run", "sim2-2", "--noise", "0", "--out", str(tmp_path / "e"))
    assert code == 0, err


@pytest.mark.parametrize("args", [
    ["run", "sim2-2", "--seed", "-1"],
    ["run", "sim2-2", "--planner", "orca", "--rule", "nash-loss"],
    ["run", "nosuch"],
    ["reproduce", "--workers", "-3"],
    ["reproduce", "--profile", "papr"],
    ["compare", "sim2-2", "--planners", "magic"],
    ["sweep", "sim2-2", "--set", "fahp.spread=wide"],
    ["ablate", "sim2-2", "--profile", "papers"],
    ["demo", "--seeds", "0"],
])
def test_a_refused_command_leaves_no_directory(cli, tmp_path, args):
    out = tmp_path / "new" / "deeper"
    code, _, err = cli(*args, "--out", str(out))
    assert code == 2, err
    assert not (tmp_path / "new").exists()


def test_a_failure_while_writing_removes_the_directory_it_made(monkeypatch, tmp_path, capsys):
    import fahpnav.viz.trajectories as traj

    def broken(fig, path):
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(traj, "save_figure", broken)
    out = tmp_path / "o"
    assert cli.main(["run", "sim2-2", "--noise", "0", "--out", str(out)]) == 1
    assert "a bug" in capsys.readouterr().err
    assert not out.exists()  # result.json and trajectories.csv were written, then removed
    monkeypatch.setattr(traj, "save_figure", lambda fig, path: (_ for _ in ()).throw(
        KeyboardInterrupt()))
    assert cli.main(["run", "sim2-2", "--noise", "0", "--out", str(out)]) == 130
    assert not out.exists()


def test_a_sweep_stopped_before_its_first_run_leaves_no_directory(monkeypatch, tmp_path,
                                                                    capsys):
    import fahpnav.experiments.sweep as sweep

    def stop(spec):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep, "execute", stop)
    out = tmp_path / "s"
    assert cli.main(["sweep", "sim2-2", "--workers", "1", "--out", str(out)]) == 130
    assert "0 of 1 runs recorded" in capsys.readouterr().err
    assert not out.exists()


def test_ctrl_c_during_a_long_run_leaves_no_directory(tmp_path):
    # a 1,000-robot random swap runs for a minute or more (the 40-robot circle this used took
    # minutes until the bounded games, 10 s since: too close to the 4 s below)
    scene = tmp_path / "rs1000.yaml"
    scene.write_text(scenario_yaml(generate.random_swap(1000, 200)))
    out = tmp_path / "o"
    p = subprocess.Popen([sys.executable, "-m", "fahpnav.cli", "run", str(scene), "--out",
                          str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(4.0)  # imported and simulating (the whole run takes a minute or more)
    assert p.poll() is None
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130 and err.strip().splitlines()[-1] == "fahpnav: interrupted"
    assert not out.exists()


# --------------------------------------------------------------------------- animations


def test_video_mp4_and_gif(cli, tmp_path):
    from PIL import Image

    out = tmp_path / "v"
    code, stdout, err = cli("run", "sim2-2", "--noise", "0", "--video", "--out", str(out))
    assert code == 0, err
    mp4 = (out / "run.mp4").read_bytes()
    assert mp4[4:8] == b"ftyp" and "run.mp4" in stdout  # an MP4 container: the default
    code, _, err = cli("run", "sim2-2", "--noise", "0", "--gif", "--out", str(out), "--force")
    assert code == 0, err
    gif = out / "run.gif"
    assert Image.open(gif).n_frames > 10
    assert len(mp4) < gif.stat().st_size  # why MP4 is the default
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temporary file


def test_mp4_without_imageio_ffmpeg_is_one_clear_line(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import -> ImportError
    out = tmp_path / "v"
    assert cli.main(["run", "sim2-2", "--video", "mp4", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pip install 'fahpnav[video]'" in err
    assert not out.exists()  # refused before the run


def test_compare_writes_one_animation_per_planner(cli, tmp_path):
    out = tmp_path / "c"
    code, stdout, err = cli("compare", "sim2-2", "--planners", "fahp-cgt,fahp", "--seeds", "1",
                            "--video", "gif", "--out", str(out))
    assert code == 0, err
    assert (out / "fahp-cgt.gif").stat().st_size > 0 and (out / "fahp.gif").stat().st_size > 0
    assert "fahp-cgt.gif" in stdout


# --------------------------------------------------------------------------- progress


def test_progress_in_a_log_is_lines_without_carriage_returns(cli, tmp_path):
    out = tmp_path / "c"
    code, _, err = cli("compare", "sim2-2", "--planners", "fahp-cgt", "--seeds", "9",
                       "--video", "gif", "--out", str(out))
    assert code == 0
    assert "\r" not in err
    lines = [ln for ln in err.splitlines() if ln.startswith("compare sim2-2")]
    assert 5 <= len(lines) <= 10 and lines[-1].startswith("compare sim2-2: 100%")
    assert "10/10" in lines[-1]


def test_quiet_prints_no_progress(cli, tmp_path):
    code, _, err = cli("--quiet", "compare", "sim2-2", "--planners", "fahp-cgt", "--seeds", "9")
    assert code == 0 and err == ""
    code, _, err = cli("compare", "sim2-2", "--planners", "fahp-cgt", "--seeds", "9", "--quiet")
    assert code == 0 and err == ""


def test_fake_terminal_gets_a_tqdm_bar(monkeypatch):
    import io

    from fahpnav.experiments.progress import Bar

    class Tty(io.StringIO):
        def isatty(self):
            return True

    s = Tty()
    with Bar(20, "sweep", stream=s) as bar:
        for _ in range(20):
            bar.step("x")
    text = s.getvalue()
    assert "\r" in text and "20/20" in text and "sweep" in text


def test_a_run_home_before_its_time_limit_closes_its_bar_at_its_last_cycle():
    # a run's bar counts to the time limit; it ended at "22% 228/1025" (a new user's trial)
    import io

    from fahpnav.experiments.progress import Bar

    class Tty(io.StringIO):
        def isatty(self):
            return True

    for stream in (Tty(), io.StringIO()):  # a terminal, a log
        with Bar(100, "run", stream=stream, unit="cycles") as bar:
            for _ in range(22):
                bar.step("3/4 home")
            bar.finish("4/4 home, done")
        last = stream.getvalue().replace("\r", "\n").strip().splitlines()[-1]
        assert "100%" in last and "22/22" in last and "4/4 home, done" in last, last
    s = io.StringIO()
    with Bar(100, "run", stream=s, delay=60) as bar:  # quiet before: quiet after
        bar.update(5)
        bar.finish("done")
    assert s.getvalue() == ""


def test_no_progress_when_disabled_or_shorter_than_its_delay():
    import io

    from fahpnav.experiments.progress import Bar

    s = io.StringIO()
    with Bar(20, "sweep", enabled=False, stream=s) as bar:
        for _ in range(20):
            bar.step()
    assert s.getvalue() == ""
    s = io.StringIO()
    with Bar(20, "sweep", stream=s, delay=60) as bar:  # a run shorter than its delay: quiet
        for _ in range(20):
            bar.step()
    assert s.getvalue() == ""


def test_resumed_sweep_bar_counts_from_the_runs_done():
    import io

    from fahpnav.experiments.progress import Bar

    s = io.StringIO()
    with Bar(10, "sweep", done=5, stream=s) as bar:
        for _ in range(5):
            bar.step()
    lines = s.getvalue().splitlines()
    assert lines[0].startswith("sweep:  60%") and lines[-1].startswith("sweep: 100%")


def test_a_long_run_shows_cycles_of_the_time_limit(monkeypatch, capsys):
    import fahpnav.experiments.run as run

    monkeypatch.setattr(run, "RUN_PROGRESS_DELAY", 0.0)  # as if the scene were big
    assert cli.main(["run", "sim2-2", "--noise", "0"]) == 0
    err = capsys.readouterr().err
    lines = err.splitlines()
    assert lines and all(ln.startswith("run sim2-2 (time limit ") and "cycles" in ln
                         for ln in lines)
    assert " home" in lines[0]  # how far the run really is, beside the limit
    assert "100%" in lines[-1] and lines[-1].endswith(" 2/2 home, done")  # closed at its end
    assert "\r" not in err
    assert cli.main(["--quiet", "run", "sim2-2", "--noise", "0"]) == 0
    assert capsys.readouterr().err == ""


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc (Linux)")
def test_an_out_in_proc_names_the_option(cli):
    """mkdir fails in /proc even for root, whom the access test lets through: the message
    named only '/proc/nope: No such file or directory' (a new user's trial)."""
    code, out, err = cli("run", "sim2-2", "--out", "/proc/nope/x")
    assert code == 2
    assert err.strip().splitlines() == [err.strip()]
    assert "--out /proc/nope/x: cannot create output directory" in err
