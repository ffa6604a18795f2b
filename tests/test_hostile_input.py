"""Hostile input at the loader level: every file fuzzynav reads goes through one strict
YAML reader, and each attack of the issue fails fast with one line and exit status 2.

The command-line cases run ``fuzzynav`` in a subprocess limited to 2 GiB of address
space and 30 s, the way a user would meet them; none leaves an output folder.
"""

from __future__ import annotations

import dataclasses
import json
import math
import resource
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzynav import io
from fuzzynav.errors import MAX_LISTED, InputError, show
from fuzzynav.fuzzy.yaml_io import dump_system, load_system, parse_system
from fuzzynav.io import (
    MAX_DEPTH,
    MAX_FILE_BYTES,
    MAX_NODES,
    load_config,
    load_scenario,
    load_yaml,
    parse_yaml,
    scenario_from_dict,
)

SMALL = """\
name: small
time_limit: 2
robots:
  - {name: R1, start: [0, 0], target: [30, 0]}
"""

#: The issue's alias bomb ("billion laughs"), as the value of ``robots``: 9^9 strings.
BOMB_ROBOTS = (
    "name: x\nrobots: &i [&h [&g [&f [&e [&d [&c [&b [&a ["
    + ",".join(['"lol"'] * 9)
    + "]"
    + "".join(f",{f'*{c},' * 7}*{c}]" for c in "abcdefgh")
    + "\n"
)

#: The same bomb as a plain mapping (what a configuration or suite file would hold).
BOMB = """a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]
b: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]
c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]
d: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]
e: &e [*d,*d,*d,*d,*d,*d,*d,*d,*d]
f: &f [*e,*e,*e,*e,*e,*e,*e,*e,*e]
g: &g [*f,*f,*f,*f,*f,*f,*f,*f,*f]
h: &h [*g,*g,*g,*g,*g,*g,*g,*g,*g]
i: &i [*h,*h,*h,*h,*h,*h,*h,*h,*h]
"""

MEMORY_LIMIT = 2 * 1024**3  # [bytes] of address space per subprocess
TIMEOUT = 30.0  # [s] per subprocess


@pytest.fixture(scope="module", autouse=True)
def _warm(warm_numba_cache: None) -> None:
    """The 30 s limit below measures the run, not a cold numba cache's compile."""


def _limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def fuzzynav(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """``fuzzynav ARGS`` in a subprocess under 2 GiB of address space; fails after 30 s."""
    return subprocess.run(
        [sys.executable, "-m", "fuzzynav.cli", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        preexec_fn=_limit_memory,
        timeout=TIMEOUT,
    )


def one_line_exit_2(res: subprocess.CompletedProcess[str], *phrases: str) -> str:
    """Assert exit status 2 and one line on stderr holding every phrase; return the line."""
    assert "Traceback" not in res.stderr, res.stderr[-2000:]
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2, res.stderr[-2000:]
    assert len(lines) == 1, lines[:5]
    for phrase in phrases:
        assert phrase in lines[0], lines[0][:500]
    return lines[0]


@pytest.fixture
def small(tmp_path: Path) -> Path:
    path = tmp_path / "small.yaml"
    path.write_text(SMALL)
    return path


# -- the inputs, through the command line ----------------------------------------


def test_deep_nesting_is_refused_with_one_line(tmp_path: Path) -> None:
    path = tmp_path / "deep.yaml"
    path.write_text(SMALL + "walls: " + "[" * 250 + "]" * 250 + "\n")
    out = tmp_path / "out"
    for args in (("check", str(path)), ("run", str(path), "--out", str(out))):
        line = one_line_exit_2(fuzzynav(*args), str(path), "walls[0][0]", "nested more than 32")
        assert len(line) < 300
    assert not out.exists()


def test_alias_bomb_in_a_scenario_is_refused_before_it_expands(tmp_path: Path) -> None:
    path = tmp_path / "bomb.yaml"
    path.write_text(BOMB_ROBOTS)
    assert len(BOMB_ROBOTS) < 400
    out = tmp_path / "out"
    one_line_exit_2(
        fuzzynav("check", str(path)), f"{path}: robots: YAML anchors and aliases are not allowed"
    )
    one_line_exit_2(fuzzynav("run", str(path), "--out", str(out)), "anchor '&i' at line 2")
    assert not out.exists()


def test_alias_bomb_as_a_configuration_suite_or_controller_file(
    small: Path, tmp_path: Path
) -> None:
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text(BOMB)
    out = tmp_path / "out"
    phrases = (str(bomb), "a: YAML anchors and aliases are not allowed", "line 1, column 4")
    one_line_exit_2(fuzzynav("run", str(small), "--config", str(bomb), "--out", str(out)), *phrases)
    one_line_exit_2(
        fuzzynav("bench", "--suite", str(bomb), "--db", str(tmp_path / "b.db")), *phrases
    )
    assert not (tmp_path / "b.db").exists()
    # the bomb as a fuzzy controller named by a configuration
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(f"navigator:\n  oa_flc: {bomb}\n")
    res = fuzzynav("run", str(small), "--config", str(cfg), "--out", str(out))
    one_line_exit_2(res, str(bomb), "navigator.oa_flc", "anchors and aliases are not allowed")
    one_line_exit_2(fuzzynav("controllers", "show", str(bomb)), str(bomb), "anchors and aliases")
    assert not out.exists()


def test_a_huge_list_of_errors_is_one_bounded_line(tmp_path: Path) -> None:
    # ~100,000 bad robots (~400 kB): every one an error; the message lists a few, counts
    # the rest, and stays short
    path = tmp_path / "many.yaml"
    path.write_text("name: x\nrobots: [" + ",".join(["[1]"] * 100_000) + "]\n")
    line = one_line_exit_2(fuzzynav("check", str(path)), "robots[0]", "... and 99994 more)")
    assert len(line) < 3000
    assert line.count("robots[") == 1 + MAX_LISTED


def test_too_large_or_endless_files_are_refused_unread(tmp_path: Path, small: Path) -> None:
    path = tmp_path / "big.yaml"
    path.write_text("name: x\nrobots: [" + ",".join(["[1]"] * (MAX_FILE_BYTES // 4)) + "]\n")
    one_line_exit_2(fuzzynav("check", str(path)), str(path), "larger than 4 MiB")
    # a device that never ends: only the first 4 MiB + 1 byte are read
    one_line_exit_2(fuzzynav("run", str(small), "--config", "/dev/zero"), "/dev/zero: the file")


def test_extreme_magnitudes_are_refused_and_leave_no_folder(tmp_path: Path) -> None:
    path = tmp_path / "far.yaml"
    path.write_text(
        "name: far\nrobots:\n  - {name: R1, start: [1e308, 50], target: [-1e308, 50]}\n"
    )
    out = tmp_path / "out"
    one_line_exit_2(
        fuzzynav("check", str(path)), f"{path}: robots[0].start[0]: must be between -1e6 and 1e6"
    )
    one_line_exit_2(fuzzynav("run", str(path), "--out", str(out)), "got 1e+308", "-1e+308")
    assert not out.exists()


# -- the strict reader itself ------------------------------------------------------------


def test_duplicate_rule_row_in_a_controller_file_is_an_error(tmp_path: Path) -> None:
    # yaml.safe_load kept the second row silently; the strict reader refuses it
    text = dump_system(load_system("oa_flc"))
    row = "      S: [PB, PB, NB, NB, NS, PB, PB, PS]\n"
    assert row in text
    path = tmp_path / "twice.yaml"
    path.write_text(text.replace(row, row + "      S: [PB, PB, NB, NB, NS, PB, PB, PB]\n", 1))
    with pytest.raises(InputError, match=r"twice\.yaml: invalid YAML: .*duplicate key 'S'"):
        load_system(path)
    with pytest.raises(InputError, match=r"line \d+, column 3: duplicate key 'v_L'"):
        parse_system(text + "  v_L: {}\n", "c.yaml")


def test_packaged_controllers_read_the_same_as_plain_yaml() -> None:
    # the packaged files wrote out their shared terms (no anchors) without changing them
    for name in ("oa_flc", "to_flc"):
        system = load_system(name)
        assert system.variable("v_L").terms == system.variable("v_R").terms


@pytest.mark.parametrize(
    ("text", "field", "phrase"),
    [
        ("a: &x 1\n", "a", "anchor '&x' at line 1, column 4"),
        ("a: [1, {b: *x}]\n", "a[1].b", "alias '*x' at line 1, column 12"),
        ("<<: {a: 1}\n", "", "merge keys (<<) are not allowed"),
        ("a: !!set {x, y}\n", "a", "YAML tag 'tag:yaml.org,2002:set' is not allowed"),
        ("a: " + "9" * 5000 + "\n", "", "unreadable YAML value"),
        ("a: {[1]: 2}\n", "", "unhashable key [1]"),
    ],
)
def test_strict_reader_refuses(text: str, field: str, phrase: str) -> None:
    with pytest.raises(InputError) as info:
        load_yaml(text, "f.yaml")
    assert info.value.file == "f.yaml"
    assert info.value.field == field
    assert phrase in info.value.reason


@pytest.mark.parametrize("depth", [MAX_DEPTH, MAX_DEPTH + 1, 250, 10_000])
def test_depth_limit(depth: int) -> None:
    text = "[" * depth + "]" * depth
    if depth <= MAX_DEPTH:
        value = load_yaml(text)
        for _ in range(depth - 1):
            (value,) = value
        assert value == []
    else:
        with pytest.raises(InputError, match=f"nested more than {MAX_DEPTH} levels"):
            load_yaml(text)


def test_node_limit() -> None:
    # the outer list and MAX_NODES numbers: one value too many (the 10,000-robot test
    # below shows a document of 150,000 values is read)
    with pytest.raises(InputError, match=r"more than 300,000 YAML values \(at line 1, column"):
        load_yaml("[" + ",".join(["1"] * MAX_NODES) + "]")


def test_a_10000_robot_scenario_is_within_the_limits() -> None:
    # the layout of `fuzzynav scenarios generate circle -p n=10000 -p radius=20000`, as
    # dump_scenario writes it (1.07 MB, about 150,000 values)
    robot = "- name: R{i}\n  start: [40007.607, {y}]\n  target: [8.393, 20007.112]\n"
    robot += "  heading: null\n  radius: 4.0\n"
    text = "name: big\ntime_limit: 30001.5\nrobots:\n" + "".join(
        robot.format(i=i, y=20000 + 10 * i) for i in range(10_000)
    )
    assert len(text.encode()) < MAX_FILE_BYTES
    assert len(parse_yaml(text)["robots"]) == 10_000


@given(
    st.recursive(
        st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(),
        lambda kids: st.lists(kids, max_size=4) | st.dictionaries(st.text(), kids, max_size=4),
        max_leaves=20,
    )
)
def test_plain_data_reads_back_as_the_reference_loader_does(value: object) -> None:
    # independent oracle: PyYAML's own safe loader, on what PyYAML's dumper writes
    import yaml

    text = yaml.safe_dump(value)
    assert load_yaml(text) == yaml.load(text, Loader=io._Loader)  # a SafeLoader


# -- the error renderer -------------------------------------------------------------------


def test_show_never_formats_more_than_it_keeps() -> None:
    # 2^80 leaves: repr() of it would never finish; show() stops after ~40 characters
    value: object = [0]
    for _ in range(80):
        value = [value, value]
    assert show(value) == "[" * 37 + "..."
    assert show("x" * 10**7, 12) == "'xxxxxxxx..."
    assert show(10**100_000).startswith("an integer of about 10000")


@given(st.integers(0, 10**5), st.integers(1, 200))
def test_input_error_lists_a_few_problems_and_counts_the_rest(n: int, length: int) -> None:
    err = InputError("f", "a", "r" * length, [("b", "why")] * n)
    assert len(err.others) == min(n, MAX_LISTED)
    assert err.more == n - len(err.others)
    assert len(str(err)) < 700
    if n:
        assert f"(and {n} more error" in str(err)


# -- ranges of values ---------------------------------------------------------------------


@given(st.floats(-2e6, 2e6, allow_nan=False))
def test_coordinate_range(x: float) -> None:
    data = {"name": "r", "robots": [{"name": "R1", "start": [x, 0], "target": [0, 50]}]}
    if abs(x) <= 1e6 and math.dist((x, 0), (0, 50)) >= 0:
        assert scenario_from_dict(data).robots[0].start == (x, 0.0)
    if abs(x) > 1e6:
        with pytest.raises(InputError, match=r"robots\[0\]\.start\[0\]: must be between"):
            scenario_from_dict(data)


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("time_limit: 100001\n", "time_limit"),
        (
            "robots: [{name: R1, start: [0, 0], target: [9, 9], radius: 0.0005}]\n",
            "robots[0].radius",
        ),
        (
            "robots: [{name: R1, start: [0, 0], target: [9, 9], heading: 2e6}]\n",
            "robots[0].heading",
        ),
        ("seed: 100000000000000000000\n", "seed"),
    ],
)
def test_scenario_ranges(tmp_path: Path, text: str, field: str) -> None:
    base = "name: x\n" + (
        "" if "robots" in text else "robots: [{name: R1, start: [0, 0], target: [9, 9]}]\n"
    )
    path = tmp_path / "s.yaml"
    path.write_text(base + text)
    with pytest.raises(InputError) as info:
        load_scenario(path)
    assert info.value.field == field


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("dt: 0.0001\n", "dt"),
        ("robot: {v_max: 1e300}\n", "robot.v_max"),
        ("sensors: {range: 2e6}\n", "sensors.range"),
        ("navigator: {remedies: {output_gain: 1e7}}\n", "navigator.remedies.output_gain"),
    ],
)
def test_configuration_ranges(tmp_path: Path, text: str, field: str) -> None:
    path = tmp_path / "c.yaml"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        load_config(path)
    assert info.value.field == field
    assert load_config("default").robot.accel_max == 8.0
    unlimited = tmp_path / "u.yaml"
    unlimited.write_text("robot: {accel_max: .inf}\n")
    assert load_config(unlimited).robot.accel_max == math.inf


# -- metrics.json is strict JSON ----------------------------------------------------------


def test_metrics_json_writes_null_for_non_finite_numbers(small: Path, tmp_path: Path) -> None:
    from fuzzynav.runlog import load_run, save_run
    from fuzzynav.simulate import run

    traj = run(load_scenario(small), seed=0)
    # an odometry estimate gone to infinity makes the odometry error infinite
    odom = traj.odom.copy()
    odom[-1, 0, 0] = math.inf
    odd = dataclasses.replace(traj, odom=odom)
    assert odd.metrics()["robots"][0]["max_odometry_error"] == math.inf
    save_run(odd, tmp_path / "run")  # json.dump(allow_nan=False) refused inf before
    text = (tmp_path / "run" / "metrics.json").read_text()

    def refuse(word: str) -> None:
        raise ValueError(word)

    metrics = json.loads(text, parse_constant=refuse)  # no Infinity / NaN in the file
    assert metrics["robots"][0]["max_odometry_error"] is None
    back = load_run(tmp_path / "run")
    assert back.events == traj.events


def test_a_run_too_long_for_memory_is_refused_before_anything_is_allocated(
    tmp_path: Path,
) -> None:
    """time_limit 1e5 s at dt 1 ms: 10**8 ticks, a log of tens of GiB, allocated up front
    (a MemoryError traceback or minutes of work before). Now one line, at once."""
    scenario = tmp_path / "long.yaml"
    scenario.write_text(
        "name: long\ntime_limit: 100000\nrobots: [{name: R1, start: [0, 0], target: [90, 0]}]\n"
    )
    config = tmp_path / "fine.yaml"
    config.write_text("dt: 0.001\n")
    out = tmp_path / "out"
    args = ["run", str(scenario), "--config", str(config), "--out", str(out)]
    proc = subprocess.run(
        [sys.executable, "-m", "fuzzynav.cli", *args],
        capture_output=True,
        text=True,
        timeout=60,
        preexec_fn=_limit_memory,
    )
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert str(scenario) in lines[0] and "time_limit" in lines[0] and "ticks" in lines[0]
    assert not out.exists()


def test_run_size_problem_bounds_the_log(tmp_path: Path) -> None:
    from fuzzynav.config import Config
    from fuzzynav.scenario import Scenario
    from fuzzynav.simulate import MAX_TICKS, run, run_size_problem

    many = [{"name": f"R{i}", "start": [10 * i, 0], "target": [10 * i, 50]} for i in range(400)]
    big = Scenario.model_validate({"name": "big", "robots": many, "time_limit": 10_000})
    assert run_size_problem(big, Config()) is not None and "GiB" in run_size_problem(big, Config())
    assert run_size_problem(big, Config(), log_every=0) is None  # outcomes only: small
    with pytest.raises(ValueError, match="time_limit"):
        run(big, Config())
    fine = Config.model_validate({"dt": 0.001})
    long = Scenario.model_validate(
        {"name": "l", "robots": many[:1], "time_limit": (MAX_TICKS + 10) * 0.001}
    )
    assert "ticks" in run_size_problem(long, fine)
