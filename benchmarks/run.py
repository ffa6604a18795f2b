"""fuzzynav performance benchmark: ``python benchmarks/run.py [--quick]``.

Prints a table of medians and ratios (all measured in this one process, side by side)
and appends a dated section to ``benchmarks/RESULTS.md``. See ``benchmarks/README.md``.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from peers import (  # noqa: E402
    SK_OUT_STEP,
    SK_STEP,
    simpful_decide,
    simpful_system,
    skfuzzy_decide,
    skfuzzy_simulation,
)

from fuzzynav.fuzzy import evaluate, load_system  # noqa: E402

warnings.filterwarnings("ignore", category=DeprecationWarning)

SYSTEMS = ("oa_flc", "to_flc")
SCENARIOS = ("paper-no-obstacles", "paper-static", "paper-dynamic")
#: circle radius = CIRCLE_K * sqrt(N) [units]: fixed robots per unit area of the disc.
CIRCLE_K = 50.0
SCALING_TIME_LIMIT = 5.0  # simulated seconds
SCALING_BUDGET_S = 60.0  # skip an N whose estimated wall time exceeds this

TARGETS = {
    "single": 1000.0,  # x faster than the fastest peer, per single decision
    "batch_us": 0.5,  # us per decision in a batch of 10,000
    "dynamic_s": 0.1,  # paper-dynamic wall time
    "robot_ticks": 200_000.0,  # robot-ticks/s at N = 10,000
}


# -- helpers --------------------------------------------------------------------------------


def median_time(fn: Callable[[], Any], repeats: int, warmup: int = 1) -> float:
    """Median wall time [s] of ``fn()`` over ``repeats`` calls, after ``warmup`` calls."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def per_call(fn: Callable[[], Any], calls: int, repeats: int) -> float:
    """Median over ``repeats`` of (time of ``calls`` calls / ``calls``) [s]."""

    def block() -> None:
        for _ in range(calls):
            fn()

    return median_time(block, repeats) / calls


def random_inputs(system: Any, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    cols = [rng.uniform(*v.universe, n) for v in system.inputs]
    return np.column_stack(cols)


def grid_inputs(system: Any, n: int) -> np.ndarray:
    axes = []
    for v in system.inputs:
        g = np.linspace(*v.universe, n + 1 if v.periodic else n)
        axes.append(g[:-1] if v.periodic else g)  # a periodic universe is [lo, hi)
    return np.array(np.meshgrid(*axes, indexing="ij")).reshape(len(axes), -1).T


def fmt_time(s: float) -> str:
    if s < 1e-6:
        return f"{s * 1e9:.0f} ns"
    if s < 1e-3:
        return f"{s * 1e6:.2f} µs"
    if s < 1:
        return f"{s * 1e3:.2f} ms"
    return f"{s:.2f} s"


def machine() -> dict[str, str]:
    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    from importlib.metadata import version

    return {
        "platform": platform.platform(),
        "cpu": cpu,
        "cores": f"{os.cpu_count()} logical (affinity {len(os.sched_getaffinity(0))})",
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": version("scipy"),
        "scikit-fuzzy": version("scikit-fuzzy"),
        "simpful": version("simpful"),
    }


# -- 1. fuzzy decisions ----------------------------------------------------------------------


def bench_fuzzy(quick: bool) -> list[dict[str, Any]]:
    rows = []
    n_batch = 10_000
    peer_batch_rows = 20 if quick else 100
    grid_sk = 31 if quick else 61
    grid_sp = 9 if quick else 21
    for name in SYSTEMS:
        rows.append(_bench_system(name, quick, n_batch, peer_batch_rows, grid_sk, grid_sp))
        print(f"  fuzzy {name}: done", file=sys.stderr)
    return rows


def _bench_system(
    name: str, quick: bool, n_batch: int, peer_batch_rows: int, grid_sk: int, grid_sp: int
) -> dict[str, Any]:
    system = load_system(name)
    sk = skfuzzy_simulation(system)
    sp = simpful_system(system)
    x1 = random_inputs(system, 1, seed=0)
    row = x1[0]
    batch = random_inputs(system, n_batch, seed=1)

    ours_single = per_call(lambda: evaluate(system, x1), 200, 7 if quick else 15)
    sk_single = per_call(lambda: skfuzzy_decide(sk, system, row), 5, 5 if quick else 9)
    sp_single = per_call(lambda: simpful_decide(sp, system, row), 5, 5 if quick else 9)

    ours_batch = median_time(lambda: evaluate(system, batch), 5 if quick else 15) / n_batch
    sub = batch[:peer_batch_rows]

    def loop(decide: Callable[..., Any], peer: Any) -> None:
        for r in sub:
            decide(peer, system, r)

    sk_batch = median_time(lambda: loop(skfuzzy_decide, sk), 3) / len(sub)
    sp_batch = median_time(lambda: loop(simpful_decide, sp), 3) / len(sub)

    # accuracy: scikit-fuzzy's vectorised path on the dense grid; simpful row by row
    g = grid_inputs(system, grid_sk)
    ours_g = evaluate(system, g)
    for i, v in enumerate(system.inputs):
        sk.input[v.name] = g[:, i]
    sk.compute()
    sk_g = np.column_stack([sk.output[v.name] for v in system.outputs])
    sk_err = float(np.abs(sk_g - ours_g).max())
    gs = grid_inputs(system, grid_sp)
    ours_gs = evaluate(system, gs)
    sp_gs = np.array([simpful_decide(sp, system, r) for r in gs])
    sp_err = float(np.abs(sp_gs - ours_gs).max())
    return {
        "system": name,
        "ours_single": ours_single,
        "sk_single": sk_single,
        "sp_single": sp_single,
        "ours_batch": ours_batch,
        "sk_batch": sk_batch,
        "sp_batch": sp_batch,
        "peer_batch_rows": len(sub),
        "sk_err": sk_err,
        "sk_grid": f"{grid_sk}x{grid_sk}",
        "sp_err": sp_err,
        "sp_grid": f"{grid_sp}x{grid_sp}",
    }


# -- 2. whole runs ---------------------------------------------------------------------------


def bench_runs(quick: bool) -> list[dict[str, Any]]:
    from fuzzynav.io import load_scenario
    from fuzzynav.runlog import save_run
    from fuzzynav.simulate import run

    repeats = 5 if quick else 9
    rows = []
    for name in SCENARIOS:
        scenario = load_scenario(name)
        traj = run(scenario)  # warm-up (imports, compiled fuzzy systems, caches)
        wall = median_time(lambda s=scenario: run(s), repeats, warmup=0)
        with tempfile.TemporaryDirectory() as tmp:
            counter = iter(range(10**6))
            save = median_time(
                lambda t=traj, d=Path(tmp), c=counter: save_run(t, d / f"run{next(c)}"), repeats
            )
        ticks = len(traj.t)
        rows.append(
            {
                "scenario": name,
                "robots": len(scenario.robots),
                "ticks": ticks,
                "wall": wall,
                "ticks_per_s": ticks / wall,
                "save": save,
            }
        )
        print(f"  run {name}: done", file=sys.stderr)
    return rows


# -- 3. scaling ------------------------------------------------------------------------------

_CHILD = r"""
import json, math, resource, sys, time
from fuzzynav.scenario import ArenaSpec, RobotSpec, Scenario
from fuzzynav.simulate import run

def circle(n, k, limit):
    rad = k * math.sqrt(n)
    side = 2 * rad + 40.0
    c = side / 2
    robots = []
    for i in range(n):
        a = 2 * math.pi * i / n
        ca, sa = math.cos(a), math.sin(a)
        robots.append(RobotSpec(name=f"r{i}", start=(c + rad * ca, c + rad * sa),
                                target=(c - rad * ca, c - rad * sa)))
    return Scenario(name=f"circle-{n}", arena=ArenaSpec(width=side, height=side),
                    time_limit=limit, robots=robots)

n, k, limit = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
run(circle(10, k, 1.0))  # warm-up
rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
s = circle(n, k, limit)
t0 = time.perf_counter()
traj = run(s)
wall = time.perf_counter() - t0
ticks = len(traj.t)
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
del traj
import tracemalloc
tracemalloc.start()
run(s)  # a second, untimed run: peak of Python-level allocations (numpy included)
traced = tracemalloc.get_traced_memory()[1]
tracemalloc.stop()
print(json.dumps({"n": n, "wall": wall, "ticks": ticks,
                  "maxrss_kib": rss, "maxrss_before_kib": rss0, "traced_peak": traced}))
"""


def bench_scaling(quick: bool) -> list[dict[str, Any]]:
    ns = [10, 100] if quick else [10, 100, 1000, 10_000]
    rows: list[dict[str, Any]] = []
    for n in ns:
        if len(rows) >= 2:  # extrapolate from the last two sizes
            (a, b) = rows[-2], rows[-1]
            expo = math.log(b["wall"] / a["wall"]) / math.log(b["n"] / a["n"])
            est = b["wall"] * (n / b["n"]) ** expo
            if est > SCALING_BUDGET_S:
                rows.append({"n": n, "skipped": f"est. {est:.0f} s (~N^{expo:.2f}) > budget"})
                continue
        cmd = [sys.executable, "-c", _CHILD, str(n), str(CIRCLE_K), str(SCALING_TIME_LIMIT)]
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        r = json.loads(out.strip().splitlines()[-1])
        r["ticks_per_s"] = r["ticks"] / r["wall"]
        r["robot_ticks_per_s"] = r["ticks"] * n / r["wall"]
        rows.append(r)
        print(f"  scaling N={n}: done", file=sys.stderr)
    return rows


# -- profile -------------------------------------------------------------------------------


def profile_dynamic(top: int = 15) -> str:
    """cProfile of one (warmed-up) paper-dynamic run: top fuzzynav/numpy entries."""
    import cProfile
    import pstats

    from fuzzynav.io import load_scenario
    from fuzzynav.simulate import run

    scenario = load_scenario("paper-dynamic")
    run(scenario)
    prof = cProfile.Profile()
    prof.enable()
    run(scenario)
    prof.disable()
    stats = pstats.Stats(prof)
    total = stats.total_tt  # type: ignore[attr-defined]
    entries = []
    for (file, line, func), (_cc, nc, tt, ct, _callers) in stats.stats.items():  # type: ignore[attr-defined]
        short = file.split("site-packages/")[-1].split("src/")[-1]
        entries.append((ct, tt, nc, f"{short}:{line}({func})"))
    entries.sort(reverse=True)
    body = [
        [name, str(nc), f"{ct * 1e3:.1f}", f"{100 * ct / total:.0f}%", f"{tt * 1e3:.1f}"]
        for ct, tt, nc, name in entries[:top]
    ]
    head = (
        f"### Where the time goes: cProfile of one paper-dynamic run ({total * 1e3:.0f} ms "
        "under the profiler, after a warm-up run; sorted by cumulative time)\n\n"
    )
    return head + table(["function", "calls", "cum ms", "cum %", "own ms"], body) + "\n"


# -- report ----------------------------------------------------------------------------------


def table(header: list[str], body: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in body]
    return "\n".join(lines)


def report(fuzzy: list[dict], runs: list[dict], scaling: list[dict], quick: bool) -> str:
    out = []
    out.append("### 1. Fuzzy decisions (ours vs peers, same process)\n")
    body = []
    for r in fuzzy:
        for kind in ("single", "batch"):
            o, s, p = r[f"ours_{kind}"], r[f"sk_{kind}"], r[f"sp_{kind}"]
            body.append(
                [
                    r["system"],
                    "single decision" if kind == "single" else "per decision, batch 10,000",
                    fmt_time(o),
                    fmt_time(s),
                    fmt_time(p),
                    f"{s / o:,.0f}×",
                    f"{p / o:,.0f}×",
                ]
            )
    out.append(
        table(
            [
                "system",
                "measure",
                "fuzzynav",
                "scikit-fuzzy",
                "simpful",
                "skfuzzy/ours",
                "simpful/ours",
            ],
            body,
        )
    )
    nsub = fuzzy[0]["peer_batch_rows"]
    out.append(
        f"\nBatch: fuzzynav evaluates all 10,000 rows in one `evaluate` call; the peers loop "
        f"one row at a time over the first {nsub} rows of the same batch (a full 10,000-row "
        "loop would take minutes), time / rows.\n"
    )
    body = [
        [r["system"], f"{r['sk_err']:.2e} ({r['sk_grid']})", f"{r['sp_err']:.2e} ({r['sp_grid']})"]
        for r in fuzzy
    ]
    out.append(table(["system", "max |Δ| scikit-fuzzy (grid)", "max |Δ| simpful (grid)"], body))
    steps = ", ".join(f"{k} {v}" for k, v in SK_STEP.items())
    out.append(
        f"\nscikit-fuzzy samples its universes (input steps {steps}; outputs step "
        f"{SK_OUT_STEP}, 4001 points) and its grid uses its vectorised path; simpful "
        "defuzzifies by its own sampled centroid (1000 subdivisions) and is evaluated row by "
        "row on a coarser grid. fuzzynav's centroid is exact (closed form).\n"
    )

    out.append("### 2. Whole runs (medians; import and warm-up excluded)\n")
    body = [
        [
            r["scenario"],
            str(r["robots"]),
            str(r["ticks"]),
            fmt_time(r["wall"]),
            f"{r['ticks_per_s']:,.0f}",
            fmt_time(r["save"]),
        ]
        for r in runs
    ]
    out.append(table(["scenario", "robots", "ticks", "run() wall", "ticks/s", "save_run"], body))

    out.append(
        f"\n### 3. Scaling (antipodal circle, radius {CIRCLE_K:g}·√N, "
        f"{SCALING_TIME_LIMIT:g} s simulated, one subprocess per N)\n"
    )
    body = []
    for r in scaling:
        if "skipped" in r:
            body.append([f"{r['n']:,}", "skipped", r["skipped"], "", "", "", "", ""])
            continue
        body.append(
            [
                f"{r['n']:,}",
                str(r["ticks"]),
                fmt_time(r["wall"]),
                f"{r['ticks_per_s']:,.1f}",
                f"{r['robot_ticks_per_s']:,.0f}",
                f"{r['maxrss_kib'] / 1024:.0f} MiB",
                f"{(r['maxrss_kib'] - r['maxrss_before_kib']) / 1024:.1f} MiB",
                f"{r['traced_peak'] / 2**20:.1f} MiB",
            ]
        )
    out.append(
        table(
            [
                "N",
                "ticks",
                "wall",
                "ticks/s",
                "robot-ticks/s",
                "peak RSS",
                "RSS growth in run",
                "tracemalloc peak",
            ],
            body,
        )
    )
    out.append(
        "\nPeak RSS is the subprocess's `ru_maxrss` (includes the interpreter and all imports); "
        "RSS growth is that peak minus the peak after imports and a warm-up run (N=10, 1 s), "
        "i.e. what the run itself added (0 = fitted in memory already reserved); tracemalloc "
        "peak is the peak of Python-level allocations (numpy arrays included) during a "
        "second, untimed run of the same scenario.\n"
    )

    out.append("### Targets of the issue\n")
    fastest_ratio = min(min(r["sk_single"], r["sp_single"]) / r["ours_single"] for r in fuzzy)
    worst_batch = max(r["ours_batch"] for r in fuzzy) * 1e6
    dyn = next(r["wall"] for r in runs if r["scenario"] == "paper-dynamic")
    big = [r for r in scaling if r["n"] == 10_000 and "skipped" not in r]
    biggest = max((r for r in scaling if "skipped" not in r), key=lambda r: r["n"])
    body = [
        [
            "≥1000× the fastest peer per single decision",
            f"{fastest_ratio:,.0f}× (worst system)",
            "met"
            if fastest_ratio >= TARGETS["single"]
            else f"not met: {TARGETS['single'] / fastest_ratio:.1f}× short",
        ],
        [
            "≤0.5 µs per decision in a batch of 10,000",
            f"{worst_batch:.2f} µs (worst system)",
            "met"
            if worst_batch <= TARGETS["batch_us"]
            else f"not met: {worst_batch / TARGETS['batch_us']:.1f}× too slow",
        ],
        [
            "paper-dynamic < 0.1 s wall",
            fmt_time(dyn),
            "met"
            if dyn < TARGETS["dynamic_s"]
            else f"not met: {dyn / TARGETS['dynamic_s']:.1f}× too slow",
        ],
    ]
    if big:
        rt = big[0]["robot_ticks_per_s"]
        body.append(
            [
                "≥200,000 robot-ticks/s at N=10,000",
                f"{rt:,.0f}",
                "met"
                if rt >= TARGETS["robot_ticks"]
                else f"not met: {TARGETS['robot_ticks'] / rt:.0f}× too slow",
            ]
        )
    else:
        rt = biggest["robot_ticks_per_s"]
        body.append(
            [
                "≥200,000 robot-ticks/s at N=10,000",
                f"not measured; {rt:,.0f} at N={biggest['n']:,}",
                f"not met (already {TARGETS['robot_ticks'] / rt:.0f}× short at N={biggest['n']:,})"
                if rt < TARGETS["robot_ticks"]
                else "unknown",
            ]
        )
    out.append(table(["target", "now", "status"], body))
    if quick:
        out.append("\n(--quick mode: fewer repeats, smaller grids, N ≤ 100.)")
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="fewer repeats, N=10 and 100 only")
    ap.add_argument(
        "--results", type=Path, default=HERE / "RESULTS.md", help="markdown file to append to"
    )
    ap.add_argument("--no-append", action="store_true", help="print only")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    fuzzy = bench_fuzzy(args.quick)
    runs = bench_runs(args.quick)
    scaling = bench_scaling(args.quick)
    body = report(fuzzy, runs, scaling, args.quick) + "\n" + profile_dynamic()
    print(body)
    if not args.no_append:
        info = machine()
        stamp = dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
        head = [f"## {stamp}{' (--quick)' if args.quick else ''}\n"]
        head += [f"- {k}: {v}" for k, v in info.items()]
        head.append(f"- benchmark wall time: {time.perf_counter() - t0:.0f} s\n")
        new = not args.results.exists()
        with args.results.open("a", encoding="utf-8") as f:
            if new:
                f.write("# fuzzynav benchmark results\n\nAppended by `benchmarks/run.py`.\n\n")
            f.write("\n".join(head) + "\n" + body + "\n")
        print(f"appended to {args.results}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
