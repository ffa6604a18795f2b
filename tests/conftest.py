"""Test hygiene: headless matplotlib, figures closed after each test, fixed hypothesis profile."""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, settings

os.environ.setdefault("MPLBACKEND", "Agg")

settings.register_profile(
    "fuzzynav", deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True
)
settings.load_profile("fuzzynav")


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import sys

    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")


@pytest.fixture(scope="session")
def results_db(tmp_path_factory):
    """A small results database in the bench's schema (the columns ``fuzzynav report``
    reads), filled with random but plausible metrics: two families, every planner of the
    report's order, 4 seeds, 3 robots a run; one run stored as an error.
    """
    import json
    import sqlite3

    import numpy as np

    from fuzzynav.bench.report import PLANNER_ORDER

    rng = np.random.default_rng(7)
    path = tmp_path_factory.mktemp("results") / "results.sqlite"
    conn = sqlite3.connect(path)
    conn.execute(
        "CREATE TABLE runs (task_key TEXT PRIMARY KEY, suite TEXT, family TEXT, params TEXT, "
        "seed INTEGER, planner TEXT, config TEXT, status TEXT, error TEXT, version TEXT, "
        "n_robots INTEGER, success INTEGER, mean_time_to_goal REAL, mean_spl REAL, "
        "min_clearance REAL, decision_time_us REAL)"
    )
    conn.execute(
        "CREATE TABLE robots (task_key TEXT, robot TEXT, success INTEGER, "
        "collision_robot INTEGER, collision_static INTEGER, collision_moving INTEGER, "
        "timeout INTEGER, time_to_goal REAL)"
    )
    for family, params in (("circle", {"n": 4}), ("random-walk", {"n": 3, "m": 2})):
        for planner in PLANNER_ORDER:
            for seed in range(4):
                key = f"{family}-{planner}-{seed}"
                if planner == "dwa" and seed == 3:
                    conn.execute(
                        "INSERT INTO runs (task_key, suite, family, params, seed, planner, "
                        "config, status, error, version) VALUES (?,?,?,?,?,?,?,?,?,?)",
                        (key, "smoke", family, json.dumps(params), seed, planner, "default",
                         "error", "ValueError: boom", "0.1.0"),
                    )  # fmt: skip
                    continue
                ok = rng.random(3) < 0.7
                ttg = np.where(ok, rng.uniform(20.0, 150.0, 3), np.nan)
                outcome = rng.integers(0, 4, 3)  # when not ok: robot, static, moving, timeout
                for r in range(3):
                    flags = [int(not ok[r] and outcome[r] == k) for k in range(4)]
                    conn.execute(
                        "INSERT INTO robots VALUES (?,?,?,?,?,?,?,?)",
                        (key, f"R{r + 1}", int(ok[r]), *flags,
                         None if np.isnan(ttg[r]) else float(ttg[r])),
                    )  # fmt: skip
                conn.execute(
                    "INSERT INTO runs VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
                    (key, "smoke", family, json.dumps(params), seed, planner, "default", "ok",
                     None, "0.1.0", 3, int(ok.all()),
                     float(np.nanmean(ttg)) if ok.any() else None,
                     float(rng.uniform(0.0, 1.0)), float(rng.uniform(-0.5, 12.0)),
                     float(rng.uniform(5.0, 3000.0))),
                )  # fmt: skip
    conn.commit()
    conn.close()
    return path


@pytest.fixture(scope="session")
def warm_numba_cache(tmp_path_factory):
    """Run once without limits: a cold numba cache (a fresh checkout, or changed kernels)
    compiles for tens of seconds, which tests that bound a subprocess's time must not
    measure."""
    import subprocess
    import sys
    from pathlib import Path

    folder = Path(tmp_path_factory.mktemp("warm"))
    (folder / "s.yaml").write_text(
        "name: warm\ntime_limit: 1\nrobots: [{name: R1, start: [0, 0], target: [9, 0]}]\n"
    )
    args = ["run", str(folder / "s.yaml"), "--out", str(folder / "out"), "--no-figures", "-q"]
    subprocess.run([sys.executable, "-m", "fuzzynav.cli", *args], capture_output=True)
