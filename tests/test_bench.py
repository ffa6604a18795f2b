"""The benchmark runner: suite expansion, the SQLite store, resume, kill, Ctrl-C, Dask.

Every run here is tiny (circle of 2-3 robots, the fuzzy and goal planners) so the module
stays fast; the process-pool and Dask paths are run for real (spawned workers, a Dask
LocalCluster on loopback), never mocked.
"""

from __future__ import annotations

import doctest
import hashlib
import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzynav.bench import command, runner, store, suite
from fuzzynav.bench.runner import run_bench, run_task
from fuzzynav.bench.store import Result, open_store
from fuzzynav.bench.suite import expand, load_suite, suite_from_dict
from fuzzynav.cli import main
from fuzzynav.controllers import controller_names, register_controller
from fuzzynav.errors import InputError
from fuzzynav.families import family_names, family_parameters, generate
from fuzzynav.io import load_config
from fuzzynav.metrics import ROBOT_METRICS, RUN_METRICS, robot_metrics, run_metrics
from fuzzynav.simulate import run

# Columns that measure this machine's clock, not the run: they differ between two runs of
# the same task; every other column must be identical.
TIMING = {"wall_time_s", "finished_at", "decision_time_us"}
SEVEN = {"fuzzy", "apf", "vfh", "dwa", "orca", "orca-oracle", "goal"}


# -- test planners (registered in this process, and in workers that import this module) ---


class _Raises:
    """A planner that fails on its first decision."""

    def __init__(self, config: Any) -> None:
        pass

    def reset(self, n_robots: int) -> None:
        pass

    def step(self, obs: Any) -> Any:
        raise RuntimeError("planner exploded on purpose")


class _KillsItsProcess(_Raises):
    """A planner whose first decision ends the process it runs in (a crashed worker)."""

    def step(self, obs: Any) -> Any:
        os._exit(7)


if "test-raises" not in controller_names():
    register_controller("test-raises")(_Raises)
    register_controller("test-crash")(_KillsItsProcess)


def _import_this_module() -> None:
    """Worker initializer: unpickling it imports this module, registering the planners."""


# -- helpers --------------------------------------------------------------------------------


def write_suite(path: Path, **fields: Any) -> Path:
    data = {"name": "tiny", "seeds": 2, "planners": ["fuzzy"], "wall_time_limit": 60}
    data.update(fields)
    data.setdefault("families", [{"family": "circle", "grid": {"n": [2]}}])
    path.write_text(json.dumps(data))  # JSON is YAML
    return path


def fuzzynav(*args: str, **kw: Any) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "fuzzynav.cli", *args], capture_output=True, text=True, **kw
    )


def table(db: Path, name: str) -> dict[tuple[str, ...], dict[str, Any]]:
    """Every row of a table, by primary key."""
    conn = sqlite3.connect(db)
    conn.row_factory = sqlite3.Row
    try:
        rows = [dict(r) for r in conn.execute(f"SELECT * FROM {name}")]
    finally:
        conn.close()
    if name == "runs":
        return {(r["task_key"],): r for r in rows}
    return {(r["task_key"], r["robot"]): r for r in rows}


def stored(db: Path) -> int:
    if not db.exists():
        return 0
    conn = sqlite3.connect(db, timeout=10)
    try:
        return conn.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    except sqlite3.OperationalError:  # not created yet
        return 0
    finally:
        conn.close()


def oracle_key(suite_name: str, family: str, params: dict, seed: int, planner: str) -> str:
    text = json.dumps(
        [suite_name, family, params, seed, planner], sort_keys=True, separators=(",", ":")
    )
    return hashlib.sha256(text.encode()).hexdigest()


def check_whole_runs(db: Path) -> None:
    """Every ok run has exactly its robots' rows, every robots row belongs to a run."""
    runs, robots = table(db, "runs"), table(db, "robots")
    per_run: dict[str, int] = {}
    for key, _ in robots:
        assert (key,) in runs
        per_run[key] = per_run.get(key, 0) + 1
    for (key,), row in runs.items():
        expected = row["n_robots"] if row["status"] == "ok" else 0
        assert per_run.get(key, 0) == expected, row


# -- suites --------------------------------------------------------------------------------


def _combos(grid: dict[str, list[Any]], keys: list[str]) -> list[dict[str, Any]]:
    """Brute-force cartesian product, first key slowest."""
    if not keys:
        return [{}]
    return [{keys[0]: v, **rest} for v in grid[keys[0]] for rest in _combos(grid, keys[1:])]


@st.composite
def suites(draw: st.DrawFn) -> dict[str, Any]:
    entries = []
    for _ in range(draw(st.integers(1, 3))):
        family = draw(st.sampled_from(family_names()))
        names = draw(
            st.lists(st.sampled_from(sorted(family_parameters(family))), max_size=3, unique=True)
        )
        values = st.lists(st.integers(1, 30), min_size=1, max_size=3, unique=True)
        entries.append({"family": family, "grid": {k: draw(values) for k in names}})
    seeds = draw(
        st.integers(1, 4) | st.lists(st.integers(0, 99), min_size=1, max_size=4, unique=True)
    )
    planners = draw(st.permutations(["fuzzy", "goal", "test-raises"]).map(lambda p: p[:2]))
    return {"name": "prop", "seeds": seeds, "planners": planners, "families": entries}


@given(suites())
def test_expansion_is_complete_ordered_and_keyed(data: dict[str, Any]):
    seeds = list(range(data["seeds"])) if isinstance(data["seeds"], int) else data["seeds"]
    expected = [
        (e["family"], params, seed, planner)
        for e in data["families"]
        for params in _combos(e["grid"], list(e["grid"]))
        for seed in seeds
        for planner in data["planners"]
    ]
    keys = [oracle_key("prop", f, p, s, pl) for f, p, s, pl in expected]
    s = suite_from_dict(data, "prop.yaml")
    if len(set(keys)) < len(keys):  # two entries repeat a run: refused, naming the entry
        with pytest.raises(InputError, match=r"^prop\.yaml: families\[\d\]: repeats the runs"):
            expand(s)
        return
    tasks = expand(s)
    got = [(t.family, t.param_dict, t.seed, t.planner) for t in tasks]
    assert got == expected
    assert [t.key for t in tasks] == keys
    assert [t.key for t in expand(s)] == keys  # deterministic


def test_task_keys_do_not_depend_on_the_process(tmp_path: Path):
    path = write_suite(
        tmp_path / "s.yaml", families=[{"family": "random", "grid": {"k": [3], "n": [2, 3]}}]
    )
    code = (
        "from fuzzynav.bench.suite import expand, load_suite;"
        f"print(' '.join(t.key for t in expand(load_suite({str(path)!r}))))"
    )
    outs = {
        subprocess.run(
            [sys.executable, "-c", code],
            capture_output=True,
            text=True,
            check=True,
            env={**os.environ, "PYTHONHASHSEED": h},
        ).stdout
        for h in ("1", "2")
    }
    assert len(outs) == 1
    expected = [
        oracle_key("tiny", "random", {"k": 3, "n": n}, s, "fuzzy") for n in (2, 3) for s in (0, 1)
    ]
    assert outs.pop().split() == expected


def test_packaged_suites():
    smoke, standard = load_suite("smoke"), load_suite("standard")
    for s in (smoke, standard):
        assert set(s.spec.planners) == SEVEN
        usable = [p for p in s.spec.planners if p in controller_names()]
        tasks = expand(s, planners=usable)  # families and parameter names all valid
        assert len({t.key for t in tasks}) == len(tasks)
    assert {e.family for e in smoke.spec.families} == set(family_names())
    # every family is benchmarked: in standard, or (the dynamic worlds of issue 13) in dynamic
    dynamic = load_suite("dynamic")
    benchmarked = {e.family for s in (standard, dynamic) for e in s.spec.families}
    assert benchmarked == set(family_names())
    assert set(dynamic.spec.planners) >= SEVEN  # with every planner
    assert len(standard.spec.seed_list()) >= 10
    (random,) = [e for e in standard.spec.families if e.family == "random"]
    assert len(random.grid["density"]) >= 3
    # the smoke suite is small: at most 4 robots in every scenario
    for t in expand(smoke, planners=["goal"]):
        assert len(generate(t.family, t.seed, **t.param_dict).robots) <= 4


def test_fixed_scenario_entries(tmp_path: Path):
    (tmp_path / "scen").mkdir()
    (tmp_path / "scen" / "two.yaml").write_text(
        "robots:\n  - {name: R1, start: [0, 0], target: [20, 0]}\n"
    )
    (tmp_path / "cfg.yaml").write_text("dt: 0.05\n")
    path = write_suite(
        tmp_path / "s.yaml",
        config="cfg.yaml",
        families=[{"scenario": "scen/two.yaml"}, {"scenario": "paper-static"}],
    )
    tasks = expand(load_suite(path))
    assert [(t.family, t.param_dict["name"], t.seed) for t in tasks] == [
        ("scenario", "scen/two.yaml", 0),
        ("scenario", "scen/two.yaml", 1),
        ("scenario", "paper-static", 0),
        ("scenario", "paper-static", 1),
    ]
    assert tasks[0].scenario is not None and tasks[0].scenario.name == "two"
    assert tasks[0].config.dt == 0.05 and tasks[0].config_name == "cfg.yaml"
    assert tasks[0].config_hash != suite.config_hash(load_config("default"))


@pytest.mark.parametrize(
    ("fields", "args", "message"),
    [
        (
            {"families": [{"family": "circel", "grid": {"n": [2]}}]},
            [],
            "S: families[0].family: unknown family 'circel'; did you mean 'circle'?",
        ),
        (
            {"families": [{"family": "circle", "grid": {"radus": [2]}}]},
            [],
            "S: families[0].grid.radus: not a parameter of 'circle'; did you mean 'radius'?",
        ),
        (
            {"families": [{"family": "circle", "grid": {"n": 2}}]},
            [],
            "S: families[0].grid.n: expected a list of values like [2], got 2",
        ),
        (
            {"families": [{"family": "circle", "scenario": "paper-static"}]},
            [],
            "S: families[0]: give exactly one of 'family' (with a grid) or 'scenario'",
        ),
        ({"planners": ["fuzzy", "fuzy"]}, [], "S: planners[1]: unknown planner 'fuzy'"),
        ({}, ["--planners", "fuzzy,nope"], "--planners[1]: unknown planner 'nope'"),
        ({"seeds": 0}, [], "S: seeds: must be at least 1 (the number of seeds), got 0"),
        ({"seeds": [1, 1]}, [], "S: seeds[1]: repeats the seed 1"),
        ({"wall_time_limit": -1}, [], "S: wall_time_limit: must be greater than 0, got -1"),
        ({"familes": []}, [], "S: familes: unknown key; did you mean 'families'?"),
    ],
)
def test_bad_suites_are_one_line_exit_2_before_anything_runs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], fields, args, message
):
    path = write_suite(tmp_path / "s.yaml", **fields)
    db = tmp_path / "r.sqlite"
    assert main(["bench", "--suite", str(path), "--db", str(db), *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("fuzzynav: error: " + message.replace("S:", f"{path}:")), err
    assert not db.exists()


def test_bad_arguments(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    assert command.seeds_arg("3") == [0, 1, 2]
    assert command.seeds_arg("4..6") == [4, 5, 6]
    assert command.seeds_arg("7,2") == [7, 2]
    path = write_suite(tmp_path / "s.yaml")
    for args in (["--seeds", "-3"], ["--seeds", "1,1"], ["--workers", "0"], ["--planners", ","]):
        with pytest.raises(SystemExit) as exc:
            main(["bench", "--suite", str(path), *args])
        assert exc.value.code == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "error: argument" in err
    assert main(["bench", "--suite", str(path), "--db", str(tmp_path)]) == 2
    assert (
        capsys.readouterr().err
        == f"fuzzynav: error: {tmp_path}: --db: is a folder, not a database file\n"
    )
    (tmp_path / "junk.sqlite").write_text("not a database, just text " * 100)
    assert main(["bench", "--suite", str(path), "--db", str(tmp_path / "junk.sqlite")]) == 2
    assert "--db: cannot use it as a results database" in capsys.readouterr().err


# -- the store ---------------------------------------------------------------------------


def _row(key: str, **values: Any) -> dict[str, Any]:
    row = {
        "task_key": key,
        "suite": "s",
        "family": "f",
        "params": "{}",
        "seed": 0,
        "planner": "p",
        "status": "ok",
    }
    row.update(values)
    return row


def test_store_writes_whole_runs_once(tmp_path: Path):
    db = tmp_path / "r.sqlite"
    metrics = {"success": "INTEGER", "score": "REAL"}
    with open_store(db, run_metrics=metrics, robot_metrics={"spl": "REAL"}) as s:
        assert s.conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
        res = Result(
            _row("a", success=np.int64(1), score=np.float64(np.nan)),
            [{"robot": "R1", "spl": np.float32(0.5)}, {"robot": "R2", "spl": None}],
        )
        assert s.write_result(res)
        assert not s.write_result(Result(_row("a", success=0), []))  # no duplicate
        # a failure inside the transaction (duplicate robot) leaves nothing of that run
        bad = Result(_row("b"), [{"robot": "R1"}, {"robot": "R1"}])
        with pytest.raises(sqlite3.IntegrityError):
            s.write_result(bad)
        assert s.done_keys() == {"a"}
        with pytest.raises(ValueError, match="status"):
            s.write_result(Result(_row("c", status="fine")))
    runs, robots = table(db, "runs"), table(db, "robots")
    assert runs[("a",)]["success"] == 1 and runs[("a",)]["score"] is None  # NaN -> NULL
    assert robots[("a", "R1")]["spl"] == 0.5 and robots[("a", "R2")]["spl"] is None
    assert set(robots) == {("a", "R1"), ("a", "R2")}
    # reopening with a new metric adds its column and keeps the rows
    with open_store(db, run_metrics={**metrics, "new": "TEXT"}, robot_metrics={}) as s:
        assert s.done_keys() == {"a"}
        assert s.write_result(Result(_row("d", new="x")))
    assert table(db, "runs")[("d",)]["new"] == "x"
    assert table(db, "runs")[("a",)]["new"] is None


def test_default_schema_is_the_metrics_contract(tmp_path: Path):
    with open_store(tmp_path / "r.sqlite") as s:
        cols = {
            t: [r[1] for r in s.conn.execute(f"PRAGMA table_info({t})")] for t in ("runs", "robots")
        }
        pk = [r[1] for r in s.conn.execute("PRAGMA table_info(robots)") if r[5]]
    assert cols["runs"] == [*store.RUN_COLUMNS, *RUN_METRICS]
    assert cols["robots"] == ["task_key", "robot", *ROBOT_METRICS]
    assert pk == ["task_key", "robot"]


# -- one task --------------------------------------------------------------------------------


def test_run_task_gives_the_metrics_of_the_run(tmp_path: Path):
    s = suite_from_dict(
        {
            "name": "t",
            "seeds": [3],
            "planners": ["fuzzy"],
            "families": [{"family": "circle", "grid": {"n": [3], "radius": [20]}}],
        }
    )
    (task,) = expand(s)
    res = run_task(task)
    assert res.status == "ok" and res.run["error"] is None
    traj = run(generate("circle", 3, n=3, radius=20), load_config("default"), seed=3)
    robots = robot_metrics(traj)
    expected = run_metrics(traj, robots)
    for name in RUN_METRICS:
        if name not in TIMING:
            assert res.run[name] == expected[name], name
    assert [{k: v for k, v in r.items() if k not in TIMING} for r in res.robots] == [
        {k: v for k, v in r.items() if k not in TIMING} for r in robots
    ]
    assert res.run["task_key"] == oracle_key("t", "circle", {"n": 3, "radius": 20}, 3, "fuzzy")
    assert res.run["config_hash"] == suite.config_hash(load_config("default"))
    assert res.run["finished_at"].endswith("+00:00") and res.run["wall_time_s"] > 0


def test_run_task_timeout_and_errors_are_rows():
    s = suite_from_dict(
        {
            "name": "t",
            "seeds": 1,
            "planners": ["fuzzy", "test-raises"],
            "wall_time_limit": 1e-9,
            "families": [{"family": "circle", "grid": {"n": [2]}}],
        }
    )
    timeout, raises = (run_task(t) for t in expand(s))
    assert timeout.status == "timeout" and timeout.robots == []
    assert timeout.run["error"].startswith("wall-time limit of 1e-09 s exceeded at 0.1 of ")
    assert all(timeout.run.get(m) is None for m in RUN_METRICS)
    # the planner raises in its first decision, before the first tick ends
    assert raises.status == "error" and raises.robots == []
    assert raises.run["error"].startswith("RuntimeError: planner exploded on purpose (at ")
    assert all(raises.run.get(m) is None for m in RUN_METRICS)


# -- benchmarks --------------------------------------------------------------------------


def test_errors_are_stored_and_the_bench_goes_on(tmp_path: Path):
    s = suite_from_dict(
        {
            "name": "t",
            "seeds": 2,
            "planners": ["fuzzy", "test-raises"],
            "families": [{"family": "circle", "grid": {"n": [2, 0]}}],
        }  # n = 0 cannot be generated
    )
    tasks = expand(s)
    with open_store(tmp_path / "r.sqlite") as db:
        summary = run_bench(tasks, db, make_executor=lambda: ThreadPoolExecutor(2), workers=2)
    assert summary.written == 8 and not summary.interrupted
    assert summary.statuses == {"ok": 2, "error": 6}
    runs = table(tmp_path / "r.sqlite", "runs")
    for t in tasks:
        row = runs[(t.key,)]
        if t.param_dict["n"] == 0:
            assert row["status"] == "error"
            assert "FamilyError: family 'circle': parameter 'n': must be at least 1" in row["error"]
        elif t.planner == "test-raises":
            assert row["error"].startswith("RuntimeError: planner exploded on purpose")
        else:
            assert row["status"] == "ok" and row["success"] == 1
    check_whole_runs(tmp_path / "r.sqlite")


def test_a_crashed_worker_loses_nothing_and_is_blamed_alone(tmp_path: Path):
    import multiprocessing

    s = suite_from_dict(
        {
            "name": "t",
            "seeds": 2,
            "planners": ["fuzzy", "test-crash"],
            "families": [{"family": "circle", "grid": {"n": [2]}}],
        }
    )
    tasks = expand(s)

    def pool() -> ProcessPoolExecutor:
        return ProcessPoolExecutor(
            2, mp_context=multiprocessing.get_context("spawn"), initializer=_import_this_module
        )

    with open_store(tmp_path / "r.sqlite") as db:
        summary = run_bench(tasks, db, make_executor=pool, workers=2)
    assert summary.written == 4 and summary.statuses == {"ok": 2, "error": 2}
    runs = table(tmp_path / "r.sqlite", "runs")
    for t in tasks:
        row = runs[(t.key,)]
        if t.planner == "fuzzy":
            assert row["status"] == "ok"
        else:
            assert row["error"].startswith("the worker process running this task died")


def test_local_workers_pin_numpy_threads():
    before = {v: os.environ.get(v) for v in runner.THREAD_ENV_VARS}
    pool = runner.local_executor(1)
    try:
        seen = list(pool.map(os.getenv, runner.THREAD_ENV_VARS))
    finally:
        pool.shutdown()
    assert seen == ["1"] * len(runner.THREAD_ENV_VARS)
    assert {v: os.environ.get(v) for v in runner.THREAD_ENV_VARS} == before


def test_resume_skips_stored_runs_and_never_duplicates(tmp_path: Path):
    path = write_suite(
        tmp_path / "s.yaml",
        planners=["fuzzy", "goal"],
        families=[{"family": "circle", "grid": {"n": [2, 3]}}],
    )
    db = tmp_path / "r.sqlite"
    first = fuzzynav("bench", "--suite", str(path), "--db", str(db), "--workers", "2")
    assert first.returncode == 0, first.stderr
    assert first.stderr == ""  # not a terminal: no progress bar, only the summary line
    assert first.stdout.count("\n") == 1
    assert first.stdout.startswith("tiny: 8 runs stored now (8 ok), 0 were already stored")
    runs, robots = table(db, "runs"), table(db, "robots")
    assert len(runs) == 8 and len(robots) == 2 * 2 * 2 + 2 * 2 * 3
    check_whole_runs(db)

    again = fuzzynav("bench", "--suite", str(path), "--db", str(db), "--quiet")
    assert again.returncode == 0, again.stderr
    assert again.stdout.startswith("tiny: 0 runs stored now (none), 8 were already stored")
    assert table(db, "runs") == runs and table(db, "robots") == robots  # nothing re-run

    more = fuzzynav("bench", "--suite", str(path), "--db", str(db), "--seeds", "3", "-q")
    assert more.returncode == 0, more.stderr
    assert more.stdout.startswith("tiny: 4 runs stored now (4 ok), 8 were already stored")
    after = table(db, "runs")
    assert len(after) == 12 and all(after[k] == row for k, row in runs.items())

    # the same suite with another configuration must not be mixed into this database
    (tmp_path / "c.yaml").write_text("dt: 0.05\n")
    write_suite(
        path,
        config="c.yaml",
        planners=["fuzzy", "goal"],
        families=[{"family": "circle", "grid": {"n": [2, 3]}}],
    )
    mixed = fuzzynav("bench", "--suite", str(path), "--db", str(db))
    assert mixed.returncode == 2 and mixed.stderr.count("\n") == 1
    assert "config_hash: holds 8 runs of suite 'tiny' made with a different configuration" in (
        mixed.stderr
    )


def test_error_rows_give_exit_1_and_retry(tmp_path: Path):
    path = write_suite(
        tmp_path / "s.yaml", seeds=1, families=[{"family": "circle", "grid": {"n": [2, 0]}}]
    )
    db = tmp_path / "r.sqlite"
    res = fuzzynav("bench", "--suite", str(path), "--db", str(db), "--workers", "1")
    assert res.returncode == 1, res.stderr
    lines = res.stdout.splitlines()
    assert lines[0].startswith("tiny: 2 runs stored now (1 ok, 1 error)")
    assert lines[1].startswith('first error: circle {"n":0} seed 0 fuzzy: FamilyError: ')
    before = table(db, "runs")
    retry = fuzzynav("bench", "--suite", str(path), "--db", str(db), "--retry-errors", "-q")
    assert retry.returncode == 1 and "1 runs stored now (1 error), 1 were already" in retry.stdout
    after = table(db, "runs")
    ok = [k for k, r in before.items() if r["status"] == "ok"]
    assert len(after) == 2 and all(after[k] == before[k] for k in ok)


def _start(suite_path: Path, db: Path) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "fuzzynav.cli",
            "bench",
            "--suite",
            str(suite_path),
            "--db",
            str(db),
            "--workers",
            "2",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group: the workers can be signalled too
    )


def _wait_for_rows(proc: subprocess.Popen[str], db: Path, n: int) -> None:
    deadline = time.monotonic() + 120
    while stored(db) < n:
        assert proc.poll() is None, "the bench ended before it could be stopped"
        assert time.monotonic() < deadline
        time.sleep(0.02)


def _many_tasks(tmp_path: Path) -> tuple[Path, list[str]]:
    """20 runs of about half a second each (a fine time step makes them long enough)."""
    (tmp_path / "fine.yaml").write_text("dt: 0.01\n")
    path = write_suite(
        tmp_path / "s.yaml",
        seeds=10,
        config="fine.yaml",
        families=[{"family": "crossing", "grid": {"per_stream": [3, 4]}}],
    )
    return path, [t.key for t in expand(load_suite(path))]


def test_sigkill_mid_way_then_rerun_completes_with_one_row_per_task(tmp_path: Path):
    path, keys = _many_tasks(tmp_path)
    assert len(keys) == 20
    db = tmp_path / "r.sqlite"
    proc = _start(path, db)
    _wait_for_rows(proc, db, 3)
    os.killpg(proc.pid, signal.SIGKILL)  # the main process and its workers
    proc.communicate()
    assert proc.returncode == -signal.SIGKILL
    runs, robots = table(db, "runs"), table(db, "robots")  # all that was committed
    assert 3 <= len(runs) < 20
    check_whole_runs(db)

    res = fuzzynav("bench", "--suite", str(path), "--db", str(db), "--workers", "2")
    assert res.returncode == 0, res.stderr
    assert f"{20 - len(runs)} runs stored now" in res.stdout
    final_runs, final_robots = table(db, "runs"), table(db, "robots")
    assert sorted(k for (k,) in final_runs) == sorted(keys)  # exactly one row per task
    assert all(final_runs[k] == row for k, row in runs.items())  # unchanged
    assert all(final_robots[k] == row for k, row in robots.items())
    check_whole_runs(db)


def test_ctrl_c_stores_what_finished_and_exits_130(tmp_path: Path):
    path, keys = _many_tasks(tmp_path)
    db = tmp_path / "r.sqlite"
    proc = _start(path, db)
    _wait_for_rows(proc, db, 2)
    os.killpg(proc.pid, signal.SIGINT)  # as a terminal does: to the whole process group
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    n = stored(db)
    assert err == (
        f"fuzzynav: interrupted: {n} of 20 runs of suite 'tiny' are stored in {db}; "
        "rerun the same command to resume\n"
    )
    runs = table(db, "runs")
    res = fuzzynav("bench", "--suite", str(path), "--db", str(db), "--workers", "2")
    assert res.returncode == 0, res.stderr
    final = table(db, "runs")
    assert sorted(k for (k,) in final) == sorted(keys)
    assert all(final[k] == row for k, row in runs.items())
    check_whole_runs(db)


def test_dask_cluster_gives_the_same_rows_as_the_process_pool(tmp_path: Path):
    distributed = pytest.importorskip("distributed")
    path = write_suite(
        tmp_path / "s.yaml",
        planners=["fuzzy", "goal"],
        families=[{"family": "circle", "grid": {"n": [2, 3]}}],
    )
    pool_db, dask_db = tmp_path / "pool.sqlite", tmp_path / "dask.sqlite"
    res = fuzzynav("bench", "--suite", str(path), "--db", str(pool_db), "--workers", "2")
    assert res.returncode == 0, res.stderr
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
    ) as cluster:
        res = fuzzynav(
            "bench",
            "--suite",
            str(path),
            "--db",
            str(dask_db),
            "--scheduler",
            cluster.scheduler_address,
        )
        assert res.returncode == 0, res.stderr
        assert "on Dask scheduler tcp://127.0.0.1:" in res.stdout
        env = {**os.environ, runner.SCHEDULER_ENV: cluster.scheduler_address}
        res = fuzzynav("bench", "--suite", str(path), "--db", str(dask_db), "--seeds", "3", env=env)
        assert res.returncode == 0, res.stderr
        assert "on Dask scheduler" in res.stdout and "4 runs stored now" in res.stdout
    for name in ("runs", "robots"):
        a = table(pool_db, name)
        b = {k: v for k, v in table(dask_db, name).items() if k[0] in {x[0] for x in a}}
        assert a.keys() == b.keys() and len(a) > 0
        for k in a:
            for col in a[k]:
                if col not in TIMING:
                    assert a[k][col] == b[k][col], (name, col)


def test_dask_errors_are_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    path = write_suite(tmp_path / "s.yaml")
    tasks = expand(load_suite(path))
    monkeypatch.setattr(runner, "DASK_CONNECT_TIMEOUT", 0.5)
    with open_store(tmp_path / "r.sqlite") as db, pytest.raises(InputError) as err:
        run_bench(tasks, db, scheduler="tcp://127.0.0.1:9")
    assert str(err.value).startswith(
        "tcp://127.0.0.1:9: --scheduler: cannot connect to the Dask scheduler"
    )
    code = (
        "import sys; sys.modules['distributed'] = None;"  # as if Dask were not installed
        "from fuzzynav.cli import main;"
        f"sys.exit(main(['bench', '--suite', {str(path)!r}, '--db', {str(tmp_path / 'x.db')!r},"
        "'--scheduler', 'tcp://127.0.0.1:9']))"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert res.returncode == 2
    assert res.stderr == (
        "fuzzynav: error: --scheduler: needs Dask's distributed scheduler, which is not "
        "installed; pip install 'fuzzynav[dask]'\n"
    )


@pytest.mark.parametrize("module", [suite, store, runner, command])
def test_docstring_examples(module):
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.failed == 0


def test_config_hash_is_unchanged_by_the_position_fix_while_it_is_off():
    # databases made before sensors.position_fix existed must still resume: the hash of a
    # configuration with the fix off is the one it had then (this value is the hash of
    # the default configuration at 02521cd, before the field was added)
    from fuzzynav.bench.suite import config_hash
    from fuzzynav.config import Config, PositionFixParams, SensorParams

    default = Config()
    assert config_hash(default) == (
        "cb7c35766c962a7f2738faf9fb649377c2c3a911a67618164b29a2cc5e678558"
    )
    with_fix = default.model_copy(
        update={"sensors": SensorParams(position_fix=PositionFixParams(enabled=True))}
    )
    assert config_hash(with_fix) != config_hash(default)
