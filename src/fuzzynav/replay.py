"""A run as one self-contained, interactive HTML page (``fuzzynav replay``).

:func:`replay_html` turns a :class:`~fuzzynav.trajectory.Trajectory` into a single
HTML file that replays the run on a ``<canvas>``: play/pause, a time slider, a
speed selector, zoom and pan, and a panel per robot with its 16 readings as a
polar plot, the navigator's inputs (R, Φ, φ, Ψ, D), its branch and special
situation, and its wheel speeds over the whole run. The page needs no network at
all: the template, its script and its style live in ``fuzzynav/data/replay`` and
are inlined, and a Content-Security-Policy of ``default-src 'none'`` forbids
every request.

The log is embedded as one binary payload: every per-tick array is quantised to
a fixed number of decimals (see :data:`FIELD_DECIMALS`), stored as little-endian
``int16`` when its codes fit and ``int32`` otherwise (positions and headings as
differences along time, which compress far better), packed into one buffer,
compressed with zlib (RFC 1950, what the browser's
``DecompressionStream('deflate')`` reads) and written as base64.
:func:`decode_replay` reads the payload back in Python, the way the page does.

Codes of a quantised field are ``round(value * 10**decimals)``; the page shows
them with exactly those decimals, so a value on screen is the logged value
rounded to the shown digits. Non-finite values of non-delta fields use reserved
codes (``NaN`` = type minimum, ``-inf`` = minimum + 1, ``+inf`` = maximum). A
field whose codes do not fit ``int32`` is stored unquantised as ``float64``.

A controller's diagnostics are embedded when the log has them (see
``docs/controllers.md``): ``extras["subgoal"]`` (T, N, 2) as the field ``subgoal`` and
``extras["tracks"]`` (T, N, K, 5) as ``tracks``, both moved from the robot's odometry
frame to where they lie relative to the true robot
(:func:`~fuzzynav.trajectory.odometry_to_world`; velocities turned alike, radii kept).
Clicking a robot then also draws its tracks (circles of their radius, velocity arrows
of one second) and its sub-goal (a marker, and a line from the robot).

Row ``k`` of the log covers ``[t[k], t[k + 1])`` (``t[k] + dt`` for the last row; see
:mod:`fuzzynav.trajectory`: a log may hold only every k-th tick); the page shows row
``k`` while its clock is in that interval, labels it with its tick ``t[k] / dt``, and
draws wheel speeds as post-steps.

Examples
--------
>>> from fuzzynav.io import load_scenario
>>> from fuzzynav.simulate import run
>>> traj = run(load_scenario("paper-no-obstacles"))
>>> html = replay_html(traj)
>>> "https://" in html, len(html) < 2_000_000
(False, True)
>>> data = decode_replay(html)
>>> data.meta["stride"], data.rows.shape == traj.t.shape
(1, True)
>>> bool(abs(data.D - traj.D).max() <= 0.005)  # D is kept to 2 decimals
True
"""

from __future__ import annotations

import base64
import html as html_lib
import json
import math
import re
import zlib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from fuzzynav.atomic import atomic_open
from fuzzynav.record import (
    BRANCHES,
    SPECIAL_SITUATIONS,
    odometry_to_world,
    odometry_vectors_to_world,
)
from fuzzynav.sensors import SENSOR_BEARINGS_DEG
from fuzzynav.version import __version__

if TYPE_CHECKING:
    from fuzzynav.trajectory import Trajectory

__all__ = [
    "DEFAULT_MAX_BYTES",
    "DIAGNOSTICS",
    "FIELD_DECIMALS",
    "FORMAT",
    "FORMAT_VERSION",
    "ReplayData",
    "decode_replay",
    "replay_html",
    "write_replay",
]

#: Name and version of the embedded payload's format (in the page's metadata).
FORMAT = "fuzzynav-replay"
FORMAT_VERSION = 1

#: Default upper bound on the size of the page [bytes]; a longer log is decimated.
DEFAULT_MAX_BYTES = 2_000_000

#: Decimals kept per embedded field (quantisation step ``10**-decimals`` in the field's
#: unit). Positions [units], heading [deg], wheel speeds [units/s], readings [units],
#: R [s], Phi / phi / Psi [deg], D [robot radii], clearance [units].
FIELD_DECIMALS: dict[str, int] = {
    "position": 2,
    "heading": 1,
    "wheels": 2,
    "readings": 2,
    "R": 2,
    "Phi": 1,
    "phi": 1,
    "Psi": 1,
    "D": 2,
    "clearance": 2,
    "obstacles": 2,
    "pedestrians": 2,
    "polygons": 2,
    "subgoal": 2,
    "tracks": 2,
}

#: Names of :attr:`Trajectory.extras <fuzzynav.trajectory.Trajectory.extras>` the page
#: draws, and the per-robot shape each must have (None: any length).
DIAGNOSTICS: dict[str, tuple[int | None, ...]] = {"subgoal": (2,), "tracks": (None, 5)}

#: Fields stored as differences along time (always finite).
_DELTA_FIELDS = frozenset({"position", "heading", "obstacles", "polygons"})

_TEMPLATE_FILES = ("replay.html", "replay.js", "replay.css")
_PLACEHOLDER = re.compile(r"/\*@(TITLE|CSS|JS|META|DATA)@\*/")
_ALIGN = 8


# -- encoding ---------------------------------------------------------------------------


def _int_codes(values: NDArray[np.float64], decimals: int) -> NDArray[np.float64]:
    """``round(values * 10**decimals)`` (NaN/inf kept), as floats."""
    with np.errstate(invalid="ignore", over="ignore"):
        return np.rint(values * 10.0**decimals)


def _encode_field(
    values: NDArray[np.float64], decimals: int | None, delta: bool
) -> tuple[bytes, dict[str, Any]]:
    """Quantise and pack one array; return its bytes and its descriptor (no offset yet)."""
    values = np.asarray(values, dtype=np.float64)
    desc: dict[str, Any] = {"shape": list(values.shape), "decimals": decimals}
    if decimals is None:
        desc |= {"dtype": "f8", "delta": False, "sentinels": False}
        return values.astype("<f8").tobytes(), desc
    codes = _int_codes(values, decimals)
    finite = np.isfinite(codes)
    # the page sums differences in float64: exact while every code is below 2**53
    if delta and finite.all() and np.abs(codes).max(initial=0.0) < 2.0**52:
        diffs = np.diff(codes, axis=0, prepend=0.0)
        for dtype in ("<i2", "<i4"):
            if np.abs(diffs).max(initial=0.0) <= np.iinfo(dtype).max:
                desc |= {"dtype": dtype[1:], "delta": True, "sentinels": False}
                return diffs.astype(dtype).tobytes(), desc
    for dtype in ("<i2", "<i4"):
        info = np.iinfo(dtype)
        lo, hi = info.min + 2, info.max - 1  # reserved: min (NaN), min + 1 (-inf), max (+inf)
        fin = codes[finite]
        if fin.min(initial=lo) >= lo and fin.max(initial=hi) <= hi:
            packed = np.where(finite, codes, 0.0).astype(np.int64)
            packed[np.isnan(codes)] = info.min
            packed[codes == -np.inf] = info.min + 1
            packed[codes == np.inf] = info.max
            desc |= {"dtype": dtype[1:], "delta": False, "sentinels": True}
            return packed.astype(dtype).tobytes(), desc
    desc |= {"dtype": "f8", "delta": False, "sentinels": False}
    return values.astype("<f8").tobytes(), desc


def _series(traj: Trajectory, rows: NDArray[np.intp]) -> dict[str, NDArray[np.float64]]:
    """The embedded per-tick arrays at ``rows``, in their embedded units."""
    pose = traj.pose[rows]
    heading = (np.degrees(pose[:, :, 2]) + 180.0) % 360.0 - 180.0
    return (
        {
            "position": pose[:, :, :2],
            "heading": heading,
            "wheels": traj.wheels[rows],
            "readings": traj.readings[rows],
            "R": traj.R[rows],
            "Phi": traj.Phi[rows],
            "phi": traj.phi[rows],
            "Psi": traj.Psi[rows],
            "D": traj.D[rows],
            "clearance": traj.clearance[rows],
            "obstacles": traj.obstacles[rows],
        }
        | _pedestrians(traj, rows)
        | _polygons(traj, rows)
        | _diagnostics(traj, rows)
    )


def _pedestrians(traj: Trajectory, rows: NDArray[np.intp]) -> dict[str, NDArray[np.float64]]:
    """The pedestrians' centres (K, P, 2) [units, world frame; NaN while absent], only
    when the scenario has pedestrians (a page without them is as before)."""
    if not traj.pedestrian_names:
        return {}
    return {"pedestrians": np.asarray(traj.pedestrians[rows], dtype=np.float64)}


def _polygons(traj: Trajectory, rows: NDArray[np.intp]) -> dict[str, NDArray[np.float64]]:
    """The moving polygons' corners (K, E, 2) at ``rows`` [units, world frame], polygon
    after polygon (:meth:`fuzzynav.polygon_motion.PolygonMotion.vertices` at the rows'
    times), when the scenario has moving polygons."""
    sc = traj.scenario
    if not sc.moving_polygons:
        return {}
    from fuzzynav.polygon_motion import PolygonMotion

    motion = PolygonMotion.from_specs(sc.moving_polygons, traj.config.robot.v_max)
    return {"polygons": np.stack([motion.vertices(float(t)) for t in traj.t[rows]])}


def _diagnostics(traj: Trajectory, rows: NDArray[np.intp]) -> dict[str, NDArray[np.float64]]:
    """The sub-goal (K, N, 2) and tracks (K, N, P, 5) at ``rows``, if the log has them,
    moved from the odometry frame to the true robot's (see the module docstring)."""
    out: dict[str, NDArray[np.float64]] = {}
    for name, shape in DIAGNOSTICS.items():
        a = traj.extras.get(name)
        if a is None:
            continue
        fits = a.ndim == 2 + len(shape) and all(
            want is None or got == want for got, want in zip(a.shape[2:], shape, strict=True)
        )
        if not fits or a.dtype.kind not in "fiu":
            want = ", ".join("K" if w is None else str(w) for w in ("T", "N", *shape))
            raise ValueError(
                f"extras[{name!r}] has shape {a.shape} and dtype {a.dtype}; the replay "
                f"draws a numeric ({want}) array"
            )
        a = np.asarray(a[rows], dtype=np.float64)
        pose, odom = traj.pose[rows], traj.odom[rows]
        if name == "subgoal":
            out[name] = odometry_to_world(a[:, :, None, :], pose, odom)[:, :, 0]
        else:
            moved = a.copy()
            moved[..., 0:2] = odometry_to_world(a[..., 0:2], pose, odom)
            moved[..., 2:4] = odometry_vectors_to_world(a[..., 2:4], pose, odom)
            out[name] = moved
    return out


def _pack(traj: Trajectory, rows: NDArray[np.intp]) -> tuple[bytes, dict[str, Any]]:
    """Pack every embedded array at ``rows`` into one buffer; return it and the descriptors."""
    parts: list[tuple[str, bytes, dict[str, Any]]] = [
        ("rows", rows.astype("<i4").tobytes(), _raw_desc("i4", rows.shape)),
        ("t", traj.t[rows].astype("<f8").tobytes(), _raw_desc("f8", rows.shape)),
        ("branch", traj.branch[rows].astype("u1").tobytes(), _raw_desc("u1", traj.branch[rows])),
        (
            "special",
            traj.special[rows].astype("u1").tobytes(),
            _raw_desc("u1", traj.special[rows]),
        ),
    ]
    for name, values in _series(traj, rows).items():
        data, desc = _encode_field(values, FIELD_DECIMALS[name], name in _DELTA_FIELDS)
        parts.append((name, data, desc))
    buffer = bytearray()
    fields: dict[str, dict[str, Any]] = {}
    for name, data, desc in parts:
        buffer += b"\0" * (-len(buffer) % _ALIGN)
        fields[name] = desc | {"offset": len(buffer), "nbytes": len(data)}
        buffer += data
    return bytes(buffer), fields


def _raw_desc(dtype: str, shape_or_array: Any) -> dict[str, Any]:
    shape = getattr(shape_or_array, "shape", shape_or_array)
    return {
        "dtype": dtype,
        "shape": list(shape),
        "decimals": None,
        "delta": False,
        "sentinels": False,
    }


def _rows(n_rows: int, stride: int) -> NDArray[np.intp]:
    """Rows kept at ``stride``: 0, stride, 2 stride, ... and always the last row."""
    rows = np.arange(0, n_rows, stride, dtype=np.intp)
    if rows.size and rows[-1] != n_rows - 1:
        rows = np.append(rows, n_rows - 1)
    return rows


def _scene_meta(traj: Trajectory) -> dict[str, Any]:
    """Everything static the page draws: arena, bodies, paths, targets, parameters."""
    sc, cfg = traj.scenario, traj.config
    rho = cfg.sensors.range
    return {
        "name": sc.name,
        "description": sc.description,
        "reconstructed": sc.reconstructed,
        "arena": {"width": sc.arena.width, "height": sc.arena.height, "walls": sc.arena.walls},
        "time_limit": sc.time_limit,
        "robots": [
            {
                "name": r.name,
                "radius": r.radius,
                "start": list(r.start),
                "target": list(r.target),
            }
            for r in sc.robots
        ],
        "static_obstacles": [
            {"name": o.name, "center": list(o.center), "radius": o.radius}
            for o in sc.static_obstacles
        ],
        "moving_obstacles": [
            {
                "name": o.name,
                "radius": o.radius,
                "vertices": [list(v) for v in o.vertices],
                "closed": len(o.vertices) > 2,
            }
            for o in sc.moving_obstacles
        ],
        "polygon_obstacles": [
            {"name": p.name, "vertices": [list(v) for v in p.vertices]}
            for p in sc.polygon_obstacles
        ],
        **_pedestrian_meta(traj),
        # their corners at every kept row are the field "polygons", polygon after polygon
        "moving_polygons": [
            {
                "name": p.name,
                "n_vertices": len(p.vertices),
                "path": [list(v) for v in p.path],
                "closed": len(p.path) > 2,
            }
            for p in sc.moving_polygons
        ],
        # walls and arena sides; the polygons' edges are drawn as the filled polygons
        "walls": [
            {"name": w.name, "a": list(w.a), "b": list(w.b)}
            for w, kind in zip(sc.all_walls(), sc.wall_kinds(), strict=True)
            if kind == "wall"
        ],
        "config": {
            "name": cfg.name,
            "dt": cfg.dt,
            "v_max": cfg.robot.v_max,
            "axle_offset": cfg.robot.axle_offset,
            "sensor_range": rho,
            "beam_half_angle": cfg.sensors.beam_half_angle,
            "D_safe": cfg.navigator.D_safe,
            "goal_tolerance": cfg.navigator.goal_tolerance,
        },
    }


def _pedestrian_meta(traj: Trajectory) -> dict[str, Any]:
    """The pedestrians' static part (only when there are some)."""
    peds = traj.scenario.pedestrians
    if not peds:
        return {}
    return {
        "pedestrians": [
            {
                "name": q.name,
                "radius": q.radius,
                "start": list(q.start),
                "goal": [list(g) for g in q.goal],
                "sees_robots": q.sees_robots,
            }
            for q in peds
        ]
    }


def _decimals(step: float) -> int:
    """Decimals (1 to 3) that show multiples of ``step`` [s], e.g. 1 for 0.1, 2 for 0.05."""
    for d in (1, 2):
        if abs(step * 10**d - round(step * 10**d)) < 1e-6:
            return d
    return 3


def _meta(traj: Trajectory, fields: dict[str, Any], stride: int, raw_bytes: int) -> dict[str, Any]:
    return {
        "format": FORMAT,
        "version": FORMAT_VERSION,
        "generator": f"fuzzynav {__version__}",
        "seed": traj.seed,
        "dt": traj.dt,
        "stride": stride,
        "n_rows": int(traj.t.shape[0]),
        "time_decimals": _decimals(traj.dt),
        "robot_names": list(traj.robot_names),
        "obstacle_names": list(traj.obstacle_names),
        "branches": list(BRANCHES),
        "special_situations": list(SPECIAL_SITUATIONS),
        "sensor_bearings_deg": [float(b) for b in SENSOR_BEARINGS_DEG],
        "events": [
            {"time": e.time, "robot": e.robot, "kind": e.kind, "other": e.other}
            | ({"other_kind": e.other_kind} if e.other_kind else {})
            for e in traj.events
        ],
        "scene": _scene_meta(traj),
        "payload": {"codec": "zlib+base64", "raw_bytes": raw_bytes, "fields": fields},
    }


def _script_json(obj: Any) -> str:
    """JSON that is safe inside a ``<script>`` element (no ``<``, ``>``, ``&``)."""
    text = json.dumps(obj, ensure_ascii=False, allow_nan=False, separators=(",", ":"))
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def _template() -> dict[str, str]:
    folder = resources.files("fuzzynav") / "data" / "replay"
    return {name: (folder / name).read_text(encoding="utf-8") for name in _TEMPLATE_FILES}


def _build(traj: Trajectory, stride: int, title: str, parts: dict[str, str]) -> str:
    rows = _rows(int(traj.t.shape[0]), stride)
    raw, fields = _pack(traj, rows)
    data = base64.b64encode(zlib.compress(raw, 9)).decode("ascii")
    values = {
        "TITLE": html_lib.escape(title),
        "CSS": parts["replay.css"],
        "JS": parts["replay.js"],
        "META": _script_json(_meta(traj, fields, stride, len(raw))),
        "DATA": data,
    }
    # one pass, so that nothing inserted is scanned for placeholders again
    return _PLACEHOLDER.sub(lambda m: values[m.group(1)], parts["replay.html"])


def replay_html(
    traj: Trajectory, *, max_bytes: int | None = DEFAULT_MAX_BYTES, title: str | None = None
) -> str:
    """The run as one self-contained HTML page (see the module docstring).

    Parameters
    ----------
    traj : the run to replay
    max_bytes : upper bound on the page's size [bytes, UTF-8]; when the full log does
        not fit, every ``stride``-th row is kept (and always the last row), with the
        smallest stride that fits. ``None``: no bound, every row
    title : the page's title; default ``"fuzzynav replay: SCENARIO"``

    Returns
    -------
    str
        The page. It loads nothing from anywhere.

    Raises
    ------
    ValueError
        If even two rows (the first and the last) do not fit in ``max_bytes``, or the
        trajectory has no rows.
    """
    n_rows = int(traj.t.shape[0])
    if n_rows == 0:
        raise ValueError("the trajectory has no rows")
    title = title if title is not None else f"fuzzynav replay: {traj.scenario.name}"
    parts = _template()
    stride = 1
    while True:
        page = _build(traj, stride, title, parts)
        size = len(page.encode("utf-8"))
        if max_bytes is None or size <= max_bytes:
            return page
        if stride >= n_rows - 1:
            raise ValueError(
                f"a replay of {traj.scenario.name!r} needs more than max_bytes={max_bytes} "
                f"bytes even with only its first and last rows ({size} bytes)"
            )
        grow = max(stride + 1, math.ceil(stride * size / max_bytes))
        stride = min(grow, n_rows - 1)


def write_replay(
    traj: Trajectory,
    path: str | Path,
    *,
    max_bytes: int | None = DEFAULT_MAX_BYTES,
    title: str | None = None,
) -> int:
    """Write :func:`replay_html` of ``traj`` to ``path`` atomically; return the bytes written.

    The page goes to a temporary file in the same folder, which is renamed to
    ``path`` once complete, so ``path`` never holds a partial page. A new file gets
    the usual mode (``0666`` less the umask), a replaced one keeps its mode.
    Parameters as for :func:`replay_html`.
    """
    path = Path(path)
    data = replay_html(traj, max_bytes=max_bytes, title=title).encode("utf-8")
    with atomic_open(path, "wb") as fh:  # new file: 0666 less the umask; replaced: kept
        fh.write(data)
    return len(data)


# -- decoding (what the page does, in Python) -------------------------------------------


@dataclass(frozen=True)
class ReplayData:
    """The log embedded in a replay page, decoded (values as the page shows them).

    Shapes use K = rows kept (all T rows unless the page was decimated), N =
    robots, M = moving obstacles. Values are the logged ones rounded to
    :data:`FIELD_DECIMALS`.

    Attributes
    ----------
    meta : the page's metadata (scene, parameters, events, field descriptors)
    rows : (K,) int, the trajectory rows kept
    t : (K,) [s]
    position : (K, N, 2) axle-centre position [units, world frame]
    heading : (K, N) [deg, CCW from +x, wrapped to [-180, 180)]
    wheels : (K, N, 2) [v_L, v_R, units/s]
    readings : (K, N, 16) [units]
    R : (K, N) danger coefficient [s]
    Phi : (K, N) bearing input of the OA-FLC [deg, robot frame, + left]
    phi : (K, N) estimated direction of the coming risk [deg] (NaN when unused)
    Psi : (K, N) heading error [deg]
    D : (K, N) distance to target [robot radii]
    clearance : (K, N) [units]
    branch : (K, N) codes into :data:`~fuzzynav.record.BRANCHES`
    special : (K, N) codes into :data:`~fuzzynav.record.SPECIAL_SITUATIONS`
    obstacles : (K, M, 2) [units, world frame]
    pedestrians : (K, P, 2) pedestrian centres [units, world frame; NaN while absent], or
        None when the scenario has no pedestrians
    subgoal : (K, N, 2) the controller's sub-goal [units, placed relative to the true
        robot as it is to the odometry pose; NaN = none], or None when the log has none
    tracks : (K, N, P, 5) the controller's tracks [x, y units; vx, vy units/s; radius
        units; placed like ``subgoal``; NaN rows = empty slots], or None
    polygons : (K, E, 2) the moving polygons' corners [units, world frame], polygon after
        polygon (``meta["scene"]["moving_polygons"][p]["n_vertices"]`` each), or None
        when the scenario has none
    """

    meta: dict[str, Any]
    rows: NDArray[np.int32]
    t: NDArray[np.float64]
    position: NDArray[np.float64]
    heading: NDArray[np.float64]
    wheels: NDArray[np.float64]
    readings: NDArray[np.float64]
    R: NDArray[np.float64]
    Phi: NDArray[np.float64]
    phi: NDArray[np.float64]
    Psi: NDArray[np.float64]
    D: NDArray[np.float64]
    clearance: NDArray[np.float64]
    branch: NDArray[np.uint8]
    special: NDArray[np.uint8]
    obstacles: NDArray[np.float64]
    pedestrians: NDArray[np.float64] | None = None
    subgoal: NDArray[np.float64] | None = None
    tracks: NDArray[np.float64] | None = None
    polygons: NDArray[np.float64] | None = None


def _script_text(page: str, element_id: str) -> str:
    m = re.search(rf'<script[^>]*\bid="{element_id}"[^>]*>(.*?)</script>', page, re.S)
    if m is None:
        raise ValueError(f"not a fuzzynav replay page: no <script id={element_id!r}>")
    return m.group(1)


def _decode_field(buffer: bytes, desc: dict[str, Any]) -> NDArray[Any]:
    shape = tuple(desc["shape"])
    count = math.prod(shape)
    raw = np.frombuffer(buffer, dtype="<" + desc["dtype"], count=count, offset=desc["offset"])
    raw = raw.reshape(shape)
    if desc["decimals"] is None or desc["dtype"] == "f8":
        return raw.copy()
    if desc["delta"]:
        codes = np.cumsum(raw.astype(np.float64), axis=0)
    else:
        info = np.iinfo(raw.dtype)
        codes = raw.astype(np.float64)
        codes[raw == info.min] = np.nan
        codes[raw == info.min + 1] = -np.inf
        codes[raw == info.max] = np.inf
    return codes / 10.0 ** desc["decimals"]


def decode_replay(page: str) -> ReplayData:
    """Read the log embedded in a page made by :func:`replay_html`.

    Raises
    ------
    ValueError
        If ``page`` is not a fuzzynav replay page of a known format version.
    """
    meta = json.loads(_script_text(page, "fuzzynav-meta"))
    if meta.get("format") != FORMAT or meta.get("version") != FORMAT_VERSION:
        raise ValueError(f"not a {FORMAT} page of version {FORMAT_VERSION}")
    buffer = zlib.decompress(base64.b64decode(_script_text(page, "fuzzynav-data").strip()))
    fields = meta["payload"]["fields"]
    arrays = {name: _decode_field(buffer, desc) for name, desc in fields.items()}
    return ReplayData(meta=meta, **arrays)
