"""Cost of continuous collision checking and of moving polygons, per simulated tick.

For each world (the paper's dynamic scenario; seeds 0-3 of the ``moving``, ``random`` and
``moving-polygons`` families), ``simulate.run`` with the fuzzy controller under the
``default`` configuration and under ``continuous`` (the defaults with
``collisions.continuous: true``), alternating the two ``--repeat`` times (default 5) after
one warm-up run each; reports the median wall time per tick [µs] of each and their ratio.
The runs' events are printed when they differ between the two configurations (a
collision that only the swept check sees).

Usage: ``python benchmarks/continuous_collisions.py [--repeat 5] [--append]``
(``--append`` adds the table to ``benchmarks/RESULTS.md``).
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import statistics
import time
from pathlib import Path

from fuzzynav.families import generate
from fuzzynav.io import load_config, load_scenario
from fuzzynav.simulate import run


def worlds() -> list[tuple[str, list]]:
    out = [("paper-dynamic", [load_scenario("paper-dynamic")])]
    for fam in ("moving", "random", "moving-polygons"):
        out.append((f"{fam} (seeds 0-3)", [generate(fam, s) for s in range(4)]))
    return out


def per_tick(scenarios: list, cfg) -> tuple[float, list]:
    """Wall time per tick [µs] over one pass of every world; the events of each world."""
    wall, ticks = 0.0, 0
    events = []
    for sc in scenarios:
        t0 = time.perf_counter()
        traj = run(sc, cfg, seed=0)
        wall += time.perf_counter() - t0
        ticks += len(traj.t)
        events.append(traj.events)
    return wall / ticks * 1e6, events


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--append", action="store_true")
    args = ap.parse_args()
    off, on = load_config("default"), load_config("continuous")
    rows = []
    for name, scs in worlds():
        for sc in scs:  # warm-up (compilation, caches)
            run(sc, off, seed=0)
            run(sc, on, seed=0)
        ta, tb = [], []
        for _ in range(args.repeat):  # alternate, so that load changes hit both alike
            x, ea = per_tick(scs, off)
            y, eb = per_tick(scs, on)
            ta.append(x)
            tb.append(y)
        a, b = statistics.median(ta), statistics.median(tb)
        if ea != eb:
            print(f"{name}: events differ:\n  off {ea}\n  on  {eb}")
        rows.append((name, a, b, b / a))
        print(f"{name:28s} off {a:8.1f} µs/tick   on {b:8.1f} µs/tick   x{b / a:.2f}")
    if args.append:
        now = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
        cpu = platform.processor() or platform.machine()
        try:
            for line in Path("/proc/cpuinfo").read_text().splitlines():
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
        except OSError:
            pass
        lines = [
            "",
            f"## Continuous collision checking and moving polygons, per tick ({now})",
            "",
            f"`benchmarks/continuous_collisions.py --repeat {args.repeat}`: {platform.platform()}, "
            f"{cpu}, {os.cpu_count()} logical cores (shared with other jobs: figures are "
            "medians of alternated passes); fuzzy controller, seed 0, whole runs.",
            "",
            "| worlds | default [µs/tick] | continuous [µs/tick] | ratio |",
            "|---|---|---|---|",
        ]
        lines += [f"| {n} | {a:.1f} | {b:.1f} | {r:.2f} |" for n, a, b, r in rows]
        with open(Path(__file__).with_name("RESULTS.md"), "a", encoding="utf-8") as fh:
            fh.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
