"""Cold and warm start of ``fuzzynav run paper-dynamic``: from process start to exit.

- **cold**: an empty numba cache (a new ``NUMBA_CACHE_DIR``; with it set, numba neither
  reads nor writes the ``__pycache__`` beside the sources), so every kernel is compiled;
- **warm**: the same command again, with the cache the cold run filled;
- **import**: ``python -c "import fuzzynav.simulate"`` with that cache.

Each is a fresh ``python -m fuzzynav.cli run paper-dynamic --out TMP --quiet`` process;
wall time, and CPU time (user + sys of the process and of its children, so a compile
subprocess counts) and the 1-minute load average just before it. Several source trees
can be compared in one sitting (``--src before=/tmp/old/src --src after=src``); their
measurements are interleaved, so a change in the machine's load hits them alike.

``--breakdown`` also compiles each kernel of :data:`fuzzynav.jit.KERNELS` alone, one after
the other in one process with an empty cache, and prints its wall and CPU time (the numba
functions a kernel shares with an earlier one, e.g. ``np.full``, count for the earlier).

Usage::

    python benchmarks/cold_start.py                       # this checkout, 3 repetitions
    python benchmarks/cold_start.py --src before=/tmp/main/src --src after=src --reps 3
    python benchmarks/cold_start.py --breakdown --reps 0  # only the per-kernel table
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

BREAKDOWN = """
import json, sys, time
t0, c0 = time.perf_counter(), time.process_time()
from fuzzynav import jit
for name in jit.KERNELS:
    jit.KERNELS[name].dispatcher()
t1, c1 = time.perf_counter(), time.process_time()
rows = [("import numba and the kernel modules", t1 - t0, c1 - c0)]
for name, k in jit.KERNELS.items():
    t, c = time.perf_counter(), time.process_time()
    k.dispatcher().compile(k.signature())
    rows.append((name, time.perf_counter() - t, time.process_time() - c))
print(json.dumps(rows))
"""


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _timed(cmd: list[str], env: dict[str, str]) -> tuple[float, float, float]:
    """(wall s, CPU s, load average before) of one process run to its end."""
    load = os.getloadavg()[0]
    c = _cpu()
    t = time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if proc.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr}")
    return wall, _cpu() - c, load


def _env(src: str, cache: str) -> dict[str, str]:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=src)
    env.pop("FUZZYNAV_JIT_WORKERS", None)
    return env


def measure(trees: dict[str, str], reps: int) -> dict[str, dict[str, list]]:
    """{label: {"cold"|"warm"|"import": [(wall, cpu, load), ...]}}, interleaved."""
    res: dict[str, dict[str, list]] = {k: {"cold": [], "warm": [], "import": []} for k in trees}
    for rep in range(reps):
        for label, src in trees.items():
            cache = tempfile.mkdtemp(prefix="fuzzynav-cold-")
            out = tempfile.mkdtemp(prefix="fuzzynav-run-")
            env = _env(src, cache)
            run = [sys.executable, "-m", "fuzzynav.cli", "run", "paper-dynamic", "--quiet"]
            try:
                for kind, cmd in (  # a new --out folder each time: no --overwrite needed
                    ("cold", [*run, "--out", os.path.join(out, "cold")]),
                    ("warm", [*run, "--out", os.path.join(out, "warm")]),
                    ("import", [sys.executable, "-c", "import fuzzynav.simulate"]),
                ):
                    m = _timed(cmd, env)
                    res[label][kind].append(m)
                    print(
                        f"rep {rep + 1} {label:>8} {kind:>6}: {m[0]:6.2f} s wall,"
                        f" {m[1]:6.2f} s CPU, load {m[2]:.2f}",
                        file=sys.stderr,
                        flush=True,
                    )
            finally:
                shutil.rmtree(cache, ignore_errors=True)
                shutil.rmtree(out, ignore_errors=True)
    return res


def breakdown(src: str) -> list[tuple[str, float, float]]:
    import json

    cache = tempfile.mkdtemp(prefix="fuzzynav-cold-")
    try:
        load = os.getloadavg()[0]
        out = subprocess.run(
            [sys.executable, "-c", BREAKDOWN],
            env=_env(src, cache),
            capture_output=True,
            text=True,
            check=True,
        ).stdout
    finally:
        shutil.rmtree(cache, ignore_errors=True)
    rows = json.loads(out.splitlines()[-1])
    print(f"\nPer-kernel compile, one process, empty cache (load before: {load:.2f}):\n")
    print("| kernel | wall | CPU |\n|---|---|---|")
    for name, wall, cpu in rows:
        print(f"| {name} | {wall:.2f} s | {cpu:.2f} s |")
    total = sum(r[1] for r in rows[1:]), sum(r[2] for r in rows[1:])
    print(f"| all kernels | {total[0]:.2f} s | {total[1]:.2f} s |")
    return rows


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "--src",
        action="append",
        default=[],
        metavar="LABEL=DIR",
        help="a source tree to measure (its src folder); repeatable",
    )
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--breakdown", action="store_true", help="also time each kernel's compile")
    args = ap.parse_args()
    trees = dict(s.split("=", 1) for s in args.src) or {"this": str(ROOT / "src")}
    trees = {k: str(Path(v).resolve()) for k, v in trees.items()}

    import numba

    print(
        f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {_cpu_model()},"
        f" {os.cpu_count()} CPUs, Python {platform.python_version()}, numba {numba.__version__}"
    )
    res = measure(trees, args.reps)
    if args.reps:
        print("\n| tree | what | wall (each run) | CPU (each run) | load before (each run) |")
        print("|---|---|---|---|---|")
        for label, kinds in res.items():
            for kind, ms in kinds.items():
                walls = ", ".join(f"{m[0]:.1f}" for m in ms)
                cpus = ", ".join(f"{m[1]:.1f}" for m in ms)
                loads = ", ".join(f"{m[2]:.1f}" for m in ms)
                print(f"| {label} | {kind} | {walls} s | {cpus} s | {loads} |")
    if args.breakdown:
        breakdown(list(trees.values())[-1])
    return 0


if __name__ == "__main__":
    sys.exit(main())
