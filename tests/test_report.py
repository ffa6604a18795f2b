"""`fuzzynav report` on a small results database built here with sqlite3.

The database follows the schema of the bench contract (tables ``runs`` and ``robots``);
its rows hold the metrics of real ``simulate.run`` runs of generated scenarios. The
report's numbers are checked against an independent computation from those metrics
(scipy's Wilson and bootstrap intervals, plain means), and its files against what must
be there.
"""

from __future__ import annotations

import hashlib
import json
import sqlite3

import numpy as np
import pytest
from scipy import stats as ss

from fuzzynav.bench.report import family_reports, load_results, worst_runs
from fuzzynav.cli import main
from fuzzynav.config import Config
from fuzzynav.families import generate
from fuzzynav.io import load_scenario, save_scenario
from fuzzynav.metrics import ROBOT_METRICS, RUN_METRICS, robot_metrics, run_metrics
from fuzzynav.scenario import Scenario
from fuzzynav.simulate import run

SUITE = "tiny"
RUN_FIXED = {
    "task_key": "TEXT PRIMARY KEY",
    "suite": "TEXT",
    "family": "TEXT",
    "params": "TEXT",
    "seed": "INTEGER",
    "planner": "TEXT",
    "config": "TEXT",
    "config_hash": "TEXT",
    "version": "TEXT",
    "status": "TEXT",
    "error": "TEXT",
    "wall_time_s": "REAL",
    "finished_at": "TEXT",
}


def _canonical(value) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def _key(family, params, seed, planner) -> str:
    return hashlib.sha256(_canonical([SUITE, family, params, seed, planner]).encode()).hexdigest()


def _create(conn: sqlite3.Connection) -> None:
    runs = {**RUN_FIXED, **RUN_METRICS}
    robots = {"task_key": "TEXT", "robot": "TEXT", **ROBOT_METRICS}
    conn.execute(f"CREATE TABLE runs ({', '.join(f'{c} {t}' for c, t in runs.items())})")
    conn.execute(
        f"CREATE TABLE robots ({', '.join(f'{c} {t}' for c, t in robots.items())}, "
        "PRIMARY KEY (task_key, robot))"
    )


def _insert(conn, family, params, seed, planner, status="ok", traj=None, error=None):
    key = _key(family, params, seed, planner)
    row = {
        "task_key": key,
        "suite": SUITE,
        "family": family,
        "params": _canonical(params),
        "seed": seed,
        "planner": planner,
        "config": "default",
        "config_hash": "0" * 64,
        "version": "0.1.0",
        "status": status,
        "error": error,
        "wall_time_s": 0.5,
        "finished_at": "2025-01-01T00:00:00+00:00",
    }
    robots = []
    if traj is not None:
        robots = robot_metrics(traj)
        row.update(run_metrics(traj, robots))
    with conn:
        cols = list(row)
        conn.execute(
            f"INSERT INTO runs ({', '.join(cols)}) VALUES ({', '.join('?' * len(cols))})",
            [row[c] for c in cols],
        )
        for r in robots:
            values = {"task_key": key, **r}
            cols = list(values)
            conn.execute(
                f"INSERT INTO robots ({', '.join(cols)}) VALUES ({', '.join('?' * len(cols))})",
                [values[c] for c in cols],
            )
    return row, robots


@pytest.fixture(scope="module")
def bench(tmp_path_factory):
    """The database, and the metrics it was built from (family -> planner -> runs)."""
    tmp = tmp_path_factory.mktemp("bench")
    fixed = tmp / "one.yaml"
    save_scenario(
        Scenario(name="one", robots=[{"name": "R1", "start": (10, 10), "target": (40, 30)}]),
        fixed,
    )
    grid = {
        "circle": [{"n": n, "radius": 20.0} for n in (2, 3)],
        "random": [{"n": 1, "k": 2, "size": 60.0, "min_distance": 30.0}],
    }
    db = tmp / "results.sqlite"
    conn = sqlite3.connect(db)
    _create(conn)
    stored: dict[str, dict[str, list]] = {}
    for family, combos in grid.items():
        for params in combos:
            for seed in (0, 1, 2):
                for planner in ("fuzzy", "goal"):
                    traj = run(generate(family, seed, **params), Config(), seed=seed,
                               controller=planner)  # fmt: skip
                    row, robots = _insert(conn, family, params, seed, planner, traj=traj)
                    stored.setdefault(family, {}).setdefault(planner, []).append((row, robots))
    _insert(conn, "random", grid["random"][0], 7, "goal", status="error", error="boom: x")
    _insert(conn, "random", grid["random"][0], 8, "goal", status="timeout", error="over 60 s")
    params = {"name": str(fixed)}
    traj = run(load_scenario(fixed), Config(), seed=0, controller="fuzzy")
    _insert(conn, "scenario", params, 0, "fuzzy", traj=traj)
    conn.close()
    return db, stored


def _task_order(row):
    return _canonical(row["params"]), row["seed"]


def _bootstrap(values):
    values = np.asarray(values, float)
    if np.all(values == values[0]):
        return values[0], values[0]
    ci = ss.bootstrap(
        (values,), np.mean, n_resamples=9999, method="BCa", rng=np.random.default_rng(0)
    ).confidence_interval
    return ci.low, ci.high


def _expected_row(planner: str, runs: list) -> list[str]:
    """The main table's cells for one planner, computed from the stored metrics."""
    runs = sorted(runs, key=lambda rr: _task_order(rr[0]))
    k = sum(r["success"] for r, _ in runs)
    n = len(runs)
    ci = ss.binomtest(k, n).proportion_ci(method="wilson")
    robots = [x for _, rob in runs for x in rob]

    def pooled(key):
        return f"{sum(x[key] for x in robots) / len(robots):.2f}"

    def mean_ci(values, digits):
        if not values:
            return "-"
        low, high = _bootstrap(values)
        return f"{np.mean(values):.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"

    ttg = [r["mean_time_to_goal"] for r, _ in runs if r["mean_time_to_goal"] is not None]
    spl = [r["mean_spl"] for r, _ in runs]
    clear = [r["min_clearance"] for r, _ in runs]
    return [
        planner,
        str(n),
        "0",
        f"{k / n:.2f} [{ci.low:.2f}, {ci.high:.2f}]",
        pooled("success"),
        pooled("collision_robot"),
        pooled("collision_static"),
        pooled("collision_moving"),
        pooled("timeout"),
        mean_ci(ttg, 1),
        mean_ci(spl, 2),
        f"{np.median(clear):.2f} / {min(clear):.2f}",
        f"{np.median([r['decision_time_us'] for r, _ in runs]):.0f}",
    ]


def _markdown_rows(md: str, heading: str) -> list[list[str]]:
    """The rows of the first table after ``## heading``."""
    lines = md.splitlines()
    start = lines.index(f"## {heading}")
    rows, in_table = [], False
    for line in lines[start + 1 :]:
        if line.startswith("| "):
            in_table = True
            rows.append([c.strip() for c in line.strip("|").split(" | ")])
        elif in_table:
            break
    return rows[2:]  # header and alignment rows


@pytest.fixture(scope="module")
def written(bench, tmp_path_factory):
    db, _ = bench
    out = tmp_path_factory.mktemp("report")
    status = main(["report", str(db), "-o", str(out)])
    assert status == 0
    return out, (out / "report.md").read_text()


def test_tables_match_an_independent_computation(bench, written):
    _, stored = bench
    _, md = written
    for family in ("circle", "random"):
        rows = _markdown_rows(md, f"{SUITE} / {family}")
        by_planner = {r[0]: r for r in rows}
        assert list(by_planner) == ["fuzzy", "goal"]
        for planner in ("fuzzy", "goal"):
            expected = _expected_row(planner, stored[family][planner])
            if family == "random" and planner == "goal":
                expected[2] = "2"  # the error row and the wall-time timeout row
            assert by_planner[planner] == expected, (family, planner)


def test_goal_seeker_collides_in_the_table(bench, written):
    """A sanity check with a known answer: the floor planner hits the other robot."""
    _, md = written
    goal = {r[0]: r for r in _markdown_rows(md, f"{SUITE} / circle")}["goal"]
    assert goal[3].startswith("0.00 [0.00, ")
    assert goal[5] == "1.00"  # every robot of every circle run collided with a robot


def test_paired_differences_against_fuzzy(bench):
    db, stored = bench
    (circle,) = [r for r in family_reports(load_results(db)) if r.family == "circle"]
    (pair,) = circle.paired
    fuzzy = {_task_order(r): r for r, _ in stored["circle"]["fuzzy"]}
    goal = {_task_order(r): r for r, _ in stored["circle"]["goal"]}
    diffs = [goal[t]["success"] - fuzzy[t]["success"] for t in sorted(fuzzy)]
    assert pair.success.n == 6
    assert pair.success.value == pytest.approx(np.mean(diffs))
    spl = [goal[t]["mean_spl"] - fuzzy[t]["mean_spl"] for t in sorted(fuzzy)]
    assert pair.spl.value == pytest.approx(np.mean(spl))
    assert pair.spl.low <= pair.spl.value <= pair.spl.high
    assert pair.time_to_goal.n == 0  # the goal seeker never arrives on the circle


def test_printed_tables_hold_the_same_rows(bench, written, capsys):
    db, _ = bench
    _, md = written
    assert main(["report", str(db)]) == 0
    printed = capsys.readouterr().out
    lines = [[c.strip() for c in line.strip("│┃ ").split("│")] for line in printed.splitlines()]
    for family in ("circle", "random"):
        for row in _markdown_rows(md, f"{SUITE} / {family}"):
            assert row in lines, row
    assert f"{SUITE} / circle (6 tasks)" in printed and f"{SUITE} / random" in printed
    headers = [c.strip() for c in md.splitlines()[md.splitlines().index("## tiny / circle") + 4]
               .strip("| ").split(" | ")]  # fmt: skip
    assert headers[9] == "time to goal [s] [95% CI]" and headers[-1] == "decision [us]"
    assert any(line == headers for line in (
        [c.strip() for c in raw.strip("┃ ").split("┃")] for raw in printed.splitlines()
    ))  # fmt: skip


def test_figures_are_written(written):
    out, md = written
    names = {p.name for p in out.iterdir()}
    assert "success-circle.png" in names  # n varies in the circle family
    assert "success-random.png" not in names  # nothing varies in the random family
    for family in ("circle", "random"):
        assert f"time-to-goal-{family}.png" in names
    assert {f"worst-circle-{i}.png" for i in (1, 2, 3)} <= names
    assert "worst-scenario-1.png" in names
    for name in names - {"report.md"}:
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, name
        assert f"]({name})" in md  # linked from the markdown
    # the re-runs are the stored runs: no note that one differs
    assert "differs" not in md and "Could not" not in md
    assert "boom: x" in md and "over 60 s" in md


def test_worst_runs_are_the_fuzzy_failures_first(bench):
    db, _ = bench
    results = load_results(db)
    picked = worst_runs(results, SUITE, "circle", 6)
    assert {r["planner"] for r in picked} == {"fuzzy"}
    flags = [r["success"] for r in picked]
    assert flags == sorted(flags)  # failed runs first
    ok = [r for r in picked if r["success"]]
    clear = [r["min_clearance"] for r in ok]
    assert clear == sorted(clear)


def test_report_on_an_empty_database(tmp_path, capsys):
    db = tmp_path / "empty.sqlite"
    conn = sqlite3.connect(db)
    _create(conn)
    conn.close()
    assert main(["report", str(db), "-o", str(tmp_path / "out")]) == 0
    assert "0 runs" in capsys.readouterr().out
    assert (tmp_path / "out" / "report.md").exists()


@pytest.mark.parametrize("kind", ["missing", "text", "no-runs", "no-column", "folder"])
def test_bad_database_is_one_error_line(tmp_path, capsys, kind):
    db = tmp_path / "x.sqlite"
    if kind == "text":
        db.write_text("hello, this is not a database\n" * 100)
    elif kind == "no-runs":
        conn = sqlite3.connect(db)
        conn.execute("CREATE TABLE other (a INTEGER)")
        conn.close()
    elif kind == "no-column":
        conn = sqlite3.connect(db)
        _create(conn)
        conn.execute("ALTER TABLE runs DROP COLUMN mean_spl")
        conn.close()
    elif kind == "folder":
        db.mkdir()
    assert main(["report", str(db)]) == 2
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith(f"fuzzynav: error: {db}: ")
    assert "Traceback" not in captured.err
    if kind == "missing":
        assert not db.exists()  # a read must not create the file
    if kind == "no-column":
        assert "runs.mean_spl" in lines[0]


def test_output_that_is_a_file_is_an_error(bench, tmp_path, capsys):
    db, _ = bench
    target = tmp_path / "taken"
    target.write_text("x")
    assert main(["report", str(db), "-o", str(target)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [f"fuzzynav: error: {target}: -o: exists and is not a folder"]


def test_worst_case_rerun_is_checked_against_the_stored_run(tmp_path):
    """A stored row that the re-run does not reproduce is flagged; one that cannot be
    re-run here is named, and the report goes on."""
    db = tmp_path / "r.sqlite"
    conn = sqlite3.connect(db)
    _create(conn)
    params = {"n": 2, "radius": 20.0}
    for seed in (0, 1):
        traj = run(generate("circle", seed, **params), Config(), seed=seed)
        _insert(conn, "circle", params, seed, "fuzzy", traj=traj)
    with conn:
        conn.execute(
            "UPDATE runs SET min_clearance = min_clearance - 1, config = 'no-such-config' "
            "WHERE seed = 0"
        )
        conn.execute("UPDATE runs SET mean_spl = 0.5 WHERE seed = 1")
    conn.close()
    out = tmp_path / "out"
    assert main(["report", str(db), "-o", str(out), "--worst", "2"]) == 0
    md = (out / "report.md").read_text()
    assert "Could not redraw the run fuzzy, n=2, radius=20.0, seed 0" in md
    assert "no-such-config" in md
    assert "The re-run of fuzzy, n=2, radius=20.0, seed 1 differs from the stored run" in md
    assert "mean_spl 0.5 stored" in md
    assert (out / "worst-circle-2.png").exists() and not (out / "worst-circle-1.png").exists()
