"""TOML configs: every key checked, overrides parsed as TOML values, round trip to TOML."""

from __future__ import annotations

import tomllib

import pytest

from hopper_mj import config

ALLOWED = {"substrate", "voltage_v", "bed", "duration_s", "seed"}


def test_every_shipped_config_parses_with_known_keys():
    names = config.shipped_configs()
    assert {"poppy_5v5", "cornmeal_3v0", "millet_4v0"} <= set(names)
    for name in names:
        data = config.load(name, allowed=ALLOWED | {"model", "gamma", "alpha_z", "h_m", "mu_s"})
        assert data


def test_unknown_key_is_named(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text('substrate = "poppy"\nvoltage = 5.5\n')
    with pytest.raises(ValueError, match=r"unknown key 'voltage'.*voltage_v"):
        config.load(f, allowed=ALLOWED)


def test_bad_toml_and_missing_file(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text("substrate = \n")
    with pytest.raises(ValueError, match="not valid TOML"):
        config.load(f, allowed=ALLOWED)
    with pytest.raises(ValueError, match="neither a file nor a shipped config"):
        config.load(tmp_path / "nope.toml", allowed=ALLOWED)


def test_assignments_parse_as_toml_values():
    got = config.parse_assignments(["voltage-v=5.5", "bed=plane", "seed=3"], allowed=ALLOWED)
    assert got == {"voltage_v": 5.5, "bed": "plane", "seed": 3}
    with pytest.raises(ValueError, match="KEY=VALUE"):
        config.parse_assignments(["voltage_v"], allowed=ALLOWED)
    with pytest.raises(ValueError, match="unknown key 'colour'"):
        config.parse_assignments(["colour=red"], allowed=ALLOWED)


def test_to_toml_round_trips():
    data = {"substrate": "poppy", "voltage_v": 5.5, "seed": 0, "planar": True, "xs": (1, 2.5)}
    assert tomllib.loads(config.to_toml(data)) == {**data, "xs": [1, 2.5]}


def test_arrays_become_tuples(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text("motor_offset_m = [0.001, 0.0]\n")
    assert config.load(f, allowed={"motor_offset_m"}) == {"motor_offset_m": (0.001, 0.0)}
    assert config.parse_value("[1, 2]") == (1, 2)
