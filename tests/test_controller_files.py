"""Controller files: YAML round trips, configs naming systems by relative path, fuzzy-plus's
system fields, and fuzzynav.controller_files.write_controller through the real CLI.

Oracles: the packaged systems and the loader (bit-identical round trips), runs with the
same systems passed in Python (``PaperNavigator`` / ``PlusNavigator`` as the controller of
``fuzzynav.simulate.run``), the configuration hash of the default configuration recorded
before the new fields existed (tests/test_bench.py records the same value).
"""

from __future__ import annotations

import json
import shutil
import sqlite3
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzynav.bench.suite import config_hash
from fuzzynav.cli import main
from fuzzynav.config import SYSTEM_FIELDS, Config, NavigatorParams, names_a_file
from fuzzynav.controller_files import write_controller
from fuzzynav.controllers.paper import PaperNavigator
from fuzzynav.controllers.plus import PlusNavigator
from fuzzynav.fuzzy import FuzzySystem, dump_system, load_system, parse_system
from fuzzynav.fuzzy.params import MembershipSpace
from fuzzynav.fuzzy.yaml_io import _is_name
from fuzzynav.io import dump_config, load_config, load_scenario, parse_yaml
from fuzzynav.metrics import RUN_METRICS, robot_metrics, run_metrics
from fuzzynav.runlog import load_run
from fuzzynav.simulate import run
from fuzzynav.trajectory import ARRAY_FIELDS

PAPER = ("oa_flc", "to_flc")
PLUS = ("plus_heading", "plus_risk", "plus_speed")
SCENARIO = "paper-static"

#: config_hash(Config()) at 02521cd, before sensors.position_fix and the plus_* fields.
DEFAULT_HASH = "cb7c35766c962a7f2738faf9fb649377c2c3a911a67618164b29a2cc5e678558"


def _bits(system: FuzzySystem) -> list[tuple[str, str, tuple[str, ...]]]:
    return [
        (v.name, t.name, tuple(float(p).hex() for p in t.params))
        for v in (*system.inputs, *system.outputs)
        for t in v.terms
    ]


def _same_run(a, b) -> bool:
    return all(np.array_equal(getattr(a, f), getattr(b, f), equal_nan=True) for f in ARRAY_FIELDS)


def _candidate(roles: tuple[str, ...], seed: int) -> dict[str, FuzzySystem]:
    """A changed point of the membership space: x0 plus a CMA-ES-sized random step."""
    space = MembershipSpace({r: load_system(r) for r in roles})
    step = np.random.default_rng(seed).normal(0.0, space.sigma0, space.dim)
    decoded = space.decode(space.x0() + step)
    assert all(_bits(decoded[r]) != _bits(space.systems[r]) for r in roles)
    return decoded


# -- YAML round trips, bit for bit -------------------------------------------------------


@pytest.mark.parametrize("name", [*PAPER, *PLUS])
def test_packaged_systems_round_trip_bit_for_bit(name):
    system = load_system(name)
    back = parse_system(dump_system(system), f"{name}.yaml")
    assert back == system and _bits(back) == _bits(system)


@settings(max_examples=25)
@given(seed=st.integers(0, 2**32 - 1), scale=st.sampled_from([0.3, 3.0, 1e6]))
def test_decoded_systems_round_trip_bit_for_bit(seed, scale):
    space = MembershipSpace({r: load_system(r) for r in (*PAPER, *PLUS)})
    x = np.random.default_rng(seed).normal(0.0, scale, space.dim)
    for role, system in space.decode(x).items():
        back = parse_system(dump_system(system), f"{role}.yaml")
        assert back == system and _bits(back) == _bits(system)


# -- configuration fields and relative paths ------------------------------------------------


def test_file_rule_is_the_loaders_rule():
    for value in ("oa_flc", "plus_heading", "a.yaml", "a.yml", "d/a", "./a.yaml", "/abs/a.yaml"):
        assert names_a_file(value) == (not _is_name(value)), value


def test_new_fields_change_no_dump_and_no_hash_at_their_defaults():
    default = Config()
    assert config_hash(default) == DEFAULT_HASH
    text = dump_config(default)
    assert "plus_" not in text
    nav_keys = set(parse_yaml(text)["navigator"])
    assert nav_keys == set(NavigatorParams.model_fields) - set(PLUS)
    # an exclude given by the caller still works alongside
    assert "position_fix" not in dump_config(default, {"sensors": {"position_fix"}})
    assert "plus_" not in dump_config(default, {"sensors": {"position_fix"}})
    for field in PLUS:
        changed = default.model_copy(
            update={"navigator": default.navigator.model_copy(update={field: "x/h.yaml"})}
        )
        text = dump_config(changed)
        assert f"{field}: x/h.yaml" in text
        assert parse_yaml(text)["navigator"][field] == "x/h.yaml"
        assert config_hash(changed) != DEFAULT_HASH


def test_relative_system_paths_resolve_against_the_config_folder(tmp_path, monkeypatch):
    folder = tmp_path / "d"
    folder.mkdir()
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    absolute = tmp_path / "abs.yaml"
    (folder / "tuned.yaml").write_text(
        "navigator:\n  oa_flc: oa_flc.yaml\n  to_flc: sub/to.yaml\n"
        f"  plus_heading: {absolute}\n  plus_risk: plus_risk\n"
    )
    monkeypatch.chdir(elsewhere)
    for given_path in ("../d/tuned.yaml", folder / "tuned.yaml"):
        nav = load_config(given_path).navigator
        assert nav.oa_flc == str(folder.resolve() / "oa_flc.yaml")
        assert nav.to_flc == str(folder.resolve() / "sub" / "to.yaml")
        assert nav.plus_heading == str(absolute)  # absolute: as it is
        assert nav.plus_risk == "plus_risk"  # a built-in name: as it is
        assert nav.plus_speed == "plus_speed"


def test_a_copy_of_plus_heading_by_path_runs_like_the_default(tmp_path, monkeypatch):
    src = resources.files("fuzzynav") / "data" / "controllers" / "plus_heading.yaml"
    (tmp_path / "cfg").mkdir()
    (tmp_path / "cfg" / "heading.yaml").write_text(src.read_text(encoding="utf-8"))
    (tmp_path / "cfg" / "c.yaml").write_text("navigator:\n  plus_heading: heading.yaml\n")
    monkeypatch.chdir(tmp_path)
    config = load_config("cfg/c.yaml")
    assert config.navigator.plus_heading == str(tmp_path.resolve() / "cfg" / "heading.yaml")
    scenario = load_scenario(SCENARIO)
    by_path = run(scenario, config, controller="fuzzy-plus")
    default = run(scenario, Config(name=config.name), controller="fuzzy-plus")
    assert _same_run(by_path, default)


@pytest.mark.parametrize("field", [*PAPER, *PLUS])
def test_a_missing_system_file_is_one_line_naming_file_and_field(tmp_path, capsys, field):
    (tmp_path / "c.yaml").write_text(f"navigator:\n  {field}: nope/{field}.yaml\n")
    controller = "fuzzy" if field in PAPER else "fuzzy-plus"
    out = tmp_path / "run"
    status = main(
        ["run", SCENARIO, "--config", str(tmp_path / "c.yaml"), "--controller", controller,
         "--out", str(out), "-q", "--no-figures"]
    )  # fmt: skip
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert status == 2 and len(lines) == 1 and "Traceback" not in err
    assert str(tmp_path.resolve() / "nope" / f"{field}.yaml") in lines[0]
    assert f"navigator.{field}" in lines[0] and "No such file" in lines[0]
    assert not out.exists()


def test_a_bad_plus_system_file_is_one_line(tmp_path, capsys):
    (tmp_path / "broken.yaml").write_text("name: [\n")
    (tmp_path / "c.yaml").write_text("navigator:\n  plus_speed: broken.yaml\n")
    status = main(
        ["run", SCENARIO, "--config", str(tmp_path / "c.yaml"), "--controller", "fuzzy-plus",
         "--out", str(tmp_path / "run"), "-q", "--no-figures"]
    )  # fmt: skip
    lines = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(lines) == 1
    assert "navigator.plus_speed" in lines[0] and "invalid YAML" in lines[0]


# -- write_controller ------------------------------------------------------------------------


def test_write_controller_writes_the_files_and_a_loadable_config(tmp_path):
    systems = _candidate(PAPER, seed=1)
    base = Config(dt=0.05)
    path = write_controller(tmp_path / "new" / "dir", systems, base, name="tuned")
    assert path == tmp_path / "new" / "dir" / "tuned.yaml"
    assert sorted(p.name for p in path.parent.iterdir()) == [
        "oa_flc.yaml",
        "to_flc.yaml",
        "tuned.yaml",
    ]
    raw = parse_yaml(path.read_text())
    assert raw["name"] == "tuned"
    assert raw["navigator"]["oa_flc"] == "oa_flc.yaml"  # relative: the folder can move
    for role in PAPER:
        assert _bits(load_system(path.parent / f"{role}.yaml")) == _bits(systems[role])
    config = load_config(path)
    assert config.dt == 0.05 and config.name == "tuned"
    assert config.navigator.plus_heading == "plus_heading"
    with pytest.raises(ValueError, match="unknown role 'oa'"):
        write_controller(tmp_path, {"oa": systems["oa_flc"]}, name="x")
    for bad in ("a/b", "x.yaml", "", "oa_flc"):
        with pytest.raises(ValueError, match="name"):
            write_controller(tmp_path, systems, name=bad)
    assert set(PAPER) <= set(SYSTEM_FIELDS)


@pytest.mark.parametrize(
    ("roles", "controller"), [(PAPER, "fuzzy"), (PLUS, "fuzzy-plus")], ids=["paper", "plus"]
)
def test_written_controller_runs_through_the_cli_like_in_python(
    tmp_path, monkeypatch, capsys, roles, controller
):
    systems = _candidate(roles, seed=7)
    path = write_controller(tmp_path / "cand", systems, name="cand")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    out = tmp_path / "out"
    status = main(
        ["run", SCENARIO, "--config", "../cand/cand.yaml", "--controller", controller,
         "--out", str(out), "-q", "--no-figures"]
    )  # fmt: skip
    capsys.readouterr()
    assert status in (0, 1)  # 1: a robot did not arrive; the log is written either way
    by_cli = load_run(out)

    config = Config(name="cand")
    scenario = load_scenario(SCENARIO)
    if controller == "fuzzy":
        nav = PaperNavigator(config, systems["oa_flc"], systems["to_flc"])
    else:
        nav = PlusNavigator(
            config, systems["plus_heading"], systems["plus_risk"], systems["plus_speed"]
        )
    in_python = run(scenario, config, controller=nav)
    assert _same_run(by_cli, in_python)
    assert not _same_run(in_python, run(scenario, config, controller=controller))
    assert by_cli.config.navigator == load_config(path).navigator


def test_written_controller_runs_in_a_bench_suite(tmp_path, monkeypatch, capsys):
    systems = _candidate(PAPER, seed=11)
    path = write_controller(tmp_path / "cand", systems, name="cand")
    suite = tmp_path / "suite.yaml"
    suite.write_text(
        json.dumps(
            {
                "name": "cand",
                "config": "cand/cand.yaml",  # relative to the suite file
                "seeds": [0],
                "planners": ["fuzzy"],
                "wall_time_limit": 120,
                "families": [{"scenario": SCENARIO}],
            }
        )
    )
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    status = main(["bench", "--suite", "../suite.yaml", "--db", "r.sqlite", "--workers", "1", "-q"])
    capsys.readouterr()
    assert status == 0
    with sqlite3.connect(elsewhere / "r.sqlite") as db:
        db.row_factory = sqlite3.Row
        (row,) = db.execute("SELECT * FROM runs").fetchall()
    config = load_config(path)
    assert row["status"] == "ok" and row["config_hash"] == config_hash(config)
    traj = run(
        load_scenario(SCENARIO),
        config,
        seed=0,
        controller=PaperNavigator(config, systems["oa_flc"], systems["to_flc"]),
    )
    expected = run_metrics(traj, robot_metrics(traj))
    for name in ("success", "mean_time_to_goal", "mean_spl", "min_clearance"):
        assert name in RUN_METRICS
        assert row[name] == pytest.approx(expected[name], rel=0, abs=0), name


def test_write_controller_replaces_files_and_the_folder_can_move(tmp_path, monkeypatch):
    first = _candidate(PLUS, seed=2)
    second = _candidate(PLUS, seed=3)
    write_controller(tmp_path / "a", first, name="c")
    path = write_controller(tmp_path / "a", second, name="c")
    shutil.move(tmp_path / "a", tmp_path / "b")
    monkeypatch.chdir(tmp_path / "b")
    config = load_config(Path("c.yaml"))
    assert config.navigator.oa_flc == "oa_flc"  # roles not written stay built-in
    for role in PLUS:
        assert _bits(load_system(getattr(config.navigator, role))) == _bits(second[role])
    assert not path.exists()  # it moved with its folder


def test_config_hash_follows_the_files_contents_not_their_place(tmp_path):
    first = _candidate(PAPER, seed=5)
    write_controller(tmp_path / "a", first, name="c")
    h_a = config_hash(load_config(tmp_path / "a" / "c.yaml"))
    shutil.copytree(tmp_path / "a", tmp_path / "b")
    h_b = config_hash(load_config(tmp_path / "b" / "c.yaml"))
    assert h_b == h_a  # the same files elsewhere: the same hash
    # a changed file at the same path: another hash (a database must not resume over it)
    write_controller(tmp_path / "b", _candidate(PAPER, seed=6), name="c")
    assert config_hash(load_config(tmp_path / "b" / "c.yaml")) != h_a
    # the built-in names hash as names: the default config's hash is unchanged by this
    assert config_hash(Config()) == config_hash(
        Config(navigator=NavigatorParams(oa_flc="oa_flc", to_flc="to_flc"))
    )
