"""Typed method parameters: frozen dataclasses whose fields say their unit, range and flag.

Each registered method (:mod:`skyhaul_opt.methods`) carries a :class:`Params` subclass. A field
is declared with :func:`parameter`, which records what the field means (``help``), its unit, its
range or choices and its command-line flag, so that one declaration gives the Python default,
the check of a value a user passes (an :class:`~skyhaul_opt.errors.InputError` naming the
parameter) and the ``skyhaul solve`` flag with its help (:mod:`skyhaul_opt.cli.method_flags`).

A field may hold another parameter dataclass (the MILP's ``grid``): its fields are then
parameters of the method too, reached by their own names (:func:`flat_fields`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any, TypeVar

from skyhaul_opt.errors import InputError
from skyhaul_opt.validation import show_number

SPEC = "skyhaul_opt.spec"  # the dataclass field metadata key of a parameter's Spec


@dataclass(frozen=True)
class Spec:
    """What a parameter means, where its values lie, and how the command line sets it.

    Attributes
    ----------
    help
        One sentence for ``help()`` and ``--help``.
    unit
        The unit of a number (``"s"``, ``"m"``, ``"deg"``), or ``None``.
    flag
        The command-line flag; ``None`` derives ``--name-with-dashes`` from the field name.
    minimum, maximum
        Closed range of a number (``None``: unbounded on that side).
    above
        Open lower end of a number's range (values must exceed it).
    choices
        The allowed values of a text parameter.
    integer
        Whether a number must be an integer.
    negated
        For a boolean that defaults to ``True``: the flag (``--no-...``) sets it to ``False``.
    repeated
        The flag may be given several times; each value is appended (a tuple parameter).
    read
        Turns one command-line word into the value (e.g. a solution file into its
        configuration); ``None`` parses numbers and text from the field's range.
    metavar
        The placeholder of the flag's value in ``--help``.
    optional
        ``None`` is a value (besides a ``None`` default, which always is).
    zero_is_none
        On the command line, 0 stands for ``None``.
    flag_help
        The help of a boolean's flag when it says more than ``help`` (a negated flag's).
    """

    help: str
    unit: str | None = None
    flag: str | None = None
    minimum: float | None = None
    maximum: float | None = None
    above: float | None = None
    choices: tuple[str, ...] | None = None
    integer: bool = False
    negated: bool = False
    repeated: bool = False
    read: Callable[[str], Any] | None = None
    metavar: str | None = None
    optional: bool = False
    zero_is_none: bool = False
    flag_help: str | None = None


def parameter(default: Any = dataclasses.MISSING, *, factory: Any = None, **spec: Any) -> Any:
    """A dataclass field of a :class:`Params` class, with its :class:`Spec`.

    Parameters
    ----------
    default
        The default value.
    factory
        A callable making the default (for a nested parameter dataclass).
    **spec
        The :class:`Spec`'s attributes (``help`` is required).

    Returns
    -------
    dataclasses.Field
        The field.
    """
    metadata = {SPEC: Spec(**spec)}
    if factory is not None:
        return dataclasses.field(default_factory=factory, metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


def spec_of(item: dataclasses.Field) -> Spec:
    """The :class:`Spec` of a parameter field."""
    return item.metadata[SPEC]


def flag_of(item: dataclasses.Field) -> str:
    """The command-line flag of a parameter field."""
    spec = spec_of(item)
    if spec.flag:
        return spec.flag
    return ("--no-" if spec.negated else "--") + item.name.replace("_", "-")


def _is_params(value: Any) -> bool:
    return dataclasses.is_dataclass(value) and any(
        SPEC in f.metadata for f in dataclasses.fields(value)
    )


def flat_fields(cls: Any) -> Iterator[tuple[tuple[str, ...], dataclasses.Field]]:
    """Every parameter of ``cls``, nested ones included, with its path of field names."""
    for item in dataclasses.fields(cls):
        if SPEC not in item.metadata:
            continue
        default = item.default_factory() if callable(item.default_factory) else item.default
        if _is_params(default):
            for path, inner in flat_fields(type(default)):
                yield (item.name, *path), inner
        else:
            yield (item.name,), item


def check_value(name: str, item: dataclasses.Field, value: Any) -> None:
    """Raise :class:`~skyhaul_opt.errors.InputError` when ``value`` lies outside the range."""
    spec = spec_of(item)
    if value is None:
        if item.default is not None and not spec.optional:
            raise InputError("<argument>", name, "must be given (None is not allowed)")
        return
    if spec.repeated:
        if not isinstance(value, tuple):
            raise InputError("<argument>", name, f"must be a tuple, got {type(value).__name__}")
        return
    if isinstance(item.default, bool):
        if not isinstance(value, bool):
            raise InputError("<argument>", name, f"must be True or False, got {value!r}")
        return
    if spec.choices is not None:
        if value not in spec.choices:
            known = ", ".join(spec.choices)
            raise InputError("<argument>", name, f"must be one of {known}, got {value!r}")
        return
    if spec.minimum is None and spec.maximum is None and spec.above is None and not spec.integer:
        return
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError("<argument>", name, f"must be a finite number, got {value!r}")
    if spec.integer and not isinstance(value, int):
        raise InputError("<argument>", name, f"must be an integer, got {value!r}")
    if spec.above is not None and not value > spec.above:
        raise InputError("<argument>", name, f"must be > {show_number(spec.above)}, got {value}")
    if spec.minimum is not None and value < spec.minimum:
        raise InputError("<argument>", name, f"must be >= {show_number(spec.minimum)}, got {value}")
    if spec.maximum is not None and value > spec.maximum:
        raise InputError("<argument>", name, f"must be <= {show_number(spec.maximum)}, got {value}")


P = TypeVar("P", bound="Params")


@dataclass(frozen=True)
class Params:
    """Base of a method's parameters: every value is range-checked when the object is made."""

    def __post_init__(self) -> None:
        for item in dataclasses.fields(self):
            if SPEC in item.metadata and not _is_params(getattr(self, item.name)):
                check_value(item.name, item, getattr(self, item.name))

    @classmethod
    def names(cls) -> list[str]:
        """Every parameter's name (nested ones by their own name), in declaration order."""
        return [path[-1] for path, _ in flat_fields(cls)]

    @classmethod
    def from_keywords(cls: type[P], keywords: Mapping[str, Any], base: P | None = None) -> P:
        """The parameters ``base`` (default: the defaults) with ``keywords`` set.

        A nested parameter is set by its own name (``ring_step_m``), by a mapping under its
        group's name (``grid={"ring_step_m": 25}``), or the whole group by its object
        (``grid=GridParameters(...)``).

        Raises
        ------
        InputError
            For a name that is no parameter of ``cls`` (the message lists the accepted ones)
            or a value out of range.

        Examples
        --------
        >>> from skyhaul_opt import MilpParams, TwoStepParams
        >>> TwoStepParams.from_keywords({"yaw_step_deg": 5.0, "refine": False})
        TwoStepParams(budget=None, yaw_step_deg=5.0, init_deploy='multiplier', refine=False,
        gs_stop='demands', time_limit=None)
        >>> MilpParams.from_keywords({"ring_step_m": 25}).grid.ring_step_m
        25
        >>> TwoStepParams.from_keywords({"ring_step_m": 25})
        Traceback (most recent call last):
        ...
        skyhaul_opt.errors.InputError: <argument>: ring_step_m: is not a parameter of ...
        """
        params = cls() if base is None else base
        paths = {path[-1]: path for path, _ in flat_fields(cls)}
        groups = {path[0] for path in paths.values() if len(path) > 1}
        for name, value in keywords.items():
            if name in groups and isinstance(value, Params):
                params = _replace_path(params, (name,), value)
            elif name in groups and isinstance(value, Mapping):
                for inner, inner_value in value.items():
                    if paths.get(inner, ())[:1] != (name,):
                        raise _unknown(cls, f"{name}.{inner}")
                    params = _replace_path(params, paths[inner], inner_value)
            elif name in paths:
                params = _replace_path(params, paths[name], value)
            else:
                raise _unknown(cls, name)
        return params


def _unknown(cls: type[Params], name: str) -> InputError:
    accepted = ", ".join(cls.names()) or "none"
    return InputError(
        "<argument>", name, f"is not a parameter of {cls.__name__} (accepted: {accepted})"
    )


def _replace_path(params: Any, path: tuple[str, ...], value: Any) -> Any:
    """``params`` with the parameter at ``path`` set to ``value`` (checked on the way)."""
    head, *rest = path
    if rest:
        value = _replace_path(getattr(params, head), tuple(rest), value)
    try:
        return dataclasses.replace(params, **{head: value})
    except (TypeError, ValueError) as error:
        raise InputError("<argument>", path[-1], str(error)) from None
