"""Loading at the edge: files, YAML, built-in names, configs, and round trips."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from fuzzynav.config import Config
from fuzzynav.errors import InputError
from fuzzynav.io import (
    builtin_configs,
    builtin_scenarios,
    config_from_dict,
    dump_config,
    dump_scenario,
    load_config,
    load_scenario,
    parse_yaml,
    save_config,
    save_scenario,
    scenario_from_dict,
)

GOOD = """\
name: tiny
robots:
  - name: R1
    start: [0, 0]
    target: [40, 0]
"""


def write(tmp_path: Path, text: str | bytes, name: str = "my.yaml") -> Path:
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return path


def load_error(source: str | Path) -> InputError:
    with pytest.raises(InputError) as info:
        load_scenario(source)
    assert "\n" not in str(info.value)
    return info.value


# -- files -------------------------------------------------------------------------------------


def test_load_file(tmp_path: Path) -> None:
    s = load_scenario(write(tmp_path, GOOD))
    assert s.name == "tiny"
    assert s.robots[0].target == (40.0, 0.0)
    assert s.robots[0].radius == 4.0


def test_load_file_by_string_path(tmp_path: Path) -> None:
    assert load_scenario(str(write(tmp_path, GOOD))).name == "tiny"


def test_name_defaults_to_file_stem(tmp_path: Path) -> None:
    path = write(tmp_path, GOOD.replace("name: tiny\n", ""), "corridor.yaml")
    assert load_scenario(path).name == "corridor"


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "nope.yaml"
    err = load_error(path)
    assert (err.file, err.field, err.reason) == (str(path), "", "file not found")
    assert str(err) == f"{path}: file not found"


def test_directory_is_not_a_file(tmp_path: Path) -> None:
    err = load_error(tmp_path)
    assert err.file == str(tmp_path)
    assert "is a directory" in err.reason


def test_unreadable_bytes(tmp_path: Path) -> None:
    err = load_error(write(tmp_path, b"name: \xff\xfe\n"))
    assert err.file.endswith("my.yaml")
    assert "not UTF-8 text" in err.reason


def test_yaml_syntax_error_names_line(tmp_path: Path) -> None:
    text = "name: x\nrobots:\n  - name: R1\n    start: [0, 0\n    target: [1, 1]\n"
    err = load_error(write(tmp_path, text))
    assert err.field == ""
    assert err.reason.startswith("YAML syntax error at line ")
    assert str(err).startswith(f"{tmp_path / 'my.yaml'}: YAML syntax error at line")


def test_yaml_bad_indentation_names_line(tmp_path: Path) -> None:
    err = load_error(write(tmp_path, "name: x\n  robots: 3\n"))
    assert "YAML syntax error at line 2, column 9" in err.reason


def test_yaml_duplicate_key_names_line(tmp_path: Path) -> None:
    text = "name: x\nrobots:\n  - name: R1\n    start: [0, 0]\n    start: [5, 5]\n"
    err = load_error(write(tmp_path, text))
    assert "line 5" in err.reason and "duplicate key 'start'" in err.reason


@pytest.mark.parametrize(
    ("text", "phrase"),
    [("- 1\n- 2\n", "got a list"), ("just words\n", "got 'just words'"), ("", "empty")],
)
def test_top_level_must_be_a_mapping(tmp_path: Path, text: str, phrase: str) -> None:
    err = load_error(write(tmp_path, text))
    assert err.field == ""
    assert phrase in err.reason


def test_validation_error_names_file_and_field(tmp_path: Path) -> None:
    err = load_error(write(tmp_path, GOOD.replace("    target:", "    radus: 3\n    target:")))
    assert (
        str(err) == f"{tmp_path / 'my.yaml'}: robots[0].radus: unknown key; did you mean 'radius'?"
    )


@pytest.mark.parametrize("bad", [".nan", ".inf", "-.inf", ".NaN"])
def test_yaml_nan_and_inf_in_a_coordinate(tmp_path: Path, bad: str) -> None:
    err = load_error(write(tmp_path, GOOD.replace("target: [40, 0]", f"target: [40, {bad}]")))
    assert err.field == "robots[0].target[1]"
    assert err.reason.startswith("must be finite")


def test_yaml_boolean_is_not_a_number(tmp_path: Path) -> None:
    err = load_error(write(tmp_path, GOOD + "time_limit: yes\n"))
    assert (err.field, err.reason) == ("time_limit", "expected a number, got true")


def test_yaml_exponent_without_dot_is_a_number(tmp_path: Path) -> None:
    # PyYAML (YAML 1.1) reads 2e2 as a string; it still validates as the number 200
    assert load_scenario(write(tmp_path, GOOD + "time_limit: 2e2\n")).time_limit == 200.0


# -- built-in names -------------------------------------------------------------------------------


def test_builtin_by_name() -> None:
    assert load_scenario("paper-dynamic").name == "paper-dynamic"


def test_misspelled_builtin_suggests_nearest() -> None:
    err = load_error("paper-statc")
    assert err.file == "paper-statc"
    assert err.reason.endswith("did you mean 'paper-static'?")


def test_unknown_builtin_lists_the_builtins() -> None:
    err = load_error("warehouse")
    assert "built-in names are: paper-dynamic, paper-no-obstacles, paper-static" in err.reason


def test_path_like_name_is_a_file_not_a_builtin(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    write(tmp_path, GOOD, "paper-static")
    assert load_scenario("paper-static").name == "paper-static"  # the built-in wins
    assert load_scenario("./paper-static").name == "tiny"  # a path forces the file
    assert load_error("missing.yaml").reason == "file not found"


# -- configurations --------------------------------------------------------------------------------


def test_default_config_always_loads() -> None:
    cfg = load_config("default")
    assert cfg.name == "default"
    assert cfg.model_dump(exclude={"name"}) == Config().model_dump(exclude={"name"})
    assert "default" in builtin_configs()


def test_builtin_configs_have_one_line_descriptions() -> None:
    for name, description in builtin_configs().items():
        assert "\n" not in description, name
        assert load_config(name).name == name


def test_config_file_overrides_some_fields(tmp_path: Path) -> None:
    path = write(tmp_path, "navigator:\n  D_safe: 10\nrobot:\n  accel_max: .inf\n", "fast.yaml")
    cfg = load_config(path)
    assert cfg.name == "fast"
    assert cfg.navigator.D_safe == 10.0
    assert cfg.navigator.T_safe == Config().navigator.T_safe
    assert math.isinf(cfg.robot.accel_max)


def test_config_unknown_key_nested(tmp_path: Path) -> None:
    with pytest.raises(InputError) as info:
        load_config(write(tmp_path, "navigator:\n  remedies:\n    oa_hld: 1\n"))
    assert info.value.field == "navigator.remedies.oa_hld"
    assert info.value.reason == "unknown key; did you mean 'oa_hold'?"


def test_config_unknown_key_top_level() -> None:
    with pytest.raises(
        InputError, match=r"^x.yaml: sensor: unknown key; did you mean 'sensors'\?$"
    ):
        config_from_dict({"sensor": {"range": 20}}, "x.yaml")


def test_config_bad_values() -> None:
    with pytest.raises(InputError, match=r"^dt: must be at least 0.001, got 0$"):
        config_from_dict({"dt": 0})
    with pytest.raises(InputError, match=r"^sensors.dropout: must be less than 1, got 1$"):
        config_from_dict({"sensors": {"dropout": 1}})
    with pytest.raises(InputError, match=r"^robot.accel_max: "):
        config_from_dict({"robot": {"accel_max": math.nan}})
    with pytest.raises(InputError, match=r"^dt: expected a number, got true$"):
        config_from_dict({"dt": True})


def test_misspelled_builtin_config() -> None:
    with pytest.raises(InputError) as info:
        load_config("defualt")
    assert info.value.reason.endswith("did you mean 'default'?")


# -- round trips ---------------------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(builtin_scenarios()))
def test_builtin_scenarios_round_trip(name: str, tmp_path: Path) -> None:
    s = load_scenario(name)
    assert scenario_from_dict(parse_yaml(dump_scenario(s))) == s
    save_scenario(s, tmp_path / "copy.yaml")
    assert load_scenario(tmp_path / "copy.yaml") == s


@pytest.mark.parametrize("name", sorted(builtin_configs()))
def test_builtin_configs_round_trip(name: str, tmp_path: Path) -> None:
    cfg = load_config(name)
    assert config_from_dict(parse_yaml(dump_config(cfg))) == cfg
    save_config(cfg, tmp_path / "copy.yaml")
    assert load_config(tmp_path / "copy.yaml") == cfg


def test_infinite_accel_limit_round_trips() -> None:
    cfg = Config(robot={"accel_max": math.inf})
    text = dump_config(cfg)
    assert "accel_max: .inf" in text
    assert config_from_dict(parse_yaml(text)) == cfg


def test_dump_is_readable_yaml() -> None:
    text = dump_scenario(load_scenario("paper-dynamic"))
    assert "vertices: [[20.0, 70.0], [50.0, 20.0]]" in text
    assert "start: [0.0, 0.0]" in text
    assert yaml.safe_load(text)["moving_obstacles"][2]["speeds"] == [0.75, 0.3, 0.35]


def test_round_trip_of_a_full_scenario() -> None:
    s = scenario_from_dict(
        {
            "name": "full",
            "description": "line one\nline two",
            "arena": {"width": 60, "height": 40, "walls": True},
            "seed": 7,
            "time_limit": 33.5,
            "robots": [{"name": "A", "start": [10, 10], "target": [50, 30], "heading": -30.5}],
            "static_obstacles": [{"name": "O", "center": [30, 20], "radius": 2.25}],
            "moving_obstacles": [
                {
                    "name": "M",
                    "radius": 1,
                    "vertices": [[5, 35], [55, 35], [30, 25]],
                    "speeds": [0.1],
                }
            ],
            "walls": [{"name": "w", "a": [20, 0], "b": [20, 5]}],
        }
    )
    assert scenario_from_dict(parse_yaml(dump_scenario(s))) == s


def test_the_documented_example_is_valid() -> None:
    doc = (Path(__file__).parents[1] / "docs" / "scenarios.md").read_text(encoding="utf-8")
    example = doc.split("## A complete example", 1)[1].split("```yaml\n", 1)[1].split("```", 1)[0]
    s = scenario_from_dict(parse_yaml(example, "docs/scenarios.md"), "docs/scenarios.md")
    assert s.name == "crossing"
    assert s.all_walls()[0].name == "stub"
    assert len(s.all_walls()) == 5
