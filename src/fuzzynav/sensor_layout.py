"""Where the 16 proximity sensors point (SPEC §3): the one table of sensor bearings.

A small module with no dependency but numpy, so that the plotting code and the
run log can use the layout without importing the sensor model (which compiles
its kernels with numba). :mod:`fuzzynav.sensors` re-exports both names.

Sensors ``s0 .. s15`` are 22.5° apart, numbered alternately left and right from
the front (odd = left, even = right, ``s0`` front, ``s15`` back at -180°).

Examples
--------
>>> SENSOR_BEARINGS_DEG[[0, 1, 2, 15]].tolist()
[0.0, 22.5, -22.5, -180.0]
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["N_SENSORS", "SENSOR_BEARINGS_DEG", "SENSOR_BEARINGS_RAD"]

#: Number of proximity sensors per robot.
N_SENSORS = 16


def _bearings_deg() -> NDArray[np.float64]:
    # s0 = 0, then +22.5k (odd, left) and -22.5k (even, right); s15 = -180.
    b = np.zeros(N_SENSORS)
    for k in range(1, 8):
        b[2 * k - 1] = 22.5 * k
        b[2 * k] = -22.5 * k
    b[15] = -180.0
    b.setflags(write=False)
    return b


#: Sensor bearings, shape (16,) [deg, robot frame, positive to the robot's left]:
#: 0, 22.5, -22.5, 45, -45, ..., 157.5, -157.5, -180 (SPEC §3). Read-only.
SENSOR_BEARINGS_DEG: NDArray[np.float64] = _bearings_deg()
#: The same bearings in radians, shape (16,). Read-only.
SENSOR_BEARINGS_RAD: NDArray[np.float64] = np.radians(SENSOR_BEARINGS_DEG)
SENSOR_BEARINGS_RAD.setflags(write=False)
