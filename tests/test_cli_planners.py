"""`fahpnav planners`: every registered planner listed; one planner's parameters are its
config's fields, with the paper profile's values (the config classes are the reference)."""

import json

import pytest

from fahpnav.planners import PLANNERS
from fahpnav.planners.fahp_cgt import PAPER_CGT, FahpCgtConfig


def test_lists_every_planner(cli):
    code, out, err = cli("planners", "--json")
    assert code == 0, err
    rows = json.loads(out)
    assert [r["name"] for r in rows] == list(PLANNERS)
    assert all(r["description"] for r in rows)  # a line each, none blank
    by = {r["name"]: r for r in rows}
    assert by["fahp-cgt"]["parameters"] == len(FahpCgtConfig.keys())
    assert by["fahp"]["installed"] and by["fahp"]["extra"] is None


def test_one_planner_shows_its_keys_defaults_and_the_paper_profile(cli):
    code, out, err = cli("planners", "fahp-cgt", "--json")
    assert code == 0, err
    rows = {r["key"]: r for r in json.loads(out)}
    assert tuple(rows) == FahpCgtConfig.keys()
    assert rows["horizon"]["default"] == repr(FahpCgtConfig().horizon)
    for key, value in PAPER_CGT.items():
        assert rows[key]["paper"] == repr(value), key
    code, text, _ = cli("planners", "fahp-cgt")
    assert code == 0 and "max_game = 12; paper: 0" in text


def test_another_planners_key_names_its_owners_and_a_typo_gets_a_suggestion():
    from fahpnav.planners.config import ConfigError
    from fahpnav.planners.registry import make_planner

    with pytest.raises(ConfigError, match=r"planner 'orca' takes no 'spread' \(a parameter "
                       r"of fahp, fahp-cgt\)"):
        make_planner("orca", {"spread": 2.0})
    with pytest.raises(ValueError, match="unknown planner 'orcaa'; did you mean 'orca'"):
        make_planner("orcaa")


def test_unknown_planner_is_one_line_exit_2(cli):
    code, out, err = cli("planners", "fahp-cgtt")
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "unknown planner 'fahp-cgtt'" in err and "fahp-cgt" in err
