"""A run directory: the full log as Parquet, metrics as JSON, the inputs as run.

Layout of a run directory::

    log.parquet        one row per (tick, robot): poses, wheels, readings, R, Phi, branch, ...
    obstacles.parquet  one row per (tick, moving obstacle): centre
    metrics.json       per-robot outcomes and metrics (SPEC §10) and the events (strict JSON:
                       a non-finite number, NaN or ±infinity, is written as null)
    scenario.yaml      the scenario as run
    config.yaml        the configuration as run
    paths.png, wheels.png   the paper's figures (written by the CLI)

Every file is written to a temporary name in the same directory and renamed
into place, so an interrupted run never leaves a half-written file under its
final name.
"""

from __future__ import annotations

import contextlib
import json
import os
import stat
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from fuzzynav.errors import InputError
from fuzzynav.sensors import N_SENSORS
from fuzzynav.trajectory import BRANCHES, SPECIAL_SITUATIONS, Event, Trajectory

LOG_FILE = "log.parquet"
OBSTACLES_FILE = "obstacles.parquet"
METRICS_FILE = "metrics.json"
SCENARIO_FILE = "scenario.yaml"
CONFIG_FILE = "config.yaml"

_SENSOR_COLUMNS = [f"s{i}" for i in range(N_SENSORS)]


def _file_mode(path: Path) -> int:
    """The mode of ``path`` if it exists, else what a plain ``open()`` would give it."""
    try:
        return stat.S_IMODE(path.stat().st_mode)
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


@contextlib.contextmanager
def _replacing(path: Path) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; on success rename it to ``path``.

    On an exception (or interruption) the temporary file is removed and ``path`` is
    left as it was. A replaced file keeps its permissions; a new one gets those a plain
    ``open()`` would give (``mkstemp``'s private 0600 is not kept).
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, _file_mode(path))
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def atomic_open(path: Path, mode: str = "w") -> Iterator[IO[Any]]:
    """Open a temporary file next to ``path``; on success rename it to ``path``.

    An interrupted write leaves ``path`` as it was (see :func:`_replacing`).
    """
    with _replacing(path) as tmp, open(tmp, mode) as fh:
        yield fh
        fh.flush()
        os.fsync(fh.fileno())


def atomic_write(path: Path, writer: Callable[[Path], None]) -> None:
    """Call ``writer(tmp_path)`` and rename the result to ``path`` atomically."""
    with _replacing(path) as tmp:
        writer(tmp)


def trajectory_table(traj: Trajectory) -> pa.Table:
    """The per-tick log as a long Arrow table, one row per (tick, robot)."""
    t_rows, n = traj.branch.shape
    tick = np.repeat(np.arange(t_rows, dtype=np.int32), n)
    robot = np.tile(np.arange(n, dtype=np.int32), t_rows)

    def flat(a: np.ndarray) -> np.ndarray:
        return a.reshape(t_rows * n, *a.shape[2:])

    cols: dict[str, Any] = {
        "tick": tick,
        "t": np.repeat(traj.t, n),
        "robot": pa.DictionaryArray.from_arrays(robot, pa.array(traj.robot_names)),
    }
    pose, odom, wheels, cmd = (flat(a) for a in (traj.pose, traj.odom, traj.wheels, traj.command))
    cols |= {"x": pose[:, 0], "y": pose[:, 1], "theta": pose[:, 2]}
    cols |= {"x_odom": odom[:, 0], "y_odom": odom[:, 1], "theta_odom": odom[:, 2]}
    cols |= {"v_left": wheels[:, 0], "v_right": wheels[:, 1]}
    cols |= {"cmd_left": cmd[:, 0], "cmd_right": cmd[:, 1]}
    readings = flat(traj.readings)
    cols |= {name: readings[:, i] for i, name in enumerate(_SENSOR_COLUMNS)}
    for name in ("R", "Phi", "phi", "Psi", "D", "clearance"):
        cols[name] = flat(getattr(traj, name))
    cols["branch"] = pa.DictionaryArray.from_arrays(
        flat(traj.branch).astype(np.int32), pa.array(BRANCHES)
    )
    cols["special"] = pa.DictionaryArray.from_arrays(
        flat(traj.special).astype(np.int32), pa.array(SPECIAL_SITUATIONS)
    )
    return pa.table(cols)


def _obstacle_table(traj: Trajectory) -> pa.Table:
    t_rows, m = traj.obstacles.shape[:2]
    names = traj.obstacle_names
    idx = np.tile(np.arange(m, dtype=np.int32), t_rows)
    return pa.table(
        {
            "tick": np.repeat(np.arange(t_rows, dtype=np.int32), m),
            "t": np.repeat(traj.t, m),
            "obstacle": pa.DictionaryArray.from_arrays(idx, pa.array(names, type=pa.string())),
            "x": traj.obstacles[:, :, 0].reshape(-1),
            "y": traj.obstacles[:, :, 1].reshape(-1),
        }
    )


def _events_json(traj: Trajectory) -> list[dict[str, Any]]:
    return [e.__dict__.copy() for e in traj.events]


def _json_default(o: Any) -> Any:
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def save_run(traj: Trajectory, out_dir: Path) -> dict[str, Path]:
    """Write the run directory (see module docstring) and return the paths written."""
    from fuzzynav.io import dump_config, dump_scenario, json_safe

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {
        "log": out / LOG_FILE,
        "obstacles": out / OBSTACLES_FILE,
        "metrics": out / METRICS_FILE,
        "scenario": out / SCENARIO_FILE,
        "config": out / CONFIG_FILE,
    }
    with atomic_open(paths["scenario"]) as fh:
        fh.write(dump_scenario(traj.scenario))
    with atomic_open(paths["config"]) as fh:
        fh.write(dump_config(traj.config))
    meta = {b"fuzzynav.seed": str(traj.seed).encode(), b"fuzzynav.dt": repr(traj.dt).encode()}
    table = trajectory_table(traj)
    table = table.replace_schema_metadata({**(table.schema.metadata or {}), **meta})
    atomic_write(paths["log"], lambda p: pq.write_table(table, p, compression="zstd"))
    obstacles = _obstacle_table(traj)
    atomic_write(paths["obstacles"], lambda p: pq.write_table(obstacles, p, compression="zstd"))
    metrics = json_safe(traj.metrics() | {"events": _events_json(traj)})  # inf, NaN: null
    with atomic_open(paths["metrics"]) as fh:
        json.dump(metrics, fh, indent=2, default=_json_default, allow_nan=False)
        fh.write("\n")
    return paths


def load_run(run_dir: Path) -> Trajectory:
    """Read a run directory written by :func:`save_run` back into a Trajectory."""
    from fuzzynav.io import load_config, load_scenario

    run = Path(run_dir)
    if not run.is_dir():
        raise InputError(str(run), "", "not a run directory (it does not exist)")
    for name in (LOG_FILE, OBSTACLES_FILE, METRICS_FILE, SCENARIO_FILE, CONFIG_FILE):
        if not (run / name).is_file():
            raise InputError(str(run / name), "", "missing from the run directory")
    scenario = load_scenario(str(run / SCENARIO_FILE))
    config = load_config(str(run / CONFIG_FILE))
    try:
        table = pq.read_table(run / LOG_FILE)
        obst = pq.read_table(run / OBSTACLES_FILE)
        metrics = json.loads((run / METRICS_FILE).read_text())
    except (OSError, ValueError, pa.ArrowException) as exc:
        raise InputError(str(run), "", f"unreadable run file: {exc}") from None
    n = len(scenario.robots)
    t_rows = table.num_rows // n

    def arr(*names: str) -> np.ndarray:
        cols = [table.column(c).to_numpy() for c in names]
        a = np.stack(cols, axis=-1) if len(cols) > 1 else cols[0]
        return a.reshape(t_rows, n, *a.shape[1:])

    def codes(name: str, vocab: tuple[str, ...]) -> np.ndarray:
        col = table.column(name).combine_chunks()
        labels = np.asarray(col.dictionary.to_pylist())[col.indices.to_numpy()]
        lookup = {v: i for i, v in enumerate(vocab)}
        return np.array([lookup[v] for v in labels], dtype=np.int8).reshape(t_rows, n)

    m = len(scenario.moving_obstacles)
    obstacles = np.stack(
        [obst.column("x").to_numpy(), obst.column("y").to_numpy()], axis=-1
    ).reshape(t_rows, m, 2)
    seed = int((table.schema.metadata or {}).get(b"fuzzynav.seed", b"0"))
    return Trajectory(
        scenario=scenario,
        config=config,
        seed=seed,
        robot_names=tuple(r.name for r in scenario.robots),
        obstacle_names=tuple(o.name for o in scenario.moving_obstacles),
        t=table.column("t").to_numpy()[::n].copy(),
        pose=arr("x", "y", "theta"),
        odom=arr("x_odom", "y_odom", "theta_odom"),
        wheels=arr("v_left", "v_right"),
        command=arr("cmd_left", "cmd_right"),
        readings=arr(*_SENSOR_COLUMNS),
        R=arr("R"),
        Phi=arr("Phi"),
        phi=arr("phi"),
        Psi=arr("Psi"),
        D=arr("D"),
        branch=codes("branch", BRANCHES),
        special=codes("special", SPECIAL_SITUATIONS),
        obstacles=obstacles,
        clearance=arr("clearance"),
        events=tuple(Event(**e) for e in metrics.get("events", [])),
    )
