"""Reading and writing fuzzy systems as YAML (the only file I/O of :mod:`fuzzynav.fuzzy`).

The format is the dictionary of :meth:`FuzzySystem.to_dict
<fuzzynav.fuzzy.system.FuzzySystem.to_dict>`, written for people: terms as
``NAME: [a, b, c]`` (triangle) or ``[a, b, c, d]`` (trapezoid), two-input rule tables as
rows like the paper's, e.g. ``S: [PB, PB, NB, NB, NS, PB, PB, PS]`` under ``rows`` /
``columns`` / ``header`` naming the inputs and the column terms. See
``docs/controllers.md``.

The paper's controllers ship with the package as ``oa_flc`` and ``to_flc``
(``fuzzynav/data/controllers/*.yaml``).
"""

from __future__ import annotations

import functools
import os
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from fuzzynav.errors import InputError
from fuzzynav.fuzzy.system import FuzzySystem

__all__ = ["builtin_systems", "dump_system", "load_system", "parse_system", "save_system"]


def builtin_systems() -> list[str]:
    """Names of the packaged fuzzy systems (the paper's ``oa_flc``, ``to_flc``; ``plus_*``)."""
    root = resources.files("fuzzynav") / "data" / "controllers"
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".yaml"))


def load_system(name_or_path: str | os.PathLike[str]) -> FuzzySystem:
    """Load and validate a fuzzy system.

    Parameters
    ----------
    name_or_path
        A packaged name (``"oa_flc"``, ``"to_flc"``) or the path of a YAML file. A
        string without a path separator or ``.yaml``/``.yml`` suffix is a packaged name.

    Returns
    -------
    FuzzySystem

    Raises
    ------
    InputError
        (a ``ValueError``) Unknown packaged name, invalid YAML, or an invalid
        definition; the message starts with the file. The YAML is read by the one strict
        reader of every fuzzynav input (:func:`fuzzynav.io.load_yaml`): no duplicate
        keys (a repeated rule row is an error, not a silent overwrite), no anchors or
        aliases, bounded depth and size.
    FileNotFoundError
        A path that does not exist (any ``OSError`` of reading the file).

    Examples
    --------
    >>> load_system("to_flc").input_names
    ('D', 'Psi')
    """
    if _is_name(name_or_path):
        return _load_packaged(os.fspath(name_or_path))
    text, source = _read(name_or_path)
    return parse_system(text, source)


@functools.cache
def _load_packaged(name: str) -> FuzzySystem:
    """A packaged system, parsed once per process (systems are immutable, so sharing
    one object is safe; every ``run()`` would otherwise re-parse both YAML files)."""
    text, source = _read(name)
    return parse_system(text, source)


def parse_system(text: str, source: str = "<string>") -> FuzzySystem:
    """Build a fuzzy system from YAML text (``source`` names it in error messages).

    Raises
    ------
    InputError
        Invalid YAML (``invalid YAML: ...``) or an invalid definition.

    Examples
    --------
    >>> try:
    ...     parse_system("name: x\\nname: y\\n", "c.yaml")
    ... except InputError as err:
    ...     print(err.file, "|", err.reason)
    c.yaml | invalid YAML: syntax error at line 2, column 1: duplicate key 'name'
    """
    from fuzzynav.io import load_yaml

    try:
        data = load_yaml(text, source)
    except InputError as exc:
        reason = "invalid YAML: " + exc.reason.removeprefix("YAML ")
        raise InputError(source, exc.field, reason, exc.others, exc.more) from None
    try:
        return FuzzySystem.from_dict(data)
    except (ValueError, TypeError) as exc:
        raise InputError(source, "", str(exc)) from None


def dump_system(system: FuzzySystem) -> str:
    """The YAML text of a system (what :func:`save_system` writes).

    Lists of scalars (term parameters, table rows) are written inline, so a rule table
    reads as rows like the paper's. Comments of a hand-written file are not preserved.
    """
    header = f"# fuzzy system {system.name!r} (fuzzynav); format: docs/controllers.md\n"
    body = yaml.dump(
        system.to_dict(),
        Dumper=_Dumper,
        sort_keys=False,
        default_flow_style=False,
        allow_unicode=True,
        width=100,
    )
    return header + body


def save_system(system: FuzzySystem, path: str | os.PathLike[str]) -> Path:
    """Write ``system`` to ``path`` as YAML; :func:`load_system` reads it back equal.

    Returns
    -------
    Path
        The path written.
    """
    path = Path(path)
    path.write_text(dump_system(system), encoding="utf-8")
    return path


# -- helpers --------------------------------------------------------------------------------


def _is_name(name_or_path: str | os.PathLike[str]) -> bool:
    s = os.fspath(name_or_path)
    return (
        isinstance(name_or_path, str)
        and "/" not in s
        and os.sep not in s
        and not s.endswith((".yaml", ".yml"))
    )


def _read(name_or_path: str | os.PathLike[str]) -> tuple[str, str]:
    from fuzzynav.io import read_text

    s = os.fspath(name_or_path)
    if _is_name(name_or_path):
        names = builtin_systems()
        if s not in names:
            raise InputError(
                s,
                "",
                f"unknown built-in fuzzy system {s!r}; built-in: {', '.join(names)} "
                "(or give the path of a YAML file)",
            )
        res = resources.files("fuzzynav") / "data" / "controllers" / f"{s}.yaml"
        return res.read_text(encoding="utf-8"), s
    path = Path(s)
    return read_text(path), str(path)


class _Dumper(yaml.SafeDumper):
    """Safe dumper: no aliases, lists of scalars inline, others block style."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


def _represent_list(dumper: yaml.SafeDumper, data: list[Any]) -> yaml.Node:
    flow = all(not isinstance(v, (list, dict, tuple)) for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


def _represent_str(dumper: yaml.SafeDumper, data: str) -> yaml.Node:
    style: str | None = None
    if not all(ch.isprintable() or ch == "\n" for ch in data):
        style = '"'  # escapes control and YAML line-break characters (U+0085, U+2028, ...)
    elif len(data) > 60 or "\n" in data:
        style = ">"  # long text: a folded block (PyYAML falls back to quotes if it must)
    return dumper.represent_scalar("tag:yaml.org,2002:str", data, style=style)


_Dumper.add_representer(list, _represent_list)
_Dumper.add_representer(str, _represent_str)
