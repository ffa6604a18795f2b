"""Log digests: one fingerprint per run, to check that a machine gives the stored bits.

fuzzynav promises that the same scenario, configuration and seed give bit-identical logs
on every x86-64 CPU (docs/reproducibility.md). :func:`log_digest` condenses a run's log
into a SHA-256 digest of every logged array and of the events; :data:`CASES` are the
runs whose digests the test suite stores (``tests/data/log_digests.json``) and checks,
on this machine and with the CPU features that numpy, numba and glibc dispatch on
turned off in turn (``tests/test_portability.py``).

Run ``python -m fuzzynav.reproducibility`` to print this machine's digests of the
cases as JSON, and compare them with the stored ones.
"""

from __future__ import annotations

import hashlib
import json
import sys
from typing import Any

import numpy as np

from fuzzynav.io import load_config, load_scenario
from fuzzynav.simulate import run
from fuzzynav.trajectory import ARRAY_FIELDS, Trajectory

__all__ = ["CASES", "case_digests", "case_key", "log_digest"]

#: (scenario, configuration, seed) of the stored digests: the paper's three experiments,
#: on the defaults and with sensor and encoder noise.
CASES: tuple[tuple[str, str, int], ...] = tuple(
    (name, config, seed)
    for name in ("paper-no-obstacles", "paper-static", "paper-dynamic")
    for config, seed in (("default", 0), ("noisy", 3))
)


def log_digest(traj: Trajectory) -> str:
    """SHA-256 (hex) of every array of ``ARRAY_FIELDS`` (name, shape, bytes) and the events.

    A controller's diagnostics (``traj.extras``, ``traj.snapshots``) are hashed after
    them, and only when there are any, so a log without diagnostics has the digest it
    had before they existed; so are the pedestrians' positions (``traj.pedestrians``).
    """
    h = hashlib.sha256()
    arrays = [(field, getattr(traj, field)) for field in ARRAY_FIELDS]
    for field, a in arrays:
        _update(h, field, a)
    h.update(repr(traj.events).encode())
    if traj.pedestrian_names:  # only then: a log without pedestrians keeps its digest
        _update(h, "pedestrians", traj.pedestrians)
    for name in sorted(traj.extras):
        _update(h, f"extras/{name}", traj.extras[name])
    for name in sorted(traj.snapshots):
        series = traj.snapshots[name]
        _update(h, f"snapshots/{name}/t", series.t)
        _update(h, f"snapshots/{name}/values", series.values)
    return h.hexdigest()


def _update(h: Any, name: str, array: np.ndarray) -> None:  # h: a hashlib hash
    a = np.ascontiguousarray(array)
    h.update(name.encode())
    h.update(str(a.shape).encode())
    h.update(a.tobytes())


def case_key(name: str, config: str, seed: int) -> str:
    """The key of a case in the stored digests, e.g. ``paper-static/noisy/seed3``."""
    return f"{name}/{config}/seed{seed}"


def case_digests() -> dict[str, str]:
    """This machine's digest of every case of :data:`CASES`."""
    return {
        case_key(name, config, seed): log_digest(
            run(load_scenario(name), load_config(config), seed=seed)
        )
        for name, config, seed in CASES
    }


if __name__ == "__main__":  # pragma: no cover - used by tests/test_portability.py
    json.dump(case_digests(), sys.stdout, indent=2)
    sys.stdout.write("\n")
