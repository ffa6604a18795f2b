"""Controllers: the paper's navigator (``fuzzy``) and, behind the same interface, baselines."""

from __future__ import annotations

from fuzzynav.controllers import baselines as _baselines  # noqa: F401  (goal, apf, vfh)
from fuzzynav.controllers import dwa as _dwa  # noqa: F401  (dwa)
from fuzzynav.controllers import paper as _paper  # noqa: F401  (registers "fuzzy")
from fuzzynav.controllers import plus as _plus  # noqa: F401  (fuzzy-plus and its ablations)
from fuzzynav.controllers.base import (
    Controller,
    Decision,
    Observation,
    Truth,
    controller_names,
    make_controller,
    register_controller,
    register_lazy_controller,
)

# ORCA needs pyrvo (the `orca` extra): its module is imported when one is first built.
register_lazy_controller("orca", "fuzzynav.controllers.orca", needs="pyrvo")
register_lazy_controller("orca-oracle", "fuzzynav.controllers.orca", needs="pyrvo")

__all__ = [
    "Controller",
    "Decision",
    "Observation",
    "Truth",
    "controller_names",
    "make_controller",
    "register_controller",
    "register_lazy_controller",
]
