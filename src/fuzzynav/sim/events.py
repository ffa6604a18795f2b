"""Collisions and arrivals, detected on the state after each tick."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fuzzynav.config import Config
from fuzzynav.record import Event
from fuzzynav.scenario import Scenario
from fuzzynav.spatial import check_bodies
from fuzzynav.world import Layout, WorldState

FloatArray = NDArray[np.float64]


def detect_events(
    state: WorldState, layout: Layout, scenario: Scenario, config: Config, events: list[Event]
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Record new collisions and arrivals at the current state (mutates ``state``).

    A robot whose body overlaps another body (gap < 0; the pedestrians present count,
    kind ``"pedestrian"``) collides with the nearest one; an
    active robot whose axle centre is within ``navigator.goal_tolerance`` of its target
    arrives. Each appends an :class:`~fuzzynav.record.Event` at ``state.time`` [s] and
    sets ``state.collided`` / ``state.arrived``.

    Returns
    -------
    centers : (N, 2) robot body centres [units, world frame]
    disk_centers, disk_radii : (B, 2), (B,) every disk body (robots first) [units]
    clearance : (N,) surface distance to the nearest other body [units] at this state,
        which the next tick senses and logs
    """
    moving_c, moving_r = state.moving, layout.moving_radii
    names = layout.body_names
    kinds = layout.body_kinds
    crowd = state.crowd
    if crowd is not None:  # the pedestrians present are disks after the moving obstacles
        here = np.flatnonzero(crowd.present)
        moving_c = np.concatenate([moving_c, crowd.position[here]])
        moving_r = np.concatenate([moving_r, layout.crowd.radius[here]])
        names = names + tuple(layout.crowd.names[i] for i in here)
        kinds = kinds + ("pedestrian",) * here.shape[0]
    centers, disk_c, disk_r, gap, nearest, dist, pending = check_bodies(
        state.pose,
        config.robot.axle_offset,
        layout.robot_radius,
        layout.static_centers,
        layout.static_radii,
        moving_c,
        moving_r,
        layout.walls_a,
        layout.walls_b,
        layout.target,
        state.collided,
        state.active,
        config.navigator.goal_tolerance,
    )
    if not pending:
        return centers, disk_c, disk_r, gap
    names = names + layout.wall_names
    kinds = kinds + layout.wall_kinds
    for i in np.flatnonzero((gap < 0) & ~state.collided):
        j = int(nearest[i])
        events.append(Event(state.time, scenario.robots[i].name, "collision", names[j], kinds[j]))
        state.collided[i] = True
    for i in np.flatnonzero((dist <= config.navigator.goal_tolerance) & state.active):
        events.append(Event(state.time, scenario.robots[i].name, "arrived"))
        state.arrived[i] = True
    return centers, disk_c, disk_r, gap
