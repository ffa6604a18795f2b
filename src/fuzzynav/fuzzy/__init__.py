"""Fuzzy systems: immutable definitions, batched Mamdani inference, YAML files.

- :mod:`~fuzzynav.fuzzy.system` -- :class:`Term`, :class:`Variable`, :class:`FuzzySystem`
  (frozen, validated, ``to_dict`` / ``from_dict``);
- :mod:`~fuzzynav.fuzzy.inference` -- :func:`evaluate` (min / min / max / exact centroid),
  :func:`firing_strengths`, :func:`memberships`, :func:`centroid`;
- :mod:`~fuzzynav.fuzzy.fast` -- the compiled (numba) engine behind :func:`evaluate`,
  bit-identical to the numpy reference (``evaluate(..., engine="numpy")``);
- :mod:`~fuzzynav.fuzzy.yaml_io` -- :func:`load_system` (``"oa_flc"``, ``"to_flc"`` or a
  path), :func:`save_system`, :func:`dump_system`.

Plots of a system live in :mod:`fuzzynav.plot.fuzzy`.

Examples
--------
>>> from fuzzynav.fuzzy import evaluate, load_system
>>> to = load_system("to_flc")
>>> evaluate(to, [[30.0, 0.0]]).round(4).tolist()  # far away, facing the target
[[0.8333, 0.8333]]
"""

from __future__ import annotations

from fuzzynav.fuzzy.inference import (
    CompiledSystem,
    centroid,
    compile_system,
    evaluate,
    firing_strengths,
    memberships,
    output_activations,
)
from fuzzynav.fuzzy.system import FuzzySystem, Term, Variable
from fuzzynav.fuzzy.yaml_io import (
    builtin_systems,
    dump_system,
    load_system,
    parse_system,
    save_system,
)

__all__ = [
    "CompiledSystem",
    "FuzzySystem",
    "Term",
    "Variable",
    "builtin_systems",
    "centroid",
    "compile_system",
    "dump_system",
    "evaluate",
    "firing_strengths",
    "load_system",
    "memberships",
    "output_activations",
    "parse_system",
    "save_system",
]
