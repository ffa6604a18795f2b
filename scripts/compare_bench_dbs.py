"""Compare the metric rows of two `fuzzynav bench` databases.

Usage: ``python scripts/compare_bench_dbs.py A.sqlite B.sqlite``

Both tables (``runs``, ``robots``) are compared row by row on every column except the
clock measurements (wall time, finish time, decision time). Prints the number of rows
compared and exits 0 when they are identical, 1 otherwise (listing the first
differences). Used to show that a Dask cluster and the local process pool give the same
numbers for the same seeds.
"""

from __future__ import annotations

import sqlite3
import sys
from typing import Any

CLOCK = {"wall_time_s", "finished_at", "decision_time_us"}
KEYS = {"runs": ("task_key",), "robots": ("task_key", "robot")}


def rows(path: str, table: str) -> dict[tuple[Any, ...], dict[str, Any]]:
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    con.row_factory = sqlite3.Row
    out = {}
    for r in con.execute(f"SELECT * FROM {table}"):
        d = {k: r[k] for k in r.keys() if k not in CLOCK}
        out[tuple(d[k] for k in KEYS[table])] = d
    con.close()
    return out


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    differ = 0
    for table in KEYS:
        a, b = rows(argv[0], table), rows(argv[1], table)
        if a.keys() != b.keys():
            print(
                f"{table}: different rows: {len(a.keys() - b.keys())} only in {argv[0]}, "
                f"{len(b.keys() - a.keys())} only in {argv[1]}"
            )
            differ += 1
            continue
        bad = [k for k in a if a[k] != b[k]]
        for k in bad[:5]:
            cols = [c for c in a[k] if a[k][c] != b[k][c]]
            print(f"{table} {k}: {', '.join(cols)} differ")
        print(f"{table}: {len(a)} rows compared, {len(bad)} differ")
        differ += bool(bad)
    return 1 if differ else 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
