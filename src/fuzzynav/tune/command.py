"""``fuzzynav tune``: CMA-ES over a navigator's fuzzy controllers on a training suite.

::

    fuzzynav tune --controller fuzzy --suite tune --budget 300 --db tune.sqlite \\
        [--space membership|gains|both] [--seed 0] [--popsize N] [--config FILE] \\
        [--workers N | --scheduler tcp://HOST:8786] [--out DIR] [--name tuned] \\
        [--plot FILE] [--holdout-suite standard [--holdout-seeds 10]] [--quiet]

The search (:mod:`fuzzynav.tune.runner`) stores every evaluation in ``--db`` and resumes
when the same command is run again; a database made with other settings is refused.
When the budget is spent it writes the convergence plot (``--plot``, default
``DB-convergence.png`` beside the database) and the best candidate's controller files
(``--out``, default ``DB-best/`` beside the database: ``NAME.yaml``, a configuration
that ``fuzzynav run --config`` and a suite's ``config:`` accept, and one YAML per fuzzy
system). With ``--holdout-suite`` it then runs the tuned and the untuned controller on
that suite's worlds at seeds training never used and prints the comparison
(:mod:`fuzzynav.tune.holdout`), also written to ``OUT/holdout.md`` and
``OUT/holdout.json``.

The argument parser is built here (:func:`add_arguments`); :mod:`fuzzynav.cli` only
registers it. Exit status: 0 done; 1 an evaluation or the executor failed (everything
finished is stored); 2 bad input (one line); 130 interrupted by Ctrl-C (everything
finished is stored; rerunning resumes).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fuzzynav.console import ProgressBar, int_at_least

if TYPE_CHECKING:
    from fuzzynav.config import Config
    from fuzzynav.fuzzy.system import FuzzySystem
    from fuzzynav.tune.objective import World
    from fuzzynav.tune.runner import TuneSummary

__all__ = ["add_arguments", "tune"]

#: Settings a rerun may change (everything else stored must match).
_FREE = {"budget"}


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``fuzzynav tune`` (the command runs :func:`tune`)."""
    from fuzzynav.bench.command import seeds_arg, workers_arg
    from fuzzynav.tune.space import ROLES, SPACES

    p.add_argument(
        "--controller",
        default="fuzzy",
        help=f"the navigator to tune: {', '.join(ROLES)} (default: %(default)s)",
    )
    p.add_argument(
        "--suite",
        default="tune",
        help="training suite: built-in (tune, dev, ...) or YAML path (default: %(default)s)",
    )
    p.add_argument("--config", help="configuration to tune with (default: the suite's)")
    p.add_argument(
        "--space",
        default="membership",
        choices=SPACES,
        help="what to tune: membership functions, gains (fuzzy only) or both "
        "(default: %(default)s)",
    )
    p.add_argument(
        "--budget", type=int_at_least(1), required=True, help="candidate evaluations to run"
    )
    p.add_argument(
        "--seed", type=int_at_least(0), default=0, help="seed of the search (default: %(default)s)"
    )
    p.add_argument(
        "--popsize", type=int_at_least(2), help="candidates per generation (default: cma's)"
    )
    p.add_argument("--db", default="tune.sqlite", help="database (default: %(default)s)")
    p.add_argument("--workers", type=workers_arg, help="local processes (default: all cores)")
    p.add_argument(
        "--scheduler",
        help="address of an existing Dask scheduler, e.g. tcp://127.0.0.1:8786 (needs the "
        "dask extra; see docs/dask.md) (default: $FUZZYNAV_SCHEDULER, else local processes)",
    )
    p.add_argument("--out", "-o", help="folder for the best controller (default: DB-best)")
    p.add_argument("--name", default="tuned", help="the best controller's name (default: tuned)")
    p.add_argument("--plot", help="convergence plot PNG (default: DB-convergence.png)")
    p.add_argument(
        "--holdout-suite", help="compare tuned and untuned on this suite's worlds (e.g. standard)"
    )
    p.add_argument(
        "--holdout-seeds",
        type=seeds_arg,
        help="seeds of the held-out worlds: N (0..N-1), A..B or 3,5,8 (default: the suite's)",
    )
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar; summary only")


# -- set-up -------------------------------------------------------------------------------


def _worlds(tasks: list[Any]) -> list[World]:
    from fuzzynav.families import generate
    from fuzzynav.tune.objective import World

    return [
        World(
            t.family,
            t.params,
            t.seed,
            t.scenario if t.scenario is not None else generate(t.family, t.seed, **t.param_dict),
        )
        for t in tasks
    ]


def _untuned(controller: str, config: Config) -> dict[str, FuzzySystem]:
    """The systems of the original files that ``config`` names, by role."""
    from fuzzynav.controllers.base import configured_system
    from fuzzynav.tune.space import ROLES

    return {role: configured_system(config, role) for role in ROLES[controller]}


def _check_name(name: str, roles: tuple[str, ...]) -> None:
    import re

    from fuzzynav.errors import InputError

    if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]*", name) or name.endswith((".yaml", ".yml")):
        raise InputError(None, "--name", f"must be a plain file stem like 'tuned', got {name!r}")
    if name in roles:
        raise InputError(None, "--name", f"{name!r} is the file stem of a fuzzy system's file")


def _digest(value: Any) -> str:
    from fuzzynav.bench.suite import canonical_json

    return hashlib.sha256(canonical_json(value).encode("utf-8")).hexdigest()


def _settings(
    args: argparse.Namespace, suite_name: str, worlds: list[World], config: Config, space: Any,
    popsize: int,
) -> dict[str, str]:  # fmt: skip
    import cma
    import numpy as np

    from fuzzynav.bench.suite import config_hash
    from fuzzynav.version import __version__

    values: dict[str, Any] = {
        "controller": args.controller,
        "suite": suite_name,
        "worlds": _digest([[w.family, w.params, w.seed] for w in worlds]),
        "config_hash": config_hash(config),
        "space": args.space,
        "coordinates": _digest(list(space.names)),
        "dim": space.dim,
        "sigma0": space.sigma0,
        "seed": args.seed,
        "popsize": popsize,
        "fuzzynav": __version__,
        "cma": cma.__version__,
        "numpy": np.__version__,
        "budget": args.budget,
    }
    return {k: json.dumps(v) for k, v in values.items()}


def _check_settings(db: str, stored: dict[str, str], new: dict[str, str]) -> None:
    from fuzzynav.errors import InputError

    for key, value in new.items():
        if key in _FREE or key not in stored or stored[key] == value:
            continue
        raise InputError(
            db,
            key,
            f"the database was made with {key} {stored[key]}, not {value}; "
            "rerun with the same settings or use another --db",
        )


def _beside(db: str, suffix: str) -> Path:
    p = Path(db)
    return p.with_name(p.stem + suffix)


def _check_out(path: Path, field: str, *, folder: bool) -> None:
    from fuzzynav.errors import InputError

    if not path.parent.is_dir():
        raise InputError(str(path), field, f"the folder {path.parent} does not exist")
    if folder and path.exists() and not path.is_dir():
        raise InputError(str(path), field, "exists and is not a folder")
    if not folder and path.is_dir():
        raise InputError(str(path), field, "is a folder; give a file name, e.g. tune.png")


def _duration(seconds: float) -> str:
    m, s = divmod(round(seconds), 60)
    return f"{m} min {s} s" if m else f"{seconds:.1f} s"


def _rate(value: float) -> str:
    return "-" if math.isnan(value) else f"{value:.3f}"


# -- the command --------------------------------------------------------------------------


def tune(args: argparse.Namespace) -> int:
    """Run ``fuzzynav tune`` with parsed arguments (:func:`add_arguments`); returns the
    exit status (module docstring)."""
    from fuzzynav.bench.runner import SCHEDULER_ENV
    from fuzzynav.bench.suite import expand, load_suite
    from fuzzynav.errors import InputError
    from fuzzynav.extras import require
    from fuzzynav.io import load_config
    from fuzzynav.tune.holdout import check_no_overlap, holdout_units
    from fuzzynav.tune.runner import TuneError, Workers, run_holdout, run_search
    from fuzzynav.tune.search import default_popsize
    from fuzzynav.tune.space import ROLES, Candidate, make_space
    from fuzzynav.tune.store import open_tune_store

    if args.controller not in ROLES:
        raise InputError(
            None, "--controller", f"cannot tune {args.controller!r}; tunable: {', '.join(ROLES)}"
        )
    _check_name(args.name, ROLES[args.controller])
    require("cma", "fuzzynav tune")
    suite = load_suite(args.suite)
    tasks = expand(suite, planners=[args.controller])
    config = load_config(args.config) if args.config else tasks[0].config
    worlds = _worlds(tasks)
    untuned = _untuned(args.controller, config)
    try:
        space = make_space(args.space, args.controller, config, untuned)
    except ValueError as exc:
        raise InputError(None, "--space", str(exc)) from None
    popsize = args.popsize or default_popsize(space.dim)
    out = Path(args.out) if args.out else _beside(args.db, "-best")
    plot = Path(args.plot) if args.plot else _beside(args.db, "-convergence.png")
    _check_out(out, "--out", folder=True)
    _check_out(plot, "--plot", folder=False)
    holdout: list[World] = []
    if args.holdout_suite:
        hsuite = load_suite(args.holdout_suite)
        htasks = expand(hsuite, planners=[args.controller], seeds=args.holdout_seeds)
        overlap = check_no_overlap((w.seed for w in worlds), (t.seed for t in htasks))
        if overlap:
            shown = ", ".join(map(str, overlap[:5])) + (", ..." if len(overlap) > 5 else "")
            raise InputError(
                None,
                "--holdout-seeds",
                f"seeds {shown} are training seeds too; held-out seeds must be new",
            )
        require("scipy.stats", "the held-out comparison of fuzzynav tune")
        holdout = _worlds(htasks)
    elif args.holdout_seeds:
        raise InputError(None, "--holdout-seeds", "needs --holdout-suite")
    scheduler = args.scheduler or os.environ.get(SCHEDULER_ENV) or None
    settings = _settings(args, suite.spec.name, worlds, config, space, popsize)

    with open_tune_store(args.db) as store:
        _check_settings(args.db, store.settings(), settings)
        store.write_settings(settings)
        if scheduler is None:
            from fuzzynav.jit import compile_missing, kernels_for

            noisy = config.sensors.noise > 0 or config.sensors.dropout > 0
            compile_missing(kernels_for(args.controller, noisy), quiet=args.quiet)
        x0 = Candidate(args.controller, config, untuned)
        warm_world = min(worlds, key=lambda w: len(w.scenario.robots))
        workers = Workers(args.workers, scheduler, warm=(x0, warm_world))
        bar = ProgressBar(
            f"tune {suite.spec.name}", enabled=not args.quiet, amount="{task.completed:.0f}/"
            "{task.total:.0f} evaluations"
        )  # fmt: skip
        t0 = time.perf_counter()
        summary: TuneSummary | None = None
        try:
            summary = run_search(
                space,
                worlds,
                store,
                budget=args.budget,
                seed=args.seed,
                popsize=popsize,
                workers=workers,
                progress=bar,
                baseline=x0,
            )
        except KeyboardInterrupt:
            workers.close(kill=True)
            summary = None
        except TuneError as exc:
            bar.close()
            workers.close(kill=True)
            print(f"fuzzynav: error: {exc} ({store.count()} evaluations are stored in "
                  f"{args.db})", file=sys.stderr)  # fmt: skip
            return 1
        finally:
            bar.close()
        if summary is None or summary.interrupted:
            workers.close(kill=True)
            print(
                f"fuzzynav: interrupted: {store.count()} evaluations are stored in {args.db}; "
                "rerun the same command to resume",
                file=sys.stderr,
            )
            return 130
        where = f" on {workers.name}" if workers.name else ""
        best = summary.best
        assert best is not None
        print(
            f"{suite.spec.name}: {summary.evaluated} evaluations run now, {summary.replayed} "
            f"were stored; {len(summary.evaluations)} of budget {args.budget} in {args.db} "
            f"({len(worlds)} worlds each); {_duration(time.perf_counter() - t0)}{where}"
        )
        if summary.stopped:
            print(f"CMA-ES stopped before the budget: {', '.join(summary.stopped)}")
        for label, e in (("untuned", summary.baseline), ("best", best)):
            if e is None:
                continue
            which = f" (generation {e.generation}, candidate {e.idx})" if e.generation >= 0 else ""
            print(
                f"{label}: objective {e.objective:.4f}{which}: success {_rate(e.success_rate)}, "
                f"collisions {_rate(e.collision_rate)}, mean time to goal {_rate(e.mean_time)} s"
            )
        from fuzzynav.tune.store import x_array

        tuned = space.decode(x_array(best.x))
        written = _write_outputs(summary, tuned, out, plot, args.name)
        for path in written:
            print(f"wrote {path}")
        if not holdout:
            workers.close()
            return 0
        units = holdout_units(holdout)
        runs = [
            ("untuned", (-1, -1), x0),
            ("tuned", (best.generation, best.idx), tuned),
        ]
        hbar = ProgressBar(
            "held-out", enabled=not args.quiet, amount="{task.completed:.0f}/{task.total:.0f} runs"
        )
        try:
            interrupted = run_holdout(runs, units, store, workers=workers, progress=hbar)
        except KeyboardInterrupt:
            interrupted = True
        except TuneError as exc:
            hbar.close()
            workers.close(kill=True)
            print(f"fuzzynav: error: {exc}", file=sys.stderr)
            return 1
        finally:
            hbar.close()
        workers.close(kill=interrupted)
        if interrupted:
            print(
                f"fuzzynav: interrupted: the held-out runs stored so far are in {args.db}; "
                "rerun the same command to resume",
                file=sys.stderr,
            )
            return 130
        rows = store.holdout_rows()
    trained = {w.family for w in worlds}
    for path in _write_holdout(rows, (best.generation, best.idx), trained, out):
        print(f"wrote {path}")
    if {w.family for w in holdout} <= trained:
        print("note: every held-out family was trained on; add one that was not")
    return 0


def _write_outputs(
    summary: TuneSummary, tuned: Any, out: Path, plot: Path, name: str
) -> list[Path]:
    """The convergence plot and the best candidate's controller files."""
    from fuzzynav.atomic import atomic_write
    from fuzzynav.plot.tune import convergence_figure

    fig = convergence_figure(
        [e.objective for e in summary.evaluations],
        [e.generation for e in summary.evaluations],
        untuned=None if summary.baseline is None else summary.baseline.objective,
    )
    atomic_write(plot, lambda p: fig.savefig(p, dpi=120, format="png"))
    written = [plot]
    written.append(_write_controller(out, tuned, name))
    return written


def _write_controller(out: Path, candidate: Any, name: str) -> Path:
    from fuzzynav.controller_files import write_controller

    return write_controller(out, candidate.systems, candidate.config, name=name)


def _write_holdout(
    rows: list[dict[str, Any]], key: tuple[int, int], trained: set[str], out: Path
) -> list[Path]:
    from fuzzynav.atomic import atomic_write
    from fuzzynav.tune.holdout import format_table, holdout_table

    table = holdout_table(rows, key, trained)
    text = format_table(table)
    print(text)
    out.mkdir(exist_ok=True)
    md, js = out / "holdout.md", out / "holdout.json"
    atomic_write(md, lambda p: Path(p).write_text(text + "\n", encoding="utf-8"))
    clean = [{k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in e.items()}
             for e in table]  # fmt: skip
    atomic_write(js, lambda p: Path(p).write_text(json.dumps(clean, indent=1) + "\n"))
    return [md, js]
