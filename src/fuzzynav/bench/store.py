"""The benchmark's results database (SQLite, WAL mode): one row per finished run.

Tables
------
``runs``
    ``task_key TEXT PRIMARY KEY`` (:func:`fuzzynav.bench.suite.task_key`), ``suite``,
    ``family``, ``params`` (canonical JSON, sorted keys), ``seed``, ``planner``,
    ``config`` (the name or path as written in the suite), ``config_hash``, ``version``
    (``fuzzynav.__version__`` of the worker), ``status`` (``'ok'``, ``'error'`` or
    ``'timeout'``), ``error`` (the message; NULL when ok), ``wall_time_s`` [s],
    ``finished_at`` (ISO 8601, UTC), then one column per entry of
    :data:`fuzzynav.metrics.RUN_METRICS` (NULL in an error row).
``robots``
    ``task_key``, ``robot`` (its name), one column per entry of
    :data:`fuzzynav.metrics.ROBOT_METRICS`; ``PRIMARY KEY (task_key, robot)``.

A run's ``runs`` row and its ``robots`` rows are written in one transaction, committed at
once (:meth:`Store.write_result`), so a killed process leaves only whole runs. Writing a
run whose key is already stored changes nothing: rerunning a benchmark never duplicates.

This module does file I/O only; it computes nothing.
"""

from __future__ import annotations

import math
import os
import sqlite3
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fuzzynav.errors import InputError

__all__ = ["RUN_COLUMNS", "STATUSES", "Result", "Store", "connect_database", "open_store"]

#: The fixed leading columns of ``runs`` and their SQLite types.
RUN_COLUMNS: dict[str, str] = {
    "task_key": "TEXT PRIMARY KEY",
    "suite": "TEXT NOT NULL",
    "family": "TEXT NOT NULL",
    "params": "TEXT NOT NULL",
    "seed": "INTEGER NOT NULL",
    "planner": "TEXT NOT NULL",
    "config": "TEXT",
    "config_hash": "TEXT",
    "version": "TEXT",
    "status": "TEXT NOT NULL",
    "error": "TEXT",
    "wall_time_s": "REAL",
    "finished_at": "TEXT",
}

#: The values of ``runs.status``.
STATUSES = ("ok", "error", "timeout")

_ROBOT_KEY_COLUMNS: dict[str, str] = {"task_key": "TEXT NOT NULL", "robot": "TEXT NOT NULL"}
_TYPES = ("REAL", "INTEGER", "TEXT")


@dataclass(frozen=True)
class Result:
    """What one run produced, ready to store.

    Attributes
    ----------
    run : the ``runs`` row: every key of :data:`RUN_COLUMNS`, and the run metrics
        (missing metrics are stored as NULL)
    robots : the ``robots`` rows (keys ``robot`` and robot metrics; ``task_key`` is taken
        from ``run``)
    """

    run: dict[str, Any]
    robots: list[dict[str, Any]] = field(default_factory=list)

    @property
    def key(self) -> str:
        """The run's task key."""
        return str(self.run["task_key"])

    @property
    def status(self) -> str:
        """``'ok'``, ``'error'`` or ``'timeout'``."""
        return str(self.run["status"])


def _quote(name: str) -> str:
    return '"' + name.replace('"', '""') + '"'


def _sql_value(value: Any) -> Any:
    """Python / numpy scalars to what SQLite stores: NaN -> NULL, bool -> 0/1."""
    if value is None or isinstance(value, str):
        return value
    if hasattr(value, "item") and not isinstance(value, bytes):  # numpy scalar
        value = value.item()
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


class Store:
    """An open results database (use :func:`open_store`). A context manager that closes it.

    Parameters
    ----------
    conn : the connection (autocommit mode; transactions are explicit)
    run_metrics, robot_metrics : metric name -> SQLite type of the metric columns
    path : the database file
    """

    def __init__(
        self,
        conn: sqlite3.Connection,
        run_metrics: Mapping[str, str],
        robot_metrics: Mapping[str, str],
        path: Path,
    ) -> None:
        self.conn = conn
        self.path = path
        self.run_columns = [*RUN_COLUMNS, *run_metrics]
        self.robot_columns = [*_ROBOT_KEY_COLUMNS, *robot_metrics]

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close the connection (every written run is already committed)."""
        self.conn.close()

    def done_keys(self) -> set[str]:
        """The task keys of every stored run (any status)."""
        return {row[0] for row in self.conn.execute("SELECT task_key FROM runs")}

    def count(self, keys: Iterable[str] | None = None) -> int:
        """Number of stored runs, or of those among ``keys``."""
        if keys is None:
            return int(self.conn.execute("SELECT COUNT(*) FROM runs").fetchone()[0])
        return len(self.done_keys() & set(keys))

    def status_by_key(self, keys: Iterable[str]) -> dict[str, str]:
        """``task_key -> status`` of the stored runs among ``keys``."""
        wanted = set(keys)
        return {
            k: s for k, s in self.conn.execute("SELECT task_key, status FROM runs") if k in wanted
        }

    def statuses(self, keys: Iterable[str]) -> dict[str, int]:
        """``status -> count`` over the stored runs among ``keys``."""
        out: dict[str, int] = {}
        for status in self.status_by_key(keys).values():
            out[status] = out.get(status, 0) + 1
        return out

    def first_error(self, keys: Iterable[str]) -> str | None:
        """``family params seed planner: message`` of the earliest ``'error'`` run among
        ``keys``, or None."""
        wanted = set(keys)
        rows = self.conn.execute(
            "SELECT task_key, family, params, seed, planner, error FROM runs "
            "WHERE status = 'error' ORDER BY finished_at, task_key"
        )
        for key, family, params, seed, planner, error in rows:
            if key in wanted:
                return f"{family} {params} seed {seed} {planner}: {error}"
        return None

    def config_hashes(self, keys: Iterable[str]) -> dict[str, str]:
        """``task_key -> config_hash`` of the stored runs among ``keys``."""
        wanted = set(keys)
        return {
            k: h
            for k, h in self.conn.execute("SELECT task_key, config_hash FROM runs")
            if k in wanted
        }

    def write_result(self, result: Result) -> bool:
        """Store one run and its robots in one committed transaction.

        Returns
        -------
        bool
            True if written; False if a run with this key was already stored (nothing
            changes then).
        """
        run = result.run
        unknown = set(run) - set(self.run_columns)
        if unknown:
            raise ValueError(f"not columns of runs: {sorted(unknown)}")
        if run.get("status") not in STATUSES:
            raise ValueError(f"status must be one of {STATUSES}, got {run.get('status')!r}")
        cols = self.run_columns
        values = [_sql_value(run.get(c)) for c in cols]
        robot_rows = []
        for r in result.robots:
            extra = set(r) - set(self.robot_columns)
            if extra:
                raise ValueError(f"not columns of robots: {sorted(extra)}")
            row = {**r, "task_key": result.key}
            robot_rows.append([_sql_value(row.get(c)) for c in self.robot_columns])
        conn = self.conn
        conn.execute("BEGIN IMMEDIATE")
        try:
            cur = conn.execute(
                f"INSERT OR IGNORE INTO runs ({', '.join(map(_quote, cols))}) "
                f"VALUES ({', '.join('?' * len(cols))})",
                values,
            )
            if cur.rowcount == 0:
                conn.execute("ROLLBACK")
                return False
            if robot_rows:
                conn.executemany(
                    f"INSERT INTO robots ({', '.join(map(_quote, self.robot_columns))}) "
                    f"VALUES ({', '.join('?' * len(self.robot_columns))})",
                    robot_rows,
                )
            conn.execute("COMMIT")
        except BaseException:
            if conn.in_transaction:
                conn.execute("ROLLBACK")
            raise
        return True

    def delete(self, keys: Iterable[str]) -> int:
        """Remove the runs (and their robots) with these keys, in one transaction.

        Returns the number of runs removed.
        """
        keys = list(keys)
        conn = self.conn
        conn.execute("BEGIN IMMEDIATE")
        try:
            n = 0
            for key in keys:
                n += conn.execute("DELETE FROM runs WHERE task_key = ?", (key,)).rowcount
                conn.execute("DELETE FROM robots WHERE task_key = ?", (key,))
            conn.execute("COMMIT")
        except BaseException:
            if conn.in_transaction:
                conn.execute("ROLLBACK")
            raise
        return n


def _check_types(metrics: Mapping[str, str], fixed: Sequence[str], what: str) -> None:
    for name, kind in metrics.items():
        if kind not in _TYPES:
            raise ValueError(f"{what}[{name!r}]: SQLite type must be one of {_TYPES}, got {kind}")
        if name in fixed:
            raise ValueError(f"{what}: metric {name!r} clashes with a fixed column")


def _create_or_extend(
    conn: sqlite3.Connection, table: str, columns: Mapping[str, str], tail: str
) -> None:
    """Create ``table``; if it exists, add the columns it lacks (new metrics)."""
    have = [row[1] for row in conn.execute(f"PRAGMA table_info({_quote(table)})")]
    if not have:
        body = ", ".join(f"{_quote(c)} {t}" for c, t in columns.items())
        conn.execute(f"CREATE TABLE {_quote(table)} ({body}{tail})")
        return
    first = next(iter(columns))
    if first not in have:
        raise sqlite3.DatabaseError(f"table {table} has no column {first}: not a results database")
    for col, kind in columns.items():
        if col not in have:
            plain = kind.split()[0]  # ALTER TABLE cannot add constraints
            conn.execute(f"ALTER TABLE {_quote(table)} ADD COLUMN {_quote(col)} {plain}")


def connect_database(path: str | os.PathLike[str]) -> sqlite3.Connection:
    """A connection to the SQLite file ``path`` as every results database of fuzzynav
    uses it (``bench``'s and ``tune``'s): autocommit (transactions are explicit), WAL
    journal, full sync, a 60 s busy timeout.

    Raises
    ------
    InputError
        ``path`` is a folder, or its folder does not exist (field ``--db``).
    sqlite3.Error
        SQLite cannot open it; the caller says what it wanted it for.
    """
    p, shown = Path(path), os.fspath(path)
    if p.is_dir():
        raise InputError(shown, "--db", "is a folder, not a database file")
    if not p.parent.is_dir():
        raise InputError(shown, "--db", f"the folder {p.parent} does not exist")
    conn = sqlite3.connect(p, timeout=60.0, isolation_level=None)
    try:
        conn.execute("PRAGMA journal_mode=WAL")
        conn.execute("PRAGMA synchronous=FULL")
    except sqlite3.Error:
        conn.close()
        raise
    return conn


def open_store(
    path: str | os.PathLike[str],
    *,
    run_metrics: Mapping[str, str] | None = None,
    robot_metrics: Mapping[str, str] | None = None,
) -> Store:
    """Open (creating if needed) a results database at ``path``, in WAL mode.

    Parameters
    ----------
    path : the SQLite file
    run_metrics, robot_metrics : metric name -> SQLite type (``REAL``/``INTEGER``/``TEXT``);
        default :data:`fuzzynav.metrics.RUN_METRICS` and :data:`~fuzzynav.metrics.ROBOT_METRICS`.
        Columns missing from an existing database are added.

    Raises
    ------
    InputError
        When the file cannot be opened or is not a results database (field ``--db``).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> db = pathlib.Path(tempfile.mkdtemp()) / "r.sqlite"
    >>> with open_store(db, run_metrics={"success": "INTEGER"}, robot_metrics={}) as store:
    ...     store.done_keys()
    set()
    """
    if run_metrics is None or robot_metrics is None:
        from fuzzynav import metrics

        run_metrics = metrics.RUN_METRICS if run_metrics is None else run_metrics
        robot_metrics = metrics.ROBOT_METRICS if robot_metrics is None else robot_metrics
    _check_types(run_metrics, list(RUN_COLUMNS), "RUN_METRICS")
    _check_types(robot_metrics, list(_ROBOT_KEY_COLUMNS), "ROBOT_METRICS")
    p = Path(path)
    shown = os.fspath(path)
    conn = None
    try:
        conn = connect_database(p)
        conn.execute("BEGIN IMMEDIATE")
        _create_or_extend(conn, "runs", {**RUN_COLUMNS, **run_metrics}, "")
        _create_or_extend(
            conn,
            "robots",
            {**_ROBOT_KEY_COLUMNS, **robot_metrics},
            ", PRIMARY KEY (task_key, robot)",
        )
        conn.execute("COMMIT")
    except sqlite3.Error as exc:
        if conn is not None:
            conn.close()
        raise InputError(shown, "--db", f"cannot use it as a results database: {exc}") from None
    return Store(conn, run_metrics, robot_metrics, p)
