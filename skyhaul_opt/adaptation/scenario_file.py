"""The scenario file format (layer 2): pydantic models, strict, unknown keys forbidden.

This module is the single definition of the format. ``skyhaul schema scenario`` prints the
JSON Schema generated from :class:`ScenarioFile`, and ``docs/scenario.schema.json`` is that
output. Checks that need the base instance or more than one field (application ids, the start
of each track, leg speeds, event order, relay ids, the controller's parameters) happen when
the typed scenario is built, in :mod:`skyhaul_opt.adaptation.read`.
"""

from __future__ import annotations

from typing import Annotated, Any

import pydantic

from skyhaul_opt import limits
from skyhaul_opt.adaptation.params import ControllerParams
from skyhaul_opt.instance.schema import (
    _STRICT,
    Angle,
    Coordinate,
    _inlined,
    _not_null,
    _number_or_absent,
    instance_json_schema,
)
from skyhaul_opt.params import flat_fields, spec_of
from skyhaul_opt.validation import ID_PATTERN, json_type_name, show_value

WEEK_S = 7 * 86_400.0
"""Longest scenario (s): the replay's work grows with the simulated time, so it is bounded."""

WEEK_MIN = WEEK_S / 60.0

_XY = limits.MAX_COORDINATE_M
_DEG = limits.MAX_INSTANCE_ANGLE_DEG

Time = Annotated[float, pydantic.Field(ge=0, le=WEEK_S, description="seconds from the start")]
Id = Annotated[str, pydantic.Field(pattern=ID_PATTERN)]


def _instance_reference(value: Any) -> Any:
    if isinstance(value, str) and value:
        return value
    if isinstance(value, dict):
        return value
    got = json_type_name(value)
    if not isinstance(value, list) and value is not None:
        got += f" {show_value(value)}"
    raise ValueError(f"must be an instance file's path or an inline instance (object), got {got}")


INSTANCE_REFERENCE_SCHEMA = {
    "description": (
        "the base instance: a path relative to this file, or an inline instance document"
    ),
    "anyOf": [
        {"type": "string", "minLength": 1, "description": "path relative to this file"},
        {k: v for k, v in _inlined(instance_json_schema()).items() if k != "$schema"},
    ],
}

InstanceReference = Annotated[
    Any,
    pydantic.PlainValidator(_instance_reference),
    pydantic.WithJsonSchema(INSTANCE_REFERENCE_SCHEMA),
]

# Exactly one of the two position forms, as the reader's model validator demands.
_ONE_POSITION: dict[str, Any] = {
    "oneOf": [
        {
            "required": ["x_m", "y_m"],
            "not": {"anyOf": [{"required": ["r_m"]}, {"required": ["theta_deg"]}]},
        },
        {
            "required": ["r_m", "theta_deg"],
            "not": {"anyOf": [{"required": ["x_m"]}, {"required": ["y_m"]}]},
        },
    ]
}


class WaypointSpec(pydantic.BaseModel):
    """An application's position at a time: ``x_m``/``y_m`` or ``r_m``/``theta_deg``.

    The position forms are those of an instance's applications (``x``/``y`` or
    ``r``/``theta_deg``), with the same ranges; bearings are counter-clockwise from east.
    """

    model_config = pydantic.ConfigDict(
        extra="forbid", strict=True, allow_inf_nan=False, json_schema_extra=_ONE_POSITION
    )
    t_s: Time
    x_m: Annotated[Coordinate | None, _number_or_absent(minimum=-_XY, maximum=_XY)] = (
        pydantic.Field(default=None, description="metres east of the GS")
    )
    y_m: Annotated[Coordinate | None, _number_or_absent(minimum=-_XY, maximum=_XY)] = (
        pydantic.Field(default=None, description="metres north of the GS")
    )
    r_m: Annotated[float | None, _number_or_absent(exclusiveMinimum=0, maximum=_XY)] = (
        pydantic.Field(default=None, gt=0, le=_XY, description="distance from the GS, m")
    )
    theta_deg: Annotated[Angle | None, _number_or_absent(minimum=-_DEG, maximum=_DEG)] = (
        pydantic.Field(
            default=None, description="bearing from the GS, degrees counter-clockwise from east"
        )
    )

    _no_null = pydantic.field_validator("x_m", "y_m", "r_m", "theta_deg", mode="before")(_not_null)

    @pydantic.model_validator(mode="after")
    def _one_position(self) -> WaypointSpec:
        cartesian = (self.x_m is not None, self.y_m is not None)
        polar = (self.r_m is not None, self.theta_deg is not None)
        if any(cartesian) and any(polar):
            raise ValueError("give the position as x_m and y_m, or as r_m and theta_deg, not both")
        if not (all(cartesian) or all(polar)):
            raise ValueError("give the position as x_m and y_m, or as r_m and theta_deg")
        return self


class DemandSpec(pydantic.BaseModel):
    """From ``t_s`` on, application ``app`` asks for ``demand_mbps`` per session."""

    model_config = _STRICT
    t_s: Time
    app: Id
    demand_mbps: float = pydantic.Field(
        gt=0, le=limits.MAX_DEMAND_MBPS, description="traffic of each session, Mbps"
    )


class RetaskSpec(pydantic.BaseModel):
    """At ``t_s`` application ``app`` is sent to a new region (its track says where)."""

    model_config = _STRICT
    t_s: Time
    app: Id


class FailureSpec(pydantic.BaseModel):
    """At ``t_s`` the relay ``uav`` (an id such as ``R1`` of the active configuration) is lost."""

    model_config = _STRICT
    t_s: Time
    uav: Id


class GsOutageSpec(pydantic.BaseModel):
    """From ``t_s`` on, the GS site ``gs`` (an id of the instance's ``ground_stations``) is down."""

    model_config = _STRICT
    t_s: Time
    gs: Id


class BatterySpec(pydantic.BaseModel):
    """Battery facts, in minutes of hover."""

    model_config = _STRICT
    capacity_min: float = pydantic.Field(
        gt=0, le=WEEK_MIN, description="a full battery: minutes of hover"
    )
    hover_drain_per_min: float = pydantic.Field(
        default=1.0, ge=0, le=WEEK_MIN, description="drain per minute aloft"
    )
    flight_drain_per_m: float = pydantic.Field(
        default=0.0, ge=0, le=WEEK_MIN, description="extra drain per metre flown"
    )
    spares: int = pydantic.Field(
        default=0, ge=0, le=limits.MAX_FLEET, description="charged relays waiting at the depot"
    )


def _parameter_schema(item: Any) -> dict[str, Any]:
    """JSON Schema of one controller parameter, from its declaration."""
    spec = spec_of(item)
    unit = f"; unit: {spec.unit}" if spec.unit else ""
    described = f"{spec.help}{unit}; default: {show_value(item.default)}"
    schema: dict[str, Any] = {"description": described}
    if spec.choices is not None:
        return {**schema, "enum": list(spec.choices)}
    if isinstance(item.default, bool):
        return {**schema, "type": "boolean"}
    if isinstance(item.default, str):
        return {**schema, "type": "string"}
    schema["type"] = "integer" if spec.integer else "number"
    bounds = {"minimum": spec.minimum, "maximum": spec.maximum, "exclusiveMinimum": spec.above}
    return {**schema, **{k: v for k, v in bounds.items() if v is not None}}


CONTROLLER_SCHEMA = {
    "type": "object",
    "description": "the controller's parameters by name; those left out keep their defaults",
    "properties": {
        path[-1]: _parameter_schema(item) for path, item in flat_fields(ControllerParams)
    },
    "additionalProperties": False,
}

Controller = Annotated[dict[str, Any], pydantic.WithJsonSchema(CONTROLLER_SCHEMA)]


class ScenarioFile(pydantic.BaseModel):
    """A skyhaul_opt scenario file: a base instance, a timeline and the controller's settings."""

    model_config = pydantic.ConfigDict(
        extra="forbid",
        strict=True,
        allow_inf_nan=False,
        populate_by_name=True,
        title="skyhaul_opt scenario",
    )
    schema_ref: str | None = pydantic.Field(
        default=None, alias="$schema", description="optional JSON Schema reference"
    )
    name: str = pydantic.Field(
        min_length=1,
        max_length=limits.MAX_NAME_LENGTH,
        description="the scenario's name (not only spaces)",
    )
    description: str = pydantic.Field(default="", max_length=limits.MAX_DESCRIPTION_LENGTH)
    instance: InstanceReference
    duration_s: float = pydantic.Field(
        gt=0, le=WEEK_S, description="simulated time, s (at most a week)"
    )
    tracks: dict[str, Annotated[list[WaypointSpec], pydantic.Field(min_length=1)]] = pydantic.Field(
        default_factory=dict,
        description=(
            "timed waypoints per application id, flown in straight lines; the first at"
            " t_s = 0 where the instance puts the application; an application without a"
            " track hovers there"
        ),
    )
    demands: list[DemandSpec] = pydantic.Field(default_factory=list, description="in time order")
    retasks: list[RetaskSpec] = pydantic.Field(default_factory=list, description="in time order")
    failures: list[FailureSpec] = pydantic.Field(default_factory=list, description="in time order")
    gs_outages: list[GsOutageSpec] = pydantic.Field(
        default_factory=list,
        description=(
            "in time order: GS sites of a multi-GS instance that become unavailable (their"
            " uplink is down for good); at least one site stays available"
        ),
    )
    battery: BatterySpec | None = None
    controller: Controller = pydantic.Field(default_factory=dict)

    @pydantic.field_validator("name")
    @classmethod
    def _visible_name(cls, name: str) -> str:
        if not name.strip():
            raise ValueError("must contain a character other than spaces")
        return name


def scenario_json_schema() -> dict[str, Any]:
    """The JSON Schema of scenario files, generated from :class:`ScenarioFile`.

    Returns
    -------
    dict
        A draft 2020-12 JSON Schema.

    Examples
    --------
    >>> from skyhaul_opt.adaptation.scenario_file import scenario_json_schema
    >>> schema = scenario_json_schema()
    >>> schema["title"], schema["required"]
    ('skyhaul_opt scenario', ['name', 'instance', 'duration_s'])
    """
    schema = ScenarioFile.model_json_schema(by_alias=True)
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    return schema
