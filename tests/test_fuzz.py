"""Fuzzing the command line with hostile files (hypothesis, derandomized as the conftest).

Random YAML trees, random bytes, and random mutations of a valid scenario, a valid
configuration and a valid fuzzy controller go through ``fuzzynav check`` and
``fuzzynav run`` in a subprocess limited to 2 GiB of address space and 30 s. Whatever
the input: the exit status is 0, 1 or 2; stderr has at most a few lines and never a
traceback; a run that exits 2 has not created its ``--out`` folder, and a run that
exits 0 or 1 has written its metrics.

Budget: a fixed, small number of examples (about 30 subprocesses of 1-2 s each). Runs
are kept short: a mutated scenario's ``time_limit`` is cut to 2 s and a mutated
configuration's ``dt`` raised to 0.05 s before ``run`` (``check`` sees them as drawn).
"""

from __future__ import annotations

import copy
import resource
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzynav.fuzzy.yaml_io import load_system

MEMORY_LIMIT = 2 * 1024**3  # [bytes] of address space per subprocess
TIMEOUT = 30.0  # [s] per subprocess

SCENARIO: dict[str, Any] = {
    "name": "fuzz",
    "time_limit": 2.0,
    "arena": {"width": 100.0, "height": 100.0, "walls": False},
    "robots": [
        {"name": "R1", "start": [0.0, 0.0], "target": [30.0, 0.0], "radius": 4.0},
        {"name": "R2", "start": [30.0, 20.0], "target": [0.0, 20.0], "heading": 180.0},
    ],
    "static_obstacles": [{"name": "O1", "center": [15.0, 50.0], "radius": 3.0}],
    "moving_obstacles": [
        {"name": "M1", "radius": 2.0, "vertices": [[60.0, 0.0], [60.0, 40.0]], "speeds": [0.5]}
    ],
    "walls": [{"name": "W1", "a": [-10.0, 80.0], "b": [40.0, 80.0]}],
    "polygon_obstacles": [{"name": "P1", "vertices": [[70.0, 70.0], [90.0, 70.0], [80.0, 90.0]]}],
}

CONFIG: dict[str, Any] = {
    "dt": 0.1,
    "robot": {"v_max": 4.0, "wheel_base": 8.0, "accel_max": 8.0, "encoder_noise": 0.01},
    "sensors": {"range": 30.0, "beam_half_angle": 11.25, "noise": 0.1, "dropout": 0.05},
    "navigator": {"D_safe": 15.0, "T_safe": 6.0, "remedies": {"oa_hold": 0.5}},
}

CONTROLLER: dict[str, Any] = load_system("to_flc").to_dict()

#: Characters that mean something to YAML, for text-level mutations.
YAML_CHARS = "&*[]{}:,-!|>'\"#%@`?<= \n\t0123456789.eE+abcxyz"

scalars = (
    st.none()
    | st.booleans()
    | st.integers(-(10**30), 10**30)
    | st.floats()  # NaN, infinities, 1e308 and subnormals included
    | st.text(max_size=12)
    | st.sampled_from(["R1", "O1", "yes", "NO", ".inf", "~", "1e308", "PB", "Z", "D"])
)
trees = st.recursive(
    scalars,
    lambda kids: (
        st.lists(kids, max_size=5)
        | st.dictionaries(st.text(max_size=10) | st.sampled_from(list(SCENARIO)), kids, max_size=5)
    ),
    max_leaves=25,
)


@pytest.fixture(scope="module", autouse=True)
def _warm(warm_numba_cache: None) -> None:
    """The 30 s limit below measures the run, not a cold numba cache's compile."""


def _limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def fuzzynav(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "fuzzynav.cli", *args],
        capture_output=True,
        text=True,
        preexec_fn=_limit_memory,
        timeout=TIMEOUT,
    )


def assert_well_behaved(res: subprocess.CompletedProcess[str], out: Path | None = None) -> None:
    """Exit 0/1/2, a few stderr lines, no traceback; ``run`` leaves no partial folder."""
    shown = f"exit {res.returncode}: {res.stderr[-3000:]}"
    assert res.returncode in (0, 1, 2), shown
    assert "Traceback" not in res.stderr, shown
    assert len(res.stderr.strip().splitlines()) <= 3, shown
    if res.returncode == 2:
        assert res.stderr.startswith("fuzzynav"), shown
        if out is not None:
            assert not out.exists(), shown
    elif out is not None:
        assert (out / "metrics.json").is_file(), shown


def check_and_run(path: Path, run_path: Path | None = None, *extra: str) -> None:
    """``fuzzynav check PATH`` and ``fuzzynav run RUN_PATH EXTRA`` (default: PATH)."""
    assert_well_behaved(fuzzynav("check", str(path)))
    out = path.parent / f"out-{path.stem}"
    res = fuzzynav("run", str(run_path or path), "--out", str(out), "--no-figures", "-q", *extra)
    assert_well_behaved(res, out)


def _new_folder(tmp_path_factory: Any) -> Path:
    return Path(tmp_path_factory.mktemp("fuzz"))


# -- mutations ----------------------------------------------------------------------------


def mutate(data: st.DataObject, value: Any) -> Any:
    """One random change somewhere in the tree ``value`` (a deep copy is changed)."""
    root = [copy.deepcopy(value)]
    parent: Any = root
    key: Any = 0
    while isinstance(parent[key], dict | list) and parent[key] and data.draw(st.booleans()):
        node = parent[key]
        key = data.draw(st.sampled_from(list(node) if isinstance(node, dict) else range(len(node))))
        parent = node
    node = parent[key]
    ops = ["replace", "delete", "insert", "duplicate", "wrap", "scale", "extreme"]
    op = data.draw(st.sampled_from(ops))
    if op == "replace":
        parent[key] = data.draw(trees)
    elif op == "delete" and parent is not root:
        del parent[key]
    elif op == "insert" and isinstance(node, dict):
        node[data.draw(st.text(max_size=8) | st.sampled_from(["radus", "name", "speeds"]))] = (
            data.draw(trees)
        )
    elif op == "duplicate" and isinstance(node, list) and node:
        node.append(copy.deepcopy(node[data.draw(st.integers(0, len(node) - 1))]))
    elif op == "wrap":
        parent[key] = [node]
    elif op == "scale" and isinstance(node, int | float) and not isinstance(node, bool):
        parent[key] = float(min(max(node, -1e308), 1e308)) * data.draw(
            st.sampled_from([-1, 0, 1e-300, 1.0000001e6, 1e300])
        )
    elif op == "extreme":
        parent[key] = data.draw(st.sampled_from([10**400, 2**63, 1e308, -1e308, 5e-324, 1e6]))
    return root[0]


def mutated_text(data: st.DataObject, value: Any) -> str:
    """The YAML of 1-3 tree mutations of ``value``, then maybe a few characters spliced."""
    for _ in range(data.draw(st.integers(1, 3))):
        value = mutate(data, value)
    text = yaml.safe_dump(value, sort_keys=False)
    if data.draw(st.booleans()):
        at = data.draw(st.integers(0, len(text)))
        cut = data.draw(st.integers(0, 3))
        text = text[:at] + data.draw(st.text(YAML_CHARS, max_size=4)) + text[at + cut :]
    return text


def short_run(text: str, key: str, limit: float, lower: bool) -> str:
    """``text`` with ``key`` (if a number) cut to at most / raised to at least ``limit``."""
    try:
        value = yaml.safe_load(text)
    except (yaml.YAMLError, ValueError):
        return text
    if isinstance(value, dict):
        current = value.get(key)
        number = isinstance(current, int | float) and not isinstance(current, bool)
        if not number or (current < limit if lower else current > limit):
            value[key] = limit
        return yaml.safe_dump(value, sort_keys=False)
    return text


# -- the fuzz tests ------------------------------------------------------------------------


@settings(max_examples=4)
@given(trees)
def test_random_yaml_trees(tmp_path_factory: Any, tree: Any) -> None:
    folder = _new_folder(tmp_path_factory)
    path = folder / "tree.yaml"
    path.write_text(yaml.safe_dump(tree))
    check_and_run(path)


@settings(max_examples=3)
@given(st.binary(max_size=300))
def test_random_bytes(tmp_path_factory: Any, blob: bytes) -> None:
    folder = _new_folder(tmp_path_factory)
    path = folder / "bytes.yaml"
    path.write_bytes(blob)
    check_and_run(path)


@settings(max_examples=6)
@given(st.data())
def test_mutated_scenarios(tmp_path_factory: Any, data: st.DataObject) -> None:
    folder = _new_folder(tmp_path_factory)
    text = mutated_text(data, SCENARIO)
    path = folder / "scenario.yaml"
    path.write_text(text)
    short = folder / "short.yaml"
    short.write_text(short_run(text, "time_limit", 2.0, lower=False))
    check_and_run(path, short)


@settings(max_examples=4)
@given(st.data())
def test_mutated_configurations(tmp_path_factory: Any, data: st.DataObject) -> None:
    folder = _new_folder(tmp_path_factory)
    scenario = folder / "scenario.yaml"
    scenario.write_text(yaml.safe_dump(SCENARIO))
    config = folder / "config.yaml"
    config.write_text(short_run(mutated_text(data, CONFIG), "dt", 0.05, lower=True))
    out = folder / "out"
    res = fuzzynav(
        "run", str(scenario), "--config", str(config), "--out", str(out), "--no-figures", "-q"
    )
    assert_well_behaved(res, out)


@settings(max_examples=4)
@given(st.data())
def test_mutated_controller_files(tmp_path_factory: Any, data: st.DataObject) -> None:
    folder = _new_folder(tmp_path_factory)
    scenario = folder / "scenario.yaml"
    scenario.write_text(yaml.safe_dump(SCENARIO))
    controller = folder / "to.yaml"
    controller.write_text(mutated_text(data, CONTROLLER))
    config = folder / "config.yaml"
    config.write_text(f"navigator:\n  to_flc: {controller}\n")
    out = folder / "out"
    res = fuzzynav(
        "run", str(scenario), "--config", str(config), "--out", str(out), "--no-figures", "-q"
    )
    assert_well_behaved(res, out)
    assert_well_behaved(fuzzynav("controllers", "show", str(controller)))
