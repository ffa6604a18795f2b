"""The logs of the three paper scenarios are bit-identical to the stored reference.

The digests in ``tests/data/log_digests.json`` were stored from the first complete
implementation, before any optimisation. Any change to the engine that alters a
single bit of these logs must either be a deliberate change of behaviour (then
regenerate with ``python tests/test_digest.py --store`` and say why in the commit) or
a bug. Optimisations must keep them.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from fuzzynav.io import load_config, load_scenario
from fuzzynav.simulate import run
from fuzzynav.trajectory import ARRAY_FIELDS

STORE = Path(__file__).parent / "data" / "log_digests.json"
CASES = [
    (name, config, seed)
    for name in ("paper-no-obstacles", "paper-static", "paper-dynamic")
    for config, seed in (("default", 0), ("noisy", 3))
]


def digest(name: str, config: str, seed: int) -> str:
    traj = run(load_scenario(name), load_config(config), seed=seed)
    h = hashlib.sha256()
    for field in ARRAY_FIELDS:
        a = np.ascontiguousarray(getattr(traj, field))
        h.update(field.encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    h.update(repr(traj.events).encode())
    return h.hexdigest()


def _key(name: str, config: str, seed: int) -> str:
    return f"{name}/{config}/seed{seed}"


@pytest.mark.parametrize(("name", "config", "seed"), CASES)
def test_log_is_bit_identical_to_the_stored_digest(name, config, seed):
    stored = json.loads(STORE.read_text())
    assert digest(name, config, seed) == stored[_key(name, config, seed)]


if __name__ == "__main__" and sys.argv[1:] == ["--store"]:
    STORE.write_text(json.dumps({_key(*c): digest(*c) for c in CASES}, indent=2) + "\n")
    print(f"wrote {STORE}")
