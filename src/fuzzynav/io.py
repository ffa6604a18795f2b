"""The edge of the package: scenarios and configurations in and out as YAML.

Everything read from outside is validated here, once, into frozen
:class:`~fuzzynav.scenario.Scenario` and :class:`~fuzzynav.config.Config` objects;
after that nothing reads raw dicts. Every failure (a missing or unreadable
file, a YAML syntax error, a top level that is not a mapping, an unknown key, a
bad value, an impossible layout) raises :class:`~fuzzynav.errors.InputError`,
whose message is one line ``FILE: FIELD: REASON``.

Names without a path separator or ``.yaml`` suffix are looked up among the
built-ins first (``fuzzynav/data/scenarios/NAME.yaml``,
``fuzzynav/data/configs/NAME.yaml``); write ``./NAME`` to force a file.

Examples
--------
>>> s = load_scenario("paper-no-obstacles")
>>> [r.name for r in s.robots]
['R1', 'R2', 'R3']
>>> scenario_from_dict(parse_yaml(dump_scenario(s))) == s
True
"""

from __future__ import annotations

import math
import os
from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path
from typing import Any, TypeVar, cast

import yaml
from pydantic import BaseModel, ValidationError

from fuzzynav.config import QUIET_DEFAULTS, SYSTEM_FIELDS, Config, NavigatorParams, names_a_file
from fuzzynav.errors import (
    InputError,
    did_you_mean,
    format_loc,
    from_validation_error,
    join_field,
    show,
)
from fuzzynav.scenario import Scenario, SocialForceSpec

__all__ = [
    "builtin_configs",
    "builtin_scenarios",
    "config_from_dict",
    "dump_config",
    "dump_scenario",
    "json_safe",
    "load_config",
    "load_scenario",
    "load_yaml",
    "parse_yaml",
    "read_text",
    "save_config",
    "save_scenario",
    "scenario_from_dict",
]

_M = TypeVar("_M", bound=BaseModel)

_DEFAULT_CONFIG_DESCRIPTION = "the defaults of SPEC.md"


# -- YAML --------------------------------------------------------------------------------


class _Loader(yaml.SafeLoader):
    """Safe YAML loader that refuses duplicate keys in a mapping."""


def _construct_mapping(loader: _Loader, node: yaml.MappingNode) -> dict[Any, Any]:
    loader.flatten_mapping(node)
    out: dict[Any, Any] = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        try:
            duplicate = key in out
        except TypeError:
            raise yaml.constructor.ConstructorError(
                None, None, f"unhashable key {show(key)}", key_node.start_mark
            ) from None
        if duplicate:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key '{key}'", key_node.start_mark
            )
        out[key] = loader.construct_object(value_node, deep=True)
    return out


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)

#: The same loader on libyaml's C parser (several times faster), when PyYAML has it. It
#: reads valid documents exactly as ``_Loader`` does (same constructors and resolver);
#: on any error the text is parsed again by ``_Loader``, whose messages the docs quote.
_FastLoader: type[Any] | None = None
if getattr(yaml, "__with_libyaml__", False):

    class _CLoader(yaml.CSafeLoader):
        """libyaml-based safe loader that refuses duplicate keys in a mapping."""

    _CLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
    _FastLoader = _CLoader


class _Dumper(yaml.SafeDumper):
    """Safe YAML dumper: points and short number lists inline, long text as blocks."""


def _represent_list(dumper: _Dumper, data: list[Any]) -> yaml.Node:
    flat = all(isinstance(x, int | float | str | bool) or x is None for x in data)
    nested_points = all(
        isinstance(x, list) and all(isinstance(y, int | float) for y in x) for x in data
    )
    flow = bool(data) and (flat or nested_points)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


def _represent_str(dumper: _Dumper, data: str) -> yaml.Node:
    style = "|" if "\n" in data else None
    return dumper.represent_scalar("tag:yaml.org,2002:str", data, style=style)


_Dumper.add_representer(list, _represent_list)
_Dumper.add_representer(str, _represent_str)


#: The largest YAML file read [bytes]: 4 MiB. A generated scenario of 10,000 robots is
#: about 1 MiB; the limit stops a huge file before it is parsed.
MAX_FILE_BYTES = 4 * 1024 * 1024

#: The most YAML nodes (scalars, lists and mappings) a document may hold: twice a
#: 10,000-robot scenario of the ``circle`` family (150,000). It bounds the work of
#: building and validating a document.
MAX_NODES = 300_000

#: The deepest nesting of lists and mappings allowed (a scenario needs 4 levels).
MAX_DEPTH = 32

#: Above this size a syntax error is reported in libyaml's words, without parsing the
#: text again with the (slower) pure-Python parser for its clearer message.
_REPARSE_BYTES = 256 * 1024


def read_text(path: str | os.PathLike[str], shown: str | None = None) -> str:
    """The UTF-8 text of a file of at most ``MAX_FILE_BYTES`` bytes.

    At most ``MAX_FILE_BYTES + 1`` bytes are read, so a huge file (or a device such as
    ``/dev/zero``) is refused without reading it all.

    Raises
    ------
    InputError
        A file that is too large or not UTF-8 text (named ``shown``, default ``path``).
    OSError
        A file that cannot be opened or read.
    """
    shown = os.fspath(path) if shown is None else shown
    with open(path, "rb") as fh:
        data = fh.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:
        raise InputError(
            shown,
            "",
            f"the file is larger than {MAX_FILE_BYTES // (1024 * 1024)} MiB "
            f"({MAX_FILE_BYTES} bytes), the limit for input files",
        )
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(shown, "", f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None


def _at(mark: Any) -> str:
    return f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else "?"


_SEQ_TAG = yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG
_MAP_TAG = yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG
_MERGE_TAG = "tag:yaml.org,2002:merge"
_NO_KEY = object()


class _Frame:
    """An open list or mapping while the document is built; ``path`` is its field."""

    __slots__ = ("is_mapping", "key", "key_mark", "path", "value")

    def __init__(self, value: list[Any] | dict[Any, Any], path: str) -> None:
        self.value = value
        self.path = path
        self.is_mapping = isinstance(value, dict)
        self.key: Any = _NO_KEY  # a mapping's key waiting for its value
        self.key_mark: Any = None

    def child(self) -> str:
        """The field path of the next node inside this collection."""
        if not self.is_mapping:
            return join_field(self.path, f"[{len(self.value)}]")
        if self.key is _NO_KEY:
            return self.path  # a key: blame the mapping
        return join_field(self.path, format_loc([str(self.key)], last_is_key=True))


def _build(text: str, file: str | None, loader: type[Any]) -> Any:
    """Build the document from the parser's events, in one pass and without recursion.

    Each event is checked before anything is built from it: no anchors or aliases (so
    nothing can expand), at most ``MAX_DEPTH`` levels and ``MAX_NODES`` nodes, no
    tags on lists and mappings, and no repeated or unhashable keys. Scalars are resolved
    and constructed exactly as ``loader`` (a safe loader) would.

    Raises
    ------
    InputError
        On any of these problems.
    yaml.YAMLError
        On a syntax error (and a scalar with an unknown tag).
    """
    helper = loader("")  # its resolver and scalar constructors
    stack: list[_Frame] = []
    root: list[Any] = []
    nodes = 0

    def add(value: Any, mark: Any) -> None:
        if not stack:
            root.append(value)
            return
        top = stack[-1]
        if not top.is_mapping:
            cast(list[Any], top.value).append(value)  # not a mapping: a list
        elif top.key is _NO_KEY:
            try:
                duplicate = value in top.value
            except TypeError:
                raise yaml.constructor.ConstructorError(
                    None, None, f"unhashable key {show(value)}", mark
                ) from None
            if duplicate:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {show(value, 60)}", mark
                )
            top.key, top.key_mark = value, mark
        else:
            top.value[top.key] = value
            top.key = _NO_KEY

    try:
        for event in yaml.parse(text, Loader=loader):  # a safe loader's parser: events only
            if isinstance(event, yaml.CollectionEndEvent):
                done = stack.pop()
                add(done.value, None)
                continue
            if not isinstance(event, yaml.NodeEvent):
                continue  # stream and document markers
            field = stack[-1].child() if stack else ""
            mark = event.start_mark
            if isinstance(event, yaml.AliasEvent) or event.anchor is not None:
                kind, sign = (
                    ("alias", "*") if isinstance(event, yaml.AliasEvent) else ("anchor", "&")
                )
                name = str(event.anchor)
                name = name if len(name) <= 40 else name[:37] + "..."
                raise InputError(
                    file,
                    field,
                    f"YAML anchors and aliases are not allowed ({kind} '{sign}{name}' at "
                    f"{_at(mark)}); write the value out in full",
                )
            nodes += 1
            if nodes > MAX_NODES:
                raise InputError(
                    file,
                    field,
                    f"more than {MAX_NODES:,} YAML values (at {_at(mark)}); "
                    "the limit for input files",
                )
            if isinstance(event, yaml.ScalarEvent):
                tag = event.tag
                if tag is None or tag == "!":
                    tag = helper.resolve(yaml.ScalarNode, event.value, event.implicit)
                if tag == _MERGE_TAG:
                    raise InputError(
                        file, field, f"YAML merge keys (<<) are not allowed (at {_at(mark)})"
                    )
                node = yaml.ScalarNode(tag, event.value, mark, event.end_mark, event.style)
                add(helper.construct_object(node), mark)
                continue
            # a list or a mapping starts
            is_mapping = isinstance(event, yaml.MappingStartEvent)
            default = _MAP_TAG if is_mapping else _SEQ_TAG
            if event.tag not in (None, "!", default):
                raise InputError(
                    file, field, f"YAML tag {show(event.tag, 60)} is not allowed (at {_at(mark)})"
                )
            if len(stack) >= MAX_DEPTH:
                raise InputError(
                    file,
                    field if len(field) <= 60 else field[:57] + "...",
                    f"lists and mappings nested more than {MAX_DEPTH} levels deep (at {_at(mark)})",
                )
            stack.append(_Frame({} if is_mapping else [], field))
    except (ValueError, OverflowError) as exc:
        if isinstance(exc, InputError):
            raise
        # e.g. an integer of more than 4300 digits (Python's int() refuses it)
        raise InputError(file, "", f"unreadable YAML value: {show(str(exc), 120)}") from None
    finally:
        helper.dispose()
    return root[0] if root else None


def load_yaml(text: str, file: str | None = None) -> Any:
    """Parse one YAML document strictly: the one YAML reader of every fuzzynav input.

    Scenarios, configurations, bench suites and fuzzy systems all come through here.
    Only plain data is read (a safe loader), and, checked before anything is built:

    - at most ``MAX_FILE_BYTES`` of text (see :func:`read_text` for files);
    - no anchors or aliases (``&a``, ``*a``, ``<<: *a``), so a few hundred bytes cannot
      expand into gigabytes (the "billion laughs");
    - at most ``MAX_DEPTH`` levels of nesting and ``MAX_NODES`` values;
    - no mapping repeats a key (YAML itself silently keeps the last one).

    Parameters
    ----------
    text
        The YAML document.
    file
        Where it came from, for error messages.

    Returns
    -------
    Any
        The document: dicts, lists, strings, numbers, booleans and None.

    Raises
    ------
    InputError
        On any of the problems above or a syntax error (with line and column).

    Examples
    --------
    >>> load_yaml("[1, two]")
    [1, 'two']
    >>> try:
    ...     load_yaml("a: &x [1]\\nb: *x\\n", "x.yaml")
    ... except InputError as err:
    ...     print(err.field, "|", err.reason.split(";")[0])
    a | YAML anchors and aliases are not allowed (anchor '&x' at line 1, column 4)
    """
    if len(text) > MAX_FILE_BYTES:  # characters: at least as many bytes
        raise InputError(
            file, "", f"the text is larger than the limit of {MAX_FILE_BYTES} bytes for input"
        )
    if _FastLoader is not None:
        try:
            return _build(text, file, _FastLoader)
        except yaml.YAMLError as exc:
            if len(text) > _REPARSE_BYTES:
                raise _syntax_error(exc, file) from None
            # else parse again below, for the pure-Python loader's message
    try:
        return _build(text, file, _Loader)
    except yaml.YAMLError as exc:
        raise _syntax_error(exc, file) from None


def _syntax_error(exc: yaml.YAMLError, file: str | None) -> InputError:
    if isinstance(exc, yaml.MarkedYAMLError):
        mark = exc.problem_mark or exc.context_mark
        where = f" at {_at(mark)}" if mark else ""
        problem = exc.problem or exc.context or "invalid YAML"
        return InputError(file, "", f"YAML syntax error{where}: {problem}")
    return InputError(file, "", f"YAML syntax error: {exc}")


def parse_yaml(text: str, file: str | None = None) -> dict[str, Any]:
    """Parse YAML text (strictly, see :func:`load_yaml`) whose top level must be a mapping.

    Parameters
    ----------
    text
        The YAML document.
    file
        Where it came from, for error messages.

    Returns
    -------
    dict
        The top-level mapping.

    Raises
    ------
    InputError
        On a syntax error (with line and column), a duplicate key, an anchor or alias,
        too deep or too large a document, or a top level that is not a mapping.

    Examples
    --------
    >>> parse_yaml("a: 1")
    {'a': 1}
    >>> try:
    ...     parse_yaml("a: [1, 2", "x.yaml")
    ... except InputError as err:
    ...     print(err)
    x.yaml: YAML syntax error at line 1, column 9: expected ',' or ']', but got '<stream end>'
    """
    return _top_mapping(load_yaml(text, file), file)


def _top_mapping(data: Any, file: str | None) -> dict[str, Any]:
    if data is None:
        raise InputError(file, "", "the file is empty; expected a mapping of keys to values")
    if not isinstance(data, dict):
        kind = "a list" if isinstance(data, list) else show(data)
        raise InputError(file, "", f"the top level must be a mapping of keys to values, got {kind}")
    return data


# -- built-ins and files -------------------------------------------------------------------


def _data_dir(kind: str) -> Traversable:
    return resources.files("fuzzynav") / "data" / kind


def _builtin_files(kind: str) -> dict[str, Traversable]:
    folder = _data_dir(kind)
    if not folder.is_dir():
        return {}
    found = {
        entry.name.removesuffix(".yaml"): entry
        for entry in folder.iterdir()
        if entry.name.endswith(".yaml") and entry.is_file()
    }
    return dict(sorted(found.items()))


def _read(name_or_path: str | os.PathLike[str], kind: str) -> tuple[str, str, str]:
    """``(display name, stem, text)`` of a built-in name or a file.

    ``kind`` is ``"scenarios"`` or ``"configs"``.
    """
    builtins = _builtin_files(kind)
    label = kind.removesuffix("s")
    if not isinstance(name_or_path, os.PathLike) and str(name_or_path) in builtins:
        name = str(name_or_path)
        shown = f"fuzzynav/data/{kind}/{name}.yaml"
        try:
            return shown, name, builtins[name].read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:  # pragma: no cover - broken install
            raise InputError(shown, "", f"cannot read built-in {label}: {exc}") from None

    shown = os.fspath(name_or_path)
    path = Path(shown)
    looks_like_name = (
        not isinstance(name_or_path, os.PathLike)
        and not any(sep in shown for sep in ("/", "\\"))
        and path.suffix.lower() not in (".yaml", ".yml")
    )
    if path.is_dir():
        raise InputError(shown, "", "is a directory, not a YAML file")
    if not path.exists():
        if looks_like_name:
            known = list(builtins) + (["default"] if kind == "configs" else [])
            guess = did_you_mean(shown, known)
            hint = (
                f"did you mean '{guess}'?"
                if guess
                else "built-in names are: " + ", ".join(sorted(set(known)))
            )
            raise InputError(
                shown, "", f"no built-in {label} of that name and no such file; {hint}"
            )
        raise InputError(shown, "", "file not found")
    try:
        text = read_text(path, shown)
    except OSError as exc:
        raise InputError(shown, "", f"cannot read the file: {exc.strerror or exc}") from None
    return shown, path.stem, text


def _validate(model: type[_M], data: Any, file: str | None) -> _M:
    if not isinstance(data, dict):
        raise InputError(
            file, "", f"the top level must be a mapping of keys to values, got {show(data)}"
        )
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise from_validation_error(exc, model, file) from None


def scenario_from_dict(data: dict[str, Any], file: str | None = None) -> Scenario:
    """Validate a raw mapping (as parsed from YAML) into a :class:`~fuzzynav.scenario.Scenario`.

    Parameters
    ----------
    data
        The mapping.
    file
        Where it came from, for error messages.

    Raises
    ------
    InputError
        On any validation error, naming the field.

    Examples
    --------
    >>> scenario_from_dict({"name": "x", "robots": [{"name": "R1", "start": [0, 0],
    ...                     "target": [9, 9], "radus": 3}]}, "x.yaml")
    Traceback (most recent call last):
    ...
    fuzzynav.errors.InputError: x.yaml: robots[0].radus: unknown key; did you mean 'radius'?
    """
    return _validate(Scenario, data, file)


def config_from_dict(data: dict[str, Any], file: str | None = None) -> Config:
    """Validate a raw mapping (as parsed from YAML) into a :class:`~fuzzynav.config.Config`.

    Parameters
    ----------
    data
        The mapping; missing keys take their defaults.
    file
        Where it came from, for error messages.

    Raises
    ------
    InputError
        On any validation error, naming the field.
    """
    return _validate(Config, data, file)


def load_scenario(name_or_path: str | os.PathLike[str]) -> Scenario:
    """Load and validate a scenario: a built-in name or a YAML file.

    Parameters
    ----------
    name_or_path
        A built-in name (see :func:`builtin_scenarios`), or the path of a YAML file.
        A file without a ``name`` key takes its file name (without suffix).

    Returns
    -------
    Scenario
        The validated, frozen scenario.

    Raises
    ------
    InputError
        On any problem, naming the file, the field and the reason.

    Examples
    --------
    >>> load_scenario("paper-dynamic").moving_obstacles[0].name
    'M1'
    >>> try:
    ...     load_scenario("paper-dynamc")
    ... except InputError as err:
    ...     print(err.file, "|", err.reason)
    paper-dynamc | no built-in scenario of that name and no such file; did you mean 'paper-dynamic'?
    """
    shown, stem, text = _read(name_or_path, "scenarios")
    data = parse_yaml(text, shown)
    data.setdefault("name", stem)
    return scenario_from_dict(data, shown)


def load_config(name_or_path: str | os.PathLike[str]) -> Config:
    """Load and validate a configuration: a built-in name or a YAML file.

    Keys a file leaves out take the defaults of :class:`~fuzzynav.config.Config`.
    ``default`` always works: without a ``default.yaml`` it is ``Config(name="default")``.

    Parameters
    ----------
    name_or_path
        A built-in name (see :func:`builtin_configs`), or the path of a YAML file.
        A file without a ``name`` key takes its file name (without suffix).

    Returns
    -------
    Config
        The validated, frozen configuration.

    Raises
    ------
    InputError
        On any problem, naming the file, the field and the reason.

    Examples
    --------
    >>> load_config("default").dt
    0.1
    """
    if (
        not isinstance(name_or_path, os.PathLike)
        and name_or_path == "default"
        and "default" not in _builtin_files("configs")
    ):
        return Config(name="default")
    shown, stem, text = _read(name_or_path, "configs")
    data = parse_yaml(text, shown)
    data.setdefault("name", stem)
    builtin = not isinstance(name_or_path, os.PathLike) and str(name_or_path) in (
        _builtin_files("configs")
    )
    if not builtin:
        data = _resolve_systems(data, Path(shown).resolve().parent)
    return config_from_dict(data, shown)


def _resolve_systems(data: dict[str, Any], base: Path) -> dict[str, Any]:
    """``data`` with each relative YAML path of a fuzzy system (``navigator.oa_flc``, ...)
    made absolute against ``base``, the folder of the configuration file.

    Built-in names and absolute paths stay as they are; values that are not text are
    left for validation to report.
    """
    nav = data.get("navigator")
    if not isinstance(nav, dict):
        return data
    nav = dict(nav)
    for field in SYSTEM_FIELDS:
        value = nav.get(field)
        if isinstance(value, str) and names_a_file(value) and not os.path.isabs(value):
            nav[field] = str(base / value)
    return {**data, "navigator": nav}


def _first_line(text: str) -> str:
    for line in text.strip().splitlines():
        if line.strip():
            return line.strip()
    return ""


def builtin_scenarios() -> dict[str, str]:
    """The built-in scenarios: name -> one-line description.

    Examples
    --------
    >>> sorted(builtin_scenarios())
    ['paper-dynamic', 'paper-no-obstacles', 'paper-static']
    """
    return {
        name: _first_line(load_scenario(name).description) for name in _builtin_files("scenarios")
    }


def builtin_configs() -> dict[str, str]:
    """The built-in configurations: name -> one-line description (always has ``default``).

    Examples
    --------
    >>> "default" in builtin_configs()
    True
    """
    out = {"default": _DEFAULT_CONFIG_DESCRIPTION}
    for name in _builtin_files("configs"):
        out[name] = _first_line(load_config(name).description) or out.get(name, "")
    return dict(sorted(out.items()))


# -- out -------------------------------------------------------------------------------------


def json_safe(value: Any) -> Any:
    """``value`` with every non-finite number (NaN, ±infinity) replaced by ``None``.

    JSON has no infinity or NaN (Python's ``json`` would write the invalid ``Infinity`` /
    ``NaN``, or refuse with ``allow_nan=False``); the metrics files write ``null`` for
    them. Mappings, lists and tuples are walked (tuples become lists); numpy scalars
    become Python numbers; anything else is returned as it is.

    Examples
    --------
    >>> json_safe({"a": float("inf"), "b": [1.5, float("nan")], "c": "x"})
    {'a': None, 'b': [1.5, None], 'c': 'x'}
    """
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    if hasattr(value, "dtype") and hasattr(value, "item") and getattr(value, "ndim", 1) == 0:
        value = value.item()  # a numpy scalar
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _plain(value: Any) -> Any:
    """Tuples to lists, recursively (YAML has no tuples; the models read lists back)."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def _dump(model: BaseModel, exclude: Any = None) -> str:
    # mode="python" keeps an infinite float (e.g. accel_max: .inf); JSON mode would null it.
    data = _plain(model.model_dump(mode="python", exclude=exclude))
    return yaml.dump(data, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=100, indent=2)


def dump_scenario(scenario: Scenario) -> str:
    """The scenario as YAML text (every field written); ``load`` gives it back equal.

    A scenario without pedestrians is written without ``pedestrians`` and, while it is at
    its defaults, ``social_force``: as before pedestrians existed, byte for byte.

    Examples
    --------
    >>> s = load_scenario("paper-no-obstacles")
    >>> scenario_from_dict(parse_yaml(dump_scenario(s))) == s
    True
    >>> "social_force" in dump_scenario(s)
    False
    """
    exclude = None
    if not scenario.pedestrians and scenario.social_force == SocialForceSpec():
        exclude = {"pedestrians", "social_force"}
    return _dump(scenario, exclude)


def dump_config(config: Config, exclude: Any = None) -> str:
    """The configuration as YAML text (every field written); ``load`` gives it back equal.

    ``exclude`` leaves fields out, as pydantic's ``model_dump`` does (e.g.
    ``{"sensors": {"position_fix"}}``); the text then no longer loads back equal.

    The fields of :data:`fuzzynav.config.QUIET_DEFAULTS` (fuzzy-plus's systems,
    ``navigator.plus_heading`` ...) are written only when they differ from their
    defaults, so the text (and ``config_hash``) of every configuration that leaves them
    at their defaults is what it was before they existed.

    Examples
    --------
    >>> config_from_dict(parse_yaml(dump_config(Config()))) == Config()
    True
    >>> "plus_heading" in dump_config(Config())
    False
    """
    return _dump(config, _with_quiet_defaults(config, exclude))


def _with_quiet_defaults(config: Config, exclude: Any) -> Any:
    """``exclude`` (as pydantic takes it) plus the quiet fields at their defaults."""
    fields = NavigatorParams.model_fields
    quiet = {f for f in QUIET_DEFAULTS if getattr(config.navigator, f) == fields[f].default}
    if not quiet:
        return exclude
    if exclude is None:
        return {"navigator": quiet}
    if isinstance(exclude, (set, frozenset)):
        if "navigator" in exclude:
            return exclude
        exclude = {name: True for name in exclude}
    exclude = dict(exclude)
    nav = exclude.get("navigator")
    if nav is None:
        exclude["navigator"] = quiet
    elif isinstance(nav, (set, frozenset)):
        exclude["navigator"] = set(nav) | quiet
    elif isinstance(nav, dict):
        exclude["navigator"] = {**{f: True for f in quiet}, **nav}
    return exclude


def save_scenario(scenario: Scenario, path: str | os.PathLike[str]) -> None:
    """Write :func:`dump_scenario` to ``path`` (UTF-8)."""
    Path(path).write_text(dump_scenario(scenario), encoding="utf-8")


def save_config(config: Config, path: str | os.PathLike[str]) -> None:
    """Write :func:`dump_config` to ``path`` (UTF-8)."""
    Path(path).write_text(dump_config(config), encoding="utf-8")
