"""Reactive pedestrians: the social-force model (Helbing & Molnar 1995; Helbing, Farkas &
Vicsek 2000), pure and compiled, no I/O.

Each pedestrian ``i`` is a disk of radius ``r_i`` at ``x_i`` with velocity ``v_i``
[units, units/s, world frame], walking to its current goal ``g_i`` at its preferred
speed ``v0_i``. Its acceleration (force per unit mass) is::

    dv_i/dt = (v0_i e_i - v_i) / tau
            + sum_j [a exp((r_ij - d_ij)/b) w_ij + k g(r_ij - d_ij)] n_ij
                    + kappa g(r_ij - d_ij) ((v_j - v_i) . t_ij) t_ij
            + sum_W [a_W exp((r_i - d_iW)/b_W) + k g(r_i - d_iW)] n_iW
                    - kappa g(r_i - d_iW) (v_i . t_iW) t_iW

with ``e_i = (g_i - x_i) / |g_i - x_i|``; for another agent ``j`` (a pedestrian, or a
robot when ``sees_robots``): ``d_ij = |x_i - x_j|``, ``r_ij = r_i + r_j``, ``n_ij = (x_i -
x_j) / d_ij``, ``t_ij = (-n_y, n_x)``, ``Delta v^t_ji = (v_j - v_i) . t_ij``, ``cos phi_ij
= -n_ij . e_i``, ``w = lambda + (1 - lambda)(1 + cos phi)/2``; ``g(z) = max(z, 0)``. For a
wall segment or an obstacle disk ``W`` (walls, arena sides, polygon edges, static and
moving obstacles; obstacles count as at rest in the friction term): ``d_iW`` is the
distance from ``x_i`` to the segment or to the disk's *surface*, ``n_iW`` points from the
nearest point of ``W`` to ``x_i``.

Constants (:class:`fuzzynav.scenario.SocialForceSpec`, SI, the 2000 paper's values) are
turned into fuzzynav's units with ``L = metres_per_unit`` [m]: ``a = A / (m L)``,
``a_W = A_W / (m L)`` [units/s^2], ``b = B / L``, ``b_W = B_W / L`` [units], ``k = k_SI / m``
[1/s^2], ``kappa = kappa_SI L / m`` [1/(unit s)]. A term whose surface gap exceeds
``cutoff`` ranges (``d_ij - r_ij > cutoff b``, ``d_iW - r_i > cutoff b_W``: its factor
``exp((r - d)/b)`` is below ``exp(-cutoff)``) is skipped; for two agents the test is made
on squared centre distances, ``d_ij**2 > (r_ij + cutoff b)**2``, before any square root.

Integration: ``substeps`` semi-implicit Euler steps of ``h = dt / substeps`` per tick,
all pedestrians at once from the positions at the start of each substep: ``v <- v + h
a(x, v)``, then ``|v|`` clipped to ``max_speed``, then ``x <- x + h v``. During a tick the
robots and the moving obstacles stay where they were at its start (tick ``k``): the
pedestrians react to the same state the robots' controllers see, and the robots sense
the pedestrians at tick ``k + 1`` where this step leaves them (``docs/simulator.md``).

Only ``+ - * /``, ``sqrt`` and :mod:`fuzzynav.fpmath`'s ``exp`` and ``hypot`` are used, so
the results are the same bits on every machine.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from fuzzynav import fpmath as fm
from fuzzynav.scenario import Scenario, SocialForceSpec

__all__ = ["CrowdModel", "CrowdState", "ForceConstants", "social_force"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class ForceConstants:
    """The model's constants in fuzzynav's units (see the module docstring).

    Attributes
    ----------
    tau : relaxation time [s]
    a, a_wall : repulsion strengths [units/s^2]
    b, b_wall : repulsion ranges [units]
    k : body force [1/s^2]
    kappa : sliding friction [1/(unit s)]
    anisotropy : lambda in [0, 1]
    cutoff : skip exponential factors below exp(-cutoff)
    substeps : integration steps per tick
    """

    tau: float
    a: float
    b: float
    a_wall: float
    b_wall: float
    k: float
    kappa: float
    anisotropy: float
    cutoff: float
    substeps: int

    @classmethod
    def from_spec(cls, spec: SocialForceSpec) -> ForceConstants:
        """Convert the SI parameters with ``L = spec.metres_per_unit``."""
        length, mass = spec.metres_per_unit, spec.mass
        return cls(
            tau=spec.tau,
            a=spec.A / (mass * length),
            b=spec.B / length,
            a_wall=spec.A_wall / (mass * length),
            b_wall=spec.B_wall / length,
            k=spec.k / mass,
            kappa=spec.kappa * length / mass,
            anisotropy=spec.anisotropy,
            cutoff=spec.cutoff,
            substeps=spec.substeps,
        )


@dataclass
class CrowdState:
    """The pedestrians' changing state.

    Attributes
    ----------
    position : (P, 2) centres [units, world frame]; NaN while absent
    velocity : (P, 2) [units/s, world frame]; zero while absent
    leg : (P,) index of the current goal
    present : (P,) bool; false once gone (or waiting to respawn)
    """

    position: FloatArray
    velocity: FloatArray
    leg: NDArray[np.int64]
    present: BoolArray


@dataclass(frozen=True)
class CrowdModel:
    """The fixed part of the crowd, built once from a scenario's ``pedestrians``.

    Attributes
    ----------
    names : (P,) names
    start : (P, 2) [units, world frame]
    goals : (P, G, 2) goals in order, padded with the last [units, world frame]
    n_goals : (P,)
    radius, preferred_speed, max_speed : (P,) [units, units/s, units/s]
    sees_robots, respawn : (P,) bool
    constants : the force constants in units
    """

    names: tuple[str, ...]
    start: FloatArray
    goals: FloatArray
    n_goals: NDArray[np.int64]
    radius: FloatArray
    preferred_speed: FloatArray
    max_speed: FloatArray
    sees_robots: BoolArray
    respawn: BoolArray
    constants: ForceConstants

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> CrowdModel:
        peds = scenario.pedestrians
        p = len(peds)
        g = max((len(q.goal) for q in peds), default=1)
        goals = np.zeros((p, g, 2))
        for i, q in enumerate(peds):
            pts = np.asarray(q.goal, dtype=float)
            goals[i, : len(pts)] = pts
            goals[i, len(pts) :] = pts[-1]
        return cls(
            names=tuple(q.name for q in peds),
            start=np.array([q.start for q in peds], dtype=float).reshape(p, 2),
            goals=goals,
            n_goals=np.array([len(q.goal) for q in peds], dtype=np.int64),
            radius=np.array([q.radius for q in peds], dtype=float),
            preferred_speed=np.array([q.preferred_speed for q in peds], dtype=float),
            max_speed=np.array([q.max_speed_or_default for q in peds], dtype=float),
            sees_robots=np.array([q.sees_robots for q in peds], dtype=bool),
            respawn=np.array([q.respawn for q in peds], dtype=bool),
            constants=ForceConstants.from_spec(scenario.social_force),
        )

    @classmethod
    def none(cls) -> CrowdModel:
        """No pedestrians (P = 0), with the default constants: the crowd of a world
        without pedestrians."""
        return cls(
            names=(),
            start=np.zeros((0, 2)),
            goals=np.zeros((0, 1, 2)),
            n_goals=np.zeros(0, dtype=np.int64),
            radius=np.zeros(0),
            preferred_speed=np.zeros(0),
            max_speed=np.zeros(0),
            sees_robots=np.zeros(0, dtype=bool),
            respawn=np.zeros(0, dtype=bool),
            constants=ForceConstants.from_spec(SocialForceSpec()),
        )

    @property
    def n(self) -> int:
        """Number of pedestrians P."""
        return len(self.names)

    def initial_state(self) -> CrowdState:
        """Everyone present at their start, at rest, heading for their first goal."""
        p = self.n
        return CrowdState(
            position=self.start.copy(),
            velocity=np.zeros((p, 2)),
            leg=np.zeros(p, dtype=np.int64),
            present=np.ones(p, dtype=bool),
        )

    def current_goals(self, state: CrowdState) -> FloatArray:
        """(P, 2) the goal each pedestrian walks to [units, world frame]."""
        leg = np.minimum(state.leg, self.n_goals - 1)
        return self.goals[np.arange(self.n), leg]

    def accelerations(
        self,
        state: CrowdState,
        robot_centers: FloatArray,
        robot_radii: FloatArray,
        robot_velocities: FloatArray,
        disk_centers: FloatArray,
        disk_radii: FloatArray,
        walls_a: FloatArray,
        walls_b: FloatArray,
    ) -> FloatArray:
        """(P, 2) the social-force acceleration of every pedestrian [units/s^2] (zero
        for absent ones); arguments as for :meth:`step`."""
        c = self.constants
        return social_force(
            state.position,
            state.velocity,
            self.current_goals(state),
            state.present,
            self.radius,
            self.preferred_speed,
            self.sees_robots,
            robot_centers,
            robot_radii,
            robot_velocities,
            disk_centers,
            disk_radii,
            walls_a,
            walls_b,
            c,
        )

    def step(
        self,
        state: CrowdState,
        dt: float,
        robot_centers: FloatArray,
        robot_radii: FloatArray,
        robot_velocities: FloatArray,
        disk_centers: FloatArray,
        disk_radii: FloatArray,
        walls_a: FloatArray,
        walls_b: FloatArray,
    ) -> list[str]:
        """Advance the crowd by one tick ``dt`` [s] (mutates ``state``).

        Parameters
        ----------
        state : the crowd at the start of the tick
        dt : the tick [s]
        robot_centers, robot_radii, robot_velocities : (N, 2), (N,), (N, 2) the robots'
            body centres [units], radii [units] and velocities [units/s], world frame
        disk_centers, disk_radii : (D, 2), (D,) obstacle disks (static and moving)
        walls_a, walls_b : (W, 2) wall segments (walls, arena sides, polygon edges)

        Returns
        -------
        list of str
            What happened at the end of the tick, in pedestrian order: ``"NAME left"``
            when one reached its last goal, ``"NAME respawned"`` when one reappeared.
        """
        c = self.constants
        _integrate(
            state.position,
            state.velocity,
            self.current_goals(state),
            state.present,
            self.radius,
            self.preferred_speed,
            self.max_speed,
            self.sees_robots,
            np.ascontiguousarray(robot_centers, dtype=np.float64),
            np.ascontiguousarray(robot_radii, dtype=np.float64),
            np.ascontiguousarray(robot_velocities, dtype=np.float64),
            np.ascontiguousarray(disk_centers, dtype=np.float64),
            np.ascontiguousarray(disk_radii, dtype=np.float64),
            np.ascontiguousarray(walls_a, dtype=np.float64),
            np.ascontiguousarray(walls_b, dtype=np.float64),
            dt / c.substeps,
            c.substeps,
            c.tau,
            c.a,
            c.b,
            c.a_wall,
            c.b_wall,
            c.k,
            c.kappa,
            c.anisotropy,
            c.cutoff,
        )
        return self._arrivals(state, robot_centers, robot_radii)

    def _arrivals(
        self, state: CrowdState, robot_centers: FloatArray, robot_radii: FloatArray
    ) -> list[str]:
        """Goals reached (a goal is reached within the pedestrian's radius), the last
        goal's leavers, and respawns at a free start (no robot or present pedestrian
        within twice the radius of the start, surface to centre)."""
        notes: list[str] = []
        goals = self.goals[np.arange(self.n), np.minimum(state.leg, self.n_goals - 1)]
        to_go = fm.np_hypot(goals[:, 0] - state.position[:, 0], goals[:, 1] - state.position[:, 1])
        for i in np.flatnonzero(state.present & (to_go <= self.radius)):
            state.leg[i] += 1
            if state.leg[i] == self.n_goals[i]:
                state.present[i] = False
                state.position[i] = np.nan
                state.velocity[i] = 0.0
                notes.append(f"{self.names[i]} left")
        for j in np.flatnonzero(~state.present & self.respawn):
            if self._start_is_free(int(j), state, robot_centers, robot_radii):
                state.present[j] = True
                state.position[j] = self.start[j]
                state.velocity[j] = 0.0
                state.leg[j] = 0
                notes.append(f"{self.names[j]} respawned")
        return notes

    def _start_is_free(
        self, i: int, state: CrowdState, robot_centers: FloatArray, robot_radii: FloatArray
    ) -> bool:
        s = self.start[i]
        room = 2.0 * self.radius[i]
        rc = np.asarray(robot_centers, dtype=np.float64).reshape(-1, 2)
        if (fm.np_hypot(rc[:, 0] - s[0], rc[:, 1] - s[1]) < room + robot_radii).any():
            return False
        here = state.present
        pos = state.position[here]
        return not (
            fm.np_hypot(pos[:, 0] - s[0], pos[:, 1] - s[1]) < room + self.radius[here]
        ).any()


def social_force(
    position: FloatArray,
    velocity: FloatArray,
    goal: FloatArray,
    present: BoolArray,
    radius: FloatArray,
    preferred_speed: FloatArray,
    sees_robots: BoolArray,
    robot_centers: FloatArray,
    robot_radii: FloatArray,
    robot_velocities: FloatArray,
    disk_centers: FloatArray,
    disk_radii: FloatArray,
    walls_a: FloatArray,
    walls_b: FloatArray,
    constants: ForceConstants,
) -> FloatArray:
    """The acceleration of every pedestrian (the module docstring's equation).

    Parameters
    ----------
    position, velocity : (P, 2) [units, units/s, world frame]
    goal : (P, 2) current goals [units]
    present : (P,) bool; absent pedestrians feel and exert nothing
    radius, preferred_speed : (P,) [units, units/s]
    sees_robots : (P,) bool
    robot_centers, robot_radii, robot_velocities : (N, 2), (N,), (N, 2)
    disk_centers, disk_radii : (D, 2), (D,) obstacle disks
    walls_a, walls_b : (W, 2) segments
    constants : :class:`ForceConstants`

    Returns
    -------
    (P, 2) [units/s^2, world frame]
    """
    c = constants
    out = np.zeros((position.shape[0], 2))
    _forces(
        np.ascontiguousarray(position, dtype=np.float64),
        np.ascontiguousarray(velocity, dtype=np.float64),
        np.ascontiguousarray(goal, dtype=np.float64),
        np.ascontiguousarray(present, dtype=np.bool_),
        np.ascontiguousarray(radius, dtype=np.float64),
        np.ascontiguousarray(preferred_speed, dtype=np.float64),
        np.ascontiguousarray(sees_robots, dtype=np.bool_),
        np.ascontiguousarray(robot_centers, dtype=np.float64).reshape(-1, 2),
        np.ascontiguousarray(robot_radii, dtype=np.float64).reshape(-1),
        np.ascontiguousarray(robot_velocities, dtype=np.float64).reshape(-1, 2),
        np.ascontiguousarray(disk_centers, dtype=np.float64).reshape(-1, 2),
        np.ascontiguousarray(disk_radii, dtype=np.float64).reshape(-1),
        np.ascontiguousarray(walls_a, dtype=np.float64).reshape(-1, 2),
        np.ascontiguousarray(walls_b, dtype=np.float64).reshape(-1, 2),
        c.tau,
        c.a,
        c.b,
        c.a_wall,
        c.b_wall,
        c.k,
        c.kappa,
        c.anisotropy,
        c.cutoff,
        out,
    )
    return out


# -- compiled kernels ----------------------------------------------------------------------

_JIT: dict[str, Any] = {"cache": True, "error_model": "numpy", "fastmath": False}


@njit(**_JIT)
def _agent_term(
    px, py, vx, vy, ex, ey, ri, qx, qy, wx, wy, rj, a, b, k, kappa, lam, cutoff, acc
):  # pragma: no cover - compiled
    """Add the force of an agent at ``q`` (velocity ``w``, radius ``rj``) on the one at
    ``p`` (velocity ``v``, desired direction ``e``, radius ``ri``) to ``acc``."""
    dx = px - qx
    dy = py - qy
    reach = ri + rj + cutoff * b  # beyond it (surface gap > cutoff b) the term is skipped
    if dx * dx + dy * dy > reach * reach:
        return
    d = fm.hypot(dx, dy)
    if d == 0.0:
        return
    gap = ri + rj - d
    nx = dx / d
    ny = dy / d
    cos_phi = -(nx * ex + ny * ey)
    w = lam + (1.0 - lam) * (1.0 + cos_phi) * 0.5
    f = a * fm.exp(gap / b) * w
    if gap > 0.0:
        f += k * gap
        tx = -ny
        ty = nx
        slide = kappa * gap * ((wx - vx) * tx + (wy - vy) * ty)
        acc[0] += slide * tx
        acc[1] += slide * ty
    acc[0] += f * nx
    acc[1] += f * ny


@njit(**_JIT)
def _obstacle_term(
    px, py, vx, vy, ri, dx, dy, d, surface, a, b, k, kappa, cutoff, acc
):  # pragma: no cover - compiled
    """Add the force of an obstacle whose nearest point is ``(dx, dy)`` away from ``p``
    (``d = |(dx, dy)|``, the gap to its surface ``surface``) to ``acc``."""
    if d == 0.0:
        return
    gap = ri - surface
    if gap < 0.0 and -gap > cutoff * b:
        return
    nx = dx / d
    ny = dy / d
    f = a * fm.exp(gap / b)
    if gap > 0.0:
        f += k * gap
        tx = -ny
        ty = nx
        slide = -kappa * gap * (vx * tx + vy * ty)
        acc[0] += slide * tx
        acc[1] += slide * ty
    acc[0] += f * nx
    acc[1] += f * ny


@njit(**_JIT)
def _forces(
    pos, vel, goal, present, radius, v0, sees, rc, rr, rv, dc, dr, wa, wb,
    tau, a, b, aw, bw, k, kappa, lam, cutoff, out,
):  # fmt: skip  # pragma: no cover - compiled
    p = pos.shape[0]
    acc = np.zeros(2)
    for i in range(p):
        out[i, 0] = 0.0
        out[i, 1] = 0.0
        if not present[i]:
            continue
        px = pos[i, 0]
        py = pos[i, 1]
        vx = vel[i, 0]
        vy = vel[i, 1]
        ri = radius[i]
        gx = goal[i, 0] - px
        gy = goal[i, 1] - py
        g = fm.hypot(gx, gy)
        ex = 0.0
        ey = 0.0
        if g > 0.0:
            ex = gx / g
            ey = gy / g
        # driving term (v0 e - v) / tau
        acc[0] = (v0[i] * ex - vx) / tau
        acc[1] = (v0[i] * ey - vy) / tau
        for j in range(p):
            if j == i or not present[j]:
                continue
            _agent_term(
                px, py, vx, vy, ex, ey, ri, pos[j, 0], pos[j, 1], vel[j, 0], vel[j, 1],
                radius[j], a, b, k, kappa, lam, cutoff, acc,
            )  # fmt: skip
        if sees[i]:
            for j in range(rc.shape[0]):
                _agent_term(
                    px, py, vx, vy, ex, ey, ri, rc[j, 0], rc[j, 1], rv[j, 0], rv[j, 1],
                    rr[j], a, b, k, kappa, lam, cutoff, acc,
                )  # fmt: skip
        for j in range(dc.shape[0]):
            dx = px - dc[j, 0]
            dy = py - dc[j, 1]
            d = fm.hypot(dx, dy)
            _obstacle_term(px, py, vx, vy, ri, dx, dy, d, d - dr[j], aw, bw, k, kappa, cutoff, acc)
        for j in range(wa.shape[0]):
            # nearest point of the segment a-b to p
            sx = wb[j, 0] - wa[j, 0]
            sy = wb[j, 1] - wa[j, 1]
            ss = sx * sx + sy * sy
            u = ((px - wa[j, 0]) * sx + (py - wa[j, 1]) * sy) / ss
            u = min(max(u, 0.0), 1.0)
            dx = px - (wa[j, 0] + u * sx)
            dy = py - (wa[j, 1] + u * sy)
            d = fm.hypot(dx, dy)
            _obstacle_term(px, py, vx, vy, ri, dx, dy, d, d, aw, bw, k, kappa, cutoff, acc)
        out[i, 0] = acc[0]
        out[i, 1] = acc[1]


@njit(**_JIT)
def _integrate(
    pos, vel, goal, present, radius, v0, vmax, sees, rc, rr, rv, dc, dr, wa, wb,
    h, substeps, tau, a, b, aw, bw, k, kappa, lam, cutoff,
):  # fmt: skip  # pragma: no cover - compiled
    p = pos.shape[0]
    acc = np.zeros((p, 2))
    for _ in range(substeps):
        _forces(
            pos, vel, goal, present, radius, v0, sees, rc, rr, rv, dc, dr, wa, wb,
            tau, a, b, aw, bw, k, kappa, lam, cutoff, acc,
        )  # fmt: skip
        for i in range(p):
            if not present[i]:
                continue
            vx = vel[i, 0] + h * acc[i, 0]
            vy = vel[i, 1] + h * acc[i, 1]
            speed = math.sqrt(vx * vx + vy * vy)
            if speed > vmax[i]:
                scale = vmax[i] / speed
                vx *= scale
                vy *= scale
            vel[i, 0] = vx
            vel[i, 1] = vy
            pos[i, 0] += h * vx
            pos[i, 1] += h * vy
