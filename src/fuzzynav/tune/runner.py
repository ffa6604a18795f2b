"""The generation loop of ``fuzzynav tune``: ask, evaluate in parallel, store, tell; resumable.

:func:`run_search` re-creates the CMA-ES from the seed (:class:`~fuzzynav.tune.search.Search`)
and walks its generations. For generation ``g`` it asks the ``popsize`` candidates and
checks that those stored for ``g`` are the same, bit for bit (else the database was made
by another search and the run stops with :class:`TuneError`); it evaluates only the
candidates not stored, each on every training world, spread over the workers, and
stores each evaluation as soon as it finishes; once every candidate of ``g`` has its
value, it tells them to the search. So a rerun after a kill (or a Ctrl-C) replays the
finished generations without running them, keeps the finished evaluations of a partly
finished one, and evaluates exactly the missing ones: no evaluation is lost or repeated,
and the database ends as an uninterrupted run's (but for ``seconds`` and
``finished_at``).

Budget: the number of candidate evaluations. ``budget // popsize`` whole generations;
a remainder is the first candidates of one more generation, evaluated and stored but
not told (a later run with a larger budget evaluates the rest of that generation and
goes on). The untuned controller is evaluated once too, beside generation 0, outside
the budget (``baseline``). The same seed, popsize, space and training worlds give the
same candidates
and values whatever the workers: a local pool of "spawn" processes (:class:`Workers`,
started once per command and warmed up) or a Dask cluster (``--scheduler``).

Stopping: SIGINT (Ctrl-C) stops waiting, stores what has finished, cancels the rest and
stops the workers (:attr:`TuneSummary.interrupted`); a second SIGINT raises
:class:`KeyboardInterrupt` at once.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import dataclass, field
from typing import Any

from fuzzynav.console import Interrupt
from fuzzynav.tune.objective import World, evaluate, summarize
from fuzzynav.tune.search import Search
from fuzzynav.tune.space import Candidate, SearchSpace
from fuzzynav.tune.store import StoredEvaluation, TuneStore, x_bytes

__all__ = [
    "TuneError",
    "TuneSummary",
    "Workers",
    "evaluation_row",
    "holdout_rows",
    "run_holdout",
    "run_search",
]

#: How long to try to reach a Dask scheduler [s].

_POLL = 0.2


class TuneError(RuntimeError):
    """The search cannot go on: an evaluation failed, the executor failed, or the
    database holds other candidates than this search asks. Everything stored is kept."""


def evaluation_row(candidate: Candidate, worlds: Sequence[World]) -> dict[str, Any]:
    """Evaluate ``candidate`` on ``worlds``: the ``evaluations`` columns it fills
    (objective, rates, mean time, counts, seconds). What a worker runs."""
    t0 = time.perf_counter()
    ev = summarize(evaluate(candidate, worlds))
    return {
        "objective": ev.objective,
        "success_rate": ev.success_rate,
        "collision_rate": ev.collision_rate,
        "timeout_rate": ev.timeout_rate,
        "mean_time": ev.mean_time,
        "n_worlds": ev.n_worlds,
        "n_robots": ev.n_robots,
        "seconds": time.perf_counter() - t0,
    }


def _warm_up(candidate: Candidate, world: World) -> int:
    """A worker's first task: import and load the kernels with a short run of two
    copies of ``world`` (a batch, for a batchable controller)."""
    short = World(
        world.family,
        world.params,
        world.seed,
        world.scenario.model_copy(update={"time_limit": 1.0}),
    )
    evaluate(candidate, [short, short])
    return os.getpid()


class Workers:
    """Where evaluations run, made on first use: a local process pool or a Dask cluster.

    Parameters
    ----------
    workers : local processes (default: the number of cores); ignored with ``scheduler``
    scheduler : address of a Dask scheduler (``tcp://HOST:8786``)
    warm : (candidate, world) of a short run each local worker does first
    make_executor : makes the executor instead (any :class:`concurrent.futures.Executor`,
        e.g. a thread pool in tests); ``workers`` then only sets how many evaluations
        are submitted at once
    """

    def __init__(
        self,
        workers: int | None = None,
        scheduler: str | None = None,
        warm: tuple[Candidate, World] | None = None,
        make_executor: Callable[[], Executor] | None = None,
    ) -> None:
        self.n = workers or os.cpu_count() or 1
        self.scheduler = scheduler
        self.warm = warm
        self.make_executor = make_executor
        self._executor: Executor | None = None
        self._close: Callable[[], None] = lambda: None
        self.name = ""

    def get(self) -> Executor:
        """The executor (started now if it is not yet)."""
        if self._executor is None:
            if self.make_executor is not None:
                self._executor = self.make_executor()
                self.name = "the given executor"
            elif self.scheduler:
                self._executor = self._dask(self.scheduler)
            else:
                from fuzzynav.bench.runner import local_executor

                pool = local_executor(self.n)
                if self.warm is not None:
                    for f in [pool.submit(_warm_up, *self.warm) for _ in range(self.n)]:
                        f.result()
                self._executor = pool
                self.name = f"{self.n} local workers"
        return self._executor

    def _dask(self, address: str) -> Executor:
        from fuzzynav.bench.runner import connect_dask

        client = connect_dask(address)
        threads = sum(client.nthreads().values())
        self.n = max(1, threads)  # the window of submitted evaluations follows the cluster
        self.name = f"Dask scheduler {address} ({threads} threads)"
        self._close = client.close
        return client.get_executor(pure=False)

    @property
    def window(self) -> int:
        """How many evaluations to keep submitted at once."""
        return 2 * self.n

    def close(self, *, kill: bool = False) -> None:
        """Stop the executor; with ``kill``, cancel queued work and stop running work."""
        from concurrent.futures import ProcessPoolExecutor

        ex, self._executor = self._executor, None
        if ex is not None:
            if isinstance(ex, ProcessPoolExecutor):
                if kill:
                    for proc in list((getattr(ex, "_processes", None) or {}).values()):
                        proc.terminate()
                ex.shutdown(wait=True, cancel_futures=True)
            else:
                ex.shutdown(wait=not kill)
        self._close()
        self._close = lambda: None


@dataclass
class TuneSummary:
    """What :func:`run_search` did.

    Attributes
    ----------
    evaluated : evaluations stored by this call
    replayed : stored evaluations reused (not run again)
    generations : generations walked (the last one possibly partial)
    interrupted : stopped by Ctrl-C (or ``stop``) before the budget
    stopped : cma's termination criteria that ended the search before the budget
    best : the stored evaluation with the lowest objective within the budget (ties:
        the earliest), or None
    evaluations : every evaluation within the budget, in (generation, idx) order
    baseline : the stored evaluation of the untuned controller, or None
    """

    evaluated: int = 0
    replayed: int = 0
    generations: int = 0
    interrupted: bool = False
    stopped: dict[str, Any] = field(default_factory=dict)
    best: StoredEvaluation | None = None
    evaluations: list[StoredEvaluation] = field(default_factory=list)
    baseline: StoredEvaluation | None = None


def run_search(
    space: SearchSpace,
    worlds: Sequence[World],
    store: TuneStore,
    *,
    budget: int,
    seed: int,
    popsize: int | None = None,
    workers: Workers | None = None,
    progress: Callable[[int, int], None] | None = None,
    stop: threading.Event | None = None,
    baseline: Candidate | None = None,
) -> TuneSummary:
    """Run (or resume) the search until ``budget`` evaluations are stored (module
    docstring).

    Parameters
    ----------
    space : the search space (its ``x0`` and ``sigma0`` start the search)
    worlds : the training worlds (every evaluation runs all of them)
    store : the database; each evaluation is committed as it finishes
    budget : candidate evaluations, >= 1
    seed : the search's seed
    popsize : candidates per generation (default: cma's)
    workers : where to evaluate (default: a local pool, all cores)
    progress : called as ``progress(stored, budget)``
    stop : an event that, once set, stops the search like Ctrl-C
    baseline : the untuned controller: evaluated once, beside generation 0, and stored
        as generation -1, idx 0 (``x`` = ``space.x0()``); not counted in the budget

    Raises
    ------
    TuneError
        See the class.
    """
    if budget < 1:
        raise ValueError(f"budget must be at least 1, got {budget}")
    pool = workers if workers is not None else Workers()
    search = Search(space.x0(), space.sigma0, seed=seed, popsize=popsize)
    stored: dict[int, dict[int, StoredEvaluation]] = {}
    for e in store.evaluations():
        stored.setdefault(e.generation, {})[e.idx] = e
    summary = TuneSummary()
    base_have = stored.setdefault(-1, {})
    base_values: dict[int, float] = {}
    done = 0
    g = 0
    if progress is not None:
        progress(0, budget)
    try:
        with Interrupt() as interrupt:
            while done < budget:
                fired = search.stop()
                if fired:
                    summary.stopped = fired
                    break
                xs = search.ask()
                n = min(len(xs), budget - done)
                have = stored.setdefault(g, {})
                for i, e in sorted(have.items()):
                    if i < len(xs) and e.x != x_bytes(xs[i]):
                        raise TuneError(
                            f"{store.path}: candidate {i} of generation {g} is not the one "
                            "stored: the database was made by another search (other "
                            "versions of cma or numpy?); use another --db"
                        )
                values = {i: e.objective for i, e in have.items() if i < n}
                summary.replayed += len(values)
                # jobs: (generation, idx, candidate, x, the values and rows they go to)
                jobs = [(g, i, space.decode(xs[i]), xs[i], values, have)
                        for i in range(n) if i not in have]  # fmt: skip
                if g == 0 and baseline is not None and 0 not in base_have:
                    jobs.insert(0, (-1, 0, baseline, space.x0(), base_values, base_have))
                if progress is not None:
                    progress(done + len(values), budget)
                in_flight: dict[Future[dict[str, Any]], tuple[Any, ...]] = {}
                while jobs or in_flight:
                    if interrupt.flag.is_set() or (stop is not None and stop.is_set()):
                        summary.interrupted = True
                        break
                    executor = pool.get()
                    while jobs and len(in_flight) < pool.window:
                        job = jobs.pop(0)
                        in_flight[executor.submit(evaluation_row, job[2], worlds)] = job
                    finished, _ = wait(list(in_flight), timeout=_POLL, return_when=FIRST_COMPLETED)
                    for fut in finished:
                        jg, ji, _, jx, jvalues, jhave = in_flight.pop(fut)
                        _store(store, fut, jg, ji, jx, jvalues, summary, jhave)
                        if progress is not None:
                            progress(done + len(values), budget)
                if summary.interrupted:
                    for fut, (jg, ji, _, jx, jvalues, jhave) in in_flight.items():
                        if fut.done() and not fut.cancelled() and fut.exception() is None:
                            _store(store, fut, jg, ji, jx, jvalues, summary, jhave)
                        else:
                            fut.cancel()
                    summary.evaluations += [have[i] for i in range(n) if i in have]
                    break
                summary.evaluations += [have[i] for i in range(n)]
                if n == len(xs):
                    search.tell([values[i] for i in range(n)])
                done += n
                g += 1
    finally:
        if workers is None:
            pool.close(kill=summary.interrupted)
    summary.generations = g + (1 if summary.interrupted else 0)
    summary.baseline = base_have.get(0)
    if summary.evaluations:
        summary.best = min(summary.evaluations, key=lambda e: e.objective)
    return summary


def _store(
    store: TuneStore,
    fut: Future[dict[str, Any]],
    g: int,
    i: int,
    x: Any,
    values: dict[int, float],
    summary: TuneSummary,
    have: dict[int, StoredEvaluation],
) -> None:
    try:
        row = fut.result()
    except Exception as exc:
        raise TuneError(
            f"evaluation {i} of generation {g} failed: {type(exc).__name__}: {exc}"
        ) from exc
    full = {"generation": g, "idx": i, "x": x_bytes(x), **row}
    store.write_evaluation(full)
    summary.evaluated += g >= 0
    values[i] = float(row["objective"])
    have[i] = StoredEvaluation(
        g,
        i,
        full["x"],
        float(row["objective"]),
        float(row["success_rate"]),
        float(row["collision_rate"]),
        float(row["timeout_rate"]),
        float(row["mean_time"]),
        int(row["n_worlds"]),
        int(row["n_robots"]),
        float(row["seconds"]),
    )


def holdout_rows(
    which: str, key: tuple[int, int], candidate: Candidate, worlds: Sequence[World]
) -> list[dict[str, Any]]:
    """Run ``candidate`` on ``worlds``: their ``holdout`` rows. What a worker runs."""
    t0 = time.perf_counter()
    outcomes = evaluate(candidate, worlds)
    share = (time.perf_counter() - t0) / max(1, len(worlds))
    return [
        {
            "which": which,
            "generation": key[0],
            "idx": key[1],
            "family": w.family,
            "params": w.params,
            "seed": w.seed,
            "score": o.score,
            "n_robots": o.n_robots,
            "arrived": o.arrived,
            "collided": o.collided,
            "time_sum": o.time_sum,
            "seconds": share,
        }
        for w, o in zip(worlds, outcomes, strict=True)
    ]


def run_holdout(
    runs: Sequence[tuple[str, tuple[int, int], Candidate]],
    units: Sequence[Sequence[World]],
    store: TuneStore,
    *,
    workers: Workers,
    progress: Callable[[int, int], None] | None = None,
) -> bool:
    """Run every (controller, unit of worlds) whose rows are not stored, storing them.

    Parameters
    ----------
    runs : (``which``, (generation, idx), candidate) of each controller to compare
    units : the held-out worlds, grouped (:func:`fuzzynav.tune.holdout.holdout_units`)
    store, workers, progress : as :func:`run_search` (progress counts worlds)

    Returns
    -------
    bool
        True if interrupted by Ctrl-C before every row was stored.
    """
    have = {
        (r["which"], r["generation"], r["idx"], r["family"], r["params"], r["seed"])
        for r in store.holdout_rows()
    }
    todo: list[tuple[str, tuple[int, int], Candidate, list[World]]] = []
    total = 0
    for which, key, cand in runs:
        for unit in units:
            total += len(unit)
            left = [w for w in unit if (which, *key, w.family, w.params, w.seed) not in have]
            if left:
                todo.append((which, key, cand, left))
    done = total - sum(len(t[3]) for t in todo)
    if progress is not None:
        progress(done, total)
    in_flight: dict[Future[list[dict[str, Any]]], int] = {}
    with Interrupt() as interrupt:
        while todo or in_flight:
            if interrupt.flag.is_set():
                for fut in in_flight:
                    if fut.done() and not fut.cancelled() and fut.exception() is None:
                        for row in fut.result():
                            store.write_holdout(row)
                    else:
                        fut.cancel()
                return True
            executor = workers.get()
            while todo and len(in_flight) < workers.window:
                which, key, cand, left = todo.pop(0)
                in_flight[executor.submit(holdout_rows, which, key, cand, left)] = len(left)
            finished, _ = wait(list(in_flight), timeout=_POLL, return_when=FIRST_COMPLETED)
            for fut in finished:
                in_flight.pop(fut)
                try:
                    rows = fut.result()
                except Exception as exc:
                    raise TuneError(f"a held-out run failed: {type(exc).__name__}: {exc}") from exc
                for row in rows:
                    store.write_holdout(row)
                done += len(rows)
                if progress is not None:
                    progress(done, total)
    return False
