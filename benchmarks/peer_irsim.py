"""IR-SIM worker for ``benchmarks/run.py``: ``python peer_irsim.py < scene.json``.

Builds fuzzynav's ``paper-dynamic`` scene in IR-SIM (``pip install ir-sim``) from the JSON
that ``peers.irsim_scene`` makes of our loaded scenario and configuration, steps it headless
for the same number of ticks as our run and prints its timing as one JSON line. It imports
nothing from fuzzynav, so it can also run under a separate virtual environment.

The scene, written as an IR-SIM YAML world file in a temporary directory:

- **world**: ``step_time`` = our dt; ``collision_mode: unobstructed`` (collisions are
  still detected every tick, but nobody freezes, so every object keeps moving and sensing
  for the whole run, as in our run on the defaults, where nobody collides);
  ``control_mode: auto``.
- **robots**: ``diff`` kinematics, circles of our radius, start pose with our initial
  heading, goal = our target with ``goal_threshold`` = our goal tolerance;
  ``vel_max`` = ``[v_max, 2 v_max / wheel_base]`` (both wheels at +-v_max, units/s and
  rad/s), ``acce`` = ``[a_max, 2 a_max / wheel_base]`` per second (our wheel limit).
  Behaviour ``dash`` (straight to the goal, no avoidance) or ``rvo`` (reciprocal velocity
  obstacles, neighbours within the lidar's reach).
- **lidar**: ``lidar2d`` with 16 beams 22.5 deg apart (``angle_range`` 337.5 deg rotated by
  ``offset`` theta = 11.25 deg, so the beams point at 0, +-22.5, ..., +-157.5, 180 deg like
  ours). IR-SIM's beams are thin rays from the robot's centre, ours are 22.5 deg cones
  measured from the robot's surface (SPEC §3), so ``range_max`` = our range + the robot's
  radius: both see a surface up to ``range`` units from the robot's surface along a beam.
- **static obstacles**: static circles. **moving obstacles**: ``omni`` circles with
  behaviour ``dash`` and ``loop: true`` over our polyline's vertices (a 2-vertex path goes
  back and forth, a longer one is closed, as in ``fuzzynav.motion``); IR-SIM has one speed
  per object, so the worker sets ``vel_max`` to the current segment's speed whenever the
  obstacle's goal changes (a dictionary look-up per obstacle per tick, included in the
  timing). ``goal_threshold`` = 0.6 x the longest step per tick, so an obstacle cannot
  oscillate around a vertex.

Timing: after building the environment (not timed), ``ticks`` calls of ``env.step()``
(plus the per-segment speed update), ``time.perf_counter``; median over ``repeats``
fresh environments (after one untimed warm-up run). Result per behaviour: ``tick_s``
(median wall / ticks [s]), ``walls``, and from the last run the robots' ``arrived`` flags
and final positions, the moving obstacles' final positions ``moving_xy`` (the harness
compares them with ``fuzzynav.motion`` at the same time) and robot 0's lidar layout.
"""

from __future__ import annotations

import json
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml


def world_dict(scene: dict[str, Any], behavior: str) -> dict[str, Any]:
    """The IR-SIM YAML world (as a dict) of the scene JSON."""
    v, wb, a = scene["v_max"], scene["wheel_base"], scene["accel_max"]
    w_max = 2.0 * v / wb  # [rad/s] spinning in place at +-v_max
    alpha = 2.0 * a / wb if math.isfinite(a) else math.inf  # [rad/s^2]
    beams = int(scene["beams"])
    spacing = 2 * math.pi / beams
    max_radius = max(
        [o["radius"] for o in scene["static"] + scene["moving"]]
        + [r["radius"] for r in scene["robots"]]
    )
    robots = []
    for r in scene["robots"]:
        reach = scene["sensor_range"] + r["radius"]  # lidar range from the robot's centre
        beh: dict[str, Any] = {"name": behavior}
        if behavior == "rvo":
            beh.update(
                vxmax=v,
                vymax=v,
                acce=a * scene["dt"] if math.isfinite(a) else 1e9,  # per step
                factor=1.0,
                mode="rvo",
                neighbor_threshold=reach + max_radius,  # centre distance
            )
        robots.append(
            {
                "name": r["name"],
                "kinematics": {"name": "diff"},
                "shape": {"name": "circle", "radius": r["radius"]},
                "state": [*r["start"], r["heading"]],
                "goal": [*r["target"], 0.0],
                "goal_threshold": scene["goal_tolerance"],
                "vel_max": [v, w_max],
                "vel_min": [-v, -w_max],
                "acce": [a, alpha],
                "behavior": beh,
                "sensors": [
                    {
                        "name": "lidar2d",
                        "range_min": 0.0,
                        "range_max": reach,
                        "angle_range": spacing * (beams - 1),
                        "number": beams,
                        "offset": [0.0, 0.0, spacing / 2],
                    }
                ],
            }
        )
    obstacles = []
    for o in scene["static"]:
        obstacles.append(
            {
                "name": o["name"],
                "shape": {"name": "circle", "radius": o["radius"]},
                "state": [*o["center"], 0.0],
                "static": True,
            }
        )
    for o in scene["moving"]:
        verts = o["vertices"]
        s_max = max(o["speeds"])
        obstacles.append(
            {
                "name": o["name"],
                "kinematics": {"name": "omni"},
                "shape": {"name": "circle", "radius": o["radius"]},
                "state": [*verts[0], 0.0],
                # one object: a list of lists would be one goal per object of a group
                "goal": [[[*p, 0.0] for p in [*verts[1:], verts[0]]]],
                "goal_threshold": 0.6 * s_max * scene["dt"],
                "vel_max": [o["speeds"][0], o["speeds"][0]],
                "vel_min": [-s_max, -s_max],
                "behavior": {"name": "dash", "loop": True},
            }
        )
    pad = 20.0
    return {
        "world": {
            "width": scene["width"] + 2 * pad,
            "height": scene["height"] + 2 * pad,
            "offset": [-pad, -pad],
            "step_time": scene["dt"],
            "collision_mode": "unobstructed",
            "control_mode": "auto",
        },
        "robot": robots,
        "obstacle": obstacles,
    }


def segment_speeds(scene: dict[str, Any]) -> list[dict[tuple[float, float], float]]:
    """Per moving obstacle: goal vertex (x, y) -> speed of the segment that ends there."""
    out = []
    for o in scene["moving"]:
        verts = o["vertices"]
        ends = [*verts[1:], verts[0]]  # segment i runs from vertex i to vertex i + 1
        out.append({(float(p[0]), float(p[1])): s for p, s in zip(ends, o["speeds"], strict=True)})
    return out


def _lidar_layout(robot: Any) -> dict[str, Any]:
    """Beam count, bearings [deg, robot frame, wrapped to [-180, 180)] and range_max."""
    lidar = robot.lidar
    bearings = np.degrees(lidar.angle_list + float(lidar.offset[2, 0]))
    bearings = (bearings + 180.0) % 360.0 - 180.0
    return {
        "beams": int(lidar.number),
        "bearings_deg": sorted(float(b) for b in bearings),
        "range_max": float(lidar.range_max),
        "ranges_last_tick": [float(r) for r in lidar.range_data],
    }


def run_once(path: Path, scene: dict[str, Any], ticks: int) -> dict[str, Any]:
    """Build the environment (untimed), step it ``ticks`` times (timed)."""
    import irsim

    env = irsim.make(str(path), headless=True, log_level="ERROR", seed=0)
    moving = [env.get_object_by_name(o["name"]) for o in scene["moving"]]
    speeds = segment_speeds(scene)
    current: list[float] = [float(ob.vel_max[0, 0]) for ob in moving]

    def update_speeds() -> None:
        for k, ob in enumerate(moving):
            g = ob.goal
            s = speeds[k].get((float(g[0, 0]), float(g[1, 0])), current[k])
            if s != current[k]:
                current[k] = s
                ob.vel_max = np.array([[s], [s]])

    t0 = time.perf_counter()
    for _ in range(ticks):
        env.step()
        update_speeds()
    wall = time.perf_counter() - t0
    robots = env.robot_list
    out = {
        "wall": wall,
        "arrived": [bool(r.arrive) for r in robots],
        "final_xy": [[float(r.state[0, 0]), float(r.state[1, 0])] for r in robots],
        "lidar": _lidar_layout(robots[0]),
        "moving_xy": [[float(ob.state[0, 0]), float(ob.state[1, 0])] for ob in moving],
    }
    env.end(0)
    return out


def main() -> int:
    try:
        import irsim  # noqa: F401
    except ImportError:
        print(
            "IR-SIM is not installed: pip install -e '.[bench]' (or pip install ir-sim)",
            file=sys.stderr,
        )
        return 1
    scene = json.load(sys.stdin)
    ticks = int(scene["ticks"])
    result: dict[str, Any] = {"ticks": ticks}
    with tempfile.TemporaryDirectory() as tmp:
        for behavior in scene["behaviors"]:
            path = Path(tmp) / f"{behavior}.yaml"
            path.write_text(yaml.safe_dump(world_dict(scene, behavior), sort_keys=False))
            runs = [run_once(path, scene, ticks) for _ in range(int(scene["repeats"]) + 1)][1:]
            walls = [r["wall"] for r in runs]
            result[behavior] = {
                "tick_s": statistics.median(walls) / ticks,
                "walls": walls,
                "arrived": runs[-1]["arrived"],
                "final_xy": runs[-1]["final_xy"],
                "lidar": runs[-1]["lidar"],
                "moving_xy": runs[-1]["moving_xy"],
            }
    from importlib.metadata import version

    result["ir-sim"] = version("ir-sim")
    result["numpy"] = np.__version__
    sys.stdout.write("\n" + json.dumps(result) + "\n")  # last line: IR-SIM may print first
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
