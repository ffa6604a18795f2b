"""Seconds per ``fuzzynav tune`` evaluation: the untuned controller on a training suite.

One evaluation = the candidate on every world of the suite (docs/tuning.md), in this
process (one core: numpy threads pinned to 1 before numpy is imported), after one
untimed evaluation that loads the kernels. Prints a Markdown section; ``--append``
also appends it to benchmarks/RESULTS.md.

    python benchmarks/tune_eval.py fuzzy:tune:3 fuzzy-plus:tune-plus:2 fuzzy-plus:tune:1
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import datetime as dt  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402


def measure(controller: str, suite_name: str, repeats: int) -> tuple[int, list[float]]:
    from fuzzynav.bench.suite import expand, load_suite
    from fuzzynav.controllers.base import configured_system
    from fuzzynav.families import generate
    from fuzzynav.tune.objective import World, evaluate
    from fuzzynav.tune.space import ROLES, Candidate

    tasks = expand(load_suite(suite_name), planners=[controller])
    worlds = [
        World(t.family, t.params, t.seed, generate(t.family, t.seed, **t.param_dict)) for t in tasks
    ]
    cfg = tasks[0].config
    cand = Candidate(controller, cfg, {r: configured_system(cfg, r) for r in ROLES[controller]})
    evaluate(cand, worlds[:2])  # load the kernels
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        evaluate(cand, worlds)
        times.append(time.perf_counter() - t0)
    return len(worlds), times


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def main(argv: list[str]) -> int:
    append = "--append" in argv
    cases = [a for a in argv if not a.startswith("--")] or ["fuzzy:tune:3"]
    now = dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        f"## `fuzzynav tune`: seconds per evaluation, one core ({now})",
        "",
        f"- platform: {platform.platform()}; cpu: {_cpu()}; "
        f"cores: {os.cpu_count()}; python {platform.python_version()}",
        "- benchmarks/tune_eval.py; the untuned controller on every world of the suite, "
        "one process, after a warm-up; the machine was shared with other jobs",
        "",
        "| controller | suite | worlds | repeats | median [s] | min [s] |",
        "|---|---|---|---|---|---|",
    ]
    for case in cases:
        controller, suite_name, repeats = case.split(":")
        n, times = measure(controller, suite_name, int(repeats))
        lines.append(
            f"| {controller} | {suite_name} | {n} | {len(times)} | "
            f"{statistics.median(times):.2f} | {min(times):.2f} |"
        )
        print(lines[-1], flush=True)
    text = "\n".join(lines) + "\n"
    print(text)
    if append:
        path = Path(__file__).with_name("RESULTS.md")
        with path.open("a", encoding="utf-8") as f:
            f.write("\n" + text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
