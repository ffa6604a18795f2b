"""examples/scenarios/plaza.yaml: a rotating moving polygon and reactive pedestrians in one
scenario validate, run and replay through the command line (issue 13's first point)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

from fuzzynav.io import load_config, load_scenario
from fuzzynav.replay import decode_replay
from fuzzynav.runlog import load_run
from fuzzynav.simulate import run

PLAZA = Path(__file__).resolve().parents[1] / "examples" / "scenarios" / "plaza.yaml"


def _fuzzynav(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "fuzzynav.cli", *args], capture_output=True, text=True
    )


def test_plaza_validates_runs_and_replays(tmp_path):
    res = _fuzzynav("check", str(PLAZA))
    assert res.returncode == 0, res.stderr
    assert "4 pedestrians" in res.stdout and "1 moving polygons" in res.stdout
    out = tmp_path / "plaza"
    res = _fuzzynav("run", str(PLAZA), "--config", "continuous", "--out", str(out))
    assert res.returncode in (0, 1), res.stderr  # 1: not every robot arrived
    traj = load_run(out)
    # the saved run is the one the library computes
    expected = run(load_scenario(PLAZA), load_config("continuous"), seed=7)
    assert np.array_equal(traj.pose, expected.pose)
    assert traj.pedestrians.shape[1:] == (4, 2)
    assert np.isfinite(traj.pedestrians[0]).all()
    page = tmp_path / "plaza.html"
    res = _fuzzynav("replay", str(out), "-o", str(page))
    assert res.returncode == 0, res.stderr
    data = decode_replay(page.read_text())
    assert data.pedestrians is not None and data.pedestrians.shape[1:] == (4, 2)
    assert data.polygons is not None and data.polygons.shape[1:] == (4, 2)  # the cart's corners
    # the cart turns (30 deg/s): its first edge points every way during the run
    edge = data.polygons[:, 1] - data.polygons[:, 0]  # (rows, 2)
    angle = np.arctan2(edge[:, 1], edge[:, 0])
    assert np.max(np.abs(np.sin(angle - angle[0]))) > 0.99
