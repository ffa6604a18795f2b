"""The built-in ``fuzzy-tuned``: the paper's navigator with the tuned membership functions.

The packaged tuned systems came from one ``fuzzynav tune`` run (docs/tuning.md). These
tests check what must hold of them whatever that run found: the rule tables, variables,
universes and term names are the paper's; the breakpoints are a point of the search space
(``MembershipSpace`` decodes its own encoding of them back); ``fuzzy-tuned`` runs exactly
as ``fuzzy`` with a configuration naming those files; and the literal and default
controllers are untouched.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fuzzynav.config import Config, NavigatorParams
from fuzzynav.controllers import controller_names
from fuzzynav.controllers.base import is_batchable
from fuzzynav.controllers.paper import TUNED_SYSTEMS
from fuzzynav.families import generate
from fuzzynav.fuzzy import load_system
from fuzzynav.fuzzy.params import MembershipSpace
from fuzzynav.simulate import run


def _shape(system):
    return [
        (v.name, v.universe, v.periodic, v.term_names) for v in (*system.inputs, *system.outputs)
    ]


@pytest.mark.parametrize("role", sorted(TUNED_SYSTEMS))
def test_tuned_systems_keep_the_papers_structure_and_rules(role):
    tuned, original = load_system(TUNED_SYSTEMS[role]), load_system(role)
    assert _shape(tuned) == _shape(original)
    assert tuned.rules == original.rules
    assert tuned != original  # the membership functions did change
    # a point of the search space: encoding the tuned system and decoding gives it back
    space = MembershipSpace({role: tuned})
    decoded = space.decode(space.x0())[role]
    for a, b in zip(
        (*decoded.inputs, *decoded.outputs), (*tuned.inputs, *tuned.outputs), strict=True
    ):
        for ta, tb in zip(a.terms, b.terms, strict=True):
            np.testing.assert_allclose(ta.params, tb.params, rtol=0, atol=1e-9)


def test_fuzzy_tuned_is_registered_and_batchable():
    assert "fuzzy-tuned" in controller_names()
    assert is_batchable("fuzzy-tuned")


@pytest.mark.parametrize("family, seed", [("circle", 3), ("moving", 4)])
def test_fuzzy_tuned_runs_as_fuzzy_with_the_tuned_files(family, seed):
    scenario = generate(family, seed)
    tuned = run(scenario, seed=seed, controller="fuzzy-tuned")
    named = Config(navigator=NavigatorParams(**TUNED_SYSTEMS))
    by_files = run(scenario, named, seed=seed, controller="fuzzy")
    # the same run; only the labels differ (the controller's name, the config's fields)
    assert by_files.controller == "fuzzy" and by_files.config != tuned.config
    assert tuned == dataclasses.replace(by_files, controller="fuzzy-tuned", config=tuned.config)
    # ... and not as the untuned paper navigator (which stays as it was)
    assert not np.array_equal(tuned.pose, run(scenario, seed=seed, controller="fuzzy").pose)


def test_the_configs_own_systems_do_not_change_fuzzy_tuned():
    scenario = generate("circle", 5)
    # a config naming other systems: it changes what fuzzy runs, not what fuzzy-tuned runs
    other = Config(navigator=NavigatorParams(oa_flc="oa_flc_tuned", to_flc="to_flc"))
    tuned = run(scenario, seed=5, controller="fuzzy-tuned")
    assert np.array_equal(run(scenario, other, seed=5, controller="fuzzy-tuned").pose, tuned.pose)
    assert not np.array_equal(run(scenario, other, seed=5, controller="fuzzy").pose, tuned.pose)


def test_the_packaged_systems_are_the_tune_runs_output():
    """``examples/tuned/fuzzy`` holds what ``fuzzynav tune --out`` wrote; the packaged
    systems are those, renamed (scripts/package_tuned.py), bit for bit."""
    from pathlib import Path

    from fuzzynav.io import load_config

    folder = Path(__file__).resolve().parents[1] / "examples" / "tuned" / "fuzzy"
    config = load_config(folder / "fuzzy-tuned.yaml")
    for role, packaged in TUNED_SYSTEMS.items():
        written = load_system(getattr(config.navigator, role))
        assert dataclasses.replace(written, name=packaged, description="") == (
            dataclasses.replace(load_system(packaged), description="")
        )
