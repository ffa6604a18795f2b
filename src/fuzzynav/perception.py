"""Perception from 16 range readings: segments (bodies) and multi-target tracks.

Pure computation for all robots at once, with per-robot state in preallocated arrays and
compiled (numba) kernels. Everything is in the **odometry frame** (the world frame at the
start, as the robot's dead reckoning sees it): the echo points are placed with the robot's
own pose estimate, so a static body keeps a fixed position in that frame while the robot
drives and turns, and a track's velocity is the body's velocity over ground (the robot's
own motion is compensated), up to the drift of the odometry.

1. **Segmentation** (:func:`segment`). Echo point of beam ``i``:
   ``p_i = c + (r + d_i) (cos, sin)(theta + a_i)``, on the beam's axis; its *reach*
   ``r + d_i`` is its distance from the robot's centre. The beams are taken in angular
   order (:data:`ANGULAR_ORDER`; the bearing table alternates left and right), and two
   angularly adjacent echoing beams are linked when their points are closer than
   ``gap + gap_ratio * min(reach)``; the ring wraps around (s13 at +157.5 deg is next
   to s15 at -180 deg). A run of linked beams is a segment.

   *Structure.* A segment's ``extent`` is the largest distance between two of its
   echoes, each placed in its cone where the two come closest: a lower bound of the
   body's true extent (noise aside), so that a disk of diameter below
   ``structure_extent`` is never structure, whatever its range. A segment of larger
   extent is **structure** (a wall, a polygon edge, a large body). Optionally
   (``flat_margin`` finite; off by default) so is a segment flatter than any disk of
   radius ``structure_extent / 2`` (its nearest beam's two neighbours read farther than
   such a disk would allow, by the edge-angle relation below, with a margin of
   ``flat_margin``): a wall near the robot, whose extent bound is small. (In a trial of
   1500 random disks of radius 2.5-6 units 0.5-15.5 units from the robot, and 1500
   walls 4.5-30 units away, alone in view, with ``flat_margin=4, line_ratio=0.05,
   line_noise=6``: without noise no disk was structure and 99.9 % of the wall echoes
   were; with noise 0.3, 1.3 % of the disks and 92 % of the wall echoes. In runs of
   fuzzy-plus, seeds 1004-1011 of four families, it made no difference without noise
   and cost 4 of 32 arrivals in ``corridor`` with noise 0.3, hence off by default.)
   Walls are then
   followed along their line: an echo of a wall lies on its cone's edge towards the
   wall's foot (the segment's nearest beam), so from the foot outwards each beam must
   read what the line through the previous two edge points predicts; the first beam
   that reads nearer (by more than ``line_tolerance + line_ratio * t + line_noise *
   range_sigma``) is another
   body, and the segment is cut there; and a neighbouring echo just beyond a structure
   segment's end that reads what its line predicts is the wall's grazing tail and
   joins it (its echo is far from the others on the beam axes). Structure: centre the
   mean of its points, radius half its extent; it never gets a velocity.

   *Disks.* Any other segment is taken as a disk. Its nearest beam ``m`` (smallest
   reach ``rho_m``) is taken to contain the direction of the disk's centre (in the
   cone model that beam reads ``|centre| - R``, the others more), so the centre is at
   ``rho_m + R`` along a bearing within +-11.25 deg of beam ``m``'s axis. A
   neighbouring beam sees the disk on the edge of its cone nearest the centre, at
   ``t`` with ``R^2 = D^2 + t^2 - 2 D t cos g`` (``D = rho_m + R``, ``g`` the angle
   from the centre's direction to that edge). This is how the cone is handled:

   - one beam (no neighbour echoes): ``R = default_radius`` (a robot), the bearing of
     the beam's axis, lateral std ``bearing_sigma_one`` (6.5 deg, about a bearing
     uniform in the 22.5 deg cone); the tracker then uses only its range (below);
   - two beams: ``R = default_radius``, and the neighbour's ``t`` gives ``g``, hence
     the bearing (exact when the body's radius is the default); lateral std
     ``bearing_sigma_many``;
   - both neighbours echo: ``R`` solves ``g_prev(R) + g_next(R) = 2 (22.5 - 11.25)
     deg`` (bisection on ``[min_radius, structure_extent / 2]``; exact without noise),
     and the bearing follows. With ``range_sigma > 0`` this fit is ill-conditioned,
     so it is combined with the prior ``default_radius +- radius_sigma`` by inverse
     variances, the fit's variance propagated from the readings' noise.

   The measurement covariance has the radius variance ``+ range_sigma^2`` along the
   bearing and ``(distance * bearing_sigma)^2`` across it.

2. **Tracking** (:class:`Tracker`). At most ``K`` tracks per robot, each a
   constant-velocity Kalman filter, state ``(x, y, vx, vy)`` [units, units/s, odometry
   frame], process noise of a continuous white acceleration of intensity
   ``accel_noise`` [units^2/s^3]. Each tick: predict every track by ``dt``; gate each
   (track, segment) pair of the same kind (body with body, structure with structure) by
   the Mahalanobis distance of the innovation (``d^2 < gate``); assign greedily, the
   smallest ``d^2`` first; update the assigned tracks (Joseph form) by the segment's
   centre -- except for a one-beam segment, whose bearing is only known to lie in the
   cone: it updates by its distance from the robot's centre only (an EKF on
   ``|p - c|``), then, if the track's bearing left the band
   ``axis +- (beam_half_angle + asin(R / distance))``, by the bearing of the band's
   nearer edge (an EKF update, variance ``bearing_sigma_many^2``). (Taking the axis as
   the bearing made a static body seen by one beam slide with the robot.) A track not
   assigned counts a miss and is deleted after ``delete_misses`` misses in a row
   (``tentative_misses`` before it is confirmed); it is confirmed after
   ``confirm_hits`` hits. Unassigned body segments start tracks, the nearest first, in
   free slots (evicting a structure track when none is free); structure segments then
   take the free slots left. Structure tracks follow a random walk (velocity held at 0).

The state arrays of a :class:`Tracker` are public attributes, shapes ``(N, K, ...)``;
see the class docstring.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray

from fuzzynav import fpmath as fm
from fuzzynav.fuzzy.fast import JIT
from fuzzynav.sensor_layout import N_SENSORS, SENSOR_BEARINGS_RAD

__all__ = [
    "ANGULAR_ORDER",
    "Segments",
    "Tracker",
    "TrackerParams",
    "segment",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

#: Sensor indices in increasing bearing, -180 deg (s15) to +157.5 deg (s13), shape (16,).
ANGULAR_ORDER: IntArray = np.argsort(SENSOR_BEARINGS_RAD, kind="stable").astype(np.int64)
ANGULAR_ORDER.setflags(write=False)
#: Angle between two adjacent beams [rad].
_SPACING = 2.0 * math.pi / N_SENSORS


@dataclass(frozen=True)
class TrackerParams:
    """Parameters of segmentation and tracking (lengths in units, times in s).

    Attributes
    ----------
    max_tracks : K, tracks per robot
    gap : adjacent echo points closer than ``gap + gap_ratio * min(reach)`` join one
        segment [units]
    gap_ratio : see ``gap`` [-]; reach = distance of the echo point from the robot centre
    structure_extent : a segment whose extent (a lower bound of the body's size, see the
        module docstring) is above this is structure [units]
    default_radius : assumed radius of a body seen by one beam [units] (4 = a robot)
    min_radius : smallest radius estimate [units]
    beam_half_angle : half-angle of a beam's cone [deg] (``config.sensors.beam_half_angle``)
    radius_sigma : std of the centre's distance along the bearing from a wrong radius [units]
    range_sigma : std of the readings' noise [units] (``config.sensors.noise``)
    bearing_sigma_one, bearing_sigma_many : std of the centre's bearing for a body seen by
        one beam / several beams [deg]
    accel_noise : intensity q of the white acceleration of the constant-velocity model
        [units^2/s^3]
    initial_speed_sigma : std of each velocity component of a new track [units/s]
    gate : Mahalanobis gate on the innovation, d^2 < gate (9.21: 99 % for 2 dof) [-]
    confirm_hits : hits to confirm a track
    delete_misses : misses in a row that delete a confirmed track
    tentative_misses : misses in a row that delete a track not yet confirmed
    radius_alpha : weight of a new radius measurement in the track's running radius [-]
    structure_noise : random-walk intensity of a structure track's position [units^2/s]
    moving_speed : a track moves when its speed is above this [units/s] ...
    moving_gate : ... and ``v' P_vv^-1 v`` is above this (the speed is significant) [-]
    line_tolerance, line_ratio, line_noise : an echo next to the end of a structure
        segment is on the segment's line when it reads within ``line_tolerance +
        line_ratio * t + line_noise * range_sigma`` of the line's prediction ``t``
        [units, -, -]
    flat_margin : a segment is structure when even the largest disk misses its nearest
        beam's neighbours' edge angles by more than this [deg] (see the module docstring);
        ``inf`` (default) turns that test off. (With ``flat_margin=4, line_ratio=0.05,
        line_noise=6`` more wall echoes are structure, but fuzzy-plus did a little worse
        in noisy corridors: see the module docstring.)
    """

    max_tracks: int = 8
    gap: float = 4.0
    gap_ratio: float = 0.3
    structure_extent: float = 12.0
    default_radius: float = 4.0
    min_radius: float = 0.5
    beam_half_angle: float = 11.25
    radius_sigma: float = 1.0
    range_sigma: float = 0.0
    bearing_sigma_one: float = 6.5
    bearing_sigma_many: float = 5.0
    accel_noise: float = 1.0
    initial_speed_sigma: float = 4.0
    gate: float = 9.21
    confirm_hits: int = 3
    delete_misses: int = 5
    tentative_misses: int = 2
    radius_alpha: float = 0.2
    structure_noise: float = 4.0
    moving_speed: float = 0.5
    moving_gate: float = 4.0
    line_tolerance: float = 1.0
    line_ratio: float = 0.1
    flat_margin: float = math.inf
    line_noise: float = 0.0

    def __post_init__(self) -> None:
        if self.max_tracks < 1:
            raise ValueError(f"max_tracks must be >= 1, got {self.max_tracks}")
        for name in ("gap", "structure_extent", "default_radius", "min_radius", "gate"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        if self.confirm_hits < 1 or self.delete_misses < 1 or self.tentative_misses < 1:
            raise ValueError("confirm_hits, delete_misses and tentative_misses must be >= 1")

    def packed(self) -> FloatArray:
        """The scalars the kernels read, in the order of the ``_P_*`` indices."""
        d2r = math.pi / 180.0
        return np.array(
            [
                self.gap,
                self.gap_ratio,
                self.structure_extent,
                self.default_radius,
                self.min_radius,
                self.beam_half_angle * d2r,
                self.radius_sigma,
                self.range_sigma,
                self.bearing_sigma_one * d2r,
                self.bearing_sigma_many * d2r,
                self.accel_noise,
                self.initial_speed_sigma,
                self.gate,
                float(self.confirm_hits),
                float(self.delete_misses),
                float(self.tentative_misses),
                self.radius_alpha,
                self.structure_noise,
                self.moving_speed,
                self.moving_gate,
                self.line_tolerance,
                self.line_ratio,
                self.flat_margin * d2r,
                self.line_noise,
                *_separation_cosines(self.beam_half_angle * d2r),
            ]
        )


def _separation_cosines(beta: float) -> list[float]:
    """cos of the smallest angle [rad] between two cones ``q = 0 .. 15`` beams apart."""
    out = []
    for q in range(N_SENSORS):
        sep = q * _SPACING
        out.append(float(fm.cos(max(0.0, min(sep, 2.0 * math.pi - sep) - 2.0 * beta))))
    return out


(
    _P_GAP,
    _P_GAP_RATIO,
    _P_STRUCT,
    _P_RADIUS,
    _P_MIN_RADIUS,
    _P_BETA,
    _P_RADIUS_SIGMA,
    _P_RANGE_SIGMA,
    _P_BEAR_ONE,
    _P_BEAR_MANY,
    _P_ACCEL,
    _P_SPEED0,
    _P_GATE,
    _P_CONFIRM,
    _P_DELETE,
    _P_TENTATIVE,
    _P_ALPHA,
    _P_STRUCT_NOISE,
    _P_MOVING_SPEED,
    _P_MOVING_GATE,
    _P_LINE_TOL,
    _P_LINE_RATIO,
    _P_FLAT,
    _P_LINE_NOISE,
    _P_SEP_COS,  # 16 entries: cos of the smallest angle between cones q beams apart
) = range(25)


@dataclass(frozen=True)
class Segments:
    """The segments of one tick, for N robots (at most 16 per robot).

    Attributes
    ----------
    count : (N,) int, segments of each robot; entries ``>= count[i]`` are unused
    centre : (N, 16, 2) estimated body centre [units, odometry frame]
    cov : (N, 16, 2, 2) its measurement covariance [units^2, odometry frame]
    radius : (N, 16) estimated radius [units]
    extent : (N, 16) largest distance between two echo points of the segment [units]
    structure : (N, 16) bool, extent above ``structure_extent`` (wall, edge, large body)
    beams : (N, 16) number of beams in the segment
    distance : (N, 16) distance of the estimated centre from the robot's centre [units]
    bearing : (N, 16) its bearing [rad, odometry frame]
    beam_segment : (N, 16) int, segment of each sensor (sensor index order), -1 for no echo
    """

    count: IntArray
    centre: FloatArray
    cov: FloatArray
    radius: FloatArray
    extent: FloatArray
    structure: BoolArray
    beams: IntArray
    distance: FloatArray
    bearing: FloatArray
    beam_segment: IntArray


def _empty_segments(n: int) -> Segments:
    return Segments(
        count=np.zeros(n, dtype=np.int64),
        centre=np.zeros((n, N_SENSORS, 2)),
        cov=np.zeros((n, N_SENSORS, 2, 2)),
        radius=np.zeros((n, N_SENSORS)),
        extent=np.zeros((n, N_SENSORS)),
        structure=np.zeros((n, N_SENSORS), dtype=np.bool_),
        beams=np.zeros((n, N_SENSORS), dtype=np.int64),
        distance=np.zeros((n, N_SENSORS)),
        bearing=np.zeros((n, N_SENSORS)),
        beam_segment=np.full((n, N_SENSORS), -1, dtype=np.int64),
    )


# -- segmentation kernel ----------------------------------------------------------------------


@njit(**JIT)
def _segment_one(
    i, centre, heading, radius, readings, rho, p, bearings, order,
    count, seg_c, seg_cov, seg_r, seg_ext, seg_struct, seg_beams, seg_d, seg_b, beam_seg,
    wf, wb, wi,
):  # fmt: skip  # pragma: no cover - compiled
    """Segment the readings of robot ``i`` into the ``seg_*`` rows of robot ``i``.

    ``wf (4, 16)``, ``wb (2, 16)``, ``wi (3, 16)``: scratch (float, bool, int).
    """
    n = order.shape[0]
    r0 = radius[i]
    cx, cy = centre[i, 0], centre[i, 1]
    px = wf[0]  # echo points and reaches, in angular order
    py = wf[1]
    reach = wf[2]
    ang = wf[3]  # beam axis angle [rad, odometry frame]
    echo = wb[0]
    for k in range(n):
        j = order[k]
        a = heading[i] + bearings[j]
        s, c = fm.sincos(a)
        ang[k] = a
        reach[k] = r0 + readings[i, j]
        px[k] = cx + reach[k] * c
        py[k] = cy + reach[k] * s
        echo[k] = readings[i, j] < rho
        beam_seg[i, j] = -1
    # link[k]: beam k (angular order) and beam k + 1 belong together
    link = wb[1]
    for k in range(n):
        k1 = (k + 1) % n
        link[k] = False
        if echo[k] and echo[k1]:
            thr = p[_P_GAP] + p[_P_GAP_RATIO] * min(reach[k], reach[k1])
            dx = px[k1] - px[k]
            dy = py[k1] - py[k]
            link[k] = dx * dx + dy * dy < thr * thr
    starts = wi[0]
    lens = wi[1]
    nseg = _walk(link, echo, starts, lens)
    # structure segments follow lines: an end beam that reads nearer than the line of
    # its two inner neighbours predicts is another body (cut off), and a neighbour beam
    # that reads what the line predicts is the wall's grazing tail (joined)
    for _ in range(n):
        changed = False
        for g in range(nseg):
            m = lens[g]
            st = starts[g]
            if m == n or not _is_structure(st, m, reach, p, n):
                continue
            q_f = 0  # the nearest beam (the foot of a wall)
            for q in range(1, m):
                if reach[(st + q) % n] < reach[(st + q_f) % n]:
                    q_f = q
            beta = p[_P_BETA]
            for side in range(2):
                sgn = 1 if side == 0 else -1  # +1: the low-angle end, inner edge +beta
                # from the foot outwards, the first beam nearer than the line: cut there
                cut = False
                q = q_f - 2 * sgn
                while 0 <= q < m:
                    c = (st + q) % n
                    b1 = (st + q + sgn) % n
                    t_hat = _line_reach(reach, ang, (st + q + 2 * sgn) % n, b1, c, sgn * beta)
                    if reach[c] < t_hat - _line_tol(t_hat, p):
                        link[c if side == 0 else b1] = False
                        changed = True
                        cut = True
                        break
                    q -= sgn
                if cut or m < 2:
                    continue
                # the neighbour beyond this end reads what the line predicts: join it
                q0 = 0 if side == 0 else m - 1
                if q0 == q_f:
                    continue
                e = (st + q0) % n
                e1 = (st + q0 + sgn) % n
                c = (e - sgn + n) % n
                lk = c if side == 0 else e
                if echo[c] and not link[lk]:
                    t_hat = _line_reach(reach, ang, e1, e, c, sgn * beta)
                    if abs(reach[c] - t_hat) < _line_tol(t_hat, p):
                        link[lk] = True
                        changed = True
        if not changed:
            break
        nseg = _walk(link, echo, starts, lens)
    members = wi[2]
    for g in range(nseg):
        m = lens[g]
        for q in range(m):
            members[q] = (starts[g] + q) % n
        _estimate(i, g, members, m, cx, cy, px, py, reach, ang, echo, p,
                  seg_c, seg_cov, seg_r, seg_ext, seg_struct, seg_d, seg_b)  # fmt: skip
        seg_beams[i, g] = m
        for q in range(m):
            beam_seg[i, order[members[q]]] = g
    count[i] = nseg


@njit(**JIT)
def _walk(link, echo, starts, lens):  # pragma: no cover - compiled
    """Segments of the ring of beams (angular order): first beam and length of each.

    A segment is a maximal run of echoing beams joined by ``link``; the ring wraps.
    Returns the number of segments.
    """
    n = echo.shape[0]
    start = -1
    any_echo = False
    for k in range(n):
        any_echo = any_echo or echo[k]
        if start < 0 and echo[k] and not link[(k - 1 + n) % n]:
            start = k
    if not any_echo:
        return 0
    if start < 0:
        start = 0  # every beam echoes and all are linked: one ring segment
    nseg = 0
    k = start
    steps = 0
    while steps < n:
        if not echo[k]:
            k = (k + 1) % n
            steps += 1
            continue
        starts[nseg] = k
        m = 1
        while link[k] and steps + 1 < n:
            k = (k + 1) % n
            steps += 1
            m += 1
        lens[nseg] = m
        nseg += 1
        k = (k + 1) % n
        steps += 1
    return nseg


@njit(**JIT)
def _line_tol(t_hat, p):  # pragma: no cover - compiled
    """How far [units] a reading may be from a wall line's prediction ``t_hat``."""
    return p[_P_LINE_TOL] + p[_P_LINE_RATIO] * t_hat + p[_P_LINE_NOISE] * p[_P_RANGE_SIGMA]


@njit(**JIT)
def _line_reach(reach, ang, a, b, c, off):  # pragma: no cover - compiled
    """Where the ray of beam ``c`` at ``ang[c] + off`` meets the line through the echoes
    of beams ``a`` and ``b`` placed at ``ang + off`` [units from the apex]; inf if it
    does not meet it ahead. (Beams in angular order; ``off``: +-beta, the cone edge
    towards the wall's foot, where a wall's nearest point in a cone lies.)"""
    sa, ca = fm.sincos(ang[a] + off)
    sb, cb = fm.sincos(ang[b] + off)
    sc, cc = fm.sincos(ang[c] + off)
    ax = reach[a] * ca
    ay = reach[a] * sa
    dx = reach[b] * cb - ax
    dy = reach[b] * sb - ay
    # ax + s dx = t cc, ay + s dy = t sc
    det = dx * sc - dy * cc
    if abs(det) < 1e-12:
        return math.inf
    t = (dx * ay - dy * ax) / det
    return t if t > 0.0 else math.inf


@njit(**JIT)
def _is_structure(start, m, reach, p, n):  # pragma: no cover - compiled
    """A segment is structure when its extent (:func:`_extent`) is above
    ``structure_extent``, or when it is flatter than the largest disk: its nearest beam
    has both neighbours in the segment and even a disk of radius ``structure_extent /
    2`` would not reach their readings (``g_prev + g_next < 2 edge`` at that radius)."""
    if _extent(start, m, reach, p, n) > p[_P_STRUCT]:
        return True
    if m < 3:
        return False
    q_f = 0
    for q in range(1, m):
        if reach[(start + q) % n] < reach[(start + q_f) % n]:
            q_f = q
    if m < n and (q_f == 0 or q_f == m - 1):
        return False
    rho_m = reach[(start + q_f) % n]
    tp = reach[(start + q_f - 1 + n) % n]
    tn = reach[(start + q_f + 1) % n]
    r_hi = 0.5 * p[_P_STRUCT]
    edge = _SPACING - p[_P_BETA]
    return _edge_angle(rho_m, tp, r_hi) + _edge_angle(rho_m, tn, r_hi) + p[_P_FLAT] < 2.0 * edge


@njit(**JIT)
def _extent(start, m, reach, p, n):  # pragma: no cover - compiled
    """Largest distance between two echoes of a segment, each placed in its cone where
    the two come closest: a lower bound of the body's extent (noise aside) [units]."""
    ext2 = 0.0
    for a in range(m):
        ta = reach[(start + a) % n]
        for b in range(a + 1, m):
            tb = reach[(start + b) % n]
            ext2 = max(ext2, ta * ta + tb * tb - 2.0 * ta * tb * p[_P_SEP_COS + b - a])
    return math.sqrt(ext2)


@njit(**JIT)
def _estimate(
    i, s, members, m, cx, cy, px, py, reach, ang, echo, p,
    seg_c, seg_cov, seg_r, seg_ext, seg_struct, seg_d, seg_b,
):  # fmt: skip  # pragma: no cover - compiled
    """Centre, covariance, radius, extent and kind of segment ``s`` of robot ``i``."""
    n = px.shape[0]
    ext = _extent(members[0], m, reach, p, n)
    seg_ext[i, s] = ext
    if _is_structure(members[0], m, reach, p, n):
        sx = 0.0
        sy = 0.0
        for a in range(m):
            sx += px[members[a]]
            sy += py[members[a]]
        seg_c[i, s, 0] = sx / m
        seg_c[i, s, 1] = sy / m
        seg_d[i, s] = math.sqrt((sx / m - cx) ** 2 + (sy / m - cy) ** 2)
        seg_b[i, s] = fm.atan2(sy / m - cy, sx / m - cx)
        half = 0.5 * ext
        seg_r[i, s] = half
        seg_struct[i, s] = True
        var = 0.25 * half * half
        seg_cov[i, s, 0, 0] = var
        seg_cov[i, s, 0, 1] = 0.0
        seg_cov[i, s, 1, 0] = 0.0
        seg_cov[i, s, 1, 1] = var
        return
    seg_struct[i, s] = False
    # the nearest beam (ties: the first in angular order within the segment)
    q_min = 0
    for a in range(1, m):
        if reach[members[a]] < reach[members[q_min]]:
            q_min = a
    km = members[q_min]
    rho_m = reach[km]
    kp = (km - 1 + n) % n  # angular neighbours of the nearest beam
    kn = (km + 1) % n
    has_p = (q_min > 0 or (m == n)) and echo[kp]
    has_n = (q_min < m - 1 or (m == n)) and echo[kn]
    edge = _SPACING - p[_P_BETA]  # a neighbour's near cone edge, from the axis of km [rad]
    r_lo = p[_P_MIN_RADIUS]
    r_hi = 0.5 * p[_P_STRUCT]
    rad = p[_P_RADIUS]
    var_rad = p[_P_RADIUS_SIGMA] ** 2
    off = 0.0  # bearing of the centre from the axis of beam km, + towards kn [rad]
    if has_p and has_n:
        # R such that the two edge angles add up: g_p + g_n = 2 edge
        lo = r_lo
        hi = r_hi
        if _edge_angle(rho_m, reach[kp], lo) + _edge_angle(rho_m, reach[kn], lo) >= 2 * edge:
            hi = lo
        elif _edge_angle(rho_m, reach[kp], hi) + _edge_angle(rho_m, reach[kn], hi) <= 2 * edge:
            lo = hi
        for _ in range(30):
            if hi - lo < 1e-6:
                break
            mid = 0.5 * (lo + hi)
            f = _edge_angle(rho_m, reach[kp], mid) + _edge_angle(rho_m, reach[kn], mid)
            if f < 2 * edge:
                lo = mid
            else:
                hi = mid
        rad = 0.5 * (lo + hi)
        # with noisy readings the fit is ill-conditioned: combine it with the prior
        # default_radius +- radius_sigma, its variance from the readings' noise
        # (finite differences of g = g_p + g_n - 2 edge in R and in the three readings)
        sn = p[_P_RANGE_SIGMA]
        if sn > 0.0:
            h = 1e-4
            tp = reach[kp]
            tn = reach[kn]
            g0 = _edge_angle(rho_m, tp, rad) + _edge_angle(rho_m, tn, rad)
            slope = (_edge_angle(rho_m, tp, rad + h) + _edge_angle(rho_m, tn, rad + h) - g0) / h
            d_m = (_edge_angle(rho_m + h, tp, rad) + _edge_angle(rho_m + h, tn, rad) - g0) / h
            d_p = (_edge_angle(rho_m, tp + h, rad) - _edge_angle(rho_m, tp, rad)) / h
            d_n = (_edge_angle(rho_m, tn + h, rad) - _edge_angle(rho_m, tn, rad)) / h
            var_g = sn * sn * (d_m * d_m + d_p * d_p + d_n * d_n)
            var_fit = var_g / (slope * slope) if slope != 0.0 else math.inf
            var_prior = p[_P_RADIUS_SIGMA] ** 2
            w = var_prior / (var_prior + var_fit)  # weight of the fit
            rad = w * rad + (1.0 - w) * p[_P_RADIUS]
            var_rad = (
                var_prior * var_fit / (var_prior + var_fit) if var_fit < math.inf else var_prior
            )
        else:
            var_rad = 1e-6  # exact up to rounding with noiseless readings
        rad = min(max(rad, r_lo), r_hi)
        off = 0.5 * (_edge_angle(rho_m, reach[kp], rad) - _edge_angle(rho_m, reach[kn], rad))
    elif has_n:
        off = edge - _edge_angle(rho_m, reach[kn], rad)
    elif has_p:
        off = _edge_angle(rho_m, reach[kp], rad) - edge
    half = 0.5 * _SPACING  # the centre is nearer the axis of km than of its neighbours
    off = min(max(off, -half), half)
    bearing = ang[km] + off
    sig_b = p[_P_BEAR_ONE] if m == 1 else p[_P_BEAR_MANY]
    rad = min(max(rad, p[_P_MIN_RADIUS]), 0.5 * p[_P_STRUCT])
    seg_r[i, s] = rad
    dist = rho_m + rad
    sb, cb = fm.sincos(bearing)
    seg_c[i, s, 0] = cx + dist * cb
    seg_c[i, s, 1] = cy + dist * sb
    seg_d[i, s] = dist
    seg_b[i, s] = bearing
    var_a = var_rad + p[_P_RANGE_SIGMA] ** 2
    var_l = (dist * sig_b) ** 2
    seg_cov[i, s, 0, 0] = var_a * cb * cb + var_l * sb * sb
    seg_cov[i, s, 1, 1] = var_a * sb * sb + var_l * cb * cb
    seg_cov[i, s, 0, 1] = (var_a - var_l) * cb * sb
    seg_cov[i, s, 1, 0] = seg_cov[i, s, 0, 1]


@njit(**JIT)
def _edge_angle(rho_m, t, R):  # pragma: no cover - compiled
    """Angle [rad] between a disk's centre direction and the ray on which it lies at ``t``.

    The disk of radius ``R`` whose nearest point is ``rho_m`` from the apex (centre at
    ``D = rho_m + R``), met at distance ``t`` by a ray: ``R^2 = D^2 + t^2 - 2 D t cos g``.
    """
    D = rho_m + R
    c = (D * D + t * t - R * R) / (2.0 * D * t)
    return fm.acos(min(max(c, -1.0), 1.0))


@njit(**JIT)
def _segment_kernel(
    centre, heading, radius, readings, active, rho, p, bearings, order,
    count, seg_c, seg_cov, seg_r, seg_ext, seg_struct, seg_beams, seg_d, seg_b, beam_seg,
):  # fmt: skip  # pragma: no cover - compiled
    n = order.shape[0]
    wf = np.empty((4, n))
    wb = np.empty((2, n), dtype=np.bool_)
    wi = np.empty((3, n), dtype=np.int64)
    for i in range(centre.shape[0]):
        if active[i]:
            _segment_one(i, centre, heading, radius, readings, rho, p, bearings, order,
                         count, seg_c, seg_cov, seg_r, seg_ext, seg_struct, seg_beams,
                         seg_d, seg_b, beam_seg, wf, wb, wi)  # fmt: skip
        else:
            count[i] = 0
            for j in range(beam_seg.shape[1]):
                beam_seg[i, j] = -1


def segment(
    centre: FloatArray,
    heading: FloatArray,
    radius: FloatArray,
    readings: FloatArray,
    rho: float,
    params: TrackerParams | None = None,
    active: BoolArray | None = None,
) -> Segments:
    """Group each robot's echoes into segments and estimate the bodies (see module doc).

    Parameters
    ----------
    centre : (N, 2) body centre, the beams' apex [units, odometry frame]
    heading : (N,) [rad, odometry frame]
    radius : (N,) the robots' own radii [units]
    readings : (N, 16) [units, from the robot's surface]; ``>= rho`` is no echo
    rho : sensor range [units]
    params : segmentation parameters (default :class:`TrackerParams` ())
    active : (N,) bool; inactive robots get no segments (default: all active)

    Returns
    -------
    Segments

    Examples
    --------
    A robot at the origin facing +x, a disk of radius 4 centred 20 ahead (reading
    20 - 4 - 4 = 12 on s0 only, a thin-ray case):

    >>> rd = np.full((1, 16), 30.0); rd[0, 0] = 12.0
    >>> s = segment(np.zeros((1, 2)), np.zeros(1), np.array([4.0]), rd, 30.0)
    >>> int(s.count[0]), s.centre[0, 0].round(6).tolist(), float(s.radius[0, 0])
    (1, [20.0, 0.0], 4.0)
    """
    p = params if params is not None else TrackerParams()
    c, h, r, rd = _as_inputs(centre, heading, radius, readings)
    n = c.shape[0]
    act = np.ones(n, dtype=np.bool_) if active is None else np.asarray(active, dtype=np.bool_)
    out = _empty_segments(n)
    _segment_kernel(
        c, h, r, rd, act, float(rho), p.packed(), SENSOR_BEARINGS_RAD, ANGULAR_ORDER,
        out.count, out.centre, out.cov, out.radius, out.extent, out.structure, out.beams,
        out.distance, out.bearing, out.beam_segment,
    )  # fmt: skip
    return out


def _as_inputs(
    centre: FloatArray, heading: FloatArray, radius: FloatArray, readings: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    c = np.ascontiguousarray(centre, dtype=np.float64)
    h = np.ascontiguousarray(heading, dtype=np.float64)
    r = np.ascontiguousarray(radius, dtype=np.float64)
    rd = np.ascontiguousarray(readings, dtype=np.float64)
    n = c.shape[0]
    if c.shape != (n, 2) or h.shape != (n,) or r.shape != (n,) or rd.shape != (n, N_SENSORS):
        raise ValueError(
            f"shapes centre {c.shape}, heading {h.shape}, radius {r.shape}, readings "
            f"{rd.shape} do not fit (N, 2), (N,), (N,), (N, 16)"
        )
    return c, h, r, rd


# -- tracking kernel --------------------------------------------------------------------------


@njit(**JIT)
def _predict(x, P, k, i, dt, q, structure, sq):  # pragma: no cover - compiled
    """x <- F x, P <- F P F' + Q for track k of robot i (constant velocity)."""
    if structure:
        P[i, k, 0, 0] += sq * dt
        P[i, k, 1, 1] += sq * dt
        return
    x[i, k, 0] += dt * x[i, k, 2]
    x[i, k, 1] += dt * x[i, k, 3]
    # P <- F P F' with F = [[I, dt I], [0, I]]: rows then columns
    for c in range(4):
        P[i, k, 0, c] += dt * P[i, k, 2, c]
        P[i, k, 1, c] += dt * P[i, k, 3, c]
    for r in range(4):
        P[i, k, r, 0] += dt * P[i, k, r, 2]
        P[i, k, r, 1] += dt * P[i, k, r, 3]
    q3 = q * dt * dt * dt / 3.0
    q2 = q * dt * dt / 2.0
    q1 = q * dt
    for a in range(2):
        P[i, k, a, a] += q3
        P[i, k, a, a + 2] += q2
        P[i, k, a + 2, a] += q2
        P[i, k, a + 2, a + 2] += q1


@njit(**JIT)
def _mahalanobis(x, P, k, i, z, Rm):  # pragma: no cover - compiled
    """d^2 of the innovation z - H x for track k of robot i, measurement cov Rm (2, 2)."""
    s00 = P[i, k, 0, 0] + Rm[0, 0]
    s01 = P[i, k, 0, 1] + Rm[0, 1]
    s10 = P[i, k, 1, 0] + Rm[1, 0]
    s11 = P[i, k, 1, 1] + Rm[1, 1]
    det = s00 * s11 - s01 * s10
    if not det > 0.0:
        return math.inf
    y0 = z[0] - x[i, k, 0]
    y1 = z[1] - x[i, k, 1]
    return (y0 * (s11 * y0 - s01 * y1) + y1 * (s00 * y1 - s10 * y0)) / det


@njit(**JIT)
def _kalman_update(x, P, k, i, z, Rm, structure, wk):  # pragma: no cover - compiled
    """Measurement update of track k of robot i by the position z (2,), cov Rm (Joseph).

    ``wk (4, 4, 4)``: scratch.
    """
    s00 = P[i, k, 0, 0] + Rm[0, 0]
    s01 = P[i, k, 0, 1] + Rm[0, 1]
    s10 = P[i, k, 1, 0] + Rm[1, 0]
    s11 = P[i, k, 1, 1] + Rm[1, 1]
    det = s00 * s11 - s01 * s10
    i00 = s11 / det
    i01 = -s01 / det
    i10 = -s10 / det
    i11 = s00 / det
    G = wk[0]  # gain P H' S^-1 (its first two columns)
    for r in range(4):
        G[r, 0] = P[i, k, r, 0] * i00 + P[i, k, r, 1] * i10
        G[r, 1] = P[i, k, r, 0] * i01 + P[i, k, r, 1] * i11
    if structure:
        for r in range(2, 4):
            G[r, 0] = 0.0
            G[r, 1] = 0.0
    y0 = z[0] - x[i, k, 0]
    y1 = z[1] - x[i, k, 1]
    for r in range(4):
        x[i, k, r] += G[r, 0] * y0 + G[r, 1] * y1
    # Joseph form: P <- (I - G H) P (I - G H)' + G Rm G'
    A = wk[1]  # I - G H
    for r in range(4):
        for c in range(4):
            A[r, c] = (1.0 if r == c else 0.0) - (G[r, c] if c < 2 else 0.0)
    AP = wk[2]
    for r in range(4):
        for c in range(4):
            acc = 0.0
            for t in range(4):
                acc += A[r, t] * P[i, k, t, c]
            AP[r, c] = acc
    M = wk[3]
    for r in range(4):
        for c in range(r, 4):
            acc = 0.0
            for t in range(4):
                acc += AP[r, t] * A[c, t]
            gr0 = G[r, 0] * Rm[0, 0] + G[r, 1] * Rm[1, 0]
            gr1 = G[r, 0] * Rm[0, 1] + G[r, 1] * Rm[1, 1]
            M[r, c] = acc + gr0 * G[c, 0] + gr1 * G[c, 1]
    for r in range(4):
        for c in range(r, 4):
            P[i, k, r, c] = M[r, c]
            P[i, k, c, r] = M[r, c]


@njit(**JIT)
def _range_update(x, P, k, i, cx, cy, z, var, wk):  # pragma: no cover - compiled
    """EKF update of track k of robot i by its distance ``z`` from ``(cx, cy)``, variance
    ``var`` (Joseph form)."""
    dx = x[i, k, 0] - cx
    dy = x[i, k, 1] - cy
    d = math.sqrt(dx * dx + dy * dy)
    if d < 1e-9:
        return
    _scalar_update(x, P, k, i, dx / d, dy / d, var, z - d, wk)


@njit(inline="always", **JIT)
def _scalar_update(x, P, k, i, h0, h1, var, y, wk):  # pragma: no cover - compiled
    """Kalman update of track k of robot i by one scalar measurement whose Jacobian is
    ``(h0, h1, 0, 0)``, variance ``var``, innovation ``y`` (Joseph form; nothing when the
    innovation's variance is not positive). ``wk``: scratch."""
    PH = wk[0, 0]
    G = wk[0, 1]
    for r in range(4):
        PH[r] = P[i, k, r, 0] * h0 + P[i, k, r, 1] * h1
    S = PH[0] * h0 + PH[1] * h1 + var
    if not S > 0.0:
        return
    for r in range(4):
        G[r] = PH[r] / S
    for r in range(4):
        x[i, k, r] += G[r] * y
    # (I - G H) P (I - G H)' + G var G' = P - G PH' - PH G' + G (H P H' + var) G'
    for r in range(4):
        for c in range(r, 4):
            v = P[i, k, r, c] - G[r] * PH[c] - PH[r] * G[c] + G[r] * S * G[c]
            P[i, k, r, c] = v
            P[i, k, c, r] = v


@njit(**JIT)
def _band_update(x, P, k, i, cx, cy, axis, half, var, wk):  # pragma: no cover - compiled
    """Keep track k of robot i in the band of bearings ``axis +- half`` [rad] seen from
    ``(cx, cy)``: if its bearing left the band, an EKF update by the bearing of the
    band's nearer edge, variance ``var`` [rad^2] (which corrects the velocity too).
    ``wk``: scratch."""
    dx = x[i, k, 0] - cx
    dy = x[i, k, 1] - cy
    d2 = dx * dx + dy * dy
    if d2 < 1e-18:
        return
    b = fm.atan2(dy, dx)
    off = b - axis
    off = off - 2.0 * math.pi * math.floor(off / (2.0 * math.pi) + 0.5)
    if -half <= off <= half:
        return
    y = (half if off > 0 else -half) - off  # innovation [rad], towards the band
    # d bearing / d (x, y)
    _scalar_update(x, P, k, i, -dy / d2, dx / d2, var, y, wk)


@njit(**JIT)
def _update_kernel(
    centre, heading, radius, readings, active, rho, dt, p, bearings, order,
    x, P, trad, hits, misses, age, tid, next_id, confirmed, structure, valid,
    count, seg_c, seg_cov, seg_r, seg_ext, seg_struct, seg_beams, seg_d, seg_b, beam_seg, seg_track,
    beam_track,
):  # fmt: skip  # pragma: no cover - compiled
    n_rob = centre.shape[0]
    K = x.shape[1]
    S = seg_c.shape[1]
    gate = p[_P_GATE]
    q = p[_P_ACCEL]
    sq = p[_P_STRUCT_NOISE]
    v0 = p[_P_SPEED0] ** 2
    cost = np.empty((K, S))
    seg_free = np.empty(S, dtype=np.bool_)
    trk_free = np.empty(K, dtype=np.bool_)
    n = order.shape[0]
    wf = np.empty((4, n))
    wb = np.empty((2, n), dtype=np.bool_)
    wi = np.empty((3, n), dtype=np.int64)
    wk = np.empty((4, 4, 4))  # scratch of the Kalman update
    for i in range(n_rob):
        for j in range(beam_track.shape[1]):
            beam_track[i, j] = -1
        if not active[i]:
            count[i] = 0
            for j in range(beam_seg.shape[1]):
                beam_seg[i, j] = -1
            continue
        _segment_one(i, centre, heading, radius, readings, rho, p, bearings, order,
                     count, seg_c, seg_cov, seg_r, seg_ext, seg_struct, seg_beams,
                     seg_d, seg_b, beam_seg, wf, wb, wi)  # fmt: skip
        ns = count[i]
        for s in range(S):
            seg_track[i, s] = -1
            seg_free[s] = s < ns
        # predict
        for k in range(K):
            trk_free[k] = valid[i, k]
            if valid[i, k]:
                _predict(x, P, k, i, dt, q, structure[i, k], sq)
        # gated costs
        for k in range(K):
            for s in range(S):
                cost[k, s] = math.inf
                if trk_free[k] and seg_free[s] and structure[i, k] == seg_struct[i, s]:
                    d2 = _mahalanobis(x, P, k, i, seg_c[i, s], seg_cov[i, s])
                    if d2 < gate:
                        cost[k, s] = d2
        # greedy assignment, the smallest d^2 first
        while True:
            best = math.inf
            bk = -1
            bs = -1
            for k in range(K):
                if not trk_free[k]:
                    continue
                for s in range(ns):
                    if seg_free[s] and cost[k, s] < best:
                        best = cost[k, s]
                        bk = k
                        bs = s
            if bk < 0:
                break
            trk_free[bk] = False
            seg_free[bs] = False
            seg_track[i, bs] = bk
            if seg_beams[i, bs] == 1 and not structure[i, bk]:
                # one beam: its range only, and the centre's bearing within the cone
                b = seg_b[i, bs]
                sb, cb = fm.sincos(b)
                C = seg_cov[i, bs]
                var = C[0, 0] * cb * cb + 2.0 * C[0, 1] * cb * sb + C[1, 1] * sb * sb
                _range_update(x, P, bk, i, centre[i, 0], centre[i, 1], seg_d[i, bs], var, wk)
                half = p[_P_BETA] + fm.asin(min(1.0, seg_r[i, bs] / seg_d[i, bs]))
                _band_update(
                    x, P, bk, i, centre[i, 0], centre[i, 1], b, half, p[_P_BEAR_MANY] ** 2, wk
                )
            else:
                _kalman_update(x, P, bk, i, seg_c[i, bs], seg_cov[i, bs], structure[i, bk], wk)
            a = p[_P_ALPHA]
            trad[i, bk] = (1.0 - a) * trad[i, bk] + a * seg_r[i, bs]
            hits[i, bk] += 1
            misses[i, bk] = 0
            if hits[i, bk] >= p[_P_CONFIRM]:
                confirmed[i, bk] = True
        # misses and deletions
        for k in range(K):
            if trk_free[k]:  # valid and not assigned
                misses[i, k] += 1
                limit = p[_P_DELETE] if confirmed[i, k] else p[_P_TENTATIVE]
                if misses[i, k] >= limit:
                    valid[i, k] = False
                    confirmed[i, k] = False
        # births: body segments (nearest first), then structure segments
        for kind in range(2):
            want_struct = kind == 1
            while True:
                bs = -1
                bd = math.inf
                for s in range(ns):
                    if seg_free[s] and seg_struct[i, s] == want_struct:
                        dx = seg_c[i, s, 0] - centre[i, 0]
                        dy = seg_c[i, s, 1] - centre[i, 1]
                        d = dx * dx + dy * dy
                        if d < bd:
                            bd = d
                            bs = s
                if bs < 0:
                    break
                seg_free[bs] = False
                slot = -1
                for k in range(K):
                    if not valid[i, k]:
                        slot = k
                        break
                if slot < 0 and not want_struct:
                    for k in range(K):  # evict a structure track, the most missed
                        if structure[i, k] and (slot < 0 or misses[i, k] > misses[i, slot]):
                            slot = k
                if slot < 0:
                    continue
                valid[i, slot] = True
                structure[i, slot] = want_struct
                confirmed[i, slot] = False
                hits[i, slot] = 1
                misses[i, slot] = 0
                age[i, slot] = 0
                tid[i, slot] = next_id[i]
                next_id[i] += 1
                trad[i, slot] = seg_r[i, bs]
                x[i, slot, 0] = seg_c[i, bs, 0]
                x[i, slot, 1] = seg_c[i, bs, 1]
                x[i, slot, 2] = 0.0
                x[i, slot, 3] = 0.0
                for r in range(4):
                    for c in range(4):
                        P[i, slot, r, c] = 0.0
                for r in range(2):
                    for c in range(2):
                        P[i, slot, r, c] = seg_cov[i, bs, r, c]
                if not want_struct:
                    P[i, slot, 2, 2] = v0
                    P[i, slot, 3, 3] = v0
                if p[_P_CONFIRM] <= 1:
                    confirmed[i, slot] = True
                seg_track[i, bs] = slot
        for k in range(K):
            if valid[i, k]:
                age[i, k] += 1
        for j in range(beam_seg.shape[1]):
            s = beam_seg[i, j]
            if s >= 0:
                beam_track[i, j] = seg_track[i, s]


@njit(**JIT)
def _moving_kernel(x, P, valid, confirmed, structure, beam_track, speed_min, gate, out):
    # pragma: no cover - compiled
    """out[i, j]: beam j of robot i belongs to a confirmed, moving body track."""
    for i in range(beam_track.shape[0]):
        for j in range(beam_track.shape[1]):
            k = beam_track[i, j]
            ok = False
            if k >= 0 and valid[i, k] and confirmed[i, k] and not structure[i, k]:
                vx = x[i, k, 2]
                vy = x[i, k, 3]
                if vx * vx + vy * vy > speed_min * speed_min:
                    a = P[i, k, 2, 2]
                    b = P[i, k, 2, 3]
                    d = P[i, k, 3, 3]
                    det = a * d - b * b
                    if det > 0.0:
                        m2 = (vx * (d * vx - b * vy) + vy * (a * vy - b * vx)) / det
                        ok = m2 > gate
            out[i, j] = ok


class Tracker:
    """Segments and constant-velocity Kalman tracks of the bodies around N robots.

    Parameters
    ----------
    n_robots : N
    params : :class:`TrackerParams`

    Attributes
    ----------
    x : (N, K, 4) track state ``(x, y, vx, vy)`` [units, units/s, odometry frame]
    cov : (N, K, 4, 4) its covariance [units^2, units^2/s, units^2/s^2]
    pos, vel : (N, K, 2) views of ``x`` [units], [units/s]
    radius : (N, K) running radius estimate [units]
    hits : (N, K) int, measurements assigned since birth
    misses : (N, K) int, ticks in a row without a measurement
    age : (N, K) int, ticks since birth
    track_id : (N, K) int, a per-robot serial number of the track (stable across ticks)
    confirmed, structure, valid : (N, K) bool. Only ``valid`` slots hold a track; a
        structure track's velocity is 0 by construction.
    segments : :class:`Segments` of the last update
    beam_track : (N, 16) int, track slot each beam's echo was assigned to, -1 if none
        (sensor index order)
    """

    def __init__(self, n_robots: int, params: TrackerParams | None = None) -> None:
        self.params = params if params is not None else TrackerParams()
        self.n_robots = int(n_robots)
        self._p = self.params.packed()
        self.reset()

    def reset(self) -> None:
        """Forget every track (keeps N and the parameters)."""
        n, K = self.n_robots, self.params.max_tracks
        self.x = np.zeros((n, K, 4))
        self.cov = np.zeros((n, K, 4, 4))
        self.radius = np.zeros((n, K))
        self.hits = np.zeros((n, K), dtype=np.int64)
        self.misses = np.zeros((n, K), dtype=np.int64)
        self.age = np.zeros((n, K), dtype=np.int64)
        self.track_id = np.full((n, K), -1, dtype=np.int64)
        self._next_id = np.zeros(n, dtype=np.int64)
        self.confirmed = np.zeros((n, K), dtype=np.bool_)
        self.structure = np.zeros((n, K), dtype=np.bool_)
        self.valid = np.zeros((n, K), dtype=np.bool_)
        self.segments = _empty_segments(n)
        self._seg_track = np.full((n, N_SENSORS), -1, dtype=np.int64)
        self.beam_track = np.full((n, N_SENSORS), -1, dtype=np.int64)

    @property
    def pos(self) -> FloatArray:
        """(N, K, 2) track positions [units, odometry frame] (a view)."""
        return self.x[:, :, :2]

    @property
    def vel(self) -> FloatArray:
        """(N, K, 2) track velocities [units/s, odometry frame] (a view)."""
        return self.x[:, :, 2:]

    def update(
        self,
        centre: FloatArray,
        heading: FloatArray,
        radius: FloatArray,
        readings: FloatArray,
        rho: float,
        dt: float,
        active: BoolArray | None = None,
    ) -> None:
        """One tick: segment, predict by ``dt``, associate, update, birth and delete.

        Parameters
        ----------
        centre : (N, 2) estimated body centre, the beams' apex [units, odometry frame]
        heading : (N,) odometry heading [rad]
        radius : (N,) the robots' radii [units]
        readings : (N, 16) [units, from the surface]; ``>= rho`` is no echo
        rho : sensor range [units]
        dt : time since the previous update [s], > 0
        active : (N,) bool; an inactive robot's tracks are left as they are and it gets
            no segments (default: all active)
        """
        c, h, r, rd = _as_inputs(centre, heading, radius, readings)
        if c.shape[0] != self.n_robots:
            raise ValueError(f"{c.shape[0]} robots given, the tracker has {self.n_robots}")
        if not dt > 0:
            raise ValueError(f"dt must be > 0, got {dt}")
        act = (
            np.ones(self.n_robots, dtype=np.bool_)
            if active is None
            else np.ascontiguousarray(active, dtype=np.bool_)
        )
        sg = self.segments
        _update_kernel(
            c, h, r, rd, act, float(rho), float(dt), self._p, SENSOR_BEARINGS_RAD,
            ANGULAR_ORDER, self.x, self.cov, self.radius, self.hits, self.misses, self.age,
            self.track_id, self._next_id, self.confirmed, self.structure, self.valid,
            sg.count, sg.centre, sg.cov, sg.radius, sg.extent, sg.structure, sg.beams,
            sg.distance, sg.bearing, sg.beam_segment, self._seg_track, self.beam_track,
        )  # fmt: skip

    def speed(self) -> FloatArray:
        """(N, K) track speeds [units/s] (0 for structure; meaningless where not valid)."""
        return np.sqrt(self.x[:, :, 2] ** 2 + self.x[:, :, 3] ** 2)

    def moving(self) -> BoolArray:
        """(N, K) bool: valid, confirmed body tracks whose speed is above ``moving_speed``
        and significant (``v' P_vv^-1 v > moving_gate``)."""
        v = self.x[:, :, 2:]
        a, b, d = self.cov[:, :, 2, 2], self.cov[:, :, 2, 3], self.cov[:, :, 3, 3]
        det = a * d - b * b
        with np.errstate(divide="ignore", invalid="ignore"):
            m2 = (v[..., 0] * (d * v[..., 0] - b * v[..., 1])
                  + v[..., 1] * (a * v[..., 1] - b * v[..., 0])) / det  # fmt: skip
        fast = (v[..., 0] ** 2 + v[..., 1] ** 2) > self.params.moving_speed**2
        return (
            self.valid
            & self.confirmed
            & ~self.structure
            & fast
            & (det > 0)
            & (m2 > self.params.moving_gate)
        )

    def moving_beams(self) -> BoolArray:
        """(N, 16) bool, sensor index order: the beams whose echo, at the last update,
        belonged to a confirmed moving track (:meth:`moving`). An occupancy map should
        not mark those echoes as occupied cells."""
        out = np.zeros((self.n_robots, N_SENSORS), dtype=np.bool_)
        _moving_kernel(
            self.x, self.cov, self.valid, self.confirmed, self.structure, self.beam_track,
            self.params.moving_speed, self.params.moving_gate, out,
        )  # fmt: skip
        return out
