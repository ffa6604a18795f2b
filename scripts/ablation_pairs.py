"""Paired differences in run success of each ablation against fuzzy-plus (docs/navigator.md).

    python scripts/ablation_pairs.py plus.sqlite [--reference fuzzy-plus]

Pairs runs on the same (family, parameters, seed); prints, per planner, the difference in
run success overall and per family with the paired bootstrap 95 % interval of
:func:`fuzzynav.stats.paired_difference_interval` (what ``fuzzynav report`` uses).
"""

from __future__ import annotations

import argparse
import sqlite3
from collections import defaultdict

from fuzzynav.stats import paired_difference_interval


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("db")
    ap.add_argument("--reference", default="fuzzy-plus")
    a = ap.parse_args()
    con = sqlite3.connect(a.db)
    runs = con.execute(
        "SELECT planner, family, params, seed, success FROM runs WHERE status = 'ok'"
    ).fetchall()
    by = defaultdict(dict)
    for planner, family, params, seed, success in runs:
        by[planner][(family, params, seed)] = float(success)
    ref = by[a.reference]
    families = sorted({k[0] for k in ref})
    print("| planner | " + " | ".join([*families, "all"]) + " |")
    print("|---|" + "---:|" * (len(families) + 1))
    for planner in sorted(by):
        if planner == a.reference:
            continue
        cells = []
        for fam in [*families, None]:
            keys = [k for k in ref if k in by[planner] and (fam is None or k[0] == fam)]
            mean, lo, hi = paired_difference_interval(
                [by[planner][k] for k in keys], [ref[k] for k in keys]
            )
            cells.append(f"{mean:+.2f} [{lo:+.2f}, {hi:+.2f}]")
        print(f"| {planner} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
