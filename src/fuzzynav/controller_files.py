"""A navigator's fuzzy controllers and a configuration that uses them, written as files.

:func:`write_controller` writes one folder that ``fuzzynav run SCENARIO --config
FOLDER/NAME.yaml`` and a bench suite's ``config: FOLDER/NAME.yaml`` take as it is, from
any working directory::

    FOLDER/
      oa_flc.yaml     one fuzzy system per role (fuzzynav.fuzzy.yaml_io's format)
      to_flc.yaml
      NAME.yaml       the configuration: navigator.oa_flc: oa_flc.yaml, ...

The configuration names the systems by paths relative to its own folder, which
:func:`fuzzynav.io.load_config` resolves against the folder of the file it reads; the
folder can be moved or copied as a whole.

This module is at the I/O edge (it writes files); it is above :mod:`fuzzynav.io` and
:mod:`fuzzynav.fuzzy.yaml_io`, and nothing below imports it.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from pathlib import Path

from fuzzynav.atomic import atomic_write
from fuzzynav.config import SYSTEM_FIELDS, Config
from fuzzynav.fuzzy.system import FuzzySystem

__all__ = ["write_controller"]


def write_controller(
    directory: str | os.PathLike[str],
    systems: Mapping[str, FuzzySystem],
    config: Config | None = None,
    *,
    name: str,
) -> Path:
    """Write ``systems`` and a configuration naming them into ``directory``.

    Parameters
    ----------
    directory
        The folder to write into (made, with its parents, if missing). Existing files
        of the same names are replaced, each one whole (written to a temporary file
        first).
    systems
        Role -> system; each role is a field of ``navigator`` that names a system
        (:data:`fuzzynav.config.SYSTEM_FIELDS`: ``oa_flc``, ``to_flc`` for the paper's
        navigator, ``plus_heading``, ``plus_risk``, ``plus_speed`` for fuzzy-plus). Each
        is written to ``directory/<role>.yaml``.
    config
        The configuration to start from (default ``Config()``); its other fields are
        written as they are.
    name
        The configuration's ``name`` and file stem: ``directory/<name>.yaml``.

    Returns
    -------
    Path
        The configuration file, ``directory/<name>.yaml``.

    Raises
    ------
    ValueError
        An unknown role, no system, a value that is not a FuzzySystem, or a ``name``
        that is not a plain file stem (or is the stem of a role's file).

    Examples
    --------
    >>> import tempfile
    >>> from fuzzynav.fuzzy import load_system
    >>> from fuzzynav.io import load_config
    >>> folder = tempfile.mkdtemp()
    >>> path = write_controller(folder, {"oa_flc": load_system("oa_flc")}, name="mine")
    >>> path.name, load_config(path).navigator.oa_flc == str(Path(folder).resolve() / "oa_flc.yaml")
    ('mine.yaml', True)
    """
    from fuzzynav.fuzzy.yaml_io import dump_system
    from fuzzynav.io import dump_config

    if not systems:
        raise ValueError("systems: give at least one role -> FuzzySystem")
    for role, system in systems.items():
        if role not in SYSTEM_FIELDS:
            raise ValueError(
                f"unknown role {role!r}: a role is a navigator field that names a fuzzy "
                f"system, one of {', '.join(SYSTEM_FIELDS)}"
            )
        if not isinstance(system, FuzzySystem):
            raise ValueError(f"{role}: expected a FuzzySystem, got {type(system).__name__}")
    if (
        not isinstance(name, str)
        or not name.strip()
        or name != name.strip()
        or any(sep in name for sep in ("/", "\\", os.sep))
        or name in (".", "..")
        or name.endswith((".yaml", ".yml"))
    ):
        raise ValueError(f"name must be a plain file stem like 'tuned', got {name!r}")
    if name in systems:
        raise ValueError(f"name {name!r} is the stem of the file of role {name!r}; choose another")

    folder = Path(directory)
    folder.mkdir(parents=True, exist_ok=True)
    base = config if config is not None else Config()
    navigator = base.navigator.model_copy(update={role: f"{role}.yaml" for role in systems})
    written = base.model_copy(update={"name": name, "navigator": navigator})
    for role, system in systems.items():
        atomic_write(folder / f"{role}.yaml", _text_writer(dump_system(system)))
    path = folder / f"{name}.yaml"
    atomic_write(path, _text_writer(dump_config(written)))
    return path


def _text_writer(text: str) -> Callable[[Path], object]:
    """A writer for :func:`fuzzynav.atomic.atomic_write` of ``text`` (UTF-8)."""

    def write(path: Path) -> object:
        return path.write_text(text, encoding="utf-8")

    return write
