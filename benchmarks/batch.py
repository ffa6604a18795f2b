"""Batched worlds: evaluations per second of one ``run()`` per world against ``run_batch``.

One *evaluation* is one run of a world to its end. The worlds are the ``random`` family
(4 robots, 8 static disks, the arena's walls; seeds 1000, 1001, ...) with a time limit of
100 s = 1,000 ticks at the default dt (a world ends earlier when all its robots have
arrived or collided: the table gives the mean ticks per world), the paper's navigator
(``fuzzy``), default config. Measured side by side in one process, in this order:

- ``run()``: :func:`fuzzynav.simulate.run` once per world, for the first
  ``--single-worlds`` worlds (default 20; the rate does not depend on how many);
- ``run_batch``: :func:`fuzzynav.sim.run_batch` over W = 1, 10, 100, 1000 worlds at once,
  one process;
- ``run_batch``, 1 process, in chunks: W > ``--chunk`` (default 100) worlds as
  consecutive batches of ``--chunk`` (smaller arrays stay in cache);
- ``run_batch``, 2 processes: the W worlds split in parts (two, or more so that none
  exceeds ``--chunk``), each a ``run_batch`` in a worker of a ``multiprocessing`` pool
  (spawned and warmed up before the clock starts; the start-up is reported apart),
  trajectories sent back to the parent.

With ``--old-tree DIR`` (a checkout of the code before batching, e.g. a ``git worktree`` of
a283f0b), the first row is that code's ``run()`` per world on the same worlds, in a child
process with ``DIR/src`` first on its path (its start-up not timed): today's code beside the
new in one run, as the issue asks.

Besides the wall-clock rate, each row gives evaluations per CPU-second (``process_time``
of the process, or the sum over the workers; the workers generate their scenarios before
their clock starts): on a machine shared with other jobs the wall-clock rate of 2
processes says little, and ``2 x`` the CPU rate is what 2 idle cores could give at most.
Every measurement logs outcomes only (``log_every = 0``, what an evaluation needs) unless
``--log-every`` says otherwise. The batched worlds are checked equal (``==``) to the
single runs of the same worlds. The kernels are compiled (and cached) by a warm-up first.

Usage: ``python benchmarks/batch.py [--sizes 1,10,100,1000] [--single-worlds 20]
[--workers 2] [--chunk 100] [--log-every 0] [--old-tree DIR] [--append]`` (``--append``
adds the table to ``benchmarks/RESULTS.md``).
"""

from __future__ import annotations

import argparse
import datetime
import multiprocessing as mp
import os
import platform
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def _scenarios(n: int, first: int = 1000) -> list:
    from fuzzynav.families import generate

    return [
        generate("random", first + i).model_copy(update={"time_limit": 100.0}) for i in range(n)
    ]


def _chunk(args: tuple[int, int, int]) -> tuple[list, float]:
    """A worker's share: worlds ``first .. first + n - 1``, as one run_batch; and the CPU
    seconds it took (scenarios generated before the clock)."""
    from fuzzynav.sim import run_batch

    first, n, log_every = args
    scenarios = _scenarios(n, first)
    c0 = time.process_time()
    out = run_batch(scenarios, log_every=log_every)
    return out, time.process_time() - c0


_OLD_CHILD = """
import json, sys, time
sys.path.insert(0, sys.argv[1])
from fuzzynav.families import generate
from fuzzynav.simulate import run
n, le = int(sys.argv[2]), int(sys.argv[3])
worlds = [generate("random", 1000 + i).model_copy(update={"time_limit": 100.0}) for i in range(n)]
run(worlds[0], log_every=le)
t0, c0 = time.perf_counter(), time.process_time()
out = [run(s, log_every=le) for s in worlds]
wall, cpu = time.perf_counter() - t0, time.process_time() - c0
ticks = sum(round(t.t[-1] / 0.1) for t in out) / n
print(json.dumps([wall, cpu, ticks, sys.modules["fuzzynav"].__file__]))
"""


def _old_tree(tree: Path, n: int, log_every: int) -> tuple[float, float, float]:
    """``run()`` per world of the code in ``tree``: (wall, CPU seconds, mean ticks)."""
    import json
    import subprocess
    import sys

    src = str((tree / "src").resolve())
    env = {**os.environ, "PYTHONPATH": src}
    res = subprocess.run(
        [sys.executable, "-c", _OLD_CHILD, src, str(n), str(log_every)],
        capture_output=True, text=True, env=env, check=True,
    )  # fmt: skip
    wall, cpu, ticks, where = json.loads(res.stdout.strip().splitlines()[-1])
    if not where.startswith(src):
        raise SystemExit(f"the old tree's child imported {where}, not {src}")
    return wall, cpu, ticks


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1,10,100,1000")
    ap.add_argument("--single-worlds", type=int, default=20)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--log-every", type=int, default=0)
    ap.add_argument("--chunk", type=int, default=100)
    ap.add_argument("--old-tree", type=Path, default=None)
    ap.add_argument("--append", action="store_true")
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]

    from fuzzynav.sim import run_batch
    from fuzzynav.simulate import run

    le = args.log_every
    worlds = _scenarios(max([*sizes, args.single_worlds]))
    run_batch(worlds[:2], log_every=le)  # compile / load the kernels
    run(worlds[0], log_every=le)
    load = os.getloadavg()
    rows: list[tuple[str, int, float, float, float, float]] = []

    n1 = args.single_worlds
    if args.old_tree is not None:
        wall, cpu, ticks = _old_tree(args.old_tree, n1, le)
        rows.append(("run() per world, old tree", n1, wall, n1 / wall, n1 / cpu, ticks))
        print(rows[-1], flush=True)
    t0, c0 = time.perf_counter(), time.process_time()
    singles = [run(s, log_every=le) for s in worlds[: args.single_worlds]]
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    ticks = float(np.mean([round(t.t[-1] / 0.1) for t in singles]))
    rows.append(("run() per world", n1, wall, n1 / wall, n1 / cpu, ticks))

    same = True
    for w in sizes:
        t0, c0 = time.perf_counter(), time.process_time()
        out = run_batch(worlds[:w], log_every=le)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        ticks = float(np.mean([round(t.t[-1] / 0.1) for t in out]))
        rows.append(("run_batch, 1 process", w, wall, w / wall, w / cpu, ticks))
        same &= all(a == b for a, b in zip(out, singles, strict=False))
        print(rows[-1], flush=True)
    ch = args.chunk
    for w in sizes:
        if w <= ch:
            continue
        t0, c0 = time.perf_counter(), time.process_time()
        out = [
            t for i in range(0, w, ch) for t in run_batch(worlds[i : min(w, i + ch)], log_every=le)
        ]
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        ticks = float(np.mean([round(t.t[-1] / 0.1) for t in out]))
        rows.append((f"run_batch, 1 process, chunks of {ch}", w, wall, w / wall, w / cpu, ticks))
        same &= all(a == b for a, b in zip(out, singles, strict=False))
        print(rows[-1], flush=True)

    startup = float("nan")
    if args.workers > 1:
        ctx = mp.get_context("spawn")
        t0 = time.perf_counter()
        with ctx.Pool(args.workers) as pool:
            pool.map(_chunk, [(1000, 1, le)] * args.workers)  # import and load the kernels
            startup = time.perf_counter() - t0
            for w in sizes:
                if w < args.workers:
                    continue
                # at least one part per worker, none larger than --chunk
                parts = np.array_split(np.arange(w), max(args.workers, -(-w // ch)))
                jobs = [(1000 + int(p[0]), len(p), le) for p in parts]
                t0 = time.perf_counter()
                results = pool.map(_chunk, jobs)
                wall = time.perf_counter() - t0
                out = [t for part, _ in results for t in part]
                cpu = sum(c for _, c in results)
                ticks = float(np.mean([round(t.t[-1] / 0.1) for t in out]))
                how = f"run_batch, {args.workers} processes, {len(jobs)} parts"
                rows.append((how, w, wall, w / wall, w / cpu, ticks))
                same &= all(a == b for a, b in zip(out, singles, strict=False))
                print(rows[-1], flush=True)

    now = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        f"## Batched worlds: evaluations per second ({now})",
        "",
        f"Machine: {_cpu()}, {os.cpu_count()} cores, {platform.platform()}; load average "
        f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f} at the start (other jobs were running).",
        "",
        f"`python benchmarks/batch.py --sizes {args.sizes} --single-worlds "
        f"{args.single_worlds} --workers {args.workers} --chunk {ch} --log-every {le}"
        + (f" --old-tree {args.old_tree}" if args.old_tree else "")
        + "`: "
        "`random` "
        "family (4 robots, 8 disks, walls), time limit 1,000 ticks, `fuzzy`, default "
        f"config, log_every {le}.",
        "",
        "| method | worlds | wall [s] | evaluations/s | evaluations per CPU-s | mean ticks "
        "per world |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    lines += [f"| {m} | {w} | {t:.2f} | {r:.1f} | {c:.1f} | {k:.0f} |" for m, w, t, r, c, k in rows]
    lines += [
        "",
        f"Pool start-up (spawn, import, load the kernels), not in the walls: {startup:.1f} s. "
        f"Batched worlds equal to their single runs (`==`): {'yes' if same else 'NO'}.",
        "",
    ]
    text = "\n".join(lines)
    print(text)
    if args.append:
        with open(HERE / "RESULTS.md", "a") as f:
            f.write("\n" + text)


if __name__ == "__main__":
    main()
