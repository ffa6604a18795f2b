"""``fuzzynav tune``: spaces, the objective, the seeded CMA-ES, storage, resume, Dask, output.

The training set is tiny (2 worlds of a 3-robot circle; a fine time step where an
evaluation must last long enough to be interrupted), budgets are 8-12 with popsize 4.
The process pool, SIGKILL, SIGINT and a Dask ``LocalCluster`` are run for real through
the command line, never mocked. Oracles: the documented closed forms, the metrics module
and ``fuzzynav run`` of the written controller files, a second search replaying the
stored values, and the same command run without interruption.
"""

from __future__ import annotations

import json
import math
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzynav.bench.suite import expand, load_suite
from fuzzynav.cli import main
from fuzzynav.config import Config
from fuzzynav.fuzzy.yaml_io import load_system
from fuzzynav.metrics import summarize as run_summary
from fuzzynav.simulate import run
from fuzzynav.tune.objective import (
    COLLISION_SCORE,
    World,
    evaluate,
    robot_scores,
    summarize,
    world_outcome,
)
from fuzzynav.tune.search import Search, default_popsize
from fuzzynav.tune.space import GAINS, Candidate, GainSpace, make_space, squash, unsquash
from fuzzynav.tune.store import x_array

pytest.importorskip("cma")

TIMING = {"seconds", "finished_at"}
SEEDS = [1000, 1001]
BUDGET = 10
POP = 4


def write_suite(path: Path, **fields: Any) -> Path:
    data: dict[str, Any] = {"name": "tiny", "seeds": SEEDS, "planners": ["fuzzy"]}
    data.update(fields)
    data.setdefault("families", [{"family": "circle", "grid": {"n": [3]}}])
    path.write_text(json.dumps(data))  # JSON is YAML
    return path


def fuzzynav(*args: str, **kw: Any) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "fuzzynav.cli", *args], capture_output=True, text=True, **kw
    )


def rows(db: Path, name: str = "evaluations") -> dict[tuple[Any, ...], dict[str, Any]]:
    """Every row of a table by primary key, without the timing columns."""
    conn = sqlite3.connect(db)
    conn.row_factory = sqlite3.Row
    try:
        got = [dict(r) for r in conn.execute(f"SELECT * FROM {name}")]
    finally:
        conn.close()
    key = ("generation", "idx") if name == "evaluations" else (
        "which", "generation", "idx", "family", "params", "seed"
    )  # fmt: skip
    return {tuple(r[k] for k in key): {c: v for c, v in r.items() if c not in TIMING} for r in got}


def count(db: Path) -> int:
    if not db.exists():
        return 0
    conn = sqlite3.connect(db, timeout=10)
    try:
        return int(conn.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0])
    except sqlite3.OperationalError:  # not created yet
        return 0
    finally:
        conn.close()


def worlds_of(suite: Path, config: Config) -> list[World]:
    from fuzzynav.families import generate

    return [
        World(t.family, t.params, t.seed, generate(t.family, t.seed, **t.param_dict))
        for t in expand(load_suite(suite))
    ]


def untuned(controller: str = "fuzzy") -> dict[str, Any]:
    roles = {
        "fuzzy": ("oa_flc", "to_flc"),
        "fuzzy-plus": ("plus_heading", "plus_risk", "plus_speed"),
    }
    return {r: load_system(r) for r in roles[controller]}


# -- spaces ---------------------------------------------------------------------------------


@given(st.floats(allow_nan=False, allow_infinity=False), st.floats(-50, 50), st.floats(0.01, 50))
def test_squash_maps_the_line_onto_the_interval_increasingly(z, lo, width):
    hi = lo + width
    v = squash(z, lo, hi)
    assert lo <= v <= hi
    assert squash(z + max(1.0, abs(z)), lo, hi) >= v  # increasing
    if abs(z) < 50:
        s = (v - lo) / width
        if 0.01 <= s <= 0.99:
            assert math.isclose(squash(unsquash(v, lo, hi), lo, hi), v, rel_tol=1e-9, abs_tol=1e-9)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-1e6, 1e6), min_size=len(GAINS), max_size=len(GAINS)))
def test_every_finite_gain_vector_decodes_to_a_valid_config(x):
    space = GainSpace("fuzzy", Config(), untuned())
    cand = space.decode(x)
    cfg = Config.model_validate(cand.config.model_dump())  # valid as a whole
    for (name, lo, hi), z in zip(GAINS, x, strict=True):
        obj: Any = cfg
        for part in name.split("."):
            obj = getattr(obj, part)
        assert lo <= obj <= hi
        assert obj == squash(z, lo, hi)


def test_gain_space_starts_at_the_config_and_refuses_non_finite_and_other_controllers():
    space = GainSpace("fuzzy", Config(), untuned())
    cfg = space.decode(space.x0()).config
    assert math.isclose(cfg.navigator.D_safe, 15.0, rel_tol=1e-12)
    assert math.isclose(cfg.navigator.remedies.output_gain, 1.2, rel_tol=1e-12)
    x = space.x0()
    x[1] = np.inf
    with pytest.raises(ValueError, match=r"x\[1\] \(navigator.D_safe\) must be finite"):
        space.decode(x)
    with pytest.raises(ValueError, match="paper navigator"):
        make_space("gains", "fuzzy-plus", Config(), untuned("fuzzy-plus"))


def test_membership_and_combined_spaces():
    mem = make_space("membership", "fuzzy", Config(), untuned())
    both = make_space("both", "fuzzy", Config(), untuned())
    assert both.dim == mem.dim + len(GAINS) and both.names[: mem.dim] == mem.names
    x = both.x0()
    x[0] += 1.0
    x[-1] += 1.0
    cand = both.decode(x)
    assert cand.systems["oa_flc"] != untuned()["oa_flc"]  # the first coordinate moved a term
    assert cand.config.navigator.R_medium != Config().navigator.R_medium
    plus = make_space("membership", "fuzzy-plus", Config(), untuned("fuzzy-plus"))
    assert set(plus.decode(plus.x0()).systems) == {"plus_heading", "plus_risk", "plus_speed"}


# -- the objective --------------------------------------------------------------------------


def test_robot_scores_follow_the_documented_formula_against_the_metrics():
    from fuzzynav.families import generate

    cases = [("circle", 1000, {"n": 3}), ("corridor", 1000, {"n": 4}), ("random", 3, {"n": 4})]
    outcomes_seen = set()
    for family, seed, params in cases:
        sc = generate(family, seed, **params)
        traj = run(sc, Config(), seed=seed)
        scores, outcomes, times = robot_scores(traj)
        summary = run_summary(traj)
        for spec, robot, s, o, t in zip(
            sc.robots, summary["robots"], scores, outcomes, times, strict=True
        ):
            outcomes_seen.add(o)
            if robot["outcome"] == "arrived":
                assert o == "arrived" and t == robot["time_to_goal"]
                assert s == robot["time_to_goal"] / sc.time_limit
            elif robot["outcome"] == "collided":
                assert o == "collided" and s == COLLISION_SCORE
            else:
                end = traj.pose[-1, sc.robots.index(spec), :2]
                left = np.hypot(*(np.asarray(spec.target) - end))
                start = np.hypot(*(np.asarray(spec.target) - np.asarray(spec.start)))
                assert o == "timeout" and math.isclose(s, 1 + min(1, left / start))
        wo = world_outcome(traj)
        assert wo.score == sum(scores) / len(scores)
    assert outcomes_seen >= {"arrived", "timeout"}


def test_evaluate_batched_equals_each_world_run_alone(tmp_path):
    suite = write_suite(tmp_path / "s.yaml", families=[{"family": "random", "grid": {"n": [3, 4]}}])
    worlds = worlds_of(suite, Config())
    cand = Candidate("fuzzy", Config(), untuned())
    got = evaluate(cand, worlds)  # one batch
    alone = [
        world_outcome(run(w.scenario, Config(), seed=w.seed, controller="fuzzy")) for w in worlds
    ]
    assert got == alone
    ev = summarize(got)
    assert ev.objective == sum(o.score for o in alone) / len(alone)
    assert math.isclose(ev.success_rate + ev.collision_rate + ev.timeout_rate, 1.0)
    plus = Candidate("fuzzy-plus", Config(), untuned("fuzzy-plus"))  # one run per world
    from fuzzynav.families import generate

    w = World("circle", '{"n":2}', 1000, generate("circle", 1000, n=2))
    assert evaluate(plus, [w]) == [
        world_outcome(run(w.scenario, Config(), seed=w.seed, controller="fuzzy-plus"))
    ]


def test_evaluate_runs_worlds_a_batch_cannot_step_one_by_one():
    """A crowd world among the training worlds of ``fuzzy``, or the continuous
    configuration: each world is run alone, with the outcome of ``run()``."""
    from fuzzynav.families import generate
    from fuzzynav.io import load_config

    worlds = [
        World("circle", '{"n":2}', 1000, generate("circle", 1000, n=2)),
        World("crowd", '{"k":4,"n":2}', 1001, generate("crowd", 1001, n=2, k=4)),
    ]
    for cfg in (Config(), load_config("continuous")):
        cand = Candidate("fuzzy", cfg, untuned())
        assert evaluate(cand, worlds) == [
            world_outcome(run(w.scenario, cfg, seed=w.seed, controller="fuzzy")) for w in worlds
        ]


# -- the search -----------------------------------------------------------------------------


def _walk(seed: int, generations: int = 4) -> list[bytes]:
    s = Search(np.zeros(6), 0.3, seed=seed, popsize=POP)
    out = []
    for _ in range(generations):
        xs = s.ask()
        out += [x.tobytes() for x in xs]
        s.tell([float(np.sum((x - 0.5) ** 2)) for x in xs])
    return out


def test_the_search_is_fixed_by_its_seed_and_leaves_numpy_global_state_alone():
    state = np.random.get_state()  # noqa: NPY002  (the global state is what is checked)
    a = _walk(7)
    after = np.random.get_state()  # noqa: NPY002
    assert np.array_equal(state[1], after[1]) and state[2] == after[2]
    np.random.seed(123)  # noqa: NPY002  (the global state does not matter)
    assert _walk(7) == a
    assert _walk(8) != a
    assert default_popsize(33) == 14


# -- the command: one reference run ---------------------------------------------------------


@pytest.fixture(scope="module")
def slow(tmp_path_factory):
    """The suite and config of the command tests (dt 0.02: about 0.5 s an evaluation)."""
    d = tmp_path_factory.mktemp("tune")
    (d / "fine.yaml").write_text("dt: 0.02\n")
    suite = write_suite(d / "s.yaml", config="fine.yaml")
    hold = write_suite(
        d / "h.yaml",
        name="held",
        seeds=[5, 6],
        families=[
            {"family": "circle", "grid": {"n": [3]}},
            {"family": "random", "grid": {"n": [2]}},
        ],
    )
    return d, suite, hold


def _args(suite: Path, db: Path, *more: str) -> list[str]:
    return ["tune", "--suite", str(suite), "--db", str(db), "--budget", str(BUDGET),
            "--popsize", str(POP), "--seed", "3", "--quiet", *more]  # fmt: skip


@pytest.fixture(scope="module")
def reference(slow):
    """An uninterrupted run on the process pool, with the held-out comparison."""
    d, suite, hold = slow
    db = d / "ref.sqlite"
    res = fuzzynav(*_args(suite, db, "--workers", "2", "--out", str(d / "best"),
                          "--holdout-suite", str(hold)))  # fmt: skip
    assert res.returncode == 0, res.stdout + res.stderr
    return db, res


def test_reference_run_stores_every_evaluation_of_the_seeded_search(slow, reference):
    d, suite, _ = slow
    db, res = reference
    got = rows(db)
    assert sorted(got) == [(-1, 0), *[(g, i) for g in range(3) for i in range(POP)][:BUDGET]]
    assert f"{BUDGET} evaluations run now, 0 were stored" in res.stdout
    # an independent replay: a second search told the stored values asks the stored x
    cfg = Config(dt=0.02)
    space = make_space("membership", "fuzzy", cfg, untuned())
    search = Search(space.x0(), space.sigma0, seed=3, popsize=POP)
    for g in range(3):
        xs = search.ask()
        for i, x in enumerate(xs):
            if (g, i) in got:
                assert got[(g, i)]["x"] == np.asarray(x, "<f8").tobytes()
        if g < 2:
            search.tell([got[(g, i)]["objective"] for i in range(POP)])
    # the stored objective is the evaluation of the decoded candidate
    worlds = worlds_of(suite, cfg)
    best = min((r for k, r in got.items() if k[0] >= 0), key=lambda r: r["objective"])
    ev = summarize(evaluate(space.decode(x_array(best["x"])), worlds))
    assert ev.objective == best["objective"]
    assert ev.success_rate == best["success_rate"] and ev.n_worlds == 2
    # generation -1: the untuned controller, from the packaged files
    base = summarize(evaluate(Candidate("fuzzy", cfg, untuned()), worlds))
    assert got[(-1, 0)]["objective"] == base.objective
    assert f"untuned: objective {base.objective:.4f}: success" in res.stdout
    assert f"best: objective {best['objective']:.4f} (generation {best['generation']}" in res.stdout
    assert (d / "ref-convergence.png").stat().st_size > 1000


def test_the_written_controller_runs_as_the_best_candidate(slow, reference):
    d = slow[0]
    db = reference[0]
    best = min((r for k, r in rows(db).items() if k[0] >= 0), key=lambda r: r["objective"])
    from fuzzynav.runlog import load_run

    scores = []
    for seed in SEEDS:
        w = d / f"w{seed}.yaml"
        assert main(["scenarios", "generate", "circle", "--seed", str(seed), "-p", "n=3",
                     "-o", str(w)]) == 0  # fmt: skip
        out = d / f"run{seed}"
        code = main(["run", str(w), "--config", str(d / "best" / "tuned.yaml"), "--seed",
                     str(seed), "--out", str(out), "--quiet"])  # fmt: skip
        assert code in (0, 1)  # 1: not every robot arrived
        scores.append(world_outcome(load_run(out)).score)
    assert sum(scores) / len(scores) == best["objective"]


def test_held_out_comparison_is_stored_and_printed(slow, reference):
    d, _, hold = slow
    db, res = reference
    held = rows(db, "holdout")
    best = min((r for k, r in rows(db).items() if k[0] >= 0), key=lambda r: r["objective"])
    assert {k[0] for k in held} == {"tuned", "untuned"}
    assert {k[1:3] for k in held if k[0] == "tuned"} == {(best["generation"], best["idx"])}
    assert {k[5] for k in held} == {5, 6} and {k[3] for k in held} == {"circle", "random"}
    # the untuned rows are the packaged controller's runs (an independent path)
    cfg = Config(dt=0.02)
    for w in worlds_of(hold, cfg):
        o = world_outcome(run(w.scenario, cfg, seed=w.seed, controller="fuzzy"))
        r = held[("untuned", -1, -1, w.family, w.params, w.seed)]
        assert (r["score"], r["arrived"], r["collided"]) == (o.score, o.arrived, o.collided)
    assert "random (not trained on)" in res.stdout and "| all | 4 |" in res.stdout
    table = json.loads((d / "best" / "holdout.json").read_text())
    assert [e["family"] for e in table] == ["circle", "random", "all"]
    assert table[-1]["worlds"] == 4


def _main(capsys: pytest.CaptureFixture[str], argv: list[str]) -> tuple[int, str]:
    """The command in this process (no start-up cost); its exit status and stdout."""
    capsys.readouterr()
    code = main(argv)
    return code, capsys.readouterr().out


def test_a_rerun_replays_and_runs_nothing(slow, reference, capsys):
    d, suite, _ = slow
    db, _ = reference
    before = rows(db)
    code, out = _main(capsys, _args(suite, db, "--workers", "2", "--out", str(d / "best")))
    assert code == 0
    assert f"0 evaluations run now, {BUDGET} were stored" in out
    assert "local workers" not in out  # no pool was started
    assert rows(db) == before


# -- kill, Ctrl-C, Dask -----------------------------------------------------------------


def _start(suite: Path, db: Path, out: Path) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "fuzzynav.cli",
         *_args(suite, db, "--workers", "2", "--out", str(out))],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group: the workers can be signalled too
    )  # fmt: skip


def _wait_for(proc: subprocess.Popen[str], db: Path, n: int) -> None:
    deadline = time.monotonic() + 180
    while count(db) < n:
        assert proc.poll() is None, "the run ended before it could be stopped"
        assert time.monotonic() < deadline
        time.sleep(0.02)


def test_sigkill_then_rerun_equals_the_uninterrupted_run(slow, reference, capsys):
    d, suite, _ = slow
    db = d / "killed.sqlite"
    proc = _start(suite, db, d / "best-k")
    _wait_for(proc, db, 3)
    os.killpg(proc.pid, signal.SIGKILL)  # the main process and its workers
    proc.communicate()
    assert proc.returncode == -signal.SIGKILL
    kept = rows(db)
    searched = len([k for k in kept if k[0] >= 0])
    assert 3 <= len(kept) and searched < BUDGET
    code, out = _main(capsys, _args(suite, db, "--workers", "2", "--out", str(d / "best-k")))
    assert code == 0
    assert f"{BUDGET - searched} evaluations run now, {searched} were stored" in out
    final = rows(db)
    assert all(final[k] == v for k, v in kept.items())
    assert final == rows(reference[0])  # same rows, none missing or repeated


def test_ctrl_c_keeps_what_finished_and_exits_130(slow, reference):
    d, suite, _ = slow
    db = d / "int.sqlite"
    proc = _start(suite, db, d / "best-i")
    _wait_for(proc, db, 2)
    os.killpg(proc.pid, signal.SIGINT)  # as a terminal does: to the whole process group
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    n = count(db)
    assert err == (
        f"fuzzynav: interrupted: {n} evaluations are stored in {db}; "
        "rerun the same command to resume\n"
    )
    assert n < BUDGET
    kept, ref = rows(db), rows(reference[0])
    assert all(ref[k] == v for k, v in kept.items())  # what finished is whole and right


def test_dask_cluster_gives_the_rows_of_the_process_pool(slow, reference, capsys):
    distributed = pytest.importorskip("distributed")
    d, suite, _ = slow
    db = d / "dask.sqlite"
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
        dashboard_address=None,
    ) as cluster:  # fmt: skip
        code, out = _main(capsys, _args(suite, db, "--scheduler", cluster.scheduler_address,
                                         "--out", str(d / "best-d")))  # fmt: skip
    assert code == 0
    assert "on Dask scheduler tcp://127.0.0.1:" in out
    assert rows(db) == rows(reference[0])


# -- bad input ------------------------------------------------------------------------------


def _one_line(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    code = None
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's usage errors
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    return err


def test_bad_input_is_one_line_exit_2(slow, reference, tmp_path, capsys):
    suite = slow[1]
    db = tmp_path / "t.sqlite"
    base = ["tune", "--suite", str(suite), "--db", str(db), "--budget", "4", "--quiet"]
    assert "--controller: cannot tune 'apf'" in _one_line(capsys, [*base, "--controller", "apf"])
    err = _one_line(capsys, ["tune", "--suite", "nosuch", "--budget", "4"])
    assert "nosuch" in err
    assert "--budget" in _one_line(capsys, [*base[:-2], "--budget", "0"])
    err = _one_line(capsys, [*base, "--holdout-suite", str(suite)])
    assert "--holdout-seeds: seeds 1000, 1001 are training seeds too" in err
    err = _one_line(capsys, [*base, "--out", str(tmp_path / "no" / "dir")])
    assert f"--out: the folder {tmp_path / 'no'} does not exist" in err
    err = _one_line(capsys, [*base, "--space", "gains", "--controller", "fuzzy-plus"])
    assert "--space" in err
    # a database made by other settings (the reference: seed 3, budget 10)
    ref = reference[0]
    err = _one_line(capsys, [*_args(suite, ref, "--out", str(tmp_path / "b")), "--seed", "4"])
    assert f"{ref}: seed: the database was made with seed 3, not 4" in err
    assert not db.exists() or count(db) == 0


def test_raising_the_budget_continues_the_search(tmp_path):
    from concurrent.futures import ThreadPoolExecutor

    from fuzzynav.tune.runner import Workers, run_search
    from fuzzynav.tune.store import open_tune_store

    worlds = worlds_of(write_suite(tmp_path / "s.yaml"), Config())
    space = make_space("gains", "fuzzy", Config(), untuned())

    def search(db: Path, budget: int) -> list[Any]:
        pool = Workers(2, make_executor=lambda: ThreadPoolExecutor(2))
        with open_tune_store(db) as store:
            s = run_search(space, worlds, store, budget=budget, seed=5, popsize=POP, workers=pool)
        pool.close()
        return [(e.generation, e.idx, e.x, e.objective) for e in s.evaluations]

    first = search(tmp_path / "a.sqlite", 6)  # one generation and a half
    assert [k[:2] for k in first] == [(0, 0), (0, 1), (0, 2), (0, 3), (1, 0), (1, 1)]
    more = search(tmp_path / "a.sqlite", 10)
    assert more[:6] == first
    assert more == search(tmp_path / "b.sqlite", 10)  # as if asked for 10 at once
    assert rows(tmp_path / "a.sqlite") == rows(tmp_path / "b.sqlite")
    # a database whose candidates are not this search's is refused, not silently reused
    conn = sqlite3.connect(tmp_path / "a.sqlite")
    conn.execute("UPDATE evaluations SET x = ? WHERE generation = 1 AND idx = 0", (b"\0" * 32,))
    conn.commit()
    conn.close()
    from fuzzynav.tune.runner import TuneError

    with pytest.raises(TuneError, match="candidate 0 of generation 1 is not the one stored"):
        search(tmp_path / "a.sqlite", 10)


@pytest.mark.parametrize(
    "module",
    ["fuzzynav.tune.space", "fuzzynav.tune.search", "fuzzynav.tune.holdout", "fuzzynav.plot.tune"],
)
def test_docstring_examples(module):
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0 and result.attempted > 0


def test_holdout_table_pairs_worlds_and_gives_the_paired_differences():
    pytest.importorskip("scipy")
    from fuzzynav.tune.holdout import format_table, holdout_table

    def row(which, fam, seed, arrived, collided, time_sum, key=(-1, -1)):
        return {"which": which, "generation": key[0], "idx": key[1], "family": fam,
                "params": "{}", "seed": seed, "score": 0.0, "n_robots": 4,
                "arrived": arrived, "collided": collided, "time_sum": time_sum}  # fmt: skip

    rows_ = []
    for seed, (ua, ta) in enumerate([(1, 3), (2, 2), (0, 4)]):  # family a: tuned better
        rows_ += [row("untuned", "a", seed, ua, 1, 10.0 * ua), row("tuned", "a", seed, ta, 0,
                  12.0 * ta, (2, 1))]  # fmt: skip
    rows_ += [row("untuned", "b", 9, 2, 0, 40.0), row("tuned", "b", 9, 2, 0, 30.0, (2, 1))]
    rows_ += [row("tuned", "b", 9, 4, 0, 4.0, (1, 0))]  # another candidate's: left out
    table = holdout_table(rows_, (2, 1), trained_families={"a"})
    a, b, every = table
    assert (a["family"], a["trained"], a["worlds"]) == ("a", True, 3)
    assert (b["family"], b["trained"], b["worlds"]) == ("b", False, 1)
    assert every["family"] == "all" and every["worlds"] == 4
    assert math.isclose(a["untuned_success_rate"], 3 / 12) and math.isclose(
        a["tuned_success_rate"], 9 / 12
    )
    assert math.isclose(a["diff_success_rate"], 0.5)
    assert math.isclose(a["diff_collision_rate"], -0.25)
    assert a["low_collision_rate"] == a["high_collision_rate"] == a["diff_collision_rate"]
    assert a["low_success_rate"] <= a["diff_success_rate"] <= a["high_success_rate"]
    # time: only worlds where both brought a robot home (seeds 0 and 1 of a)
    assert math.isclose(a["diff_mean_time"], 2.0) and math.isclose(b["diff_mean_time"], -5.0)
    text = format_table(table)
    assert "| b (not trained on) | 1 |" in text and text.count("\n") == 4


def test_convergence_plot_draws_the_best_so_far_and_each_generations_best():
    from fuzzynav.plot.tune import plot_convergence

    f = [2.0, 1.5, 1.8, 1.7, 1.2, 1.9, 1.4]
    gen = [0, 0, 0, 1, 1, 1, 2]
    dots, line, cross, base = plot_convergence(f, gen, untuned=1.6)
    assert list(dots.get_ydata()) == f and list(dots.get_xdata()) == [1, 2, 3, 4, 5, 6, 7]
    assert list(line.get_ydata()) == [2.0, 1.5, 1.5, 1.5, 1.2, 1.2, 1.2]
    assert list(cross.get_xdata()) == [3, 6, 7] and list(cross.get_ydata()) == [1.5, 1.2, 1.4]
    assert list(base.get_ydata()) == [1.6, 1.6]
    with pytest.raises(AttributeError):
        plot_convergence(f, gen, nosuchproperty=1)


def test_a_bench_database_is_not_a_tune_database(tmp_path, capsys):
    from fuzzynav.bench.store import open_store

    db = tmp_path / "bench.sqlite"
    open_store(db).close()
    suite = write_suite(tmp_path / "s.yaml")
    err = _one_line(capsys, ["tune", "--suite", str(suite), "--db", str(db), "--budget", "1"])
    assert f"{db}: --db: cannot use it as a tune database" in err
