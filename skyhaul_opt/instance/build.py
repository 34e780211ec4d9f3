"""Read instance files: text -> raw dict -> validated, typed :class:`Instance`.

Layer 1 is :func:`skyhaul_opt.fileio.read_json`, layer 2 the pydantic model in
:mod:`skyhaul_opt.instance.schema`, layer 3 this module: cross-field checks, unit conversion
to radians, and resolution of the radio profile.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from skyhaul_opt import limits
from skyhaul_opt.capacity.profile import RadioProfile
from skyhaul_opt.capacity.profile_file import (
    ProfileSpec,
    bundled_profile_names,
    load_bundled_profile,
    profile_from_spec,
    read_profile,
)
from skyhaul_opt.errors import InputError
from skyhaul_opt.fileio import read_source
from skyhaul_opt.geometry import TWO_PI, wrap_angle
from skyhaul_opt.instance.geodesy import LocalFrame
from skyhaul_opt.instance.model import (
    GS_ID,
    AltitudeBand,
    Application,
    Direction,
    FlightParameters,
    GeodeticOrigin,
    GroundStationSite,
    Instance,
    RadioLayout,
)
from skyhaul_opt.instance.schema import (
    AltitudeSpec,
    ApplicationSpec,
    InstanceFile,
)
from skyhaul_opt.validation import validate

# Two UAVs closer than this (m) are taken to be at the same point.
COINCIDENT_M = 1e-6


def read_instance(source: str | os.PathLike[str] | Mapping[str, Any]) -> Instance:
    """Read and validate an instance file, or an instance document already in memory.

    Parameters
    ----------
    source
        The JSON instance file, or its parsed document (a dict, as in the file; relative
        profile file references are then resolved against the working directory).

    Returns
    -------
    Instance
        The typed instance.

    Raises
    ------
    InputError
        With a one-line message naming the file (``<dict>`` for a document), the field path
        and the problem.

    Examples
    --------
    >>> from skyhaul_opt import read_instance
    >>> inst = read_instance("instances/paper/exp1-far.json")
    >>> inst.name, len(inst.applications)
    ('exp1-far', 2)
    """
    document, name, folder = read_source(source)
    return instance_from_document(document, source=name, base_dir=folder)


def instance_from_document(
    raw: Any, source: str = "<document>", base_dir: str | os.PathLike[str] = "."
) -> Instance:
    """Validate a parsed instance document (layers 2 and 3).

    Parameters
    ----------
    raw
        The parsed JSON document.
    source
        Name used in error messages.
    base_dir
        Directory that relative profile file references are resolved against.

    Returns
    -------
    Instance
        The typed instance.

    Raises
    ------
    InputError
        On the first problem found.
    """
    spec = validate(InstanceFile, raw, source)
    profile = _resolve_profile(spec.radio_profile, source, Path(base_dir))
    origin = None
    if spec.origin is not None:
        origin = GeodeticOrigin(spec.origin.lat, spec.origin.lon, spec.origin.amsl_m)
    flight = FlightParameters(
        horizontal_speed=spec.flight.horizontal_speed_mps,
        climb_rate=spec.flight.climb_rate_mps,
        safety_distance=spec.flight.safety_distance_m,
    )
    # the order of the checks is that of the sections: GS, relays, applications, altitude
    sites = _sites(spec, origin, flight.safety_distance, source)
    ground_station = sites[0].radios
    relays = _layout(spec.relays.radios, spec.relays.offsets_deg, source, "relays")
    single = spec.ground_stations is None
    applications = tuple(
        _application(a, i, source, single) for i, a in enumerate(spec.applications)
    )
    altitude = _altitude(spec.altitude, flight.safety_distance, source)
    _check_applications(spec.applications, applications, sites, flight.safety_distance, source)
    return Instance(
        name=spec.name,
        description=spec.description,
        profile=profile,
        ground_station=ground_station,
        relay_radios=relays,
        max_relays=spec.relays.max_fleet,
        applications=applications,
        altitude=altitude,
        flight=flight,
        origin=origin,
        source=source,
        ground_stations=() if spec.ground_stations is None else sites,
    )


def _sites(
    spec: InstanceFile, origin: GeodeticOrigin | None, safety_distance: float, source: str
) -> tuple[GroundStationSite, ...]:
    """The GS sites: the one GS at the origin, or the listed ones, checked against each other."""
    if spec.ground_station is not None and spec.ground_stations is not None:
        raise InputError(
            source, "ground_stations", "give ground_station or ground_stations, not both"
        )
    if spec.ground_station is not None:
        layout = _layout(
            spec.ground_station.radios, spec.ground_station.offsets_deg, source, "ground_station"
        )
        return (GroundStationSite(GS_ID, 0.0, 0.0, layout, fixed=True),)
    if spec.ground_stations is None:
        raise InputError(
            source, "ground_station", "missing (give ground_station or ground_stations)"
        )
    frame = None if origin is None else LocalFrame(origin)
    sites: list[GroundStationSite] = []
    first_index: dict[str, int] = {}
    for i, given in enumerate(spec.ground_stations):
        path = f"ground_stations[{i}]"
        if given.id in first_index:
            first = first_index[given.id]
            problem = f'duplicate id "{given.id}" (first used by ground_stations[{first}])'
            raise InputError(source, f"{path}.id", problem)
        first_index[given.id] = i
        if given.x is not None and given.y is not None:
            x, y = given.x, given.y
        elif frame is None or given.lat is None or given.lon is None:
            raise InputError(
                source, f"{path}.lat", "a position in lat and lon needs the instance's origin"
            )
        else:
            east, north = frame.to_local(given.lat, given.lon)
            x, y = float(east), float(north)
            if max(abs(x), abs(y)) > limits.MAX_COORDINATE_M:
                problem = (
                    f"lies {math.hypot(x, y) / 1000:.0f} km from the origin, beyond"
                    f" {limits.MAX_COORDINATE_M / 1000:g} km"
                )
                raise InputError(source, path, problem)
        layout = _layout(given.radios, given.offsets_deg, source, path)
        sites.append(
            GroundStationSite(given.id, float(x), float(y), layout, given.uplink_mbps, given.fixed)
        )
    for i, site in enumerate(sites):
        for j in range(i):
            gap = math.hypot(site.x - sites[j].x, site.y - sites[j].y)
            if gap < safety_distance:
                problem = (
                    f"{gap:.2f} m from ground_stations[{j}] ({sites[j].id}), closer than the"
                    f" safety distance {safety_distance:g} m"
                )
                raise InputError(source, f"ground_stations[{i}]", problem)
    return tuple(sites)


def _resolve_profile(reference: Any, source: str, base_dir: Path) -> RadioProfile:
    field = "radio_profile"
    if isinstance(reference, str):
        return load_bundled_profile(reference, source, field)
    if isinstance(reference, dict) and "file" in reference:
        extra = sorted(set(reference) - {"file"})
        if extra:
            raise InputError(source, f"{field}.{extra[0]}", "unknown key")
        name = reference["file"]
        if not isinstance(name, str) or not name:
            raise InputError(source, f"{field}.file", "must be a file name")
        target = base_dir / name
        if not target.exists():
            raise InputError(source, f"{field}.file", f"no such profile file: {name}")
        if target.is_dir():
            raise InputError(source, f"{field}.file", f"is a directory, not a profile file: {name}")
        return read_profile(target)
    if isinstance(reference, dict):
        spec = validate(ProfileSpec, reference, source, prefix=(field,))
        return profile_from_spec(spec, source, field)
    known = ", ".join(bundled_profile_names())
    raise InputError(
        source,
        field,
        f"must be a bundled profile name ({known}), {{'file': ...}} or inline coefficients",
    )


def _layout(radios: int | str, offsets_deg: list[float] | None, source: str, path: str):
    if radios == "unlimited":
        if offsets_deg is not None:
            raise InputError(source, f"{path}.offsets_deg", 'not allowed with "unlimited" radios')
        return RadioLayout(None)
    assert isinstance(radios, int)
    if offsets_deg is None:
        return RadioLayout.equally_spaced(radios)
    if len(offsets_deg) != radios:
        problem = f"must list one offset per radio ({radios}), got {len(offsets_deg)}"
        raise InputError(source, f"{path}.offsets_deg", problem)
    offsets = tuple(math.radians(o) % TWO_PI for o in offsets_deg)
    for i, first in enumerate(offsets):
        for j in range(i):
            if abs(float(wrap_angle(first - offsets[j]))) < 1e-9:
                problem = f"radios {j} and {i} point the same way ({offsets_deg[i]:g} deg)"
                raise InputError(source, f"{path}.offsets_deg[{i}]", problem)
    return RadioLayout(offsets)


def _application(spec: ApplicationSpec, index: int, source: str, single: bool) -> Application:
    """The typed application; with the single GS form, never named or placed as the GS."""
    if spec.x is not None and spec.y is not None:
        x, y = spec.x, spec.y
    else:
        assert spec.r is not None and spec.theta_deg is not None
        theta = math.radians(spec.theta_deg)
        x, y = spec.r * math.cos(theta), spec.r * math.sin(theta)
    if single and spec.id == GS_ID:
        raise InputError(source, f"applications[{index}].id", f'"{GS_ID}" is the ground station')
    if single and math.hypot(x, y) < COINCIDENT_M:
        problem = "position coincides with the ground station at the origin"
        raise InputError(source, f"applications[{index}]", problem)
    directions: tuple[Direction, ...] = (
        ("upstream", "downstream") if spec.direction == "both" else (spec.direction,)
    )
    return Application(spec.id, float(x), float(y), spec.demand_mbps, directions)


def _check_applications(
    specs: list[ApplicationSpec],
    applications: tuple[Application, ...],
    sites: tuple[GroundStationSite, ...],
    safety_distance: float,
    source: str,
) -> None:
    first_index: dict[str, int] = {}
    site_ids = {site.id for site in sites}
    for index, spec in enumerate(specs):
        if spec.id in first_index:
            problem = (
                f'duplicate id "{spec.id}" (first used by applications[{first_index[spec.id]}])'
            )
            raise InputError(source, f"applications[{index}].id", problem)
        if spec.id in site_ids:
            raise InputError(
                source, f"applications[{index}].id", f'"{spec.id}" is a ground station'
            )
        first_index[spec.id] = index
    for i, app in enumerate(applications):
        for site in sites:
            gap = math.hypot(app.x - site.x, app.y - site.y)
            classic = len(sites) == 1 and site.id == GS_ID and site.x == site.y == 0.0
            if gap < COINCIDENT_M:  # the single form refused it in _application already
                problem = f"position coincides with ground station {site.id}"
                raise InputError(source, f"applications[{i}]", problem)
            if gap < safety_distance:
                name = "the ground station" if classic else f"ground station {site.id}"
                problem = (
                    f"{gap:.2f} m from {name}, closer than the safety distance"
                    f" {safety_distance:g} m"
                )
                raise InputError(source, f"applications[{i}]", problem)
        for j in range(i):
            other = applications[j]
            gap = math.hypot(app.x - other.x, app.y - other.y)
            if gap < safety_distance:
                problem = (
                    f"{gap:.2f} m from applications[{j}] ({other.id}), closer than the safety"
                    f" distance {safety_distance:g} m"
                )
                raise InputError(source, f"applications[{i}]", problem)


def _altitude(spec: AltitudeSpec, safety: float, source: str) -> AltitudeBand:
    if spec.floor_m >= spec.ceiling_m:
        problem = f"must be below ceiling_m ({spec.ceiling_m:g}), got {spec.floor_m:g}"
        raise InputError(source, "altitude.floor_m", problem)
    if not spec.floor_m <= spec.operating_m <= spec.ceiling_m:
        problem = (
            f"must lie between floor_m ({spec.floor_m:g}) and ceiling_m ({spec.ceiling_m:g}),"
            f" got {spec.operating_m:g}"
        )
        raise InputError(source, "altitude.operating_m", problem)
    spacing = spec.layer_spacing_m
    if spacing is None:
        spacing = safety + 2.0 * spec.error_m
    return AltitudeBand(spec.operating_m, spacing, spec.floor_m, spec.ceiling_m, spec.error_m)
