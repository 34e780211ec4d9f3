"""The instance file format (layer 2): pydantic models, strict, unknown keys forbidden.

This module is the single definition of the format. ``skyhaul schema`` prints the JSON Schema
generated from :class:`InstanceFile`, and ``docs/instance.schema.json`` is that output.
Checks that need more than one field (duplicate ids, positions, offsets against radio counts)
happen when the typed instance is built, in :mod:`skyhaul_opt.instance.build`.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

import pydantic

from skyhaul_opt import limits
from skyhaul_opt.capacity.profile_file import ProfileSpec
from skyhaul_opt.validation import ID_PATTERN, refuse_null, show_value

_STRICT = pydantic.ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)

MAX_RADIOS = 64
GS_SECTIONS = {"ground_station": "an object", "ground_stations": "an array"}


def _radio_count(value: Any) -> Any:
    if value == "unlimited":
        return value
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f'must be a positive integer or "unlimited", got {show_value(value)}')
    if not 1 <= value <= MAX_RADIOS:
        raise ValueError(f"must lie between 1 and {MAX_RADIOS}, got {value}")
    return value


RadioCount = Annotated[
    int | Literal["unlimited"],
    pydantic.PlainValidator(_radio_count),
    pydantic.WithJsonSchema(
        {
            "anyOf": [
                {"type": "integer", "minimum": 1, "maximum": MAX_RADIOS},
                {"const": "unlimited"},
            ],
            "description": 'number of horizontal radios, or "unlimited"',
        }
    ),
]


def _inlined(schema: dict[str, Any]) -> dict[str, Any]:
    """A model's JSON Schema with its ``$defs`` substituted in place."""
    definitions = schema.pop("$defs", {})

    def substitute(node: Any) -> Any:
        if isinstance(node, dict):
            reference = node.get("$ref", "")
            if reference.startswith("#/$defs/"):
                return substitute(definitions[reference.removeprefix("#/$defs/")])
            return {k: substitute(v) for k, v in node.items()}
        if isinstance(node, list):
            return [substitute(v) for v in node]
        return node

    return substitute(schema)


PROFILE_REFERENCE_SCHEMA = {
    "description": (
        "the radio profile: a bundled profile's name, {'file': path relative to this file}, "
        "or inline coefficients with threshold and cap"
    ),
    "anyOf": [
        {"type": "string", "description": "name of a bundled profile, e.g. wap60g-paper"},
        {
            "type": "object",
            "properties": {"file": {"type": "string"}},
            "required": ["file"],
            "additionalProperties": False,
        },
        _inlined(ProfileSpec.model_json_schema()),
    ],
}


_XY = limits.MAX_COORDINATE_M
_DEG = limits.MAX_INSTANCE_ANGLE_DEG
Coordinate = Annotated[float, pydantic.Field(ge=-_XY, le=_XY)]
Angle = Annotated[float, pydantic.Field(ge=-_DEG, le=_DEG)]


def _number_or_absent(**bounds: float) -> pydantic.WithJsonSchema:
    """JSON Schema of an optional number that may be left out but never given as null."""
    return pydantic.WithJsonSchema({"type": "number", **bounds})


def _not_null(value: Any) -> Any:
    """Refuse an explicit ``null``: a field is given as a number or left out."""
    if value is None:
        raise ValueError("must be a number, got null (leave the key out instead)")
    return value


class Origin(pydantic.BaseModel):
    """Geodetic position of the ground-station UAV's take-off point."""

    model_config = _STRICT
    lat: float = pydantic.Field(ge=-90, le=90, description="latitude, degrees (WGS84)")
    lon: float = pydantic.Field(ge=-180, le=180, description="longitude, degrees (WGS84)")
    amsl_m: float = pydantic.Field(
        default=0.0,
        ge=limits.MIN_AMSL_M,
        le=limits.MAX_AMSL_M,
        description="take-off altitude above sea level, m",
    )


class GroundStationSpec(pydantic.BaseModel):
    """The ground-station (GS) UAV at the origin; its down-facing radio is not modelled."""

    model_config = _STRICT
    radios: RadioCount
    offsets_deg: list[Angle] | None = pydantic.Field(
        default=None,
        description="mounting offsets of the radios, degrees; default equally spaced",
    )


class GroundStationSiteSpec(pydantic.BaseModel):
    """One GS site of a multi-GS instance: where a GS UAV can reach the ground network."""

    model_config = _STRICT
    id: str = pydantic.Field(pattern=ID_PATTERN, description="unique id: letters, digits, _ -")
    x: Annotated[Coordinate | None, _number_or_absent(minimum=-_XY, maximum=_XY)] = pydantic.Field(
        default=None, description="metres east of the origin"
    )
    y: Annotated[Coordinate | None, _number_or_absent(minimum=-_XY, maximum=_XY)] = pydantic.Field(
        default=None, description="metres north of the origin"
    )
    lat: Annotated[float | None, _number_or_absent(minimum=-90, maximum=90)] = pydantic.Field(
        default=None, ge=-90, le=90, description="latitude, degrees (WGS84; needs origin)"
    )
    lon: Annotated[float | None, _number_or_absent(minimum=-180, maximum=180)] = pydantic.Field(
        default=None, ge=-180, le=180, description="longitude, degrees (WGS84; needs origin)"
    )
    radios: RadioCount
    offsets_deg: list[Angle] | None = pydantic.Field(
        default=None,
        description="mounting offsets of the radios, degrees; default equally spaced",
    )
    uplink_mbps: Annotated[
        float | None, _number_or_absent(exclusiveMinimum=0, maximum=limits.MAX_UPLINK_MBPS)
    ] = pydantic.Field(
        default=None,
        gt=0,
        le=limits.MAX_UPLINK_MBPS,
        description="capacity of its connection to the ground network, Mbps; default unlimited",
    )
    fixed: bool = pydantic.Field(
        default=False, description="always used (true) or a candidate a method may choose"
    )

    _no_null = pydantic.field_validator("x", "y", "lat", "lon", "uplink_mbps", mode="before")(
        _not_null
    )

    @pydantic.model_validator(mode="after")
    def _one_position(self) -> GroundStationSiteSpec:
        local = (self.x is not None, self.y is not None)
        geodetic = (self.lat is not None, self.lon is not None)
        if any(local) and any(geodetic):
            raise ValueError("give the position as x and y, or as lat and lon, not both")
        if not (all(local) or all(geodetic)):
            raise ValueError("give the position as x and y, or as lat and lon")
        return self


class RelaySpec(pydantic.BaseModel):
    """The relay UAVs: all alike."""

    model_config = _STRICT
    radios: int = pydantic.Field(ge=1, le=MAX_RADIOS, description="number of horizontal radios")
    offsets_deg: list[Angle] | None = pydantic.Field(
        default=None,
        description="mounting offsets of the radios, degrees; default equally spaced",
    )
    max_fleet: int | None = pydantic.Field(
        default=None,
        ge=0,
        le=limits.MAX_FLEET,
        description="largest number of relays available; default unbounded",
    )


class ApplicationSpec(pydantic.BaseModel):
    """An application UAV: a fixed position, a demand and a traffic direction."""

    model_config = _STRICT
    id: str = pydantic.Field(pattern=ID_PATTERN, description="unique id: letters, digits, _ -")
    x: Annotated[Coordinate | None, _number_or_absent(minimum=-_XY, maximum=_XY)] = pydantic.Field(
        default=None, description="metres east of the GS"
    )
    y: Annotated[Coordinate | None, _number_or_absent(minimum=-_XY, maximum=_XY)] = pydantic.Field(
        default=None, description="metres north of the GS"
    )
    r: Annotated[float | None, _number_or_absent(exclusiveMinimum=0, maximum=_XY)] = pydantic.Field(
        default=None, gt=0, le=_XY, description="distance from the GS, m"
    )
    theta_deg: Annotated[Angle | None, _number_or_absent(minimum=-_DEG, maximum=_DEG)] = (
        pydantic.Field(
            default=None, description="bearing from the GS, degrees counter-clockwise from east"
        )
    )
    demand_mbps: float = pydantic.Field(
        gt=0, le=limits.MAX_DEMAND_MBPS, description="traffic of each session, Mbps"
    )

    _no_null = pydantic.field_validator("x", "y", "r", "theta_deg", mode="before")(_not_null)
    direction: Literal["upstream", "downstream", "both"] = pydantic.Field(
        default="upstream",
        description="upstream (app to GS), downstream, or both (two separate sessions)",
    )

    @pydantic.model_validator(mode="after")
    def _one_position(self) -> ApplicationSpec:
        cartesian = (self.x is not None, self.y is not None)
        polar = (self.r is not None, self.theta_deg is not None)
        if any(cartesian) and any(polar):
            raise ValueError("give the position as x and y, or as r and theta_deg, not both")
        if not (all(cartesian) or all(polar)):
            raise ValueError("give the position as x and y, or as r and theta_deg")
        return self


class AltitudeSpec(pydantic.BaseModel):
    """Altitudes in metres above the GS take-off point."""

    model_config = _STRICT
    operating_m: float = pydantic.Field(
        default=60.0, gt=0, le=limits.MAX_ALTITUDE_M, description="operating altitude"
    )
    layer_spacing_m: float | None = pydantic.Field(
        default=None,
        gt=0,
        le=limits.MAX_ALTITUDE_M,
        description="vertical spacing of migration layers, at least the safety distance plus"
        " twice error_m (the default)",
    )
    error_m: float = pydantic.Field(
        default=2.0,
        ge=0,
        le=limits.MAX_SAFETY_DISTANCE_M,
        description="how far a vehicle may be above or below the altitude it holds (GNSS and"
        " barometer): layers are spaced for it and the separation checker counts every"
        " vertical distance twice this short",
    )
    floor_m: float = pydantic.Field(
        default=20.0, ge=0, le=limits.MAX_ALTITUDE_M, description="lowest allowed altitude"
    )
    ceiling_m: float = pydantic.Field(
        default=120.0,
        gt=0,
        le=limits.MAX_ALTITUDE_M,
        description="highest allowed altitude (EASA/FAA: 120 m)",
    )


class FlightSpec(pydantic.BaseModel):
    """Flight parameters used by migration plans."""

    model_config = _STRICT
    horizontal_speed_mps: float = pydantic.Field(
        default=5.0, gt=0, le=limits.MAX_HORIZONTAL_SPEED_MPS
    )
    climb_rate_mps: float = pydantic.Field(default=2.0, gt=0, le=limits.MAX_CLIMB_RATE_MPS)
    safety_distance_m: float = pydantic.Field(
        default=10.0,
        gt=0,
        le=limits.MAX_SAFETY_DISTANCE_M,
        description="minimum separation between UAVs",
    )


class InstanceFile(pydantic.BaseModel):
    """A skyhaul_opt instance file."""

    model_config = pydantic.ConfigDict(
        extra="forbid",
        strict=True,
        allow_inf_nan=False,
        populate_by_name=True,
        title="skyhaul_opt instance",
    )
    schema_ref: str | None = pydantic.Field(
        default=None, alias="$schema", description="optional JSON Schema reference"
    )
    name: str = pydantic.Field(
        min_length=1,
        max_length=limits.MAX_NAME_LENGTH,
        description="the instance's name (not only spaces)",
    )
    description: str = pydantic.Field(default="", max_length=limits.MAX_DESCRIPTION_LENGTH)
    origin: Origin | None = None
    radio_profile: Annotated[Any, pydantic.WithJsonSchema(PROFILE_REFERENCE_SCHEMA)]
    ground_station: GroundStationSpec | None = pydantic.Field(
        default=None, description="the one GS UAV, at the origin (or give ground_stations)"
    )
    ground_stations: list[GroundStationSiteSpec] | None = pydantic.Field(
        default=None,
        min_length=1,
        max_length=limits.MAX_GROUND_STATIONS,
        description="GS sites, fixed or candidates (instead of ground_station)",
    )
    relays: RelaySpec
    applications: list[ApplicationSpec] = pydantic.Field(min_length=1)
    altitude: AltitudeSpec = pydantic.Field(default_factory=AltitudeSpec)
    flight: FlightSpec = pydantic.Field(default_factory=FlightSpec)

    _no_null_gs = refuse_null(GS_SECTIONS, " (leave the key out instead)")

    @pydantic.field_validator("name")
    @classmethod
    def _visible_name(cls, name: str) -> str:
        if not name.strip():
            raise ValueError("must contain a character other than spaces")
        return name


GS_FORMS = tuple(GS_SECTIONS)


def instance_json_schema() -> dict[str, Any]:
    """The JSON Schema of instance files, generated from :class:`InstanceFile`."""
    schema = InstanceFile.model_json_schema(by_alias=True)
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    for key in GS_FORMS:  # given as an object or a list, or left out; never null
        prop = schema["properties"][key]
        (given,) = [a for a in prop.pop("anyOf") if a.get("type") != "null"]
        prop.pop("default", None)
        prop.update(given)
    schema["oneOf"] = [{"required": [key]} for key in GS_FORMS]  # exactly one of the two
    return schema
