"""Write a typed instance back as an instance document (the inverse of reading)."""

from __future__ import annotations

import os
from typing import Any

from skyhaul_opt.capacity.profile_file import bundled_profile_names, load_bundled_profile
from skyhaul_opt.fileio import dumps_json
from skyhaul_opt.geometry import degrees_exact
from skyhaul_opt.instance.model import GroundStationSite, Instance, RadioLayout
from skyhaul_opt.safe_output import atomic_write_text


def _radios(layout: RadioLayout) -> dict[str, Any]:
    if layout.offsets is None:
        return {"radios": "unlimited"}
    equal = RadioLayout.equally_spaced(len(layout.offsets))
    document: dict[str, Any] = {"radios": len(layout.offsets)}
    if layout.offsets != equal.offsets:
        document["offsets_deg"] = [degrees_exact(o) for o in layout.offsets]
    return document


def _site(site: GroundStationSite) -> dict[str, Any]:
    entry: dict[str, Any] = {"id": site.id, "x": site.x, "y": site.y, **_radios(site.radios)}
    if site.uplink is not None:
        entry["uplink_mbps"] = site.uplink
    entry["fixed"] = site.fixed
    return entry


def _profile(instance: Instance) -> Any:
    profile = instance.profile
    if profile.name in bundled_profile_names() and load_bundled_profile(profile.name) == profile:
        return profile.name
    return {
        "name": profile.name,
        "description": profile.description,
        "coefficients": {k: getattr(profile, k) for k in "abcdef"},
        "threshold_mbps": profile.threshold,
        "cap_mbps": profile.cap,
    }


def instance_document(instance: Instance) -> dict[str, Any]:
    """The instance as a JSON document that reads back to an equal :class:`Instance`."""
    relays = _radios(instance.relay_radios)
    if instance.max_relays is not None:
        relays["max_fleet"] = instance.max_relays
    document: dict[str, Any] = {"name": instance.name, "description": instance.description}
    if instance.origin is not None:
        o = instance.origin
        document["origin"] = {"lat": o.lat, "lon": o.lon, "amsl_m": o.amsl}
    document["radio_profile"] = _profile(instance)
    if instance.multi_gs:
        document["ground_stations"] = [_site(site) for site in instance.ground_stations]
    else:
        document["ground_station"] = _radios(instance.ground_station)
    document["relays"] = relays
    apps = []
    for app in instance.applications:
        entry: dict[str, Any] = {"id": app.id, "x": app.x, "y": app.y, "demand_mbps": app.demand}
        if app.directions != ("upstream",):
            entry["direction"] = "both" if len(app.directions) == 2 else app.directions[0]
        apps.append(entry)
    document["applications"] = apps
    a, f = instance.altitude, instance.flight
    document["altitude"] = {
        "operating_m": a.operating,
        "layer_spacing_m": a.layer_spacing,
        "error_m": a.error,
        "floor_m": a.floor,
        "ceiling_m": a.ceiling,
    }
    document["flight"] = {
        "horizontal_speed_mps": f.horizontal_speed,
        "climb_rate_mps": f.climb_rate,
        "safety_distance_m": f.safety_distance,
    }
    return document


def write_instance(instance: Instance, path: str | os.PathLike[str]) -> None:
    """Write an instance file atomically."""
    atomic_write_text(path, dumps_json(instance_document(instance)))
