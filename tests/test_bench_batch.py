"""Batched benchmark runs (``fuzzynav bench --batch N``): the rows of the one-by-one path.

The oracle is the one-by-one path itself (``--batch 1``, :func:`run_task`), run for real;
the batched runs go through spawned worker processes (the CLI) or a thread pool (the
library), never mocks. Suites are tiny: circles of 2-3 robots, and one suite of longer
runs (a finer time step) for the kill-and-resume test.
"""

from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_bench import (
    TIMING,
    _wait_for_rows,
    check_whole_runs,
    fuzzynav,
    table,
    write_suite,
)

from fuzzynav.bench import runner
from fuzzynav.bench.runner import run_bench, run_task, run_task_batch, work_units
from fuzzynav.bench.store import Result, open_store
from fuzzynav.bench.suite import expand, load_suite, suite_from_dict
from fuzzynav.controllers.base import is_batchable


def untimed(db: Path) -> dict[str, dict[tuple[str, ...], dict[str, Any]]]:
    """Both tables, by primary key, without the columns that measure the clock."""
    return {
        name: {k: {c: v for c, v in row.items() if c not in TIMING} for k, row in rows.items()}
        for name in ("runs", "robots")
        for rows in [table(db, name)]
    }


def _rows(result: Result) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    run = {k: v for k, v in result.run.items() if k not in TIMING}
    return run, [{k: v for k, v in r.items() if k not in TIMING} for r in result.robots]


def _circle_tasks(**fields: Any) -> list[Any]:
    data = {
        "name": "t",
        "seeds": 3,
        "planners": ["fuzzy"],
        "families": [{"family": "circle", "grid": {"n": [2, 3]}}],
        **fields,
    }
    return expand(suite_from_dict(data))


def test_a_batch_gives_the_rows_of_its_runs_alone():
    tasks = _circle_tasks()
    fixed = expand(
        suite_from_dict(
            {
                "name": "t",
                "seeds": 1,
                "planners": ["fuzzy"],
                "families": [{"scenario": "paper-static"}],
            }
        )
    )[0]
    broken = dataclasses.replace(fixed, scenario=None)  # its scenario cannot be built
    batch = [tasks[0], broken, *tasks[1:]]
    got = run_task_batch(batch)
    assert [r.key for r in got] == [t.key for t in batch]  # none left to the caller
    for task, res in zip(batch, got, strict=True):
        assert _rows(res) == _rows(run_task(task)), task.describe()
    assert got[1].status == "error" and "carries no scenario" in got[1].run["error"]
    ok = [r for r in got if r.status == "ok"]
    assert len(ok) == len(tasks) and all(r.robots for r in ok)
    # the batched rows were made together: one finish time, one share of the batch's time
    assert len({r.run["finished_at"] for r in ok}) == 1
    assert len({r.run["wall_time_s"] for r in ok}) == 1


def test_a_batch_over_the_time_limit_is_left_to_the_one_by_one_path(tmp_path: Path):
    tasks = _circle_tasks(wall_time_limit=1e-9)
    assert run_task_batch(tasks) == []  # abandoned: nothing stored from it
    with open_store(tmp_path / "r.sqlite") as db:
        summary = run_bench(tasks, db, make_executor=lambda: ThreadPoolExecutor(1), batch=3)
    assert summary.written == len(tasks) and summary.statuses == {"timeout": len(tasks)}
    runs = table(tmp_path / "r.sqlite", "runs")
    assert all(
        r["error"].startswith("wall-time limit of 1e-09 s exceeded at") for r in runs.values()
    )


def test_a_batch_of_mixed_or_unbatchable_planners_is_refused():
    tasks = _circle_tasks(planners=["fuzzy", "goal"], seeds=1)
    with pytest.raises(ValueError, match="mixes planners"):
        run_task_batch(tasks)
    with pytest.raises(ValueError, match="'orca' is not batchable"):
        run_task_batch(_circle_tasks(planners=["orca"], seeds=1))


@settings(max_examples=40, deadline=None)
@given(
    planners=st.lists(
        st.sampled_from(["fuzzy", "goal", "orca", "fuzzy-plus", "apf"]),
        min_size=1,
        max_size=4,
        unique=True,
    ),
    seeds=st.integers(1, 7),
    batch=st.integers(1, 5),
)
def test_work_units_partition_the_tasks(planners: list[str], seeds: int, batch: int):
    tasks = expand(
        suite_from_dict(
            {
                "name": "t",
                "seeds": seeds,
                "planners": planners,
                "families": [{"scenario": "paper-static"}],
            }
        )
    )
    units = work_units(tasks, batch)
    flat = [t.key for u in units for t in u]
    assert sorted(flat) == sorted(t.key for t in tasks)  # every task exactly once
    position = {t.key: i for i, t in enumerate(tasks)}
    for unit in units:
        assert 1 <= len(unit) <= max(batch, 1)
        assert [position[t.key] for t in unit] == sorted(position[t.key] for t in unit)
        if len(unit) > 1:
            assert len({(t.planner, t.config_hash) for t in unit}) == 1
            assert is_batchable(unit[0].planner)
    for planner in planners:
        sizes = [len(u) for u in units if u[0].planner == planner]
        if batch == 1 or not is_batchable(planner):
            assert sizes == [1] * seeds
        else:  # full batches, then one with the rest
            assert sizes == [batch] * (seeds // batch) + ([seeds % batch] if seeds % batch else [])
    if batch == 1:
        assert flat == [t.key for t in tasks]


def test_progress_counts_runs_not_batches(tmp_path: Path):
    tasks = _circle_tasks(planners=["fuzzy", "goal"])
    calls: list[tuple[int, int]] = []
    with open_store(tmp_path / "r.sqlite") as db:
        run_bench(
            tasks,
            db,
            make_executor=lambda: ThreadPoolExecutor(1),
            batch=4,
            progress=lambda done, total: calls.append((done, total)),
        )
    assert calls == [(k, len(tasks)) for k in range(len(tasks) + 1)]


def test_batched_mixed_bench_stores_the_rows_of_the_one_by_one_bench(tmp_path: Path):
    path = write_suite(
        tmp_path / "s.yaml",
        seeds=3,
        planners=["fuzzy", "orca", "goal"],
        families=[{"family": "circle", "grid": {"n": [2, 3]}}],
    )
    one, many = tmp_path / "one.sqlite", tmp_path / "many.sqlite"
    a = fuzzynav("bench", "--suite", str(path), "--db", str(one), "--workers", "1", "--batch", "1")
    assert a.returncode == 0, a.stderr
    b = fuzzynav("bench", "--suite", str(path), "--db", str(many), "--workers", "1", "--batch", "4")
    assert b.returncode == 0, b.stderr
    assert b.stdout.startswith("tiny: 18 runs stored now (18 ok), 0 were already stored")
    assert untimed(one) == untimed(many)
    assert len(untimed(many)["runs"]) == 18
    check_whole_runs(many)
    # fuzzy and goal went in batches (rows of one batch share their finish time), orca alone
    finished: dict[str, set[str]] = {}
    for row in table(many, "runs").values():
        finished.setdefault(row["planner"], set()).add(row["finished_at"])
    assert len(finished["fuzzy"]) <= 2 and len(finished["goal"]) <= 2
    assert len(finished["orca"]) == 6


def test_sigkill_mid_batch_then_resume_gives_the_one_by_one_database(tmp_path: Path):
    (tmp_path / "fine.yaml").write_text("dt: 0.02\n")  # runs long enough to be killed
    path = write_suite(
        tmp_path / "s.yaml",
        seeds=6,
        config="fine.yaml",
        families=[{"family": "crossing", "grid": {"per_stream": [3]}}],
    )
    keys = [t.key for t in expand(load_suite(path))]
    reference = tmp_path / "ref.sqlite"
    with open_store(reference) as db:
        run_bench(
            expand(load_suite(path)), db, make_executor=lambda: ThreadPoolExecutor(1), batch=1
        )
    db = tmp_path / "r.sqlite"
    proc = _start(path, db, "--batch", "2")  # 3 batches on 2 workers
    _wait_for_rows(proc, db, 2)
    os.killpg(proc.pid, signal.SIGKILL)  # the main process and its workers
    proc.communicate()
    assert proc.returncode == -signal.SIGKILL
    runs = table(db, "runs")
    assert 2 <= len(runs) < 6
    check_whole_runs(db)

    res = fuzzynav("bench", "--suite", str(path), "--db", str(db), "--workers", "2", "--batch", "2")
    assert res.returncode == 0, res.stderr
    assert f"{6 - len(runs)} runs stored now" in res.stdout
    final = table(db, "runs")
    assert sorted(k for (k,) in final) == sorted(keys)
    assert all(final[k] == row for k, row in runs.items())  # what was stored is unchanged
    assert untimed(db) == untimed(reference)
    check_whole_runs(db)


def _start(suite_path: Path, db: Path, *extra: str) -> subprocess.Popen[str]:
    """``fuzzynav bench`` on 2 workers in its own process group (killed as a whole)."""
    return subprocess.Popen(
        [sys.executable, "-m", "fuzzynav.cli", "bench", "--suite", str(suite_path), "--db",
         str(db), "--workers", "2", *extra],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )  # fmt: skip


def test_batched_on_dask_gives_the_rows_of_the_one_by_one_pool(tmp_path: Path):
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
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
        dashboard_address=None,
    ) as cluster:  # fmt: skip
        env = {**os.environ, runner.SCHEDULER_ENV: cluster.scheduler_address}
        res = fuzzynav("bench", "--suite", str(path), "--db", str(dask_db), "--batch", "3", env=env)
        assert res.returncode == 0, res.stderr
        assert "on Dask scheduler" in res.stdout
    assert untimed(pool_db) == untimed(dask_db)
    finished = {row["finished_at"] for row in table(dask_db, "runs").values()}
    assert len(finished) < len(table(dask_db, "runs"))  # rows of one batch share it


def test_worlds_a_batch_cannot_step_run_alone_inside_the_unit():
    """Crowd and moving-polygon worlds (pedestrians, moving polygons) in a batch of fuzzy
    tasks: each gets its one-by-one row, and the others are still batched together."""
    from fuzzynav.bench.runner import _scenario
    from fuzzynav.sim.batch import unbatchable_reason

    data = {
        "name": "t",
        "seeds": 2,
        "planners": ["fuzzy"],
        "families": [
            {"family": "circle", "grid": {"n": [2]}},
            {"family": "crowd", "grid": {"n": [2], "k": [4]}},
            {"family": "moving-polygons", "grid": {"n": [2], "k": [1]}},
        ],
    }
    tasks = expand(suite_from_dict(data))
    alone = [t for t in tasks if unbatchable_reason(_scenario(t), t.config) is not None]
    assert {t.family for t in alone} == {"crowd", "moving-polygons"}
    got = run_task_batch(tasks)
    assert [r.key for r in got] == [t.key for t in tasks]
    for task, res in zip(tasks, got, strict=True):
        assert res.status == "ok", res.run["error"]
        assert _rows(res) == _rows(run_task(task)), task.describe()
    batched = [r for r, t in zip(got, tasks, strict=True) if t not in alone]
    assert len(batched) == 2 and len({r.run["finished_at"] for r in batched}) == 1


def test_a_continuous_config_makes_every_task_its_own_unit():
    tasks = _circle_tasks(config="continuous")
    assert all(t.config.collisions.continuous for t in tasks)
    assert work_units(tasks, 50) == [[t] for t in tasks]
    assert len(work_units(_circle_tasks(), 50)) == 1  # the default config: one batch
