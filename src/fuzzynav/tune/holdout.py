"""Honest evaluation: the tuned against the untuned controller on worlds training never saw.

The held-out worlds are a suite's (``--holdout-suite``, default ``standard``) families x
grids x seeds (``--holdout-seeds``, default the suite's), with no seed that training
used (:func:`check_no_overlap`), so every family -- including those the training suite
does not have (``crossing`` for the packaged ``tune`` suite) -- is seen on new worlds.
Both controllers run every world with the training configuration (not the held-out
suite's) and the world's seed: the untuned one
with the systems of the original files (not ``decode(x0)``), the tuned one with the
best stored candidate's.

Per family, and over all worlds (:func:`holdout_table`): each controller's mean success
rate, collision rate (fractions of robots, means over worlds) and mean time to goal
[s], and the paired differences tuned - untuned with their bootstrap intervals
(:func:`fuzzynav.stats.paired_difference_interval`: resampling whole worlds, seed 0,
95 %). The time difference is over the worlds where both controllers brought at least
one robot home. Negative is better for collisions and time, positive for success.

Pure computation (the rows come from :mod:`fuzzynav.tune.store`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from fuzzynav.tune.objective import World

__all__ = [
    "UNTUNED",
    "check_no_overlap",
    "format_table",
    "holdout_table",
    "holdout_units",
]

#: (generation, idx) stored for the untuned controller's rows.
UNTUNED = (-1, -1)

_METRICS = ("success_rate", "collision_rate", "mean_time")


def check_no_overlap(training: Iterable[int], holdout: Iterable[int]) -> list[int]:
    """The held-out seeds that training used, sorted (empty: none).

    Examples
    --------
    >>> check_no_overlap([1000, 1001], [0, 1, 1001])
    [1001]
    """
    return sorted(set(training) & set(holdout))


def holdout_units(worlds: Sequence[World]) -> list[list[World]]:
    """The worlds grouped by (family, params), in order: one work unit each."""
    groups: dict[tuple[str, str], list[World]] = {}
    for w in worlds:
        groups.setdefault((w.family, w.params), []).append(w)
    return list(groups.values())


def _world_values(row: Mapping[str, Any]) -> dict[str, float]:
    n, arrived = int(row["n_robots"]), int(row["arrived"])
    return {
        "success_rate": arrived / n,
        "collision_rate": int(row["collided"]) / n,
        "mean_time": float(row["time_sum"]) / arrived if arrived else math.nan,
    }


def _mean(values: Sequence[float]) -> float:
    vals = [v for v in values if not math.isnan(v)]
    return sum(vals) / len(vals) if vals else math.nan


def holdout_table(
    rows: Sequence[Mapping[str, Any]],
    tuned: tuple[int, int],
    trained_families: Iterable[str],
    *,
    seed: int = 0,
) -> list[dict[str, Any]]:
    """The held-out comparison, one entry per family and one for all (``family = "all"``).

    Parameters
    ----------
    rows : ``holdout`` rows (:meth:`fuzzynav.tune.store.TuneStore.holdout_rows`)
    tuned : (generation, idx) of the tuned candidate whose rows to compare
    trained_families : the families of the training suite
    seed : seed of the bootstrap resampling

    Returns
    -------
    list of dict
        ``family``, ``trained`` (bool), ``worlds`` (pairs), and for each metric ``m`` of
        success_rate, collision_rate, mean_time: ``untuned_m``, ``tuned_m``,
        ``diff_m``, ``low_m``, ``high_m`` (tuned - untuned and its interval; NaN when
        no pair has it). Families in the order first seen.
    """
    from fuzzynav.stats import paired_difference_interval

    key = (int(tuned[0]), int(tuned[1]))
    base = {
        (r["family"], r["params"], r["seed"]): r
        for r in rows
        if r["which"] == "untuned" and (r["generation"], r["idx"]) == UNTUNED
    }
    mine = {
        (r["family"], r["params"], r["seed"]): r
        for r in rows
        if r["which"] == "tuned" and (r["generation"], r["idx"]) == key
    }
    pairs = [(k, base[k], mine[k]) for k in base if k in mine]
    trained = set(trained_families)
    families = list(dict.fromkeys(k[0] for k, _, _ in pairs))
    out = []
    for fam in [*families, "all"]:
        sel = [(b, t) for k, b, t in pairs if fam in ("all", k[0])]
        entry: dict[str, Any] = {
            "family": fam,
            "trained": fam in trained if fam != "all" else None,
            "worlds": len(sel),
        }
        vb = [_world_values(b) for b, _ in sel]
        vt = [_world_values(t) for _, t in sel]
        for m in _METRICS:
            a = [x[m] for x in vt]
            b = [x[m] for x in vb]
            both = [
                (x, y) for x, y in zip(a, b, strict=True) if not (math.isnan(x) or math.isnan(y))
            ]
            entry[f"untuned_{m}"] = _mean(b)
            entry[f"tuned_{m}"] = _mean(a)
            if both:
                d, lo, hi = paired_difference_interval(
                    [x for x, _ in both], [y for _, y in both], seed=seed
                )
            else:
                d = lo = hi = math.nan
            entry[f"diff_{m}"], entry[f"low_{m}"], entry[f"high_{m}"] = d, lo, hi
        out.append(entry)
    return out


def _cell(value: float, digits: int = 3) -> str:
    return "-" if value is None or math.isnan(value) else f"{value:.{digits}f}"


def format_table(table: Sequence[Mapping[str, Any]]) -> str:
    """The comparison as a Markdown table (what ``fuzzynav tune`` prints and writes)."""
    head = (
        "| family | worlds | success untuned | success tuned | diff [95% CI] "
        "| collisions untuned | collisions tuned | diff [95% CI] "
        "| time untuned [s] | time tuned [s] | diff [95% CI] |"
    )
    lines = [head, "|" + "---|" * 11]
    for e in table:
        name = e["family"] + ("" if e["trained"] in (True, None) else " (not trained on)")
        cells = [name, str(e["worlds"])]
        for m in _METRICS:
            digits = 1 if m == "mean_time" else 3
            cells += [
                _cell(e[f"untuned_{m}"], digits),
                _cell(e[f"tuned_{m}"], digits),
                f"{_cell(e[f'diff_{m}'], digits)} [{_cell(e[f'low_{m}'], digits)}, "
                f"{_cell(e[f'high_{m}'], digits)}]",
            ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
