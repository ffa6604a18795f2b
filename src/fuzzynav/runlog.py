"""A run directory: the full log as Parquet, metrics as JSON, the inputs as run.

Layout of a run directory::

    log.parquet        one row per (tick, robot): poses, wheels, readings, R, Phi, branch, ...
    obstacles.parquet  one row per (tick, moving obstacle or pedestrian): centre (a
                       pedestrian's is NaN while it is absent)
    snapshots.parquet  only when the controller gave snapshots (``Decision.snapshot``): one
                       row per (name, snapshot, robot): its time and its array's bytes
    metrics.json       per-robot outcomes and metrics (SPEC §10), the controller, the events
                       (strict JSON: a non-finite number, NaN or ±infinity, is written as null)
    scenario.yaml      the scenario as run
    config.yaml        the configuration as run
    paths.png, wheels.png   the paper's figures (written by the CLI)

A run folder is written as a unit (:func:`run_folder`): it is built in a hidden
sibling directory ``.NAME.PID.XXXX.tmp`` and renamed into place when complete. An
existing run folder is replaced only on request (``overwrite``), by an atomic
exchange of the two directories, so that a kill at any moment leaves either the
old complete folder or the new complete one; the sibling a kill leaves behind is
removed by the next run into the same folder.

A controller's per-tick diagnostics (``Decision.extra``, :attr:`Trajectory.extras
<fuzzynav.trajectory.Trajectory.extras>`) are columns ``extra.NAME`` of ``log.parquet``
(a fixed-size list of the flattened per-robot array when it has more than one value),
with each name's dtype and per-robot shape in the schema metadata ``fuzzynav.extras``
(JSON); ``snapshots.parquet`` records its names' dtypes and shapes in
``fuzzynav.snapshots``. A folder written before diagnostics existed loads with none.

Every file of a run carries the run's id (Parquet schema metadata, the ``run_id``
of ``metrics.json``, the first comment line of the YAML files), and
:func:`load_run` refuses a folder whose files are not all from one run.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import shutil
import stat
import sys
import tempfile
import uuid
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from fuzzynav.atomic import Writer
from fuzzynav.atomic import atomic_open as atomic_open  # re-exported (moved to fuzzynav.atomic)
from fuzzynav.atomic import atomic_write as atomic_write
from fuzzynav.errors import InputError
from fuzzynav.logtable import EXTRA_PREFIX as _EXTRA_PREFIX
from fuzzynav.logtable import EXTRAS_KEY as _EXTRAS
from fuzzynav.logtable import SENSOR_COLUMNS as _SENSOR_COLUMNS
from fuzzynav.logtable import layout_json as _layout_json
from fuzzynav.logtable import trajectory_table
from fuzzynav.record import BRANCHES, SPECIAL_SITUATIONS, Event, SnapshotSeries
from fuzzynav.trajectory import Trajectory

LOG_FILE = "log.parquet"
OBSTACLES_FILE = "obstacles.parquet"
METRICS_FILE = "metrics.json"
SCENARIO_FILE = "scenario.yaml"
CONFIG_FILE = "config.yaml"
#: Written only for a run whose controller gave snapshots; not one of :data:`RUN_FILES`.
SNAPSHOTS_FILE = "snapshots.parquet"
#: The files that make a run; each records the run id (see :func:`load_run`).
RUN_FILES = (LOG_FILE, OBSTACLES_FILE, METRICS_FILE, SCENARIO_FILE, CONFIG_FILE)

_RUN_ID = b"fuzzynav.run_id"
_CONTROLLER = b"fuzzynav.controller"
_SNAPSHOTS = b"fuzzynav.snapshots"
#: First line of scenario.yaml and config.yaml (a YAML comment: loaders ignore it).
_HEADER = "# fuzzynav run {run_id}, controller {controller}\n"

_HEADER_RE = re.compile(r"# fuzzynav run ([0-9a-f]+), controller (\S+)")


def _column_values(col: pa.ChunkedArray) -> np.ndarray:
    """The values of a column made by :func:`fuzzynav.logtable.per_row_column`, flattened."""
    arr = col.combine_chunks()
    if pa.types.is_fixed_size_list(arr.type):
        arr = arr.flatten()
    return arr.to_numpy(zero_copy_only=False)


def _read_extras(
    table: pa.Table, meta: dict[bytes, bytes], t_rows: int, n: int
) -> dict[str, np.ndarray]:
    """The ``extra.NAME`` columns of a log table, as (T, N, ...) arrays."""
    extras = {}
    for name, spec in json.loads(meta.get(_EXTRAS, b"{}")).items():
        dtype = np.dtype(spec["dtype"]).newbyteorder("=")
        column = table.column(_EXTRA_PREFIX + name)
        if math.prod(spec["shape"]) == 0:
            extras[name] = np.zeros((t_rows, n, *spec["shape"]), dtype=dtype)
            continue
        values = _column_values(column)
        extras[name] = values.astype(dtype).reshape(t_rows, n, *spec["shape"])
    return extras


def _snapshot_table(traj: Trajectory) -> pa.Table:
    """One row per (name, snapshot, robot): the name, the time, the robot, the bytes of
    its (...) array (little-endian)."""
    names: list[np.ndarray] = []
    times: list[np.ndarray] = []
    robots: list[np.ndarray] = []
    data: list[bytes] = []
    n = traj.n_robots
    for k, (t, values) in enumerate(traj.snapshots.values()):
        v = np.ascontiguousarray(values, dtype=values.dtype.newbyteorder("<"))
        s = v.shape[0]
        names.append(np.full(s * n, k, dtype=np.int32))
        times.append(np.repeat(np.asarray(t, dtype=float), n))
        robots.append(np.tile(np.arange(n, dtype=np.int32), s))
        data.extend(v[j, i].tobytes() for j in range(s) for i in range(n))
    table = pa.table(
        {
            "name": pa.DictionaryArray.from_arrays(
                np.concatenate(names), pa.array(list(traj.snapshots), type=pa.string())
            ),
            "t": np.concatenate(times),
            "robot": pa.DictionaryArray.from_arrays(
                np.concatenate(robots), pa.array(traj.robot_names, type=pa.string())
            ),
            "data": pa.array(data, type=pa.large_binary()),
        }
    )
    meta = _layout_json({k: v.values for k, v in traj.snapshots.items()}, skip=2)
    return table.replace_schema_metadata({_SNAPSHOTS: meta})


def _read_snapshots(table: pa.Table, n: int) -> dict[str, SnapshotSeries]:
    """The snapshots of a :func:`_snapshot_table` (rows in that order)."""
    layout = json.loads(table.schema.metadata[_SNAPSHOTS])
    col = table.column("name").combine_chunks()
    labels = np.asarray(col.dictionary.to_pylist(), dtype=object)[col.indices.to_numpy()]
    times = table.column("t").to_numpy()
    data = table.column("data").to_pylist()
    out = {}
    for name, spec in layout.items():
        rows = np.flatnonzero(labels == name)
        dtype = np.dtype(spec["dtype"])
        values = np.frombuffer(b"".join(data[r] for r in rows), dtype=dtype)
        s = rows.size // n
        out[name] = SnapshotSeries(
            times[rows[::n]].copy(),
            values.reshape(s, n, *spec["shape"]).astype(dtype.newbyteorder("="), copy=True),
        )
    return out


def _obstacle_table(traj: Trajectory) -> pa.Table:
    # per row: the moving obstacles, then the pedestrians (NaN while absent)
    centres = np.concatenate([traj.obstacles, traj.pedestrians], axis=1)
    t_rows, m = centres.shape[:2]
    names = traj.obstacle_names + traj.pedestrian_names
    idx = np.tile(np.arange(m, dtype=np.int32), t_rows)
    return pa.table(
        {
            "tick": np.repeat(np.arange(t_rows, dtype=np.int32), m),
            "t": np.repeat(traj.t, m),
            "obstacle": pa.DictionaryArray.from_arrays(idx, pa.array(names, type=pa.string())),
            "x": centres[:, :, 0].reshape(-1),
            "y": centres[:, :, 1].reshape(-1),
        }
    )


def _events_json(traj: Trajectory) -> list[dict[str, Any]]:
    return [e.__dict__.copy() for e in traj.events]


def _json_default(o: Any) -> Any:
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


# --------------------------------------------------------------------------- run folders


def _named(err: OSError, path: Path) -> OSError:
    """``err`` as an OSError that names ``path`` (pyarrow's errors name no file)."""
    code = err.errno
    if code is None:
        m = re.search(r"\[errno (\d+)\]", str(err), re.IGNORECASE)
        code = int(m.group(1)) if m else None
    reason = os.strerror(code) if code else (err.strerror or str(err))
    return OSError(code, reason, str(path))


@dataclass(frozen=True)
class RunFolder:
    """A run folder under construction: files go to ``path``, beside ``target``.

    Made by :func:`run_folder`, which renames ``path`` to ``target`` once the
    ``with`` block ends without an exception.
    """

    target: Path
    path: Path
    run_id: str

    def write(self, name: str, writer: Writer) -> Path:
        """Call ``writer(staged_path)`` for the file ``name``; return its final path.

        An OSError (a full disk, say) is re-raised naming the final path.
        """
        try:
            writer(self.path / name)
        except OSError as err:
            raise _named(err, self.target / name) from None
        return self.target / name


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _stale_siblings(target: Path) -> Iterator[Path]:
    """Staging directories of ``target`` left by processes that no longer run."""
    prefix = f".{target.name}."
    with contextlib.suppress(FileNotFoundError, NotADirectoryError):
        for p in target.parent.iterdir():
            if not (p.name.startswith(prefix) and p.name.endswith(".tmp")):
                continue
            pid = p.name[len(prefix) :].split(".", 1)[0]
            if pid.isdigit() and int(pid) != os.getpid() and not _pid_alive(int(pid)):
                yield p


def _clean_stale(target: Path) -> None:
    """Remove what a killed run into ``target`` left; put back an old folder it had moved."""
    for p in sorted(_stale_siblings(target)):
        if p.name.endswith(".old.tmp") and not target.exists():
            os.rename(p, target)  # killed between the two renames of the fallback swap
        else:
            shutil.rmtree(p, ignore_errors=True)


def _is_run_folder(path: Path) -> bool:
    return any((path / name).exists() for name in RUN_FILES)


def _exchange(a: Path, b: Path) -> bool:
    """Swap the directories ``a`` and ``b`` atomically; False where the OS cannot."""
    if not sys.platform.startswith("linux"):
        return False
    import ctypes

    try:
        renameat2 = ctypes.CDLL(None, use_errno=True).renameat2
    except AttributeError:  # glibc < 2.28
        return False
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p]
    renameat2.argtypes += [ctypes.c_uint]
    at_fdcwd, rename_exchange = -100, 2
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    code = ctypes.get_errno()
    if code in (22, 38, 95):  # EINVAL, ENOSYS, EOPNOTSUPP: not on this file system
        return False
    raise OSError(code, os.strerror(code), str(b))


def _fsync_tree(path: Path) -> None:
    for f in path.iterdir():
        if f.is_file():
            fd = os.open(f, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _commit(stage: Path, target: Path) -> None:
    """Put the complete folder ``stage`` at ``target``, replacing what is there."""
    _fsync_tree(stage)
    try:
        os.rename(stage, target)  # no target, or an empty one: one atomic rename
        return
    except OSError as err:
        if not target.is_dir() or err.errno not in (39, 17):  # ENOTEMPTY, EEXIST
            raise _named(err, target) from None
    if _exchange(stage, target):
        shutil.rmtree(stage, ignore_errors=True)  # the old folder, now at stage
        return
    # No atomic exchange here: two renames. A kill between them leaves the old folder
    # at `.NAME.PID.old.tmp`, which the next run into NAME puts back (_clean_stale).
    old = stage.with_name(stage.name.removesuffix(".tmp") + ".old.tmp")
    os.rename(target, old)
    os.rename(stage, target)
    shutil.rmtree(old, ignore_errors=True)


@contextlib.contextmanager
def run_folder(
    target: Path | str,
    *,
    overwrite: bool = False,
    field: str = "",
    option: str = "overwrite=True",
) -> Iterator[RunFolder]:
    """Build a run folder beside ``target`` and swap it in when the block ends.

    Before anything else (so before a long simulation) this checks ``target`` and
    creates the staging directory, which proves the place writable. On leaving the
    block normally the staged folder replaces ``target`` atomically; on an exception
    (or Ctrl-C) it is removed and ``target`` is left as it was. Staging directories
    left by killed runs into ``target`` are removed first.

    Parameters
    ----------
    target : path
        The run folder to write. It may not exist yet; an existing non-empty one is
        replaced only with ``overwrite``, and only if it is a run folder.
    overwrite : bool
        Replace an existing run folder.
    field, option : str
        How the caller names the target and the overwrite switch in error messages
        (the CLI: ``--out`` and ``--overwrite``).

    Raises
    ------
    InputError
        ``target`` is a file, or a non-empty folder without ``overwrite``, or a
        non-empty folder that is not a run folder.
    OSError
        The staging directory cannot be made (read-only place, full disk), or a write
        in the block failed; the error names the file.
    """
    shown = str(target)
    # Absolute, so that "." or "runs/.." have a name and a parent to stage beside.
    target = Path(target).resolve() if Path(target).is_symlink() else Path(os.path.abspath(target))
    if target.exists() and not target.is_dir():
        raise InputError(shown, field, "exists and is not a folder")
    _clean_stale(target)
    if target.is_dir() and any(target.iterdir()):
        if not overwrite:
            raise InputError(
                shown, field, f"is not empty (an earlier run?); pass {option} to replace it"
            )
        if not _is_run_folder(target):
            raise InputError(
                shown,
                field,
                f"is not a run folder (no {' or '.join(RUN_FILES[:3])}); refusing to replace it",
            )
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise _named(err, Path(err.filename or target.parent)) from None
    try:
        stage = Path(
            tempfile.mkdtemp(
                prefix=f".{target.name}.{os.getpid()}.", suffix=".tmp", dir=target.parent
            )
        )
    except OSError as err:
        raise _named(err, target) from None
    os.chmod(stage, stat.S_IMODE(target.stat().st_mode) if target.is_dir() else 0o777 & ~_umask())
    try:
        yield RunFolder(target=target, path=stage, run_id=uuid.uuid4().hex)
        _commit(stage, target)
    except BaseException as exc:
        shutil.rmtree(stage, ignore_errors=True)
        if isinstance(exc, OSError) and exc.filename is not None:
            raise OSError(
                exc.errno, f"{exc.strerror or exc}; {target} was left as it was", exc.filename
            ) from None
        raise


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask


def write_run(
    traj: Trajectory,
    folder: RunFolder,
    progress: Callable[[float, float], None] | None = None,
) -> dict[str, Path]:
    """Write the run files of ``traj`` into ``folder``; return their final paths.

    ``progress(done, total)`` is called after each file, if given.
    """
    from fuzzynav.io import dump_config, dump_scenario, json_safe

    header = _HEADER.format(run_id=folder.run_id, controller=traj.controller)
    meta = {
        b"fuzzynav.seed": str(traj.seed).encode(),
        b"fuzzynav.dt": repr(traj.dt).encode(),
        _RUN_ID: folder.run_id.encode(),
        _CONTROLLER: traj.controller.encode(),
    }

    def with_meta(table: pa.Table) -> pa.Table:
        return table.replace_schema_metadata({**(table.schema.metadata or {}), **meta})

    def text(body: str) -> Writer:
        return lambda p: p.write_text(header + body, encoding="utf-8")

    def metrics_json(p: Path) -> None:
        metrics = json_safe(  # inf, NaN: null
            _run_metrics(traj) | {"run_id": folder.run_id, "events": _events_json(traj)}
        )
        with open(p, "w") as fh:
            json.dump(metrics, fh, indent=2, default=_json_default, allow_nan=False)
            fh.write("\n")

    steps: list[tuple[str, str, Writer]] = [
        ("scenario", SCENARIO_FILE, text(dump_scenario(traj.scenario))),
        ("config", CONFIG_FILE, text(dump_config(traj.config))),
        (
            "log",
            LOG_FILE,
            lambda p: pq.write_table(with_meta(trajectory_table(traj)), p, compression="zstd"),
        ),
        (
            "obstacles",
            OBSTACLES_FILE,
            lambda p: pq.write_table(with_meta(_obstacle_table(traj)), p, compression="zstd"),
        ),
        ("metrics", METRICS_FILE, metrics_json),
    ]
    if traj.snapshots:
        steps.append(
            (
                "snapshots",
                SNAPSHOTS_FILE,
                lambda p: pq.write_table(with_meta(_snapshot_table(traj)), p, compression="zstd"),
            )
        )
    paths = {}
    for k, (key, name, writer) in enumerate(steps):
        paths[key] = folder.write(name, writer)
        if progress is not None:
            progress(k + 1, len(steps))
    return paths


def _run_metrics(traj: Trajectory) -> dict[str, Any]:
    """``traj.metrics()`` with the controller that made the run, after the config."""
    out: dict[str, Any] = {}
    for key, value in traj.metrics().items():
        out[key] = value
        if key == "config":
            out["controller"] = traj.controller
    out.setdefault("controller", traj.controller)
    return out


def save_run(traj: Trajectory, out_dir: Path | str, *, overwrite: bool = False) -> dict[str, Path]:
    """Write the run directory (see module docstring) as a unit; return the paths written.

    An existing non-empty ``out_dir`` is replaced only with ``overwrite``; see
    :func:`run_folder`.
    """
    with run_folder(out_dir, overwrite=overwrite) as folder:
        return write_run(traj, folder)


def _yaml_header(path: Path) -> tuple[str | None, str | None]:
    """(run id, controller) from the first line of a run's YAML file, or (None, None)."""
    with open(path, encoding="utf-8", errors="replace") as fh:
        m = _HEADER_RE.match(fh.readline())
    return (m.group(1), m.group(2)) if m else (None, None)


def _check_one_run(run: Path, ids: dict[str, str | None]) -> None:
    """Refuse a folder whose files record different run ids (or only some of them one)."""
    if len(set(ids.values())) <= 1:
        return  # one run (or a folder written before run ids, with none at all)
    groups: dict[str | None, list[str]] = {}
    for name, run_id in ids.items():
        groups.setdefault(run_id, []).append(name)
    parts = [
        f"{', '.join(names)} from {'run ' + rid[:8] if rid else 'an unmarked run'}"
        for rid, names in groups.items()
    ]
    raise InputError(
        str(run), "", f"files of different runs ({'; '.join(parts)}); rerun into an empty folder"
    )


def load_run(run_dir: Path) -> Trajectory:
    """Read a run directory written by :func:`save_run` back into a Trajectory.

    Raises :class:`~fuzzynav.errors.InputError` for a missing or unreadable file, and for a folder
    whose files do not all belong to one run.
    """
    from fuzzynav.io import load_config, load_scenario

    run = Path(run_dir)
    if not run.is_dir():
        raise InputError(str(run), "", "not a run directory (it does not exist)")
    for name in RUN_FILES:
        if not (run / name).is_file():
            raise InputError(str(run / name), "", "missing from the run directory")
    try:
        log_meta = pq.read_schema(run / LOG_FILE).metadata or {}
        obst_meta = pq.read_schema(run / OBSTACLES_FILE).metadata or {}
        metrics = json.loads((run / METRICS_FILE).read_text())
        has_snapshots = (run / SNAPSHOTS_FILE).is_file()
        snap_meta = (pq.read_schema(run / SNAPSHOTS_FILE).metadata or {}) if has_snapshots else {}
        (scen_id, _), (conf_id, _) = (_yaml_header(run / f) for f in (SCENARIO_FILE, CONFIG_FILE))
    except (OSError, ValueError, pa.ArrowException) as exc:
        raise InputError(str(run), "", f"unreadable run file: {exc}") from None
    if not isinstance(metrics, dict):
        raise InputError(str(run / METRICS_FILE), "", "not a JSON object")

    def decoded(meta: dict[bytes, bytes], key: bytes) -> str | None:
        value = meta.get(key)
        return value.decode(errors="replace") if value is not None else None

    _check_one_run(
        run,
        {
            LOG_FILE: decoded(log_meta, _RUN_ID),
            OBSTACLES_FILE: decoded(obst_meta, _RUN_ID),
            METRICS_FILE: metrics.get("run_id"),
            SCENARIO_FILE: scen_id,
            CONFIG_FILE: conf_id,
        }
        | ({SNAPSHOTS_FILE: decoded(snap_meta, _RUN_ID)} if has_snapshots else {}),
    )
    scenario = load_scenario(str(run / SCENARIO_FILE))
    config = load_config(str(run / CONFIG_FILE))
    try:
        table = pq.read_table(run / LOG_FILE)
        obst = pq.read_table(run / OBSTACLES_FILE)
        n = len(scenario.robots)
        snapshots = _read_snapshots(pq.read_table(run / SNAPSHOTS_FILE), n) if has_snapshots else {}
    except (OSError, ValueError, KeyError, pa.ArrowException) as exc:
        raise InputError(str(run), "", f"unreadable run file: {exc}") from None
    t_rows = table.num_rows // n
    try:
        extras = _read_extras(table, log_meta, t_rows, n)
    except (ValueError, KeyError, pa.ArrowException) as exc:
        raise InputError(str(run / LOG_FILE), "", f"unreadable diagnostics: {exc}") from None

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
    p = len(scenario.pedestrians)
    centres = np.stack([obst.column("x").to_numpy(), obst.column("y").to_numpy()], axis=-1).reshape(
        t_rows, m + p, 2
    )
    obstacles = centres[:, :m].copy()
    seed = int((table.schema.metadata or {}).get(b"fuzzynav.seed", b"0"))
    controller = decoded(log_meta, _CONTROLLER) or str(metrics.get("controller", "fuzzy"))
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
        controller=controller,
        extras=extras,
        snapshots=snapshots,
        pedestrians=centres[:, m:].copy(),
        pedestrian_names=tuple(q.name for q in scenario.pedestrians),
    )
