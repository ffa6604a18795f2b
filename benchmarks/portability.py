"""The cost of portable math (fuzzynav.fpmath) against libm and numpy, side by side.

    python benchmarks/portability.py              # print the tables
    python benchmarks/portability.py --append     # and append them to RESULTS.md
    python benchmarks/portability.py --old-tree DIR   # also time whole runs of another
                                                  # checkout (e.g. a worktree of 7f8c339)

1. per call inside a numba loop: ``fpmath.sin`` vs ``math.sin`` (libm), and so on;
2. per element of a numpy call: ``fpmath.np_sin`` vs ``numpy.sin``, ...;
3. Gaussian variates: ``fpmath.standard_normal(rng, 16)`` vs ``rng.standard_normal(16)``;
4. whole runs: ``paper-dynamic`` (default and noisy), this checkout, and with
   ``--old-tree`` the same runs of the other checkout in subprocesses, alternated.

Medians of repeated blocks; the machine is shared, so compare the ratios of one run.
"""

from __future__ import annotations

import argparse
import datetime
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

from fuzzynav import fpmath as fm

HERE = Path(__file__).parent


def _median_seconds(f, repeat: int = 15) -> float:
    f()  # warm-up (compiles)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


@njit(cache=True)
def _loop_libm(x, y, which):
    acc = 0.0
    for i in range(x.shape[0]):
        if which == 0:
            acc += math.sin(x[i])
        elif which == 1:
            acc += math.cos(x[i])
        elif which == 2:
            acc += math.atan2(y[i], x[i])
        elif which == 3:
            acc += math.hypot(x[i], y[i])
        else:
            acc += math.log(abs(y[i]) + 1.0)
    return acc


@njit(cache=True)
def _loop_fpmath(x, y, which):
    acc = 0.0
    for i in range(x.shape[0]):
        if which == 0:
            acc += fm.sin(x[i])
        elif which == 1:
            acc += fm.cos(x[i])
        elif which == 2:
            acc += fm.atan2(y[i], x[i])
        elif which == 3:
            acc += fm.hypot(x[i], y[i])
        else:
            acc += fm.log(abs(y[i]) + 1.0)
    return acc


def kernel_table(n: int = 200_000) -> list[str]:
    rng = np.random.default_rng(0)
    x = rng.uniform(-math.pi, math.pi, n)
    y = rng.uniform(-50, 50, n)
    rows = ["| function | libm (ns/call) | fpmath (ns/call) | ratio |", "|---|---|---|---|"]
    for which, name in enumerate(("sin", "cos", "atan2", "hypot", "log")):
        a = _median_seconds(lambda w=which: _loop_libm(x, y, w)) / n * 1e9
        b = _median_seconds(lambda w=which: _loop_fpmath(x, y, w)) / n * 1e9
        rows.append(f"| {name} | {a:.1f} | {b:.1f} | {b / a:.2f} |")
    return rows


def ufunc_table(n: int = 200_000) -> list[str]:
    rng = np.random.default_rng(1)
    x = rng.uniform(-math.pi, math.pi, n)
    y = rng.uniform(-50, 50, n)
    pairs = [
        ("sin", lambda: np.sin(x), lambda: fm.np_sin(x)),
        ("cos", lambda: np.cos(x), lambda: fm.np_cos(x)),
        ("arctan2", lambda: np.arctan2(y, x), lambda: fm.np_arctan2(y, x)),
        ("hypot", lambda: np.hypot(x, y), lambda: fm.np_hypot(x, y)),
        ("log", lambda: np.log(np.abs(y) + 1), lambda: fm.np_log(np.abs(y) + 1)),
    ]
    rows = ["| ufunc | numpy (ns/element) | fpmath (ns/element) | ratio |", "|---|---|---|---|"]
    for name, f, g in pairs:
        a = _median_seconds(f) / n * 1e9
        b = _median_seconds(g) / n * 1e9
        rows.append(f"| {name} | {a:.1f} | {b:.1f} | {b / a:.2f} |")
    return rows


def normal_table() -> list[str]:
    rng = np.random.default_rng(2)
    calls = 2000

    def numpy_way():
        for _ in range(calls):
            rng.standard_normal(16)

    def fpmath_way():
        for _ in range(calls):
            fm.standard_normal(rng, 16)

    a = _median_seconds(numpy_way, 7) / calls * 1e6
    b = _median_seconds(fpmath_way, 7) / calls * 1e6
    return [
        "| 16 normals per call (one robot's sensor noise) | µs/call | ratio |",
        "|---|---|---|",
        f"| `rng.standard_normal(16)` (ziggurat, libm tails) | {a:.2f} | 1 |",
        f"| `fpmath.standard_normal(rng, 16)` (Box-Muller) | {b:.2f} | {b / a:.2f} |",
    ]


_RUN = (
    "import sys, time, statistics\n"
    "from fuzzynav.io import load_config, load_scenario\n"
    "from fuzzynav.simulate import run\n"
    "s = load_scenario('paper-dynamic'); c = load_config(sys.argv[1])\n"
    "run(s, c, seed=3)\n"
    "t = []\n"
    "for _ in range(int(sys.argv[2])):\n"
    "    t0 = time.perf_counter(); run(s, c, seed=3); t.append(time.perf_counter() - t0)\n"
    "print(statistics.median(t))\n"
)


def _run_seconds(src: Path, config: str, repeat: int) -> float:
    env = {**os.environ, "PYTHONPATH": str(src)}
    out = subprocess.run(
        [sys.executable, "-c", _RUN, config, str(repeat)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return float(out.stdout.strip().splitlines()[-1])


def run_table(old_tree: Path | None, rounds: int = 3, repeat: int = 5) -> list[str]:
    here = HERE.parent / "src"
    trees = [("this checkout", here)] + ([("old", old_tree / "src")] if old_tree else [])
    rows = ["| tree | config | median run (ms) |", "|---|---|---|"]
    for config in ("default", "noisy"):
        best: dict[str, list[float]] = {name: [] for name, _ in trees}
        for _ in range(rounds):  # alternate the trees, so that load hits both alike
            for name, src in trees:
                best[name].append(_run_seconds(src, config, repeat))
        for name, _ in trees:
            rows.append(f"| {name} | {config} | {statistics.median(best[name]) * 1e3:.1f} |")
    return rows


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--append", action="store_true", help="append the tables to RESULTS.md")
    p.add_argument("--old-tree", type=Path, default=None, help="another checkout to compare")
    args = p.parse_args()
    cpu = next(
        (
            line.split(":", 1)[1].strip()
            for line in Path("/proc/cpuinfo").read_text().splitlines()
            if line.startswith("model name")
        ),
        platform.processor(),
    )
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    when = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    head = [
        f"## Portable math (benchmarks/portability.py), {when}",
        "",
        f"{platform.platform()}; {cpu}; {os.cpu_count()} cores; load average {load:.1f} "
        f"at the start; numpy {np.__version__}.",
        "",
    ]
    sections = [
        ("### Per call in a numba loop", kernel_table()),
        ("### Per element of a numpy call", ufunc_table()),
        ("### Gaussian variates", normal_table()),
        ("### Whole runs of `paper-dynamic` (subprocesses, alternated)", run_table(args.old_tree)),
    ]
    lines = head
    for title, rows in sections:
        lines += [title, "", *rows, ""]
    text = "\n".join(lines)
    print(text)
    if args.append:
        with (HERE / "RESULTS.md").open("a") as f:
            f.write("\n" + text)


if __name__ == "__main__":
    main()
