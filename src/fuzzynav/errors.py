"""One error type for every bad input, with a one-line message.

Everything that reads user input (scenario and configuration files, built-in
names) reports a problem as :class:`InputError`, whose message is a single line
``FILE: FIELD: REASON``, for example::

    my.yaml: robots[0].radus: unknown key; did you mean 'radius'?

:func:`from_validation_error` turns a pydantic ``ValidationError`` into such a
message: the field is a dotted path (``robots[1].start[0]``), the reason is
written in words, and an unknown key suggests the nearest valid key of the model
at that place.
"""

from __future__ import annotations

import difflib
import math
import types
import typing
from collections.abc import Iterable, Sequence
from typing import Any

from pydantic import BaseModel, ValidationError

__all__ = [
    "MAX_LISTED",
    "FieldError",
    "InputError",
    "did_you_mean",
    "format_loc",
    "from_validation_error",
]


#: At most this many further problems are listed in one message; the rest are counted.
MAX_LISTED = 5

#: The longest field path or reason kept in a message [characters].
_MAX_PART = 300


class InputError(ValueError):
    """A bad input: which file, which field, and why.

    A ``ValueError``, so code that catches bad values (e.g. around
    :func:`fuzzynav.fuzzy.load_system`) catches it too.

    Parameters
    ----------
    file
        The file (or built-in name) the input came from; None for input given in Python.
    field
        Dotted path of the offending field, e.g. ``robots[1].radius``; "" when the
        problem is not tied to one field (a missing file, a YAML syntax error).
    reason
        What is wrong, in words, on one line.
    others
        Further ``(field, reason)`` problems found in the same input, if any; at most
        :data:`MAX_LISTED` of them are kept (the rest are counted in ``more``).
    more
        How many further problems were found but not described.

    Examples
    --------
    >>> str(InputError("my.yaml", "robots[0].radus", "unknown key; did you mean 'radius'?"))
    "my.yaml: robots[0].radus: unknown key; did you mean 'radius'?"
    >>> str(InputError(None, "time_limit", "must be greater than 0, got -1"))
    'time_limit: must be greater than 0, got -1'
    >>> str(InputError("f", "a", "bad", [("b", "bad")] * 7))
    'f: a: bad (and 7 more errors: b: bad; b: bad; b: bad; b: bad; b: bad; ... and 2 more)'
    """

    def __init__(
        self,
        file: str | None,
        field: str,
        reason: str,
        others: Sequence[tuple[str, str]] = (),
        more: int = 0,
    ) -> None:
        self.file = None if file is None else _clip(_one_line(file))
        self.field = _clip(_one_line(field))
        self.reason = _clip(_one_line(reason))
        listed = tuple(others[:MAX_LISTED])
        self.others: tuple[tuple[str, str], ...] = tuple(
            (_clip(_one_line(f)), _clip(_one_line(r))) for f, r in listed
        )
        self.more = int(more) + len(others) - len(listed)
        super().__init__(str(self))

    def __str__(self) -> str:
        parts = [p for p in (self.file, self.field) if p]
        msg = ": ".join([*parts, self.reason])
        n = len(self.others) + self.more
        if n:
            rest = "; ".join(f"{f}: {r}" if f else r for f, r in self.others)
            if self.more:
                rest += f"{'; ' if rest else ''}... and {self.more} more"
            msg += f" (and {n} more error{'s' if n > 1 else ''}: {rest})"
        return msg

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.file, self.field, self.reason, self.others, self.more))


class FieldError(ValueError):
    """Raised inside a model validator to blame one field of the model.

    ``field`` is relative to the model that raises it; :func:`from_validation_error`
    prefixes the location of that model.

    Parameters
    ----------
    field
        Dotted path relative to the validated model, e.g. ``robots[1].start``.
    reason
        What is wrong, in words.
    """

    def __init__(self, field: str, reason: str) -> None:
        self.field = field
        self.reason = reason
        super().__init__(f"{field}: {reason}" if field else reason)


def did_you_mean(word: str, choices: Iterable[str]) -> str | None:
    """The choice nearest to ``word`` (difflib ratio >= 0.6), or None.

    Examples
    --------
    >>> did_you_mean("radus", ["name", "radius", "start"])
    'radius'
    >>> did_you_mean("zzz", ["name", "radius"]) is None
    True
    """
    choices = list(choices)
    if len(word) > 100:  # no key is that long; and difflib's time grows with the length
        return None
    exact = [c for c in choices if c.lower() == word.lower()]
    if exact:
        return exact[0]
    best = difflib.get_close_matches(word, choices, n=1, cutoff=0.6)
    return best[0] if best else None


def format_loc(loc: Sequence[int | str], *, last_is_key: bool = False) -> str:
    """Dotted path of a pydantic error location.

    Parameters
    ----------
    loc
        The location, e.g. ``("robots", 1, "start", 0)``.
    last_is_key
        True when the last element is a mapping key even if it is an integer
        (an unknown key of a YAML mapping can be ``1``).

    Examples
    --------
    >>> format_loc(("robots", 1, "start", 0))
    'robots[1].start[0]'
    """
    out = ""
    for i, part in enumerate(loc):
        is_key = last_is_key and i == len(loc) - 1
        if isinstance(part, int) and not is_key:
            out += f"[{part}]"
        else:
            text = str(part) if not isinstance(part, str) or len(part) <= 40 else part[:37] + "..."
            out += f".{text}" if out else text
    return out


def join_field(prefix: str, field: str) -> str:
    """Join two dotted paths (either may be empty)."""
    if not prefix:
        return field
    if not field:
        return prefix
    return prefix + field if field.startswith("[") else f"{prefix}.{field}"


def show(value: Any, limit: int = 40) -> str:
    """A short YAML-like rendering of a bad input value for a message.

    At most about ``limit`` characters are ever formatted: a list is rendered item by
    item until the budget is spent, a long text is cut before it is quoted. So a huge
    value (a list of a million entries, a 4 MB string) costs no more than a small one.

    Examples
    --------
    >>> show([[1, 2]] * 10**6)
    '[[1, 2], [1, 2], [1, 2], [1, 2], [1, ...'
    >>> show(float("nan")), show(True), show({"a": 1}), show("x" * 10**7, 12)
    ('nan', 'true', 'a mapping', "'xxxxxxxx...")
    """
    pieces: list[str] = []
    budget = [limit + 1]  # characters still wanted; stop once the text is too long

    def emit(text: str, scalar: bool = False) -> bool:
        text = text[: budget[0] + 1]
        text = _one_line(text) if scalar else text
        pieces.append(text)
        budget[0] -= len(text)
        return budget[0] < 0

    def walk(v: Any) -> bool:  # True: the budget is spent
        if isinstance(v, list | tuple):
            opening, closing = ("[", "]") if isinstance(v, list) else ("(", ")")
            if emit(opening):
                return True
            for i, item in enumerate(v):
                if (i and emit(", ")) or walk(item):
                    return True
            if isinstance(v, tuple) and len(v) == 1 and emit(","):
                return True
            return emit(closing)
        return emit(_scalar(v, budget[0] + 2), scalar=True)

    walk(value)
    text = "".join(pieces)
    return text if len(text) <= limit else text[: max(limit - 3, 0)] + "..."


def _scalar(value: Any, limit: int) -> str:
    """One scalar as text, formatting at most about ``limit`` characters of it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, float) and not math.isfinite(value):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, str | bytes):
        return repr(value[: limit + 1])[: limit + 2] if len(value) > limit else repr(value)
    if isinstance(value, int | float):
        if isinstance(value, int) and value.bit_length() > 3 * max(limit, 4):
            return f"an integer of about {int(value.bit_length() * 0.30103) + 1} digits"
        return repr(value)
    if isinstance(value, set | frozenset):
        return f"a set of {len(value)}"
    return f"a {type(value).__name__}"


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _clip(text: str) -> str:
    return text if len(text) <= _MAX_PART else text[: _MAX_PART - 3] + "..."


# -- walking a model along an error location ---------------------------------------------


def _unwrap(annotation: Any) -> list[Any]:
    """The types an annotation may hold (Annotated, X | None and unions unwrapped)."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _unwrap(typing.get_args(annotation)[0])
    if origin is typing.Union or origin is types.UnionType:
        out: list[Any] = []
        for arg in typing.get_args(annotation):
            if arg is not type(None):
                out.extend(_unwrap(arg))
        return out
    return [annotation]


def _model_at(model: type[BaseModel], loc: Sequence[int | str]) -> type[BaseModel] | None:
    """The model class found by following ``loc`` from ``model``, or None."""
    current: Any = model
    for part in loc:
        candidates = _unwrap(current)
        nxt = None
        for cand in candidates:
            if isinstance(cand, type) and issubclass(cand, BaseModel) and isinstance(part, str):
                field = cand.model_fields.get(part)
                if field is not None:
                    nxt = field.annotation
                    break
            origin = typing.get_origin(cand)
            if isinstance(part, int) and origin in (list, tuple, Sequence):
                args = [a for a in typing.get_args(cand) if a is not Ellipsis]
                if args:
                    nxt = args[min(part, len(args) - 1)] if origin is tuple else args[0]
                    break
        if nxt is None:
            return None
        current = nxt
    for cand in _unwrap(current):
        if isinstance(cand, type) and issubclass(cand, BaseModel):
            return cand
    return None


# -- one pydantic error in words --------------------------------------------------------

_MISSING = "required field is missing"

#: How many pydantic errors of one validation are described (the rest only counted).
_DESCRIBED = 50
_NUMBER_TYPES = {"float_parsing", "float_type", "int_parsing", "int_type", "number_type"}
_BOUNDS = {
    "greater_than": ("gt", "must be greater than {}"),
    "greater_than_equal": ("ge", "must be at least {}"),
    "less_than": ("lt", "must be less than {}"),
    "less_than_equal": ("le", "must be at most {}"),
}


def _number(x: Any) -> str:
    if isinstance(x, float) and x.is_integer():
        return str(int(x))
    return str(x)


def _suggestion(err: dict[str, Any], model: type[BaseModel]) -> str | None:
    """The valid key nearest to the unknown key of an ``extra_forbidden`` error."""
    loc = tuple(err["loc"])
    owner = _model_at(model, loc[:-1])
    if owner is None:
        return None
    return did_you_mean(str(loc[-1]), owner.model_fields)


def _describe(err: dict[str, Any], model: type[BaseModel], prefix: str) -> tuple[str, str]:
    """``(field, reason)`` of one pydantic error dict."""
    kind = err["type"]
    loc = tuple(err["loc"])
    ctx = err.get("ctx") or {}
    value = err.get("input")

    if kind == "extra_forbidden":
        field = join_field(prefix, format_loc(loc, last_is_key=True))
        guess = _suggestion(err, model)
        if guess is not None:
            return field, f"unknown key; did you mean '{guess}'?"
        owner = _model_at(model, loc[:-1])
        if owner is not None:
            return field, "unknown key; valid keys are " + ", ".join(sorted(owner.model_fields))
        return field, "unknown key"

    if kind == "invalid_key":
        return join_field(prefix, format_loc(loc, last_is_key=True)), (
            f"keys must be strings, got {show(value)}"
        )
    if kind == "missing" and loc and isinstance(loc[-1], int) and isinstance(value, list | tuple):
        # a point [x, y] with a coordinate missing
        return join_field(prefix, format_loc(loc[:-1])), (
            f"expected a point [x, y] of 2 numbers, got {len(value)}"
        )

    field = join_field(prefix, format_loc(loc))
    if kind == "value_error" and isinstance(ctx.get("error"), FieldError):
        inner: FieldError = ctx["error"]
        return join_field(field, inner.field), inner.reason
    if kind == "missing":
        return field, _MISSING
    if kind == "finite_number":
        return field, f"must be finite, got {show(value)}"
    if kind in _NUMBER_TYPES:
        return field, f"expected a number, got {show(value)}"
    if kind == "int_from_float":
        return field, f"expected a whole number, got {show(value)}"
    if kind in _BOUNDS:
        key, words = _BOUNDS[kind]
        return field, words.format(_number(ctx.get(key))) + f", got {show(value)}"
    if kind == "string_too_short":
        return field, "must not be empty"
    if kind in ("string_type", "string_sub_type"):
        return field, f"expected a string, got {show(value)}"
    if kind in ("bool_type", "bool_parsing"):
        return field, f"expected true or false, got {show(value)}"
    if kind in ("model_type", "model_attributes_type", "dict_type", "mapping_type"):
        return field, f"expected a mapping of keys to values, got {show(value)}"
    if kind in ("list_type", "tuple_type", "iterable_type", "sequence_type"):
        if kind == "tuple_type":
            return field, f"expected a point [x, y], got {show(value)}"
        return field, f"expected a list, got {show(value)}"
    if kind in ("too_short", "too_long"):
        actual = ctx.get("actual_length")
        if ctx.get("field_type") == "Tuple":
            return field, f"expected a point [x, y] of 2 numbers, got {actual}"
        if kind == "too_short":
            n = ctx.get("min_length")
            noun = "entry" if n == 1 else "entries"
            noun = "vertices" if loc and loc[-1] == "vertices" else noun
            what = "a polyline needs" if noun == "vertices" else "needs"
            return field, f"{what} at least {n} {noun}, got {actual}"
        return field, f"allows at most {ctx.get('max_length')} entries, got {actual}"
    if kind == "value_error" and "error" in ctx:
        return field, str(ctx["error"])
    return field, str(err.get("msg", kind))


def from_validation_error(
    exc: ValidationError,
    model: type[BaseModel],
    file: str | None = None,
    prefix: str = "",
) -> InputError:
    """Convert a pydantic ``ValidationError`` into an :class:`InputError`.

    The first error becomes the message's field and reason; any further errors are
    appended on the same line.

    Parameters
    ----------
    exc
        The error raised by validating ``model``.
    model
        The model class that was validated (used to list the valid keys at the
        location of an unknown key).
    file
        The file the input came from, if any.
    prefix
        Dotted path of the validated data inside a larger document, if any.

    Returns
    -------
    InputError
        The converted error (not raised).

    Examples
    --------
    >>> from fuzzynav.scenario import RobotSpec
    >>> try:
    ...     RobotSpec(name="R1", start=(0, 0), target=(1, 1), radus=3)
    ... except ValidationError as e:
    ...     print(from_validation_error(e, RobotSpec, "my.yaml"))
    my.yaml: radus: unknown key; did you mean 'radius'?
    """
    errors = exc.errors(include_url=False)
    # Unknown keys first: a misspelled key is usually why a field is "missing"; and a
    # field reported missing because its key was misspelled is not reported twice.
    # Only the first few are described (a list of a hundred thousand bad entries has as
    # many errors); the rest are counted.
    head: list[dict[str, Any]] = []
    for unknown in (True, False):
        for err in errors:
            if len(head) == _DESCRIBED:
                break
            if (err["type"] == "extra_forbidden") is unknown:
                head.append(dict(err))
    unseen = len(errors) - len(head)
    problems = [_describe(err, model, prefix) for err in head]
    suggested = {
        join_field(prefix, format_loc((*err["loc"][:-1], guess)))
        for err in head
        if err["type"] == "extra_forbidden" and (guess := _suggestion(err, model)) is not None
    }
    problems = [(f, r) for f, r in problems if not (r == _MISSING and f in suggested)]
    if not problems:  # pragma: no cover - pydantic always reports at least one
        return InputError(file, prefix, str(exc))
    field, reason = problems[0]
    return InputError(file, field, reason, problems[1:], more=unseen)
