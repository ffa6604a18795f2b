"""Motion of moving obstacles (SPEC §8): obstacles travelling closed polylines.

A motion model is built once from the obstacle specs and is then a pure
function of time: ``positions(t) -> (M, 2)`` [units, world frame]. Moving
obstacles ignore everything (they do not avoid robots).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fuzzynav.scenario import MovingObstacleSpec

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PolylineMotion:
    """Obstacles travelling closed polylines, each segment at its own speed.

    Attributes
    ----------
    starts : (M, K, 2) start vertex of each segment (K = max segments, padded)
    ends : (M, K, 2) end vertex of each segment
    t_start : (M, K) time into the cycle at which each segment starts [s]
    durations : (M, K) time to traverse each segment [s] (inf for padding)
    period : (M,) duration of one full cycle [s]
    """

    starts: FloatArray
    ends: FloatArray
    t_start: FloatArray
    durations: FloatArray
    period: FloatArray

    @classmethod
    def from_specs(cls, specs: Sequence[MovingObstacleSpec], v_max: float) -> PolylineMotion:
        """Build from specs; ``speeds`` are multiples of ``v_max`` [units/s]."""
        m = len(specs)
        k = max((s.n_segments for s in specs), default=1)
        starts = np.zeros((m, k, 2))
        ends = np.zeros((m, k, 2))
        durations = np.full((m, k), np.inf)
        for i, spec in enumerate(specs):
            verts = np.asarray(spec.vertices, dtype=float)
            if len(verts) == 2:
                seg_a, seg_b = verts[[0, 1]], verts[[1, 0]]
            else:
                seg_a, seg_b = verts, np.roll(verts, -1, axis=0)
            n = len(seg_a)
            starts[i, :n] = seg_a
            ends[i, :n] = seg_b
            lengths = np.linalg.norm(seg_b - seg_a, axis=1)
            durations[i, :n] = lengths / (np.asarray(spec.segment_speeds()) * v_max)
            starts[i, n:] = seg_a[0]
            ends[i, n:] = seg_a[0]
        finite = np.where(np.isfinite(durations), durations, 0.0)
        t_start = np.cumsum(finite, axis=1) - finite
        period = finite.sum(axis=1)
        return cls(starts, ends, t_start, durations, period)

    def positions(self, t: float) -> FloatArray:
        """Centres at time ``t`` [s] → (M, 2) [units, world frame]."""
        if self.starts.shape[0] == 0:
            return np.zeros((0, 2))
        tau = np.mod(t, self.period)[:, None]  # (M, 1) time into the cycle
        local = tau - self.t_start
        active = (local >= 0) & (local < self.durations)
        # exactly one active segment per obstacle; argmax picks it (first on rounding ties)
        seg = np.argmax(active, axis=1)
        rows = np.arange(self.starts.shape[0])
        frac = np.clip(local[rows, seg] / self.durations[rows, seg], 0.0, 1.0)[:, None]
        a = self.starts[rows, seg]
        b = self.ends[rows, seg]
        return a + frac * (b - a)

    def positions_at(self, times: FloatArray) -> FloatArray:
        """Centres at each of ``times (T,)`` [s] → (T, M, 2); row k equals ``positions(times[k])``.

        The same element-wise operations as :meth:`positions`, broadcast over the times,
        so the rows are bit-identical to the one-time calls.
        """
        t = np.asarray(times, dtype=np.float64).reshape(-1)
        m = self.starts.shape[0]
        if m == 0:
            return np.zeros((t.shape[0], 0, 2))
        tau = np.mod(t[:, None], self.period[None, :])[:, :, None]  # (T, M, 1)
        local = tau - self.t_start[None]  # (T, M, K)
        active = (local >= 0) & (local < self.durations[None])
        seg = np.argmax(active, axis=2)  # (T, M)
        rows = np.arange(m)[None, :]
        frac = np.clip(
            np.take_along_axis(local, seg[:, :, None], axis=2)[:, :, 0] / self.durations[rows, seg],
            0.0,
            1.0,
        )[:, :, None]
        a = self.starts[rows, seg]
        b = self.ends[rows, seg]
        return a + frac * (b - a)

    def trajectories(self) -> list[FloatArray]:
        """The closed path of each obstacle as an (n+1, 2) vertex array (for plotting)."""
        out = []
        for i in range(self.starts.shape[0]):
            n = int(np.isfinite(self.durations[i]).sum())
            out.append(np.vstack([self.starts[i, :n], self.starts[i, :1]]))
        return out
