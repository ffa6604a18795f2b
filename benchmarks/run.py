"""fuzzynav performance benchmark: ``python benchmarks/run.py [--quick] [--only SECTIONS]``.

Prints tables of medians and ratios (all measured in this one run, side by side; the
pyfuzzylite and IR-SIM peers in worker subprocesses) and appends a dated section to
``benchmarks/RESULTS.md``. See ``benchmarks/README.md``.
"""

from __future__ import annotations

import argparse
import datetime as dt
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
    irsim_scene,
    peer_python,
    run_worker,
    simpful_decide,
    simpful_system,
    skfuzzy_decide,
    skfuzzy_simulation,
    system_spec,
)

from fuzzynav.fuzzy import evaluate, load_system  # noqa: E402

warnings.filterwarnings("ignore", category=DeprecationWarning)

SYSTEMS = ("oa_flc", "to_flc")
SCENARIOS = ("paper-no-obstacles", "paper-static", "paper-dynamic")

TARGETS = {
    "single": 1000.0,  # x faster than the fastest peer, per single decision
    "batch_us": 0.5,  # us per decision in a batch of 10,000
    "dynamic_s": 0.1,  # paper-dynamic wall time
    "irsim": 20.0,  # x IR-SIM's ticks per second on paper-dynamic
    "robot_ticks": 200_000.0,  # robot-ticks/s at N = 10,000
}
#: Sections of the harness, in the order they run (``--only`` picks some).
SECTIONS = ("fuzzy", "runs", "irsim", "scaling", "profile")
#: pyfuzzylite's Centroid resolution (midpoint rule points over the output universe);
#: 1000 is fuzzylite's own default.
FUZZYLITE_RESOLUTION = 1000
#: Largest max |Δ| to fuzzynav expected from that sampled centroid (measured: ~1e-5).
FUZZYLITE_TOLERANCE = 1e-3
#: Largest distance [units] expected between IR-SIM's moving obstacles and ours at the end.
IRSIM_MOVING_TOLERANCE = 1.0
IRSIM_SCENARIO = "paper-dynamic"
IRSIM_BEHAVIORS = ("dash", "rvo")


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

    # ~0.1 s of calls per figure: a block of 200 calls lasts only 0.5 ms, and on a shared
    # machine one slow stretch of a few ms moved the median of 15 such blocks 2x
    ours_single = per_call(lambda: evaluate(system, x1), 1000, 9 if quick else 41)
    sk_single = per_call(lambda: skfuzzy_decide(sk, system, row), 5, 5 if quick else 9)
    sp_single = per_call(lambda: simpful_decide(sp, system, row), 5, 5 if quick else 9)

    ours_batch = median_time(lambda: evaluate(system, batch), 9 if quick else 41) / n_batch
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
    fl = _bench_fuzzylite(system, quick, x1[0], batch, len(sub), g, ours_g)
    return {
        **fl,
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


def _bench_fuzzylite(
    system: Any,
    quick: bool,
    single: np.ndarray,
    batch: np.ndarray,
    loop_rows: int,
    grid: np.ndarray,
    ours_grid: np.ndarray,
) -> dict[str, Any]:
    """pyfuzzylite in its own venv (``peer_fuzzylite.py``): timings and max |Δ| vs ours.

    Keys start with ``fl_``; ``fl_error`` says why the peer is missing if it could not run.
    """
    job = {
        "system": system_spec(system),
        "single": single.tolist(),
        "batch": batch.tolist(),
        "loop_rows": loop_rows,
        "grid": grid.tolist(),
        "repeats": 5 if quick else 9,
        "block": 5,
        "vector_repeats": 1 if quick else 3,
        "resolution": FUZZYLITE_RESOLUTION,
    }
    try:
        r = run_worker(peer_python("fuzzylite"), HERE / "peer_fuzzylite.py", job)
    except (RuntimeError, OSError, subprocess.CalledProcessError) as e:
        print(f"  pyfuzzylite unavailable: {e}", file=sys.stderr)
        return {"fl_error": str(e)}
    loop_ours = evaluate(system, batch[:loop_rows])
    return {
        "fl_single": r["single_s"],
        "fl_batch": r["vector_s"],  # its own batch API: one vectorised process()
        "fl_loop": r["loop_s"],
        "fl_loop_rows": r["loop_rows"],
        "fl_err": float(np.abs(np.asarray(r["grid_out"]) - ours_grid).max()),
        "fl_loop_err": float(np.abs(np.asarray(r["loop_out"]) - loop_ours).max()),
        "fl_loop_vs_vector": r["loop_vs_vector"],
        "fl_version": r["pyfuzzylite"],
        "fl_numpy": r["numpy"],
        "fl_resolution": r["resolution"],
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


# -- 2b. peer simulator: IR-SIM --------------------------------------------------------------


def bench_irsim(quick: bool, runs: list[dict[str, Any]] | None) -> dict[str, Any]:
    """IR-SIM on the ``paper-dynamic`` scene for as many ticks as our run, vs ours.

    Ours is the ``paper-dynamic`` row of section 2 when it ran in this process, else it is
    measured here the same way (warm-up run, then the median of 5 (quick) or 9 runs of
    ``fuzzynav.simulate.run``; scenario loading, imports and file output excluded). IR-SIM
    runs in a subprocess (``peer_irsim.py``) with the same interpreter.
    """
    from fuzzynav.config import Config
    from fuzzynav.io import load_scenario
    from fuzzynav.motion import PolylineMotion
    from fuzzynav.sensors import SENSOR_BEARINGS_DEG
    from fuzzynav.simulate import run

    scenario = load_scenario(IRSIM_SCENARIO)
    config = Config()
    ours = next((r for r in runs or [] if r["scenario"] == IRSIM_SCENARIO), None)
    if ours is None:
        traj = run(scenario, config)  # warm-up
        wall = median_time(lambda: run(scenario, config), 5 if quick else 9, warmup=0)
        ours = {"ticks": len(traj.t), "wall": wall, "ticks_per_s": len(traj.t) / wall}
    ticks = int(ours["ticks"])
    job = irsim_scene(scenario, config, ticks)
    job["behaviors"] = list(IRSIM_BEHAVIORS)
    job["repeats"] = 1 if quick else 3
    out: dict[str, Any] = {"scenario": IRSIM_SCENARIO, "ours": ours, "ticks": ticks}
    try:
        r = run_worker(sys.executable, HERE / "peer_irsim.py", job)
    except RuntimeError as e:
        print(f"  IR-SIM unavailable: {e}", file=sys.stderr)
        out["error"] = str(e)
        return out
    # independent checks that it is the same scene: the moving obstacles' positions after
    # `ticks` steps against fuzzynav.motion, and the lidar layout against our bearings
    motion = PolylineMotion.from_specs(scenario.moving_obstacles, config.robot.v_max)
    expected = motion.positions(ticks * config.dt)
    ours_bearings = np.sort((SENSOR_BEARINGS_DEG + 180.0) % 360.0 - 180.0)
    radius = scenario.robots[0].radius
    for behavior in IRSIM_BEHAVIORS:
        b = r[behavior]
        b["ticks_per_s"] = 1.0 / b["tick_s"]
        b["ratio"] = ours["ticks_per_s"] / b["ticks_per_s"]
        b["moving_dev"] = float(np.linalg.norm(np.asarray(b["moving_xy"]) - expected, axis=1).max())
        lidar = b["lidar"]
        b["bearings_ok"] = lidar["beams"] == len(ours_bearings) and bool(
            np.allclose(lidar["bearings_deg"], ours_bearings, atol=1e-9)
        )
        b["range_ok"] = math.isclose(lidar["range_max"], config.sensors.range + radius)
        out[behavior] = b
    out["version"] = r["ir-sim"]
    print("  irsim: done", file=sys.stderr)
    return out


# -- 3. scaling ------------------------------------------------------------------------------


def bench_scaling(quick: bool) -> list[dict[str, Any]]:
    """Section 3: both scenes of ``benchmarks/scaling.py`` at N = 10 .. 10,000."""
    from scaling import bench_scaling as scaling_rows

    return scaling_rows(quick)


def bench_log_levels(quick: bool) -> list[dict[str, Any]]:
    """Section 3b: peak memory of each log level (``benchmarks/scaling.py``)."""
    from scaling import bench_log_levels as level_rows

    return level_rows(quick)


# -- profile -------------------------------------------------------------------------------


def profile_dynamic() -> str:
    """pyinstrument profile of three warmed-up paper-dynamic runs (the call tree)."""
    try:
        from pyinstrument import Profiler
    except ImportError:
        return "### Where the time goes\n\npyinstrument is not installed (bench extra).\n"
    from fuzzynav.io import load_scenario
    from fuzzynav.simulate import run

    scenario = load_scenario("paper-dynamic")
    run(scenario)
    prof = Profiler(interval=0.0002)
    prof.start()
    for _ in range(3):
        run(scenario)
    prof.stop()
    text = prof.output_text(unicode=False, color=False, show_all=False)
    tree = "\n".join(line for line in text.splitlines() if line.strip())
    (HERE / "profiles").mkdir(exist_ok=True)
    (HERE / "profiles" / "paper-dynamic-after.txt").write_text(text, encoding="utf-8")
    return (
        "### Where the time goes: pyinstrument, three warmed-up paper-dynamic runs\n\n"
        "(The profile of the code before the optimisation is "
        "`benchmarks/profiles/paper-dynamic-before.txt`.)\n\n```\n" + tree + "\n```\n"
    )


# -- report ----------------------------------------------------------------------------------


def table(header: list[str], body: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in body]
    return "\n".join(lines)


def _ratio(peer: float | None, ours: float) -> str:
    return "n/a" if peer is None else f"{peer / ours:,.0f}×"


def _peer_time(r: dict[str, Any], key: str) -> str:
    return "unavailable" if r.get(key) is None else fmt_time(r[key])


def report_fuzzy(fuzzy: list[dict]) -> str:
    out = ["### 1. Fuzzy decisions (ours vs peers, same run)\n"]
    body = []
    for r in fuzzy:
        for kind in ("single", "batch"):
            o, s, p, f = r[f"ours_{kind}"], r[f"sk_{kind}"], r[f"sp_{kind}"], r.get(f"fl_{kind}")
            peers = [x for x in (s, p, f) if x is not None]
            body.append(
                [
                    r["system"],
                    "single decision" if kind == "single" else "per decision, batch 10,000",
                    fmt_time(o),
                    fmt_time(s),
                    fmt_time(p),
                    _peer_time(r, f"fl_{kind}"),
                    _ratio(s, o),
                    _ratio(p, o),
                    _ratio(f, o),
                    _ratio(min(peers), o),
                ]
            )
    header = ["system", "measure", "fuzzynav", "scikit-fuzzy", "simpful", "pyfuzzylite"]
    header += ["skfuzzy/ours", "simpful/ours", "fuzzylite/ours", "fastest peer/ours"]
    out.append(table(header, body))
    nsub = fuzzy[0]["peer_batch_rows"]
    out.append(
        f"\nBatch: fuzzynav evaluates all 10,000 rows in one `evaluate` call. scikit-fuzzy "
        f"and simpful loop one row at a time over the first {nsub} rows of the same batch "
        "(a full 10,000-row loop would take minutes), time / rows. pyfuzzylite (8.x) has a "
        "batch API -- numpy arrays as input values, one `process()` -- so its batch figure "
        "is one call on all 10,000 rows, / 10,000"
        + ("; looping one row at a time instead it costs:\n" if "fl_loop" in fuzzy[0] else ".\n")
    )
    body = [
        [
            r["system"],
            fmt_time(r["fl_loop"]),
            str(r["fl_loop_rows"]),
            f"{r['fl_loop_vs_vector']:.1e}",
        ]
        for r in fuzzy
        if "fl_loop" in r
    ]
    if body:
        out.append(
            table(
                ["system", "pyfuzzylite per decision, looped", "rows", "max |looped - batch|"],
                body,
            )
            + "\n"
        )
    body = [
        [
            r["system"],
            f"{r['sk_err']:.2e} ({r['sk_grid']})",
            f"{r['sp_err']:.2e} ({r['sp_grid']})",
            f"{r['fl_err']:.2e} ({r['sk_grid']})" if "fl_err" in r else "unavailable",
        ]
        for r in fuzzy
    ]
    out.append(
        table(
            [
                "system",
                "max |Δ| scikit-fuzzy (grid)",
                "max |Δ| simpful (grid)",
                "max |Δ| pyfuzzylite (grid)",
            ],
            body,
        )
    )
    steps = ", ".join(f"{k} {v}" for k, v in SK_STEP.items())
    fl = next((r for r in fuzzy if "fl_version" in r), None)
    fl_note = (
        f"pyfuzzylite {fl['fl_version']} (own venv, numpy {fl['fl_numpy']}) takes a "
        f"midpoint-rule centroid with resolution {fl['fl_resolution']} over the output "
        "universe and is evaluated on the same grid as scikit-fuzzy, batch path. "
        if fl
        else "pyfuzzylite could not run: " + fuzzy[0].get("fl_error", "?") + ". "
    )
    bad = [r["system"] for r in fuzzy if r.get("fl_err", 0.0) > FUZZYLITE_TOLERANCE]
    if bad:
        out.append(
            f"\n**Warning:** pyfuzzylite differs from fuzzynav by more than "
            f"{FUZZYLITE_TOLERANCE:g} on {', '.join(bad)}: its engine is not the same "
            "controller (see `peer_fuzzylite.build_engine`).\n"
        )
    out.append(
        f"\nscikit-fuzzy samples its universes (input steps {steps}; outputs step "
        f"{SK_OUT_STEP}, 4001 points) and its grid uses its vectorised path; simpful "
        "defuzzifies by its own sampled centroid (1000 subdivisions) and is evaluated row by "
        f"row on a coarser grid. {fl_note}fuzzynav's centroid is exact (closed form).\n"
    )
    return "\n".join(out)


def report_runs(runs: list[dict]) -> str:
    out = ["### 2. Whole runs (medians; import and warm-up excluded)\n"]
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
    return "\n".join(out) + "\n"


def report_irsim(ir: dict[str, Any]) -> str:
    out = [f"### 2b. Peer simulator: IR-SIM on `{ir['scenario']}` ({ir['ticks']} ticks)\n"]
    ours = ir["ours"]
    body = [
        [
            "fuzzynav",
            "paper navigator (OA-FLC + TO-FLC)",
            fmt_time(ours["wall"]),
            f"{ours['ticks_per_s']:,.0f}",
            "",
            "",
        ]
    ]
    if "error" in ir:
        body.append(["IR-SIM", "unavailable", ir["error"], "", "", ""])
    else:
        for behavior in IRSIM_BEHAVIORS:
            b = ir[behavior]
            body.append(
                [
                    f"IR-SIM {ir['version']}",
                    behavior,
                    fmt_time(b["tick_s"] * ir["ticks"]),
                    f"{b['ticks_per_s']:,.0f}",
                    f"{b['ratio']:,.1f}×",
                    ", ".join("arrived" if a else "not arrived" for a in b["arrived"]),
                ]
            )
    out.append(
        table(["simulator", "behaviour", "wall", "ticks/s", "ours/IR-SIM", "robots at end"], body)
    )
    if "error" not in ir:
        b0 = ir[IRSIM_BEHAVIORS[0]]
        dev = max(ir[b]["moving_dev"] for b in IRSIM_BEHAVIORS)
        same = all(ir[b]["bearings_ok"] and ir[b]["range_ok"] for b in IRSIM_BEHAVIORS)
        if not same or dev > IRSIM_MOVING_TOLERANCE:
            out.append(
                "\n**Warning:** the IR-SIM scene is not ours (lidar layout or moving "
                f"obstacles more than {IRSIM_MOVING_TOLERANCE:g} unit off); see "
                "`peer_irsim.world_dict`.\n"
            )
        out.append(
            f"\nSame scene, checked: IR-SIM's lidar has {b0['lidar']['beams']} beams at our "
            f"bearings with range_max {b0['lidar']['range_max']:g} = our range from the "
            f"surface + the robot's radius ({'yes' if same else 'NO'}); after the run its "
            f"moving obstacles are within {dev:.2f} units of where `fuzzynav.motion` puts "
            "them (IR-SIM's `dash` to each vertex within a threshold of 0.6 step). IR-SIM: "
            "headless, 3 diff-drive robots (vel/accel limits of our wheels), static and "
            "moving disks, `collision_mode: unobstructed` (collisions detected, nobody "
            "freezes); median over fresh environments, construction excluded. Ours: "
            "`fuzzynav.simulate.run`, median, import and file output excluded."
        )
    return "\n".join(out) + "\n"


def report_scaling(scaling: list[dict]) -> str:
    out = [
        "### 3. Scaling (one subprocess per run, outcomes-only log; `benchmarks/scaling.py`)\n\n"
        "`circle`: antipodal swap, robots ~12.6 units apart along the circle, N/10 static "
        "disks inside. `random`: one robot per 40×40 units swapping places, N/4 static "
        "disks.\n"
    ]
    body = [
        [
            r["scene"],
            f"{r['n']:,}",
            str(r["ticks"]),
            fmt_time(r["wall"]),
            f"{r['ticks_per_s']:,.1f}",
            f"{r['robot_ticks_per_s']:,.0f}",
            f"{r['us_per_robot_tick']:.2f}",
            f"{(r['maxrss_kib'] - r['maxrss_before_kib']) / 1024:.1f} MiB",
        ]
        for r in scaling
    ]
    out.append(
        table(
            [
                "scene",
                "N",
                "ticks",
                "wall",
                "ticks/s",
                "robot-ticks/s",
                "µs/robot-tick",
                "RSS growth",
            ],
            body,
        )
    )
    out.append(
        "\nRSS growth: the subprocess's peak RSS minus its peak after imports and a warm-up "
        "run (what the run itself added).\n"
    )
    return "\n".join(out)


def report_log_levels(levels: list[dict]) -> str:
    names = {1: "every tick", 10: "every 10 ticks", 0: "outcomes only"}
    body = [
        [
            names.get(r["log_every"], f"every {r['log_every']}"),
            f"{r['n']:,}",
            str(r["ticks"]),
            str(r["rows"]),
            f"{r['log_bytes'] / 2**20:,.1f} MiB",
            f"{(r['maxrss_kib'] - r['maxrss_before_kib']) / 1024:,.0f} MiB",
            fmt_time(r["wall"]),
        ]
        for r in levels
    ]
    return (
        "### 3b. Log levels (`random` scene, `simulate.run(log_every=...)`)\n\n"
        + table(["level", "N", "ticks", "rows", "log arrays", "RSS growth", "wall"], body)
        + "\n"
    )


def _status(ok: bool, miss: str) -> str:
    return "met" if ok else f"not met: {miss}"


def report_targets(
    fuzzy: list[dict] | None,
    runs: list[dict] | None,
    irsim: dict[str, Any] | None,
    scaling: list[dict] | None,
) -> str:
    """The issue's targets, for the sections that ran."""
    body = []
    if fuzzy:

        def fastest(r: dict[str, Any]) -> float:
            return min(x for x in (r["sk_single"], r["sp_single"], r.get("fl_single")) if x)

        fastest_ratio = min(fastest(r) / r["ours_single"] for r in fuzzy)
        missing = "" if all("fl_single" in r for r in fuzzy) else ", pyfuzzylite missing"
        worst_batch = max(r["ours_batch"] for r in fuzzy) * 1e6
        body.append(
            [
                "≥1000× the fastest peer per single decision",
                f"{fastest_ratio:,.0f}× (worst system{missing})",
                _status(
                    fastest_ratio >= TARGETS["single"],
                    f"{TARGETS['single'] / fastest_ratio:.1f}× short",
                ),
            ]
        )
        body.append(
            [
                "≤0.5 µs per decision in a batch of 10,000",
                f"{worst_batch:.2f} µs (worst system)",
                _status(
                    worst_batch <= TARGETS["batch_us"],
                    f"{worst_batch / TARGETS['batch_us']:.1f}× too slow",
                ),
            ]
        )
    if runs:
        dyn = next(r["wall"] for r in runs if r["scenario"] == "paper-dynamic")
        body.append(
            [
                "paper-dynamic < 0.1 s wall",
                fmt_time(dyn),
                _status(dyn < TARGETS["dynamic_s"], f"{dyn / TARGETS['dynamic_s']:.1f}× too slow"),
            ]
        )
    if irsim and "error" not in irsim:
        # the fastest IR-SIM behaviour is the one to beat
        best = min(IRSIM_BEHAVIORS, key=lambda b: irsim[b]["ratio"])
        ratio = irsim[best]["ratio"]
        body.append(
            [
                "≥20× IR-SIM's ticks/s on paper-dynamic",
                f"{ratio:,.1f}× (vs IR-SIM `{best}`, its fastest here)",
                _status(ratio >= TARGETS["irsim"], f"{TARGETS['irsim'] / ratio:.1f}× short"),
            ]
        )
    elif irsim:
        body.append(["≥20× IR-SIM's ticks/s on paper-dynamic", "IR-SIM unavailable", "unknown"])
    if scaling:
        big = [r for r in scaling if r["n"] == 10_000]
        if big:
            worst = min(big, key=lambda r: r["robot_ticks_per_s"])
            rt = worst["robot_ticks_per_s"]
            body.append(
                [
                    "≥200,000 robot-ticks/s at N=10,000",
                    f"{rt:,.0f} (`{worst['scene']}`, the slower scene)",
                    _status(
                        rt >= TARGETS["robot_ticks"],
                        f"{TARGETS['robot_ticks'] / rt:.1f}× too slow",
                    ),
                ]
            )
        else:
            body.append(["≥200,000 robot-ticks/s at N=10,000", "not measured (--quick)", ""])
    return "### Targets of the issue\n\n" + table(["target", "now", "status"], body)


def report(
    fuzzy: list[dict] | None,
    runs: list[dict] | None,
    scaling: list[dict] | None,
    quick: bool,
    irsim: dict[str, Any] | None = None,
    levels: list[dict] | None = None,
) -> str:
    """The markdown tables of the sections that ran (None = not run), then the targets."""
    out = []
    if fuzzy:
        out.append(report_fuzzy(fuzzy))
    if runs:
        out.append(report_runs(runs))
    if irsim:
        out.append(report_irsim(irsim))
    if scaling:
        out.append(report_scaling(scaling))
    if levels:
        out.append(report_log_levels(levels))
    out.append(report_targets(fuzzy, runs, irsim, scaling))
    if quick:
        out.append("\n(--quick mode: fewer repeats, smaller grids, N ≤ 100.)")
    return "\n".join(out) + "\n"


def parse_only(text: str) -> tuple[str, ...]:
    """``--only``: comma-separated section names (see :data:`SECTIONS`)."""
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    bad = [n for n in names if n not in SECTIONS]
    if bad or not names:
        raise argparse.ArgumentTypeError(
            f"unknown section(s) {', '.join(bad) or '(none)'}; choose from {', '.join(SECTIONS)}"
        )
    return names


EPILOG = """\
sections (all by default, in this order):
  fuzzy    OA-FLC and TO-FLC: fuzzynav vs scikit-fuzzy, simpful (this process) and
           pyfuzzylite (benchmarks/.venvs/fuzzylite, made once: it pins numpy < 2)
  runs     whole runs of the three paper scenarios
  irsim    paper-dynamic in IR-SIM (pip install ir-sim; part of the bench extra) vs ours
  scaling  N = 10 .. 10,000 robots (two scenes) and the log levels' memory,
           one subprocess per run (benchmarks/scaling.py)
  profile  pyinstrument profile of paper-dynamic (also written to benchmarks/profiles/)

examples:
  python benchmarks/run.py                     # everything; appends to RESULTS.md
  python benchmarks/run.py --quick --no-append
  python benchmarks/run.py --only fuzzy,irsim --no-append
"""


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--quick", action="store_true", help="fewer repeats, N=10 and 100 only")
    ap.add_argument(
        "--only",
        type=parse_only,
        default=SECTIONS,
        metavar="SECTIONS",
        help=f"comma-separated sections to run: {','.join(SECTIONS)} (default: all)",
    )
    ap.add_argument(
        "--results", type=Path, default=HERE / "RESULTS.md", help="markdown file to append to"
    )
    ap.add_argument("--no-append", action="store_true", help="print only")
    args = ap.parse_args(argv)
    only = set(args.only)
    t0 = time.perf_counter()
    fuzzy = bench_fuzzy(args.quick) if "fuzzy" in only else None
    runs = bench_runs(args.quick) if "runs" in only else None
    irsim = bench_irsim(args.quick, runs) if "irsim" in only else None
    scaling = bench_scaling(args.quick) if "scaling" in only else None
    levels = bench_log_levels(args.quick) if "scaling" in only else None
    body = report(fuzzy, runs, scaling, args.quick, irsim, levels)
    if "profile" in only:
        body += "\n" + profile_dynamic()
    print(body)
    if not args.no_append:
        info = machine()
        for r in fuzzy or []:
            if "fl_version" in r:
                info["pyfuzzylite"] = f"{r['fl_version']} (own venv, numpy {r['fl_numpy']})"
        if irsim and "version" in irsim:
            info["ir-sim"] = irsim["version"]
        stamp = dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
        what = "" if only == set(SECTIONS) else f" (--only {','.join(args.only)})"
        head = [f"## {stamp}{' (--quick)' if args.quick else ''}{what}\n"]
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
