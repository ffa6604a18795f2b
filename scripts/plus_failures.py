"""Path graphs of fuzzy-plus's failures on a bench database (the figures of docs/navigator.md).

    python scripts/plus_failures.py plus.sqlite docs/figures/navigator [--per-family 1]

For each family, the failed ``fuzzy-plus`` runs with the most failed robots (ties: the
lowest seed) are rerun from their family, parameters and seed (runs are bit-for-bit
reproducible) and their path graph is written as ``fail-FAMILY-K.png``; a line per
figure says what happened to each robot.
"""

from __future__ import annotations

import argparse
import json
import sqlite3
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("db")
    ap.add_argument("out")
    ap.add_argument("--per-family", type=int, default=1)
    ap.add_argument("--planner", default="fuzzy-plus")
    a = ap.parse_args()

    from fuzzynav.families import generate
    from fuzzynav.metrics import summarize
    from fuzzynav.plot.run import paths_figure
    from fuzzynav.simulate import run

    con = sqlite3.connect(a.db)
    rows = con.execute(
        "SELECT family, params, seed, n_robots * (1 - success_rate) AS failed FROM runs "
        "WHERE planner = ? AND status = 'ok' AND success = 0 ORDER BY family, failed DESC, seed",
        (a.planner,),
    ).fetchall()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    taken: dict[str, int] = {}
    for family, params, seed, _ in rows:
        k = taken.get(family, 0)
        if k >= a.per_family:
            continue
        taken[family] = k + 1
        scenario = generate(family, seed, **json.loads(params))
        traj = run(scenario, seed=seed, controller=a.planner)
        path = out / f"fail-{family}-{k + 1}.png"
        fig = paths_figure(traj)
        fig.savefig(path, dpi=90)
        what = ", ".join(
            f"{r['name']} {r['outcome']}"
            + (f" ({r['collision']['kind']} {r['collision']['with']})" if r["collision"] else "")
            for r in summarize(traj)["robots"]
        )
        print(f"{path}: {scenario.name} seed {seed}: {what}")


if __name__ == "__main__":
    main()
