"""`fahpnav weights`: the SPEC's figures end to end, and one-line errors with exit code 2."""

import json

import pytest


def test_chang_dist_json(cli):
    # Issue 2, done-when: [0.8107, 0.1893, 0.0] with a zero-weight warning
    code, out, err = cli("weights", "--preset", "dist", "--method", "chang", "--spread", "1",
                         "--json")
    assert code == 0, err
    r = json.loads(out)
    assert [round(w, 4) for w in r["weights"]] == [0.8107, 0.1893, 0.0]
    assert set(r) == {"weights", "lambda_max", "ci", "cr", "method", "spread", "warnings"}
    assert r["method"] == "chang" and r["spread"] == 1.0
    assert round(r["cr"], 4) == 0.0462
    assert len(r["warnings"]) == 1 and "exactly 0" in r["warnings"][0]


def test_matrix_with_fractions_table(cli):
    code, out, err = cli("weights", "--matrix", "1,2,4;1/2,1,1;1/4,1,1", "--method", "buckley")
    assert code == 0, err
    assert "0.5654" in out and "0.2656" in out and "0.1690" in out
    assert "CR 0.0462" in out and "warning" not in out


def test_spread_under_crisp_is_said_to_have_no_effect(cli):
    # crisp AHP has no spread (SPEC 1): the same weights at d = 2, and a note that says so
    code, out, err = cli("weights", "--preset", "dist", "--spread", "2")
    assert code == 0 and "0.5842" in out and "--spread has no effect" in err
    code, out, err = cli("weights", "--preset", "dist", "--method", "buckley", "--spread", "2")
    assert code == 0 and err == "" and "0.5654" not in out  # buckley's d = 1 weight moves


def test_table_shows_zero_weight_warning(cli):
    code, out, _ = cli("weights", "--preset", "safety", "--method", "chang")
    assert code == 0
    assert "0.8386" in out and "warning:" in out


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--matrix", "1,2;1/2"], "--matrix: preference matrix must be square"),
        (["--matrix", "1,2;0.3,1"], "not reciprocal: cell (2,1)"),
        (["--matrix", "1,0;1,1"], "cell (1,2) must be positive"),
        (["--matrix", "1,-2;-1/2,1"], "cell (1,2) must be positive"),
        (["--matrix", "1,x;1,1"], "cell (1,2) is not a number"),
        (["--matrix", "1,9,1/9;1/9,1,9;9,1/9,1"],
         "--matrix: preference matrix is inconsistent: CR = "),
        (["--preset", "dist", "--spread", "-1"], "--spread: expected a finite number >= 0"),
        (["--preset", "dist", "--method", "topsis"], "--method: unknown weighting method 'topsis'"),
        (["--preset", "speed"], "--preset: unknown preset 'speed'"),
    ],
)
def test_bad_input_one_line_exit_2(cli, args, needle):
    code, out, err = cli("weights", *args)
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert needle in lines[0]
    assert "Traceback" not in err


def test_crisp_prints_no_spread(cli):
    # crisp has no spread: it printed "spread 1" (a new user's trial)
    code, out, _ = cli("weights", "--preset", "dist")
    assert code == 0 and out.splitlines()[0] == "method crisp, no spread"
    code, out, _ = cli("weights", "--preset", "dist", "--method", "chang", "--spread", "0.5")
    assert code == 0 and out.splitlines()[0] == "method chang, spread 0.5"


def test_inconsistent_reports_cr_value(cli):
    code, _, err = cli("weights", "--matrix", "1,9,1/9;1/9,1,9;9,1/9,1")
    assert code == 2 and "CR = " in err
