"""Moving obstacles on polylines (SPEC §8) against hand-computed positions."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzynav.motion import PolylineMotion
from fuzzynav.scenario import MovingObstacleSpec


def spec(vertices, speeds, radius=3.0):
    return MovingObstacleSpec(name="M", radius=radius, vertices=vertices, speeds=speeds)


def test_back_and_forth_two_vertices():
    # 0 -> (30, 40): 50 units at 0.5 * 4 = 2 units/s = 25 s, back in 25 s
    m = PolylineMotion.from_specs([spec([(0, 0), (30, 40)], [0.5])], v_max=4.0)
    np.testing.assert_allclose(m.positions(0.0), [[0, 0]])
    np.testing.assert_allclose(m.positions(12.5), [[15, 20]])
    np.testing.assert_allclose(m.positions(25.0), [[30, 40]], atol=1e-12)
    np.testing.assert_allclose(m.positions(37.5), [[15, 20]])
    np.testing.assert_allclose(m.positions(50.0), [[0, 0]], atol=1e-12)
    np.testing.assert_allclose(m.positions(62.5), [[15, 20]])


def test_triangle_with_per_segment_speeds_paper_m3():
    v = [(25, 40), (90, 70), (70, 15)]
    speeds = [0.75, 0.3, 0.35]
    m = PolylineMotion.from_specs([spec(v, speeds)], v_max=4.0)
    p = np.array(v, float)
    seg = [np.linalg.norm(p[(i + 1) % 3] - p[i]) / (speeds[i] * 4.0) for i in range(3)]
    np.testing.assert_allclose(m.period, [sum(seg)])
    np.testing.assert_allclose(m.positions(seg[0]), [v[1]], atol=1e-9)
    np.testing.assert_allclose(m.positions(seg[0] + seg[1]), [v[2]], atol=1e-9)
    half = seg[0] + seg[1] + seg[2] / 2
    np.testing.assert_allclose(m.positions(half), [(p[2] + p[0]) / 2], atol=1e-9)
    # speed along each segment is the stated multiple of v_max
    for i, s in enumerate(speeds):
        t0 = sum(seg[:i]) + 0.1 * seg[i]
        d = np.linalg.norm(m.positions(t0 + 0.1) - m.positions(t0))
        assert d == pytest.approx(s * 4.0 * 0.1)


def test_several_obstacles_vectorised_equals_one_by_one():
    specs = [spec([(0, 0), (10, 0)], [1.0]), spec([(0, 0), (0, 10), (10, 10)], [0.2, 0.4, 0.6])]
    both = PolylineMotion.from_specs(specs, 4.0)
    for t in np.linspace(0, 40, 77):
        sep = [PolylineMotion.from_specs([s], 4.0).positions(t)[0] for s in specs]
        np.testing.assert_allclose(both.positions(t), sep, atol=1e-12)
