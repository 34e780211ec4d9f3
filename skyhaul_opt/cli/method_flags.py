"""The flags of ``skyhaul solve``, generated from each method's ``Params``, and back again.

Every parameter field (:mod:`skyhaul_opt.params`) gives one flag: its name, type, range and
help come from the field's declaration, so a method's flags are exactly its parameters. The
help of ``skyhaul solve`` shows the flags of the method named on the command line (the
default method's otherwise); a flag of another method is refused after parsing with one line
("does not apply to --method ..."). ``--params FILE`` sets any parameter from a JSON object
(by parameter name, the grid's as a nested object or by their own names); flags given on the
command line win over the file.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from skyhaul_opt.cli.arguments import integer, real
from skyhaul_opt.errors import InputError
from skyhaul_opt.fileio import read_json
from skyhaul_opt.methods import DEFAULT_METHOD, METHODS
from skyhaul_opt.params import Params, Spec, flag_of, flat_fields, spec_of
from skyhaul_opt.workload import WorkLimits

WORK_LIMIT_HELP = {
    "max_estimated_relays": "relays a chain method must place at least (the chain bound, a"
    " lower bound: the relays placed can be several times more)",
    "max_yaw_candidates": "GS yaws the radial step or maxcap may try",
    "max_grid_points": "candidate points of the MILP grid",
    "max_table_mib": "memory of the MILP's grid filter and tables, MiB",
}
MAX_WORK_LIMIT = 1e9
PREFIX = "param:"  # argparse destinations of parameter flags: "param:" + the flag


def chosen_method(argv: Sequence[str] | None) -> str:
    """The ``--method`` named in ``argv`` (the default when none or an unknown one is)."""
    words = list(argv or [])
    for k, word in enumerate(words):
        if word == "--method" and k + 1 < len(words):
            name = words[k + 1]
        elif word.startswith("--method="):
            name = word.split("=", 1)[1]
        else:
            continue
        return name if name in METHODS else DEFAULT_METHOD
    return DEFAULT_METHOD


def _value_type(item: dataclasses.Field) -> Any:
    """The argparse ``type=`` of a parameter: its range for numbers, text otherwise."""
    spec = spec_of(item)
    if spec.read is not None or spec.choices is not None:
        return str
    if spec.integer:
        return integer(
            None if spec.minimum is None else int(spec.minimum),
            None if spec.maximum is None else int(spec.maximum),
        )
    if spec.minimum is not None or spec.maximum is not None or spec.above is not None:
        return real(spec.minimum, spec.maximum, above=spec.above)
    return str


def _help(item: dataclasses.Field, spec: Spec) -> str:
    """The flag's help: what it sets, then its unit and default in parentheses."""
    if isinstance(item.default, bool):
        return spec.flag_help or spec.help
    default = item.default_factory() if callable(item.default_factory) else item.default
    notes = [spec.unit] if spec.unit else []
    if default is not None and not spec.repeated:
        notes.append(f"default {default:g}" if isinstance(default, float) else f"default {default}")
    return spec.help + (f" ({', '.join(notes)})" if notes else "")


def _add_flag(group, item: dataclasses.Field, shown: bool) -> None:
    spec = spec_of(item)
    flag = flag_of(item)
    keywords: dict[str, Any] = {"dest": PREFIX + flag, "default": argparse.SUPPRESS}
    keywords["help"] = _help(item, spec) if shown else argparse.SUPPRESS
    if isinstance(item.default, bool):
        keywords["action"] = "store_const"
        keywords["const"] = not spec.negated
    else:
        keywords["type"] = _value_type(item)
        if spec.choices is not None:
            keywords["choices"] = spec.choices
        if spec.repeated:
            keywords["action"] = "append"
        if spec.choices is None:
            keywords["metavar"] = spec.metavar or flag.lstrip("-").upper().replace("-", "_")
    group.add_argument(flag, **keywords)


def add_method_flags(parser: argparse.ArgumentParser, method: str) -> None:
    """Add the flags of ``method`` (shown), of the other methods (hidden), and ``--params``."""
    own = {flag_of(item) for _, item in flat_fields(METHODS[method].params)}
    group = parser.add_argument_group(f"parameters of --method {method}")
    for _, item in flat_fields(METHODS[method].params):
        _add_flag(group, item, shown=True)
    seen = set(own)
    for entry in METHODS.values():
        for _, item in flat_fields(entry.params):
            if flag_of(item) not in seen:
                seen.add(flag_of(item))
                _add_flag(group, item, shown=False)
    parser.add_argument(
        "--params",
        metavar="FILE",
        help='a JSON object of parameters by name (e.g. {"time_limit": 30}); flags given'
        " here win over it",
    )
    limits = parser.add_argument_group(
        "work limits (every method; a run whose estimate exceeds one is refused before any work)"
    )
    for item in dataclasses.fields(WorkLimits):
        limits.add_argument(
            f"--{item.name.replace('_', '-')}",
            type=real(above=0.0, maximum=MAX_WORK_LIMIT),
            default=None,
            metavar="N",
            help=f"{WORK_LIMIT_HELP[item.name]} (default {item.default:g})",
        )


def _given(args: argparse.Namespace) -> dict[str, Any]:
    """The parameter flags given on the command line, by flag."""
    return {k[len(PREFIX) :]: v for k, v in vars(args).items() if k.startswith(PREFIX)}


def parameter_flags() -> dict[str, str]:
    """Every method parameter's name and its flag (``yaw_step_deg`` -> ``--yaw-step``)."""
    return {
        item.name: flag_of(item)
        for entry in METHODS.values()
        for _, item in flat_fields(entry.params)
    }


def flag_value(args: argparse.Namespace, flag: str) -> Any:
    """The value of a parameter flag given on the command line (``None`` when not given)."""
    return _given(args).get(flag)


def _read_value(spec: Spec, value: Any) -> Any:
    """A command-line or file value turned into the parameter's (a solution file, 0 = None)."""
    if spec.read is not None:
        return tuple(spec.read(v) for v in value) if spec.repeated else spec.read(value)
    if spec.repeated and isinstance(value, list):
        return tuple(value)
    if spec.zero_is_none and value == 0:
        return None
    return value


def _from_file(path: str, cls: type[Params]) -> Params:
    document = read_json(Path(path))
    if not isinstance(document, dict):
        raise InputError(path, "", "must be a JSON object of parameters by name")
    fields = {p[-1]: item for p, item in flat_fields(cls)}
    values: dict[str, Any] = {}
    for name, value in document.items():
        if name in fields:
            value = _read_value(spec_of(fields[name]), value)
        values[name] = value
    try:
        return cls.from_keywords(values)
    except InputError as error:
        raise InputError(path, error.path, error.problem) from None


def method_params(args: argparse.Namespace) -> Params:
    """The chosen method's parameters: ``--params FILE``, then the flags given.

    Raises
    ------
    InputError
        For a flag of another method, a parameter file that is not valid, or a value the
        parameter refuses.
    """
    cls = METHODS[args.method].params
    by_flag = {flag_of(item): (path, item) for path, item in flat_fields(cls)}
    given = _given(args)
    for flag in given:
        if flag not in by_flag:
            raise InputError("<argument>", flag, f"does not apply to --method {args.method}")
    params = cls() if args.params is None else _from_file(args.params, cls)
    values = {}
    for flag, value in given.items():
        path, item = by_flag[flag]
        values[path[-1]] = _read_value(spec_of(item), value)
    try:
        return cls.from_keywords(values, params)
    except InputError as error:
        flag = next((f for f, (p, _) in by_flag.items() if p[-1] == error.path), error.path)
        raise InputError("<argument>", flag, error.problem) from None


def work_limits(args: argparse.Namespace) -> WorkLimits:
    """The work limits given on the command line (defaults for the others)."""
    given = {n: getattr(args, n) for n in WorkLimits.names() if getattr(args, n, None) is not None}
    return WorkLimits(**given)
