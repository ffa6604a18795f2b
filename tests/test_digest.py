"""The logs of the three paper scenarios are bit-identical to the stored reference.

The digests in ``tests/data/log_digests.json`` are SHA-256 digests of every logged array
(:func:`fuzzynav.reproducibility.log_digest`). They hold on every x86-64 CPU: the
transcendental functions on the simulation's path are the portable ones of
:mod:`fuzzynav.fpmath` (docs/reproducibility.md; ``tests/test_portability.py`` reruns
these cases with the CPU features that numpy, numba and glibc dispatch on turned off).

Any change to the engine that alters a single bit of these logs must either be a
deliberate change of behaviour (then regenerate with ``python tests/test_digest.py
--store`` and say why in the commit) or a bug. Optimisations must keep them.

History: stored first before any optimisation; regenerated when the simulation moved
from numpy's and libm's transcendental functions (whose last bits depend on the CPU) to
:mod:`fuzzynav.fpmath`.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from fuzzynav.io import load_config, load_scenario
from fuzzynav.reproducibility import CASES, case_digests, case_key, log_digest
from fuzzynav.simulate import run

STORE = Path(__file__).parent / "data" / "log_digests.json"


@pytest.mark.parametrize(("name", "config", "seed"), CASES)
def test_log_is_bit_identical_to_the_stored_digest(name, config, seed):
    stored = json.loads(STORE.read_text())
    traj = run(load_scenario(name), load_config(config), seed=seed)
    assert log_digest(traj) == stored[case_key(name, config, seed)]


if __name__ == "__main__" and sys.argv[1:] == ["--store"]:
    STORE.write_text(json.dumps(case_digests(), indent=2) + "\n")
    print(f"wrote {STORE}")
