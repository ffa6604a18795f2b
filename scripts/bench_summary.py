"""Markdown summary tables of one or more bench databases (the tables of docs/benchmark.md).

    python scripts/bench_summary.py standard.sqlite [more.sqlite ...] [--planners a,b]

Prints, per planner and family and over all families:

- run success (every robot of the run succeeded) with a Wilson 95 % interval;
- per robot: success / collision / timeout, as fractions of all robots of the ok runs;
- the median decision time per robot [us] (wall clock: compare within one run only).

Runs are read from every database given (the same task in two databases counts once:
the first database wins), only rows with status ``ok``.
"""

from __future__ import annotations

import argparse
import sqlite3
from collections import defaultdict

import numpy as np

from fuzzynav.stats import wilson_interval


def load(paths: list[str]) -> list[dict]:
    seen: set[str] = set()
    rows: list[dict] = []
    for path in paths:
        con = sqlite3.connect(path)
        con.row_factory = sqlite3.Row
        runs = con.execute("SELECT * FROM runs WHERE status = 'ok'").fetchall()
        robots: dict[str, list[sqlite3.Row]] = defaultdict(list)
        for r in con.execute("SELECT * FROM robots"):
            robots[r["task_key"]].append(r)
        for run in runs:
            if run["task_key"] in seen:
                continue
            seen.add(run["task_key"])
            rows.append({**dict(run), "robots": robots[run["task_key"]]})
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("db", nargs="+")
    ap.add_argument("--planners", default="", help="comma-separated, in this order")
    a = ap.parse_args()
    rows = load(a.db)
    planners = a.planners.split(",") if a.planners else sorted({r["planner"] for r in rows})
    families = sorted({r["family"] for r in rows})
    by = defaultdict(list)
    for r in rows:
        by[(r["planner"], r["family"])].append(r)
        by[(r["planner"], "all")].append(r)

    def cell_success(runs: list[dict]) -> str:
        if not runs:
            return "-"
        k, n = sum(bool(r["success"]) for r in runs), len(runs)
        lo, hi = wilson_interval(k, n)
        return f"{k / n:.2f} [{lo:.2f}, {hi:.2f}]"

    def cell_robots(runs: list[dict]) -> str:
        robots = [b for r in runs for b in r["robots"]]
        if not robots:
            return "-"
        n = len(robots)
        s = sum(b["success"] for b in robots) / n
        c = sum(b["collision"] for b in robots) / n
        t = sum(b["timeout"] for b in robots) / n
        return f"{s:.2f} / {c:.2f} / {t:.2f}"

    cols = [*families, "all"]
    print("**Run success**, Wilson 95 % intervals:\n")
    print("| planner | " + " | ".join(cols) + " |")
    print("|---|" + "---:|" * len(cols))
    for p in planners:
        print(f"| {p} | " + " | ".join(cell_success(by[(p, f)]) for f in cols) + " |")
    print("\n**Per robot**: success / collision / timeout.\n")
    print("| planner | " + " | ".join(families) + " |")
    print("|---|" + "---:|" * len(families))
    for p in planners:
        print(f"| {p} | " + " | ".join(cell_robots(by[(p, f)]) for f in families) + " |")
    print("\n**Decision time** per robot, median over runs [us]:\n")
    print("| planner | " + " | ".join(cols) + " |")
    print("|---|" + "---:|" * len(cols))
    for p in planners:
        cells = []
        for f in cols:
            d = [r["decision_time_us"] for r in by[(p, f)] if r["decision_time_us"] is not None]
            cells.append(f"{np.median(d):.0f}" if d else "-")
        print(f"| {p} | " + " | ".join(cells) + " |")
    print(f"\n({len(rows)} ok runs from {', '.join(a.db)})")


if __name__ == "__main__":
    main()
