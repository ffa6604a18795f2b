"""Log levels: every tick, every k-th tick, outcomes only (simulate.run(log_every=...))."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzynav.io import load_scenario
from fuzzynav.runlog import load_run, save_run
from fuzzynav.simulate import run
from fuzzynav.trajectory import ARRAY_FIELDS


@pytest.fixture(scope="module")
def full():
    return run(load_scenario("paper-dynamic"))


@pytest.mark.parametrize("every", [2, 7, 10, 1000])
def test_every_k_logs_exactly_the_k_th_rows_of_the_full_log_plus_the_end(full, every):
    sub = run(load_scenario("paper-dynamic"), log_every=every)
    n_rows = len(full.t)
    rows = sorted(set(range(0, n_rows, every)) | {n_rows - 1})
    for name in ARRAY_FIELDS:
        np.testing.assert_array_equal(getattr(sub, name), getattr(full, name)[rows], err_msg=name)
    assert sub.events == full.events


def test_outcomes_only_keeps_first_and_final_state_and_every_event(full):
    out = run(load_scenario("paper-dynamic"), log_every=0)
    for name in ARRAY_FIELDS:
        np.testing.assert_array_equal(getattr(out, name), getattr(full, name)[[0, -1]])
    assert out.events == full.events
    m_out, m_full = out.metrics(), full.metrics()
    for a, b in zip(m_out["robots"], m_full["robots"], strict=True):
        assert a["outcome"] == b["outcome"]
        assert a["time_to_goal"] == b["time_to_goal"]


def test_subsampled_log_round_trips_through_the_run_directory(tmp_path):
    sub = run(load_scenario("paper-static"), log_every=25)
    save_run(sub, tmp_path)
    back = load_run(tmp_path)
    for name in ARRAY_FIELDS:
        np.testing.assert_array_equal(getattr(back, name), getattr(sub, name), err_msg=name)


def test_negative_log_every_is_refused():
    with pytest.raises(ValueError, match="log_every"):
        run(load_scenario("paper-static"), log_every=-1)
