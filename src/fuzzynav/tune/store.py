"""The database of ``fuzzynav tune`` (SQLite, WAL mode): the settings and every evaluation.

Tables
------
``settings``
    ``key TEXT PRIMARY KEY, value TEXT``: the run's settings, each value canonical JSON
    (controller, suite, the training worlds' digest, config hash, space and its
    coordinate names, seed, popsize, sigma0, the versions of fuzzynav, cma and numpy);
    written once by the first run. ``budget`` is stored too, as last asked: a rerun may
    raise it (the search goes on where it stopped).
``evaluations``
    ``generation, idx`` (PRIMARY KEY: candidate ``idx`` of CMA-ES generation
    ``generation``, both from 0; generation -1, idx 0 is the untuned controller, with
    ``x`` the search's starting point), ``x BLOB`` (the candidate's coordinates, float64
    little-endian: exact), ``objective``, ``success_rate``, ``collision_rate``,
    ``timeout_rate``, ``mean_time`` [s] (NULL when no robot arrived), ``n_worlds``,
    ``n_robots``, ``seconds`` (wall time of the evaluation [s]) and ``finished_at``
    (ISO 8601, UTC). Only ``seconds`` and ``finished_at`` differ between two runs of the
    same command.
``holdout``
    One row per held-out world and controller (:mod:`fuzzynav.tune.holdout`):
    ``which`` (``tuned`` or ``untuned``), ``generation, idx`` of the tuned candidate
    (-1, -1 for the untuned), ``family``, ``params``, ``seed``, ``score``, ``n_robots``,
    ``arrived``, ``collided``, ``time_sum`` [s], ``seconds``; PRIMARY KEY (which,
    generation, idx, family, params, seed).

Every row is written in its own committed transaction as soon as it is known, so a
killed process loses only evaluations that had not finished; writing a row whose key is
stored changes nothing.

This module does file I/O only; it computes nothing.
"""

from __future__ import annotations

import datetime as _dt
import math
import os
import sqlite3
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzynav.errors import InputError

__all__ = [
    "EVALUATION_COLUMNS",
    "StoredEvaluation",
    "TuneStore",
    "open_tune_store",
    "x_array",
    "x_bytes",
]

#: The columns of ``evaluations`` and their SQLite types.
EVALUATION_COLUMNS: dict[str, str] = {
    "generation": "INTEGER NOT NULL",
    "idx": "INTEGER NOT NULL",
    "x": "BLOB NOT NULL",
    "objective": "REAL NOT NULL",
    "success_rate": "REAL",
    "collision_rate": "REAL",
    "timeout_rate": "REAL",
    "mean_time": "REAL",
    "n_worlds": "INTEGER",
    "n_robots": "INTEGER",
    "seconds": "REAL",
    "finished_at": "TEXT",
}

_HOLDOUT_COLUMNS: dict[str, str] = {
    "which": "TEXT NOT NULL",
    "generation": "INTEGER NOT NULL",
    "idx": "INTEGER NOT NULL",
    "family": "TEXT NOT NULL",
    "params": "TEXT NOT NULL",
    "seed": "INTEGER NOT NULL",
    "score": "REAL",
    "n_robots": "INTEGER",
    "arrived": "INTEGER",
    "collided": "INTEGER",
    "time_sum": "REAL",
    "seconds": "REAL",
}


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="milliseconds")


def x_bytes(x: Any) -> bytes:
    """The exact bytes stored for a candidate: float64, little-endian."""
    return np.ascontiguousarray(np.asarray(x, dtype="<f8").ravel()).tobytes()


def x_array(blob: bytes) -> NDArray[np.float64]:
    """The candidate stored as ``blob`` (:func:`x_bytes`)."""
    return np.frombuffer(blob, dtype="<f8").astype(np.float64)


def _sql(value: Any) -> Any:
    if hasattr(value, "item") and not isinstance(value, bytes):
        value = value.item()
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


@dataclass(frozen=True)
class StoredEvaluation:
    """One row of ``evaluations`` (columns as in the module docstring; ``mean_time`` NaN
    when NULL)."""

    generation: int
    idx: int
    x: bytes
    objective: float
    success_rate: float
    collision_rate: float
    timeout_rate: float
    mean_time: float
    n_worlds: int
    n_robots: int
    seconds: float


class TuneStore:
    """An open tune database (use :func:`open_tune_store`); a context manager."""

    def __init__(self, conn: sqlite3.Connection, path: Path) -> None:
        self.conn = conn
        self.path = path

    def __enter__(self) -> TuneStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close the connection (every row is already committed)."""
        self.conn.close()

    # -- settings ---------------------------------------------------------------------

    def settings(self) -> dict[str, str]:
        """``key -> value`` (JSON text) of the stored settings (empty for a new db)."""
        return dict(self.conn.execute("SELECT key, value FROM settings"))

    def write_settings(self, values: Mapping[str, str]) -> None:
        """Insert or replace these settings, in one transaction."""
        self._transaction(
            "INSERT OR REPLACE INTO settings (key, value) VALUES (?, ?)", list(values.items())
        )

    # -- evaluations ------------------------------------------------------------------

    def evaluations(self) -> list[StoredEvaluation]:
        """Every stored evaluation, ordered by (generation, idx)."""
        rows = self.conn.execute(
            "SELECT generation, idx, x, objective, success_rate, collision_rate, "
            "timeout_rate, mean_time, n_worlds, n_robots, seconds FROM evaluations "
            "ORDER BY generation, idx"
        )
        out = []
        for r in rows:
            vals = list(r)
            vals[7] = math.nan if vals[7] is None else vals[7]
            out.append(StoredEvaluation(*vals))
        return out

    def generation(self, g: int) -> dict[int, StoredEvaluation]:
        """``idx -> evaluation`` of generation ``g``."""
        return {e.idx: e for e in self.evaluations() if e.generation == g}

    def count(self) -> int:
        """Number of stored evaluations."""
        return int(self.conn.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0])

    def write_evaluation(self, row: Mapping[str, Any]) -> bool:
        """Store one evaluation (keys: :data:`EVALUATION_COLUMNS` but ``finished_at``).

        Returns False (and changes nothing) if its (generation, idx) is stored.
        """
        data = {**row, "finished_at": _now()}
        cols = list(EVALUATION_COLUMNS)
        unknown = set(data) - set(cols)
        if unknown:
            raise ValueError(f"not columns of evaluations: {sorted(unknown)}")
        cur = self.conn.execute(
            f"INSERT OR IGNORE INTO evaluations ({', '.join(cols)}) "
            f"VALUES ({', '.join('?' * len(cols))})",
            [_sql(data.get(c)) for c in cols],
        )
        return bool(cur.rowcount)

    # -- held-out rows ----------------------------------------------------------------

    def holdout_rows(self) -> list[dict[str, Any]]:
        """Every ``holdout`` row as a mapping."""
        cols = list(_HOLDOUT_COLUMNS)
        return [
            dict(zip(cols, r, strict=True))
            for r in self.conn.execute(f"SELECT {', '.join(cols)} FROM holdout")
        ]

    def write_holdout(self, row: Mapping[str, Any]) -> bool:
        """Store one held-out row; False if its key is stored."""
        cols = list(_HOLDOUT_COLUMNS)
        cur = self.conn.execute(
            f"INSERT OR IGNORE INTO holdout ({', '.join(cols)}) "
            f"VALUES ({', '.join('?' * len(cols))})",
            [_sql(row.get(c)) for c in cols],
        )
        return bool(cur.rowcount)

    def _transaction(self, sql: str, rows: list[Any]) -> None:
        conn = self.conn
        conn.execute("BEGIN IMMEDIATE")
        try:
            conn.executemany(sql, rows)
            conn.execute("COMMIT")
        except BaseException:
            if conn.in_transaction:
                conn.execute("ROLLBACK")
            raise


def open_tune_store(path: str | os.PathLike[str]) -> TuneStore:
    """Open (creating if needed) a tune database at ``path``, in WAL mode.

    Raises
    ------
    InputError
        The file cannot be opened, its folder does not exist, or it is not a tune
        database (field ``--db``).
    """
    from fuzzynav.bench.store import connect_database

    p = Path(path)
    shown = os.fspath(path)
    conn = None
    try:
        conn = connect_database(p)
        tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        if tables and "evaluations" not in tables:
            raise sqlite3.DatabaseError(
                f"it holds tables {sorted(tables)} but no 'evaluations': not a tune database"
            )
        conn.execute("BEGIN IMMEDIATE")
        conn.execute("CREATE TABLE IF NOT EXISTS settings (key TEXT PRIMARY KEY, value TEXT)")
        body = ", ".join(f"{c} {t}" for c, t in EVALUATION_COLUMNS.items())
        conn.execute(
            f"CREATE TABLE IF NOT EXISTS evaluations ({body}, PRIMARY KEY (generation, idx))"
        )
        body = ", ".join(f"{c} {t}" for c, t in _HOLDOUT_COLUMNS.items())
        conn.execute(
            f"CREATE TABLE IF NOT EXISTS holdout ({body}, "
            "PRIMARY KEY (which, generation, idx, family, params, seed))"
        )
        conn.execute("COMMIT")
    except sqlite3.Error as exc:
        if conn is not None:
            conn.close()
        raise InputError(shown, "--db", f"cannot use it as a tune database: {exc}") from None
    return TuneStore(conn, p)
