"""Controllers: the paper's navigator (``fuzzy``) and, behind the same interface, baselines."""

from __future__ import annotations

from fuzzynav.controllers import paper as _paper  # noqa: F401  (registers "fuzzy")
from fuzzynav.controllers.base import (
    Controller,
    Decision,
    Observation,
    Truth,
    controller_names,
    make_controller,
    register_controller,
)

__all__ = [
    "Controller",
    "Decision",
    "Observation",
    "Truth",
    "controller_names",
    "make_controller",
    "register_controller",
]
