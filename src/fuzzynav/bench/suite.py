"""Benchmark suites: a YAML file naming scenario families, parameter grids, seeds and planners.

A suite expands into :class:`Task` s, one per (family, parameters, seed, planner), in a
deterministic order: the entries of ``families`` in file order; within an entry the
cartesian product of its grid (keys in the order written, the last key varying fastest);
then the seeds in order; then the planners in order.

.. code-block:: yaml

    name: smoke
    config: default          # built-in config name or path (relative to the suite file)
    seeds: 3                 # seeds 0..2, or a list [0, 5, 9]; --seeds overrides
    planners: [fuzzy, apf]   # --planners overrides
    wall_time_limit: 120     # [s] of wall-clock time per run
    families:
      - family: circle
        grid: {n: [4, 8]}
      - scenario: paper-dynamic   # a built-in scenario or a scenario YAML file

A ``scenario:`` entry runs one fixed scenario (a built-in name or a YAML path, relative
to the suite file); it is stored with family ``"scenario"`` and parameters
``{"name": NAME}`` as written in the suite.

Each task has a ``key``: the SHA-256 of the canonical JSON of
``[suite, family, params, seed, planner]`` (sorted keys, no spaces), the primary key of
the results database (:mod:`fuzzynav.bench.store`).

Examples
--------
>>> suite = suite_from_dict({"name": "tiny", "seeds": 2, "planners": ["fuzzy"],
...     "families": [{"scenario": "paper-static"}]})
>>> for t in expand(suite):
...     print(t.family, t.params, t.seed, t.planner)
scenario {"name":"paper-static"} 0 fuzzy
scenario {"name":"paper-static"} 1 fuzzy
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from fuzzynav.config import Config
from fuzzynav.errors import FieldError, InputError, did_you_mean, show
from fuzzynav.scenario import Count, Name, Number, Scenario

__all__ = [
    "SCENARIO_FAMILY",
    "FamilyEntry",
    "Suite",
    "SuiteSpec",
    "Task",
    "builtin_suites",
    "canonical_json",
    "config_hash",
    "expand",
    "load_suite",
    "suite_from_dict",
    "task_key",
]

#: The family name under which ``scenario:`` entries are stored.
SCENARIO_FAMILY = "scenario"


def canonical_json(value: Any) -> str:
    """JSON text with sorted keys and no spaces: equal values give equal text.

    Examples
    --------
    >>> canonical_json({"n": 4, "k": [5, 10]})
    '{"k":[5,10],"n":4}'
    """
    return json.dumps(
        value, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False
    )


def task_key(suite: str, family: str, params: dict[str, Any], seed: int, planner: str) -> str:
    """The primary key of a run: SHA-256 (hex) of the canonical JSON of its five names.

    Examples
    --------
    >>> len(task_key("smoke", "circle", {"n": 4}, 0, "fuzzy"))
    64
    """
    text = canonical_json([suite, family, params, seed, planner])
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def config_hash(config: Config) -> str:
    """SHA-256 (hex) of the configuration's canonical YAML (:func:`fuzzynav.io.dump_config`).

    ``sensors.position_fix`` and ``collisions`` are left out while they are at their
    defaults (off), so that a configuration hashes as it did before they existed and
    databases made then still resume.

    A navigator field that names a controller file (``navigator.oa_flc: tuned/oa.yaml``,
    :data:`fuzzynav.config.SYSTEM_FIELDS`) is hashed by the file's contents, not by its
    path: a database does not resume over a file that changed since, and a folder of
    controller files that moves keeps its hash. A file that cannot be read is hashed by
    its path (the run then fails with the loader's own error). Built-in names are hashed
    as names.
    """
    from fuzzynav.config import SYSTEM_FIELDS, CollisionParams, PositionFixParams, names_a_file
    from fuzzynav.io import dump_config

    exclude: dict[str, Any] = {}
    if config.sensors.position_fix == PositionFixParams():
        exclude["sensors"] = {"position_fix"}
    if config.collisions == CollisionParams():
        exclude["collisions"] = True
    files = {}
    for field in SYSTEM_FIELDS:
        value = getattr(config.navigator, field)
        if names_a_file(value):
            try:
                digest = hashlib.sha256(Path(value).read_bytes()).hexdigest()
            except OSError:
                continue
            files[field] = f"sha256:{digest}"
    if files:
        nav = config.navigator.model_copy(update=files)
        config = config.model_copy(update={"navigator": nav})
    return hashlib.sha256(dump_config(config, exclude or None).encode("utf-8")).hexdigest()


# -- the YAML model ------------------------------------------------------------------------


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def _check_value(value: Any, where: str) -> None:
    """A grid value must be JSON: null, true/false, a finite number, text, or a list of them."""
    if value is None or isinstance(value, bool | int | str):
        return
    if isinstance(value, float):
        if not math.isfinite(value):
            raise FieldError(where, f"must be finite, got {show(value)}")
        return
    if isinstance(value, list):
        for i, v in enumerate(value):
            _check_value(v, f"{where}[{i}]")
        return
    raise FieldError(where, f"expected a number, text, true/false or a list, got {show(value)}")


class FamilyEntry(_Model):
    """One entry of a suite's ``families``: a generator family and its parameter grid, or a
    fixed scenario."""

    family: Name | None = Field(None, description="registered family name (fuzzynav.families)")
    scenario: Name | None = Field(None, description="built-in scenario name or YAML path")
    grid: dict[str, list[Any]] = Field(
        default_factory=dict,
        description="parameter name -> list of values; the runs cover their cartesian product",
    )

    @field_validator("grid", mode="before")
    @classmethod
    def _grid_lists(cls, value: Any) -> Any:
        if not isinstance(value, dict):
            return value  # pydantic reports the type
        for key, values in value.items():
            if not isinstance(values, list):
                raise FieldError(
                    str(key), f"expected a list of values like [{show(values)}], got {show(values)}"
                )
            if not values:
                raise FieldError(str(key), "needs at least 1 value, got an empty list")
            for i, v in enumerate(values):
                _check_value(v, f"{key}[{i}]")
            texts = [canonical_json(v) for v in values]
            for i, t in enumerate(texts):
                if t in texts[:i]:
                    raise FieldError(f"{key}[{i}]", f"repeats the value {show(values[i])}")
        return value

    @model_validator(mode="after")
    def _one_kind(self) -> FamilyEntry:
        if (self.family is None) == (self.scenario is None):
            raise FieldError("", "give exactly one of 'family' (with a grid) or 'scenario'")
        if self.scenario is not None and self.grid:
            raise FieldError("grid", "a fixed scenario has no parameters; remove the grid")
        if "seed" in self.grid:
            raise FieldError("grid.seed", "seeds are set by the suite's 'seeds' (or --seeds)")
        return self


class SuiteSpec(_Model):
    """A suite file, validated (see the module docstring for the format)."""

    name: Name
    description: str = ""
    config: Name = Field("default", description="built-in config name or YAML path")
    seeds: Count | list[Count] = Field(
        10, description="N: seeds 0..N-1; or a list of seeds (whole numbers >= 0)"
    )
    planners: list[Name] = Field(
        default_factory=lambda: ["fuzzy"], min_length=1, description="controller names"
    )
    wall_time_limit: Number = Field(
        120.0, gt=0, description="wall-clock limit of one run [s]; a slower run is a 'timeout'"
    )
    families: list[FamilyEntry] = Field(min_length=1)

    @field_validator("seeds")
    @classmethod
    def _check_seeds(cls, value: int | list[int]) -> int | list[int]:
        _seed_list(value)
        return value

    @field_validator("planners")
    @classmethod
    def _unique_planners(cls, value: list[str]) -> list[str]:
        for i, p in enumerate(value):
            if p in value[:i]:
                raise FieldError(f"[{i}]", f"repeats the planner '{p}'")
        return value

    def seed_list(self) -> list[int]:
        """The seeds, in order."""
        return _seed_list(self.seeds)


def _seed_list(value: int | list[int]) -> list[int]:
    if isinstance(value, int):
        if value < 1:
            raise FieldError("", f"must be at least 1 (the number of seeds), got {value}")
        return list(range(value))
    if not value:
        raise FieldError("", "needs at least 1 seed, got an empty list")
    for i, s in enumerate(value):
        if s < 0:
            raise FieldError(f"[{i}]", f"must be at least 0, got {s}")
        if s in value[:i]:
            raise FieldError(f"[{i}]", f"repeats the seed {s}")
    return list(value)


@dataclass(frozen=True)
class Suite:
    """A loaded suite: its validated spec, where it came from (for error messages) and the
    folder that relative paths in it are resolved against (None: the current folder)."""

    spec: SuiteSpec
    file: str | None = None
    base: Path | None = None


# -- tasks -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Task:
    """One run of a benchmark: everything a worker needs, and nothing it must look up.

    Attributes
    ----------
    suite, family, planner : names (``family`` is :data:`SCENARIO_FAMILY` for a fixed scenario)
    params : canonical JSON of the family's parameters (sorted keys)
    seed : seed of the scenario generator and of the run's random streams
    config_name : the configuration as written in the suite (a built-in name or a path)
    config : the loaded configuration
    config_hash : :func:`config_hash` of ``config``
    wall_time_limit : wall-clock limit of the run [s]
    scenario : the fixed scenario of a ``scenario:`` entry (None for a generated family)
    """

    suite: str
    family: str
    params: str
    seed: int
    planner: str
    config_name: str
    config: Config
    config_hash: str
    wall_time_limit: float
    scenario: Scenario | None = None

    @property
    def key(self) -> str:
        """:func:`task_key` of this run (the database's primary key)."""
        return task_key(self.suite, self.family, self.param_dict, self.seed, self.planner)

    @property
    def param_dict(self) -> dict[str, Any]:
        """The family's parameters as a mapping."""
        out: dict[str, Any] = json.loads(self.params)
        return out

    def describe(self) -> str:
        """A short human-readable label, e.g. ``circle n=4 seed 3 fuzzy``."""
        params = " ".join(f"{k}={canonical_json(v)}" for k, v in self.param_dict.items())
        return f"{self.family} {params} seed {self.seed} {self.planner}".replace("  ", " ")


# -- loading -------------------------------------------------------------------------------


def builtin_suites() -> dict[str, str]:
    """The packaged suites: name -> one-line description.

    Examples
    --------
    >>> print(*sorted(builtin_suites()))
    dev dynamic smoke standard standard-noisy standard-noisy-fix tune tune-plus
    """
    from fuzzynav.io import _builtin_files

    out = {}
    for name in _builtin_files("suites"):
        desc = load_suite(name).spec.description.strip().splitlines()
        out[name] = desc[0] if desc else ""
    return out


def suite_from_dict(
    data: dict[str, Any], file: str | None = None, base: Path | None = None
) -> Suite:
    """Validate a raw mapping (as parsed from YAML) into a :class:`Suite`.

    Raises
    ------
    InputError
        On any validation error, naming the file and the field.
    """
    from fuzzynav.io import _validate

    return Suite(_validate(SuiteSpec, data, file), file, base)


def load_suite(name_or_path: str | os.PathLike[str]) -> Suite:
    """Load and validate a suite: a packaged name (``smoke``, ``standard``) or a YAML file.

    A file without a ``name`` key takes its file name (without suffix). Relative paths in
    a suite file (its ``config``, ``scenario:`` entries) are relative to the file's folder.

    Raises
    ------
    InputError
        On any problem, naming the file, the field and the reason.

    Examples
    --------
    >>> load_suite("smoke").spec.name
    'smoke'
    """
    from fuzzynav.io import _builtin_files, _read, parse_yaml

    shown, stem, text = _read(name_or_path, "suites")
    data = parse_yaml(text, shown)
    data.setdefault("name", stem)
    packaged = not isinstance(name_or_path, os.PathLike) and str(name_or_path) in _builtin_files(
        "suites"
    )
    base = None if packaged else Path(shown).resolve().parent
    return suite_from_dict(data, shown, base)


def _resolve(name: str, base: Path | None, kind: str) -> str | Path:
    """A built-in name stays a name; a relative path is taken relative to ``base``."""
    from fuzzynav.io import _builtin_files

    if base is None or name in _builtin_files(kind) or (kind == "configs" and name == "default"):
        return name
    path = Path(name)
    return path if path.is_absolute() else base / path


def _families() -> tuple[list[str], Any]:
    try:
        import fuzzynav.families as families
    except ImportError:  # pragma: no cover - until the generators exist
        return [], None
    return list(families.family_names()), families.family_parameters


def _check_names(
    names: list[str], known: list[str], file: str | None, field: str, what: str
) -> None:
    for i, name in enumerate(names):
        if name not in known:
            guess = did_you_mean(name, known)
            hint = f"did you mean '{guess}'?" if guess else "known: " + ", ".join(known)
            raise InputError(file, f"{field}[{i}]", f"unknown {what} '{name}'; {hint}")


def expand(
    suite: Suite,
    *,
    planners: list[str] | None = None,
    seeds: list[int] | None = None,
) -> list[Task]:
    """Every task of ``suite``, in the deterministic order of the module docstring.

    Checks the planners against the registered controllers, the families and their
    parameter names against :mod:`fuzzynav.families`, and loads the configuration and
    any fixed scenarios, so that nothing can fail on bad input once runs start.

    Parameters
    ----------
    suite : the loaded suite
    planners : overrides the suite's planners (the CLI's ``--planners``)
    seeds : overrides the suite's seeds (the CLI's ``--seeds``)

    Raises
    ------
    InputError
        An unknown planner, family or parameter, a duplicate task, or a bad config or
        scenario file.
    """
    from fuzzynav.controllers import controller_names
    from fuzzynav.io import load_config, load_scenario

    spec, file = suite.spec, suite.file
    known_planners = controller_names()
    if planners is None:
        _check_names(spec.planners, known_planners, file, "planners", "planner")
        planners = list(spec.planners)
    else:
        _check_names(planners, known_planners, None, "--planners", "planner")
    seed_list = spec.seed_list() if seeds is None else list(seeds)

    config = load_config(_resolve(spec.config, suite.base, "configs"))
    chash = config_hash(config)
    family_names, family_parameters = _families()

    tasks: list[Task] = []
    seen: dict[str, int] = {}
    for i, entry in enumerate(spec.families):
        where = f"families[{i}]"
        fixed: Scenario | None = None
        if entry.scenario is not None:
            fixed = load_scenario(_resolve(entry.scenario, suite.base, "scenarios"))
            family = SCENARIO_FAMILY
            combos: list[dict[str, Any]] = [{"name": entry.scenario}]
        else:
            family = str(entry.family)
            if family not in family_names:
                guess = did_you_mean(family, family_names)
                hint = f"did you mean '{guess}'?" if guess else "known: " + ", ".join(family_names)
                raise InputError(file, f"{where}.family", f"unknown family '{family}'; {hint}")
            allowed = list(family_parameters(family))
            for key in entry.grid:
                if key not in allowed:
                    guess = did_you_mean(key, allowed)
                    hint = f"did you mean '{guess}'?" if guess else "known: " + ", ".join(allowed)
                    raise InputError(
                        file, f"{where}.grid.{key}", f"not a parameter of '{family}'; {hint}"
                    )
            keys = list(entry.grid)
            combos = [
                dict(zip(keys, values, strict=True))
                for values in itertools.product(*(entry.grid[k] for k in keys))
            ]
        for params in combos:
            label = canonical_json(params)
            for seed in seed_list:
                for planner in planners:
                    task = Task(
                        suite=spec.name,
                        family=family,
                        params=label,
                        seed=seed,
                        planner=planner,
                        config_name=spec.config,
                        config=config,
                        config_hash=chash,
                        wall_time_limit=float(spec.wall_time_limit),
                        scenario=fixed,
                    )
                    key = task.key
                    if key in seen:
                        raise InputError(
                            file,
                            where,
                            f"repeats the runs of families[{seen[key]}] ({family} {label})",
                        )
                    seen[key] = i
                    tasks.append(task)
    return tasks
