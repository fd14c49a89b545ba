"""skyrelay.Scenario (python/skyrelay/scenario.py): loading, round trips, overrides, errors."""

from __future__ import annotations

import pytest

import skyrelay
from conftest import run_cli


def test_a_scenario_dict_round_trips_through_yaml():
    s = skyrelay.Scenario.load(overrides={"payload.type": "ris", "ground_nodes.count": 4,
                                          "uav.battery_wh": 30.5})
    d = s.to_dict()
    again = skyrelay.Scenario(d)
    assert again.to_yaml() == s.to_yaml()
    assert again.to_dict() == d
    assert skyrelay.Scenario.from_yaml(s.to_yaml()) == s


def test_a_dict_with_dotted_or_nested_keys_is_a_scenario_file():
    nested = skyrelay.Scenario({"uav": {"battery_wh": 20}, "payload": {"type": "ris"}})
    dotted = skyrelay.Scenario({"uav.battery_wh": 20, "payload.type": "ris"})
    assert nested == dotted
    assert nested["uav.battery_wh"] == 20
    assert nested["payload.type"] == "ris"
    # Over the built-in defaults, like a file.
    builtin = skyrelay.Scenario.from_yaml("")
    assert nested["radio.noise_power_dbm"] == builtin["radio.noise_power_dbm"]


def test_overrides_take_dicts_strings_and_values_like_set():
    as_dict = skyrelay.Scenario.load(overrides={"ground_nodes.positions_m": [[10, 20], [-30, 40]],
                                                "mission.takeoff_landing": True})
    as_strings = skyrelay.Scenario.load(overrides=["ground_nodes.positions_m=[[10,20],[-30,40]]",
                                                   "mission.takeoff_landing=true"])
    assert as_dict == as_strings
    assert as_dict["ground_nodes.count"] == 2
    assert as_dict.model["gn_position_m"].shape == (2, 3)


def test_the_default_is_the_embedded_scenario_as_the_cli_shows_it():
    shown = run_cli("scenario", "show").stdout
    assert skyrelay.Scenario.load().to_yaml() == shown


def test_replace_applies_overrides_to_a_copy():
    s = skyrelay.Scenario()
    t = s.replace({"uav.battery_wh": 10})
    assert t["uav.battery_wh"] == 10 and s["uav.battery_wh"] == 45


def test_a_bad_set_raises_the_message_the_cli_prints():
    proc = run_cli("scenario", "show", "--set", "uav.mass_kg=-1", check=False)
    assert proc.returncode == 2
    with pytest.raises(skyrelay.ScenarioError) as e:
        skyrelay.Scenario.load(overrides={"uav.mass_kg": -1})
    assert proc.stderr == f"skyrelay: error: {e.value}\n"
    assert (e.value.file, e.value.line, e.value.key) == ("--set", None, "uav.mass_kg")
    assert isinstance(e.value, skyrelay.Error)


def test_a_bad_file_raises_the_message_the_cli_prints_with_file_line_and_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("uav:\n  mass_kg: 3\n  batery_wh: 30\n")
    proc = run_cli("scenario", "show", str(bad), check=False)
    with pytest.raises(skyrelay.ScenarioError) as e:
        skyrelay.Scenario.load(bad)
    assert proc.stderr == f"skyrelay: error: {e.value}\n"
    assert e.value.file == str(bad)
    assert e.value.line == 3
    assert e.value.key == "uav.batery_wh"
    assert "did you mean `uav.battery_wh`" in str(e.value)


def test_every_problem_of_a_file_is_an_issue(tmp_path):
    bad = tmp_path / "two.yaml"
    bad.write_text("uav:\n  mass_kg: -3\n  battery_wh: -1\n")
    with pytest.raises(skyrelay.ScenarioError) as e:
        skyrelay.Scenario.load(bad)
    assert [(i["line"], i["key"]) for i in e.value.issues] == [(2, "uav.mass_kg"),
                                                                (3, "uav.battery_wh")]
    assert str(e.value) == "\n".join(i["text"] for i in e.value.issues)


def test_a_dict_error_names_the_key():
    with pytest.raises(skyrelay.ScenarioError) as e:
        skyrelay.Scenario({"payload": {"type": "mirror"}})
    assert e.value.file == "<dict>" and e.value.key == "payload.type"


def test_an_unreadable_file_is_a_scenario_error(tmp_path):
    with pytest.raises(skyrelay.ScenarioError) as e:
        skyrelay.Scenario.load(tmp_path / "absent.yaml")
    assert str(e.value).startswith(str(tmp_path / "absent.yaml") + ": cannot read")
    assert e.value.key is None
