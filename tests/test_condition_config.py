"""Condition settings and condition tables: validation, base, combine and in_report."""

import dataclasses
import math
import tomllib

import pytest

from model import RobotParameters
from model.conditions import Drive, Friction, Mismatch, PlantCondition, Sensors
from reports.config.conditions import (
    load_conditions,
    parse_conditions,
    parse_report_conditions,
    report_conditions,
)
from reports.config.scenarios import DEFAULT_CONFIG


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: Sensors(encoder_counts=-1), "encoder_counts"),
        (lambda: Sensors(encoder_counts=2.5), "integer"),
        (lambda: Sensors(noise_std=math.nan), "noise_std"),
        (lambda: Sensors(velocity="estimated"), "velocity"),
        (lambda: Sensors(velocity_cutoff=10.0), "difference"),
        (lambda: Drive(torque_limit=0.0), "torque_limit"),
        (lambda: Drive(torque_limit=True), "number"),
        (lambda: Drive(delay_periods=2), "delay_periods"),
        (lambda: Friction(coulomb_velocity=0.0), "coulomb_velocity"),
        (lambda: Friction(viscous=-1.0), "viscous"),
        (lambda: Mismatch(mass_scale=0.0), "mass_scale"),
        (lambda: Mismatch(payload=-0.1), "payload"),
        (lambda: PlantCondition(sensors="exact"), "Sensors"),
        (lambda: RobotParameters(coulomb_velocity_scale=0.0), "coulomb_velocity_scale"),
        (lambda: RobotParameters(active_joint_coulomb_friction=-1.0), "coulomb"),
    ],
)
def test_bad_settings_are_refused_by_name(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def _config(**conditions):
    return {"condition": {"ideal": {"description": "ideal"}, **conditions}}


@pytest.mark.parametrize(
    ("conditions", "match"),
    [
        ({"a": {"description": "x", "torque": 1.0}}, "unknown key 'torque'"),
        ({"a": {"torque_limit": 1.0}}, "description"),
        ({"a": {"description": "x", "combine": ["b"]}}, "unknown condition 'b'"),
        ({"a": {"description": "x", "combine": ["a"]}}, "cycle"),
        ({"a": {"description": "x", "delay_periods": 1}, "b": {"description": "y",
          "delay_periods": 1}, "c": {"description": "z", "combine": ["a", "b"]}}, "two of"),
        ({"a": {"description": "x", "delay_periods": 1}, "c": {"description": "z",
          "combine": ["a"], "delay_periods": 0}}, "already set"),
        ({"a": {"description": "x", "torque_limit": -1.0}}, r"\[condition.a\].*torque_limit"),
    ],
)  # fmt: skip
def test_malformed_condition_tables_are_refused_by_name(conditions, match):
    with pytest.raises(ValueError, match=match):
        parse_conditions(_config(**conditions), "file.toml")


def test_ideal_must_exist_and_be_ideal():
    with pytest.raises(ValueError, match="'ideal' must be defined"):
        parse_conditions({"condition": {"a": {"description": "x"}}})
    with pytest.raises(ValueError, match="nothing but a description"):
        parse_conditions({"condition": {"ideal": {"description": "x", "payload": 0.1}}})
    for extra in ({"in_report": True}, {"base": "a"}, {"combine": []}):
        ideal = {"description": "x", **extra}
        config = {"condition": {"ideal": ideal, "a": {"description": "y"}}}
        key = next(iter(extra))
        with pytest.raises(ValueError, match=rf"\[condition.ideal\]: must set nothing.*{key}"):
            parse_conditions(config, "file.toml")


def _file_conditions(**extra):
    """The scenario file's condition tables, with ``extra`` ones after them."""
    config = tomllib.loads(DEFAULT_CONFIG.read_text())
    config["condition"].update(extra)
    return config


NOISY = {"description": "the sensors with ten times the noise", "base": "sensors",
         "noise_std": 6.4e-4}  # fmt: skip


def test_a_base_condition_is_overridden_by_the_table_own_keys():
    conditions = parse_conditions(_file_conditions(noisy=NOISY), "file.toml")
    noisy, sensors = conditions["noisy"], conditions["sensors"]
    assert sensors.sensors.noise_std == 6.4e-5 and noisy.sensors.noise_std == 6.4e-4
    assert noisy.sensors == dataclasses.replace(sensors.sensors, noise_std=6.4e-4)
    for element in ("drive", "friction", "mismatch"):
        assert getattr(noisy, element) == getattr(sensors, element), element
    assert noisy.description == NOISY["description"]
    # A base of a base: the overrides accumulate, the nearest one wins.
    quiet = {"description": "z", "base": "noisy", "noise_std": 0.0, "noise_seed": 3}
    twice = parse_conditions(_file_conditions(noisy=NOISY, quiet=quiet))["quiet"]
    assert twice.sensors == dataclasses.replace(sensors.sensors, noise_std=0.0, noise_seed=3)


def test_base_then_combine_then_own_keys():
    base_and_combine = {"description": "z", "base": "sensors", "combine": ["delay", "mismatch"],
                        "noise_std": 0.0}  # fmt: skip
    both = parse_conditions(_file_conditions(both=base_and_combine))
    c = both["both"]
    assert c.sensors == dataclasses.replace(both["sensors"].sensors, noise_std=0.0)
    assert c.drive == both["delay"].drive and c.mismatch == both["mismatch"].mismatch
    clash = {"description": "z", "base": "realistic", "combine": ["delay"]}
    with pytest.raises(ValueError, match=r"\[condition.clash\]: delay_periods is set by the"):
        parse_conditions(_file_conditions(clash=clash), "file.toml")
    own = {"description": "z", "base": "sensors", "combine": ["delay"], "delay_periods": 0}
    with pytest.raises(ValueError, match=r"\[condition.own\]: delay_periods is already set"):
        parse_conditions(_file_conditions(own=own), "file.toml")


def test_in_report_selects_the_report_conditions_in_file_order(tmp_path):
    tables = _file_conditions()["condition"]
    flagged = tuple(n for n, t in tables.items() if t.get("in_report") is True)
    assert flagged and "ideal" not in flagged
    assert report_conditions() == flagged
    # names no scenario file uses, so that the file may define any condition
    config = _file_conditions(test_noisy=NOISY, test_shown={"description": "z",
                              "base": flagged[0], "in_report": True})  # fmt: skip
    config["condition"][flagged[0]]["in_report"] = False
    names = parse_report_conditions(config, "file.toml")
    assert names == (*flagged[1:], "test_shown")
    assert "test_noisy" not in names  # the default is false, and a base's flag is not inherited
    path = tmp_path / "s.toml"
    text = DEFAULT_CONFIG.read_text().replace("in_report = true\n", "", 2)  # the first two
    path.write_text(text + '\n[condition.test_noisy]\ndescription = "x"\nbase = "sensors"\n'
                    "noise_std = 6.4e-4\nin_report = true\n")  # fmt: skip
    assert report_conditions(path) == (*flagged[2:], "test_noisy")


A = r"file.toml \[condition.a\]: "


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        ({"a": {"description": "x", "base": "nowhere"}}, A + "base: unknown condition 'nowhere'"),
        ({"a": {"description": "x", "base": ["sensors"]}}, A + "base must be a condition name"),
        ({"a": {"description": "x", "base": "a"}}, A + "base and combine form a cycle: a -> a"),
        ({"a": {"description": "x", "base": "b"}, "b": {"description": "y", "base": "a"}},
         A + "base and combine form a cycle: a -> b -> a"),
        ({"a": {"description": "x", "combine": ["b"]}, "b": {"description": "y", "base": "a"}},
         A + "base and combine form a cycle: a -> b -> a"),
        ({"a": {"description": "x", "in_report": 1}}, A + "in_report must be true or false"),
        ({"a": {"description": "x", "in_report": "true"}}, A + "in_report must be .*'true'"),
    ],
)  # fmt: skip
def test_bad_base_and_in_report_are_refused_by_name(extra, match):
    with pytest.raises(ValueError, match=match):
        parse_conditions(_config(**extra), "file.toml")
    with pytest.raises(ValueError, match=match):
        parse_report_conditions(_config(**extra), "file.toml")


def test_combined_condition_holds_every_part():
    conditions = load_conditions()
    realistic = conditions["realistic"]
    assert realistic.sensors == conditions["sensors"].sensors
    assert realistic.drive.torque_limit == conditions["actuators"].drive.torque_limit
    assert realistic.drive.delay_periods == conditions["delay"].drive.delay_periods
    assert realistic.friction == conditions["actuators"].friction
    assert realistic.mismatch.payload == conditions["mismatch"].mismatch.payload
    assert realistic.mismatch.rotor_inertia == conditions["actuators"].mismatch.rotor_inertia
