"""Run a benchmark's tasks on a process pool or a Dask cluster, storing each as it finishes.

Two pieces:

- :func:`run_task` runs one :class:`~fuzzynav.bench.suite.Task` and returns its
  :class:`~fuzzynav.bench.store.Result` (metrics rows). It is a pure, picklable function
  of the task: it generates the scenario from (family, params, seed), simulates it with a
  cooperative wall-clock limit, and computes the metrics. It never raises: an exception
  becomes an ``'error'`` row with its message, an exceeded wall-clock limit a
  ``'timeout'`` row.
- :func:`run_bench` submits the tasks not yet stored to a :mod:`concurrent.futures`
  executor, a few more than there are workers at a time, and writes every result in this
  process as it completes, each in its own committed transaction. The executor is a local
  :class:`~concurrent.futures.ProcessPoolExecutor` ("spawn" workers, numpy threads pinned
  to 1) or, given a scheduler address, ``dask.distributed.Client(address).get_executor()``:
  one code path for both.
- :func:`run_task_batch` runs several tasks of one batchable planner
  (:func:`fuzzynav.controllers.base.is_batchable`) and one configuration as one
  :class:`~fuzzynav.sim.batch.BatchSimulator`, returning for each the row
  :func:`run_task` gives (only the timing columns differ). :func:`run_bench` groups the
  pending tasks of such planners into batches of ``batch`` worlds (:func:`work_units`) and
  ships each batch to a worker as one work unit, on the local pool or on Dask alike.

Stopping: SIGINT (Ctrl-C) stops submitting, cancels what has not started, stores what
has finished and stops the workers (:attr:`BenchSummary.interrupted`); a second SIGINT
raises :class:`KeyboardInterrupt` at once. Nothing committed is ever lost, so running the
same tasks again resumes (a killed process loses at most the batches that were running).
A worker process that dies (out of memory, a crash in native
code) breaks a local pool: the pool is restarted and the tasks that were running are run
again one at a time; one that kills its worker alone is stored as an ``'error'`` row.
"""

from __future__ import annotations

import datetime as _dt
import os
import signal
import threading
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fuzzynav.bench.store import Result, Store
from fuzzynav.bench.suite import SCENARIO_FAMILY, Task
from fuzzynav.console import Interrupt
from fuzzynav.errors import InputError

if TYPE_CHECKING:
    from fuzzynav.scenario import Scenario
    from fuzzynav.trajectory import Trajectory

__all__ = [
    "DASK_CONNECT_TIMEOUT",
    "DEFAULT_BATCH",
    "SCHEDULER_ENV",
    "THREAD_ENV_VARS",
    "BenchError",
    "BenchSummary",
    "WallTimeExceeded",
    "connect_dask",
    "error_result",
    "local_executor",
    "run_bench",
    "run_task",
    "run_task_batch",
    "work_units",
]

#: Environment variable naming a Dask scheduler (like ``--scheduler``).
SCHEDULER_ENV = "FUZZYNAV_SCHEDULER"

#: Thread-pool sizes pinned to 1 in every local worker (one run per core, no oversubscription).
THREAD_ENV_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")

#: Worlds per batch for a batchable planner (``fuzzynav bench --batch``); 1 runs every
#: task alone. Batching is opt-in for now: ``--batch 50`` stores the same rows (timing
#: columns aside) about twice as fast on the standard suite (benchmarks/RESULTS.md).
DEFAULT_BATCH = 1

#: How long to try to reach a Dask scheduler [s].
DASK_CONNECT_TIMEOUT = 20.0

#: How often the main loop wakes up to notice a Ctrl-C [s].
_POLL = 0.2


class BenchError(RuntimeError):
    """The executor itself failed (e.g. the Dask scheduler went away); runs stored so far
    are kept."""


class WallTimeExceeded(Exception):
    """Raised inside a run (from its progress callback) when its wall-clock limit passes."""


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="milliseconds")


def _run_row(task: Task) -> dict[str, Any]:
    from fuzzynav.version import __version__

    return {
        "task_key": task.key,
        "suite": task.suite,
        "family": task.family,
        "params": task.params,
        "seed": task.seed,
        "planner": task.planner,
        "config": task.config_name,
        "config_hash": task.config_hash,
        "version": __version__,
    }


def _message(exc: BaseException) -> str:
    """``Type: message (at file.py:line in function)``, on one line."""
    text = " ".join(str(exc).split())
    out = f"{type(exc).__name__}: {text}" if text else type(exc).__name__
    frames = traceback.extract_tb(exc.__traceback__)
    if frames:
        f = frames[-1]
        out += f" (at {Path(f.filename).name}:{f.lineno} in {f.name})"
    return out


def error_result(task: Task, message: str, status: str = "error", wall_time: float = 0.0) -> Result:
    """The row of a run that produced no metrics: ``status`` and ``message``, metrics NULL."""
    row = _run_row(task)
    row.update(status=status, error=message, wall_time_s=wall_time, finished_at=_now())
    return Result(row, [])


def _scenario(task: Task) -> Scenario:
    """The task's world: its fixed scenario, or generated from (family, params, seed)."""
    if task.family == SCENARIO_FAMILY:
        if task.scenario is None:
            raise ValueError("a fixed-scenario task carries no scenario")
        return task.scenario
    from fuzzynav.families import generate

    return generate(task.family, task.seed, **task.param_dict)


def run_task(task: Task) -> Result:
    """Run one benchmark task and return its rows; never raises.

    Generates the scenario with ``fuzzynav.families.generate(family, seed, **params)``
    (or takes the task's fixed scenario), runs
    ``fuzzynav.simulate.run(scenario, config, seed=seed, controller=planner)`` and
    computes :func:`fuzzynav.metrics.run_metrics` and :func:`~fuzzynav.metrics.robot_metrics`.

    The wall-clock limit is cooperative: the run's progress callback, called after every
    tick, raises :class:`WallTimeExceeded` once ``task.wall_time_limit`` seconds have passed
    since the task started.

    Returns
    -------
    Result
        ``status`` ``'ok'`` with the metrics; ``'timeout'`` or ``'error'`` with the message
        and NULL metrics. ``wall_time_s`` [s] and ``finished_at`` (ISO UTC) are the only
        values that differ between two runs of the same task.
    """
    start = time.perf_counter()
    row = _run_row(task)
    robots: list[dict[str, Any]] = []
    try:
        from fuzzynav.metrics import robot_metrics, run_metrics
        from fuzzynav.simulate import run

        scenario = _scenario(task)
        limit = task.wall_time_limit
        deadline = start + limit

        def check(sim_time: float, time_limit: float) -> None:
            if time.perf_counter() > deadline:
                raise WallTimeExceeded(
                    f"wall-time limit of {limit:g} s exceeded "
                    f"at {sim_time:.1f} of {time_limit:g} s simulated"
                )

        traj = run(scenario, task.config, seed=task.seed, controller=task.planner, progress=check)
        robots = robot_metrics(traj)
        row.update(run_metrics(traj, robots))
        row.update(status="ok", error=None)
    except WallTimeExceeded as exc:
        row.update(status="timeout", error=str(exc))
        robots = []
    except Exception as exc:
        row.update(status="error", error=_message(exc))
        robots = []
    row.update(wall_time_s=time.perf_counter() - start, finished_at=_now())
    return Result(row, robots)


def _simulate_batch(
    scenarios: Sequence[Scenario], tasks: Sequence[Task], deadline: float
) -> list[Trajectory]:
    """:func:`fuzzynav.sim.batch.run_batch` of ``scenarios`` with the tasks' planner,
    config and seeds, raising :class:`WallTimeExceeded` once ``time.perf_counter()``
    passes ``deadline`` [s]."""
    from fuzzynav.controllers.base import make_controller
    from fuzzynav.sim.batch import BatchSimulator

    planner, cfg = tasks[0].planner, tasks[0].config
    ctrl = make_controller(planner, cfg)
    sim = BatchSimulator(scenarios, cfg)
    obs = sim.reset([t.seed for t in tasks])
    ctrl.reset(sim.n_robots)
    seconds = 0.0
    clock = time.perf_counter
    while not sim.all_done:
        t0 = clock()
        decision = ctrl.step(obs)
        seconds += clock() - t0
        obs = sim.step(decision)
        if clock() > deadline:
            raise WallTimeExceeded("the batch ran longer than one run's wall-time limit")
    return sim.trajectories(controller=planner, controller_seconds=seconds)


def run_task_batch(tasks: Sequence[Task]) -> list[Result]:
    """Run tasks of one batchable planner and one configuration as one batch of worlds.

    The worlds are stepped together by :class:`~fuzzynav.sim.batch.BatchSimulator` with one
    controller instance (as :func:`fuzzynav.sim.batch.run_batch` does), so each world's
    trajectory, hence its metrics, equals what :func:`run_task` computes for it alone.
    What cannot be done in the batch is left to :func:`run_task`:

    - a task whose scenario cannot be built gets its :func:`run_task` row at once, and so
      does one whose world a batch cannot step (:func:`fuzzynav.sim.batch.unbatchable_reason`:
      pedestrians, moving polygons);
    - if the batch fails (an exception anywhere in it) or runs longer than the smallest
      ``wall_time_limit`` of its tasks (a batch that ends within that time has simulated
      each of its worlds within it), the batch is abandoned and its tasks are *left out*
      of the returned list: the caller runs them one by one with :func:`run_task`, which
      gives the one-by-one rows, timeouts and error messages included.

    Parameters
    ----------
    tasks : tasks sharing ``planner`` (batchable) and ``config_hash``

    Raises
    ------
    ValueError
        The tasks mix planners or configurations, or their planner is not batchable (a
        caller's bug; :func:`work_units` makes valid batches). Nothing a run does raises.

    Returns
    -------
    list of Result
        The rows of the tasks done, in the order of ``tasks`` (a subset, see above).
        ``wall_time_s`` [s] of a batched run is the batch's wall time divided by the
        number of its runs; ``decision_time_us`` shares the batch's controller time by
        robot count (:meth:`~fuzzynav.sim.batch.BatchSimulator.trajectories`).
    """
    import fuzzynav.controllers  # noqa: F401  (registers the built-in planners)
    from fuzzynav.controllers.base import is_batchable

    start = time.perf_counter()
    kinds = {(t.planner, t.config_hash) for t in tasks}
    if len(kinds) > 1:
        raise ValueError(f"a batch mixes planners or configurations: {sorted(kinds)}")
    if tasks and len(tasks) > 1 and not is_batchable(tasks[0].planner):
        raise ValueError(f"planner {tasks[0].planner!r} is not batchable")
    by_key: dict[str, Result] = {}
    members: list[Task] = []
    worlds: list[Scenario] = []
    from fuzzynav.sim.batch import unbatchable_reason

    for task in tasks:
        try:
            world = _scenario(task)
        except Exception:
            by_key[task.key] = run_task(task)
            continue
        if unbatchable_reason(world, task.config) is not None:
            by_key[task.key] = run_task(task)  # pedestrians, moving polygons: alone
            continue
        worlds.append(world)
        members.append(task)
    if len(members) == 1:
        by_key[members[0].key] = run_task(members[0])
    elif members:
        limit = min(t.wall_time_limit for t in members)
        try:
            trajs = _simulate_batch(worlds, members, start + limit)
        except Exception:  # incl. WallTimeExceeded: the caller reruns them one by one
            trajs = []
        if trajs:
            from fuzzynav.metrics import robot_metrics, run_metrics

            share = (time.perf_counter() - start) / len(members)
            finished = _now()
            for task, traj in zip(members, trajs, strict=True):
                try:
                    robots = robot_metrics(traj)
                    row = _run_row(task)
                    row.update(run_metrics(traj, robots))
                    row.update(status="ok", error=None, wall_time_s=share, finished_at=finished)
                    by_key[task.key] = Result(row, robots)
                except Exception:
                    by_key[task.key] = run_task(task)
    return [by_key[t.key] for t in tasks if t.key in by_key]


def work_units(tasks: Sequence[Task], batch: int) -> list[list[Task]]:
    """Group ``tasks`` into the work units a worker runs: batches of up to ``batch`` tasks
    of one batchable planner and configuration, every other task alone.

    A batch is placed where its last task was in ``tasks``; batches not filled come last.
    With ``batch <= 1`` every task is a unit of its own.

    Examples
    --------
    >>> from fuzzynav.bench.suite import expand, suite_from_dict
    >>> s = suite_from_dict({"name": "t", "seeds": 3, "planners": ["fuzzy", "orca"],
    ...     "families": [{"scenario": "paper-static"}]})
    >>> [[(t.planner, t.seed) for t in u] for u in work_units(expand(s), 2)]
    [[('orca', 0)], [('fuzzy', 0), ('fuzzy', 1)], [('orca', 1)], [('orca', 2)], [('fuzzy', 2)]]
    """
    import fuzzynav.controllers  # noqa: F401  (registers the built-in planners)
    from fuzzynav.controllers.base import is_batchable

    units: list[list[Task]] = []
    filling: dict[tuple[str, str], list[Task]] = {}
    for task in tasks:
        if batch <= 1 or not is_batchable(task.planner) or task.config.collisions.continuous:
            units.append([task])
            continue
        group = filling.setdefault((task.planner, task.config_hash), [])
        group.append(task)
        if len(group) >= batch:
            units.append(group)
            del filling[(task.planner, task.config_hash)]
    units.extend(filling.values())
    return units


def _run_unit(unit: list[Task]) -> list[Result]:
    """What a worker runs: one task as today, or a batch."""
    return [run_task(unit[0])] if len(unit) == 1 else run_task_batch(unit)


# -- executors -----------------------------------------------------------------------------


def _init_worker() -> None:
    """Initializer of every local worker: numpy threads pinned to 1; Ctrl-C is the main
    process's business (it stops the workers itself)."""
    for var in THREAD_ENV_VARS:
        os.environ[var] = "1"
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextmanager
def _pinned_threads() -> Iterator[None]:
    """Set :data:`THREAD_ENV_VARS` to 1 (inherited by spawned workers), then restore them."""
    saved = {var: os.environ.get(var) for var in THREAD_ENV_VARS}
    os.environ.update(dict.fromkeys(THREAD_ENV_VARS, "1"))
    try:
        yield
    finally:
        for var, value in saved.items():
            if value is None:
                os.environ.pop(var, None)
            else:
                os.environ[var] = value


def local_executor(workers: int) -> Executor:
    """A process pool of ``workers`` "spawn" workers with numpy threads pinned to 1.

    The environment variables are set before the workers start (numpy reads them when it
    is imported) and again in each worker's initializer.
    """
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    with _pinned_threads():
        pool = ProcessPoolExecutor(
            max_workers=workers,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_init_worker,
        )
        # start every worker now, while the variables are set
        for f in [pool.submit(os.getpid) for _ in range(workers)]:
            f.result()
    return pool


def _stop(executor: Executor, *, kill: bool) -> None:
    """Shut ``executor`` down; with ``kill``, cancel what is queued and stop running work."""
    from concurrent.futures import ProcessPoolExecutor

    if isinstance(executor, ProcessPoolExecutor):
        if kill:
            terminate = getattr(executor, "terminate_workers", None)  # Python >= 3.14
            if terminate is not None:
                terminate()
            else:
                for proc in list((getattr(executor, "_processes", None) or {}).values()):
                    proc.terminate()
        executor.shutdown(wait=True, cancel_futures=True)
    else:
        executor.shutdown(wait=not kill)


@dataclass
class _Backend:
    """Where the tasks run: a way to (re)make the executor, how many tasks to keep queued."""

    make: Callable[[], Executor]
    window: int
    restartable: bool
    name: str
    close: Callable[[], None] = lambda: None


def connect_dask(address: str) -> Any:
    """A ``distributed.Client`` of the Dask scheduler at ``address`` (``bench`` and
    ``tune``'s ``--scheduler``), not made the default client.

    Raises
    ------
    InputError
        Dask's distributed scheduler is not installed, or the scheduler cannot be reached
        within :data:`DASK_CONNECT_TIMEOUT` (field ``--scheduler``).
    """
    try:
        from distributed import Client
    except ImportError:
        raise InputError(
            None,
            "--scheduler",
            "needs Dask's distributed scheduler, which is not installed; "
            "pip install 'fuzzynav[dask]'",
        ) from None
    try:
        return Client(address, timeout=DASK_CONNECT_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:  # TypeError: tls:// unset
        raise InputError(
            address, "--scheduler", f"cannot connect to the Dask scheduler: {exc}"
        ) from None


def _dask_backend(address: str) -> _Backend:
    client = connect_dask(address)
    threads = sum(client.nthreads().values())
    return _Backend(
        make=lambda: client.get_executor(pure=False),
        window=max(2, 2 * threads),
        restartable=False,
        name=f"Dask scheduler {address} ({threads} threads)",
        close=client.close,
    )


def _backend(
    workers: int | None, scheduler: str | None, make_executor: Callable[[], Executor] | None
) -> _Backend:
    n = workers or os.cpu_count() or 1
    if make_executor is not None:
        return _Backend(make_executor, max(2, 2 * n), True, "given executor")
    if scheduler:
        return _dask_backend(scheduler)
    return _Backend(lambda: local_executor(n), max(2, 2 * n), True, f"{n} local workers")


# -- the loop ------------------------------------------------------------------------------


@dataclass
class BenchSummary:
    """What :func:`run_bench` did.

    Attributes
    ----------
    total : tasks given
    skipped : tasks already stored before the call (not run again)
    written : runs stored by this call
    statuses : ``status -> count`` over the runs stored by this call
    interrupted : True if stopped by Ctrl-C (SIGINT) before every task was stored
    wall_time_s : duration of the call [s]
    backend : where the tasks ran, in words
    """

    total: int
    skipped: int
    written: int = 0
    statuses: dict[str, int] = field(default_factory=dict)
    interrupted: bool = False
    wall_time_s: float = 0.0
    backend: str = ""


def _is_killed_worker(exc: BaseException) -> bool:
    """Dask gave up on a task that killed the workers it ran on."""
    return type(exc).__name__ == "KilledWorker"


def run_bench(
    tasks: Sequence[Task],
    store: Store,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    make_executor: Callable[[], Executor] | None = None,
    progress: Callable[[int, int], None] | None = None,
    stop: threading.Event | None = None,
    batch: int = DEFAULT_BATCH,
) -> BenchSummary:
    """Run every task of ``tasks`` that ``store`` does not hold yet, storing each result.

    Parameters
    ----------
    tasks : the tasks (e.g. :func:`fuzzynav.bench.suite.expand`); stored ones are skipped
    store : the results database; each result is committed as soon as it arrives
    workers : local worker processes (default: the number of cores)
    scheduler : address of a Dask scheduler (``tcp://HOST:8786``); default: a local pool
    make_executor : makes the executor instead (any :class:`concurrent.futures.Executor`);
        called again after a worker process died
    progress : called as ``progress(stored, to_run)`` after every stored run
    stop : an event that, once set, stops the benchmark like Ctrl-C does
    batch : worlds per work unit for a batchable planner (:func:`work_units`,
        :func:`run_task_batch`); 1 runs every task alone. The stored rows are the same
        either way but for the timing columns (``wall_time_s``, ``finished_at``,
        ``decision_time_us``); the window of queued work units is counted in units

    Returns
    -------
    BenchSummary

    Notes
    -----
    Local workers are started with "spawn": a script that calls this function must do so
    under ``if __name__ == "__main__":`` (see :mod:`multiprocessing`).

    Raises
    ------
    InputError
        When Dask is missing or the scheduler cannot be reached (field ``--scheduler``).
    BenchError
        When the executor fails other than by a dying worker process.
    """
    t0 = time.perf_counter()
    done = store.done_keys()
    pending = [t for t in tasks if t.key not in done]
    summary = BenchSummary(total=len(tasks), skipped=len(tasks) - len(pending))
    if progress is not None:
        progress(0, len(pending))
    if not pending:
        summary.wall_time_s = time.perf_counter() - t0
        return summary
    to_run = len(pending)
    todo = deque(work_units(pending, batch))
    backend = _backend(workers, scheduler, make_executor)
    summary.backend = backend.name

    def store_result(result: Result) -> None:
        if store.write_result(result):
            summary.written += 1
            summary.statuses[result.status] = summary.statuses.get(result.status, 0) + 1
        if progress is not None:
            progress(summary.written, to_run)

    def store_unit(unit: list[Task], results: list[Result]) -> None:
        """Store a unit's rows; its tasks without one (an abandoned batch) run alone next."""
        for result in results:
            store_result(result)
        got = {r.key for r in results}
        todo.extendleft([t] for t in reversed(unit) if t.key not in got)

    in_flight: dict[Future[list[Result]], list[Task]] = {}
    suspects: deque[Task] = deque()  # running when a worker died: rerun one at a time
    executor: Executor | None = None
    try:
        with Interrupt() as interrupt:
            executor = backend.make()
            while todo or suspects or in_flight:
                assert executor is not None
                if interrupt.flag.is_set() or (stop is not None and stop.is_set()):
                    summary.interrupted = True
                    break
                if suspects:
                    if not in_flight:
                        unit = [suspects.popleft()]
                        in_flight[executor.submit(_run_unit, unit)] = unit
                else:
                    while todo and len(in_flight) < backend.window:
                        unit = todo.popleft()
                        in_flight[executor.submit(_run_unit, unit)] = unit
                finished, _ = wait(list(in_flight), timeout=_POLL, return_when=FIRST_COMPLETED)
                if not finished:
                    continue
                crashed: list[Task] = []
                for fut in finished:
                    unit = in_flight.pop(fut)
                    try:
                        store_unit(unit, fut.result())
                    except BrokenProcessPool:
                        crashed.extend(unit)
                    except Exception as exc:
                        if not _is_killed_worker(exc):
                            raise BenchError(
                                f"the executor failed ({_message(exc)}); every finished run "
                                "is stored, rerun to resume"
                            ) from exc
                        if len(unit) > 1:  # which world of the batch? run them one by one
                            suspects.extend(unit)
                        else:
                            store_result(
                                error_result(unit[0], f"the task killed its workers: {exc}")
                            )
                if not crashed:
                    continue
                # A worker died: every unfinished future of this pool fails; collect them all.
                for fut in list(in_flight):
                    unit = in_flight.pop(fut)
                    try:
                        store_unit(unit, fut.result())
                    except BrokenProcessPool:
                        crashed.extend(unit)
                if len(crashed) == 1:  # the only task that did not finish: the culprit
                    store_result(
                        error_result(
                            crashed[0],
                            "the worker process running this task died "
                            "(out of memory, or a crash in native code?)",
                        )
                    )
                else:
                    suspects.extend(crashed)
                _stop(executor, kill=True)
                executor = None
                if not (todo or suspects):
                    break
                if not backend.restartable:  # pragma: no cover - local pools restart
                    raise RuntimeError("a worker process died and the executor cannot restart")
                executor = backend.make()
            if summary.interrupted:
                for fut in list(in_flight):  # store what finished meanwhile
                    if fut.done() and not fut.cancelled() and fut.exception() is None:
                        store_unit(in_flight[fut], fut.result())
                    else:
                        fut.cancel()
    finally:
        if executor is not None:
            _stop(executor, kill=bool(in_flight) or summary.interrupted)
        backend.close()
    summary.wall_time_s = time.perf_counter() - t0
    return summary
