"""Turn pydantic validation errors into one-line :class:`~skyhaul_opt.errors.InputError` s.

The typed file models are pydantic models in strict mode with unknown keys forbidden. Their
errors are rewritten here into the toolkit's style, ``file: field.path[2].name: problem``,
with the offending value quoted, e.g. ``exp.json: applications[2].demand_mbps: must be > 0,
got -5``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from typing import Any, TypeVar

import pydantic

from skyhaul_opt.errors import InputError

Model = TypeVar("Model", bound=pydantic.BaseModel)

# Ids name vehicles and files (mission files are written per vehicle), so they are restricted.
ID_PATTERN = r"^[A-Za-z0-9_-]+$"

_TYPE_NAMES = {
    "float_type": "a number",
    "int_type": "an integer",
    "string_type": "a string",
    "bool_type": "true or false",
    "list_type": "an array",
    "tuple_type": "an array",
    "dict_type": "an object",
    "model_type": "an object",
    "model_attributes_type": "an object",
}


def _non_finite_at(value: Any, path: str) -> str | None:
    """Path of the first non-finite number inside a parsed JSON value, or ``None``."""
    if isinstance(value, float) and not math.isfinite(value):
        return path
    if isinstance(value, dict):
        items = ((f"{path}.{k}" if path else str(k), v) for k, v in value.items())
    elif isinstance(value, list):
        items = ((f"{path}[{i}]", v) for i, v in enumerate(value))
    else:
        return None
    for where, item in items:
        found = _non_finite_at(item, where)
        if found is not None:
            return found
    return None


def finite_everywhere(value: Any) -> Any:
    """Refuse a free-form JSON value (a record of parameters, statistics) holding NaN or infinity.

    Typed fields reject non-finite numbers themselves; free-form ones (``dict[str, Any]``)
    pass them through, so their models validate with this.

    Raises
    ------
    ValueError
        Naming the path inside the value, e.g. ``at exact_limit: must be a finite number``.
    """
    where = _non_finite_at(value, "")
    if where is not None:
        inside = f"at {where}: " if where else ""
        raise ValueError(f"{inside}must be a finite number, not NaN or Infinity")
    return value


def json_type_name(value: Any) -> str:
    """Name of the JSON type of a parsed value, as a user would call it."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "boolean"
    if isinstance(value, int | float):
        return "number"
    if isinstance(value, str):
        return "string"
    if isinstance(value, list):
        return "array"
    if isinstance(value, dict):
        return "object"
    return type(value).__name__


def refuse_null(kinds: dict[str, str], hint: str = "") -> Any:
    """A pydantic validator: the optional sections ``kinds`` are given or left out, never null.

    ``kinds`` maps each field name to what it must be (``"an object"``, ``"an array"``); the
    error says so, followed by ``hint``.
    """

    def check(value: Any, info: pydantic.ValidationInfo) -> Any:
        if value is None:
            raise ValueError(f"must be {kinds[str(info.field_name)]}, got null{hint}")
        return value

    return pydantic.field_validator(*kinds, mode="before")(check)


def show_value(value: Any) -> str:
    """Short rendering of an offending value in JSON notation."""
    if isinstance(value, float) and value != value:
        return "NaN"
    if isinstance(value, dict):
        return "an object"
    if isinstance(value, list):
        return "an array"
    try:
        text = json.dumps(value, allow_nan=True)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def show_text(text: str, limit: int = 24) -> str:
    """A piece of user text for a one-line message, cut to ``limit`` characters."""
    return text if len(text) <= limit else text[: limit - 3] + "..."


def show_number(value: Any) -> str:
    """A bound or limit as a person writes it: ``0`` rather than ``0.0``."""
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return show_value(value)


def field_path(location: Sequence[int | str]) -> str:
    """Render a pydantic location tuple as ``a.b[2].c``."""
    text = ""
    for part in location:
        if isinstance(part, int):
            text += f"[{part}]"
        else:
            text += f".{part}" if text else str(part)
    return text


def describe_error(error: Mapping[str, Any]) -> str:
    """The problem part of one pydantic error, in the toolkit's words."""
    kind = error["type"]
    context = error.get("ctx", {})
    value: Any = error.get("input")  # any JSON value
    got = f"got {show_value(value)}"
    bounds = {
        "greater_than": ("> ", "gt"),
        "greater_than_equal": (">= ", "ge"),
        "less_than": ("< ", "lt"),
        "less_than_equal": ("<= ", "le"),
    }
    if kind in bounds:
        symbol, key = bounds[kind]
        return f"must be {symbol}{show_number(context[key])}, {got}"
    if kind == "finite_number":
        return f"must be a finite number, {got}"
    if kind == "missing":
        return "required field is missing"
    if kind == "extra_forbidden":
        return "unknown key"
    if kind in _TYPE_NAMES:
        if value is None or isinstance(value, dict | list):
            return f"must be {_TYPE_NAMES[kind]}, got {json_type_name(value)}"
        return f"must be {_TYPE_NAMES[kind]}, got {json_type_name(value)} {show_value(value)}"
    if kind == "literal_error":
        expected = str(context.get("expected", "")).replace("'", '"')
        return f"must be one of {expected}, {got}"
    if kind == "string_pattern_mismatch":
        if context.get("pattern") == ID_PATTERN:
            return f"may only use letters, digits, _ and -, {got}"
        return f"must match the pattern {context.get('pattern')}, {got}"
    if kind == "too_short":
        return f"must have at least {context.get('min_length')} item(s), got {len(value)}"
    if kind == "too_long":
        return f"must have at most {context.get('max_length')} item(s), got {len(value)}"
    if kind == "value_error":
        return str(error["msg"]).removeprefix("Value error, ")
    return str(error["msg"])


def _allowed_keys(model: type[pydantic.BaseModel], location: Sequence[int | str]) -> list[str]:
    """Field names of the (sub)model that an unknown key at ``location`` was found in."""
    current: Any = model
    for part in location[:-1]:
        if isinstance(part, int):
            continue
        if not (isinstance(current, type) and issubclass(current, pydantic.BaseModel)):
            return []
        info = current.model_fields.get(part)
        if info is None:
            return []
        current = _model_in(info.annotation)
    if isinstance(current, type) and issubclass(current, pydantic.BaseModel):
        return [info.alias or name for name, info in current.model_fields.items()]
    return []


def _model_in(annotation: Any) -> Any:
    """The pydantic model inside ``Model``, ``Model | None`` or ``list[Model]``, if any."""
    if isinstance(annotation, type) and issubclass(annotation, pydantic.BaseModel):
        return annotation
    for argument in getattr(annotation, "__args__", ()):
        found = _model_in(argument)
        if found is not None:
            return found
    return None


def to_input_error(
    source: str,
    exc: pydantic.ValidationError,
    prefix: Sequence[int | str] = (),
    model: type[pydantic.BaseModel] | None = None,
) -> InputError:
    """Convert a validation error into one :class:`InputError` (the first problem)."""
    errors = exc.errors(include_url=False)
    first = errors[0]
    problem = describe_error(first)
    if first["type"] == "extra_forbidden" and model is not None:
        allowed = _allowed_keys(model, first["loc"])
        if allowed:
            problem += f" (allowed: {', '.join(allowed)})"
    if len(errors) > 1:
        problem += f" (and {len(errors) - 1} more problem(s))"
    return InputError(source, field_path((*prefix, *first["loc"])), problem)


def validate(model: type[Model], raw: Any, source: str, prefix: Sequence[int | str] = ()) -> Model:
    """Validate a raw document against a file model (layer 2 of every reader).

    Parameters
    ----------
    model
        The pydantic model of the file format.
    raw
        The parsed JSON document.
    source
        Name used in error messages.
    prefix
        Location of ``raw`` inside its file, prepended to error paths.

    Returns
    -------
    Model
        The validated model.

    Raises
    ------
    InputError
        With the first problem found, naming its field path.
    """
    if not isinstance(raw, dict):
        problem = f"must be a JSON object, got {json_type_name(raw)}"
        raise InputError(source, field_path(prefix), problem)
    try:
        return model.model_validate(raw)
    except pydantic.ValidationError as exc:
        raise to_input_error(source, exc, prefix, model) from None
