"""Read scenario files: text -> raw dict -> validated file model -> typed :class:`Scenario`.

Layer 1 is :func:`skyhaul_opt.fileio.read_json`, layer 2 the pydantic model in
:mod:`skyhaul_opt.adaptation.scenario_file`, layer 3 this module: the base instance is read
(or built from the inline document), then every part of the timeline is checked against it.
Each problem is one :class:`~skyhaul_opt.errors.InputError` naming the scenario file and the
field path, e.g. ``exp1.json: tracks.APP1[2]: ...``; problems inside a referenced instance
file name that file instead.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Protocol

from skyhaul_opt.adaptation.model import (
    Battery,
    DemandChange,
    GsOutage,
    RelayFailure,
    Retask,
    Scenario,
    Track,
    Waypoint,
)
from skyhaul_opt.adaptation.params import ControllerParams
from skyhaul_opt.adaptation.scenario_file import ScenarioFile, WaypointSpec
from skyhaul_opt.errors import InputError
from skyhaul_opt.fileio import read_source
from skyhaul_opt.instance.build import instance_from_document, read_instance
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.instance.naming import relay_prefix
from skyhaul_opt.validation import show_number, show_text, validate

START_TOLERANCE_M = 1e-6
"""How far a track's first waypoint may lie from the instance's position of its application."""

# Relative slack of the leg speed check: a leg written at exactly the limit, with positions
# from r/theta, may come out a few ulps faster in floating point.
SPEED_SLACK = 1e-9


class _Timed(Protocol):
    t_s: float


def read_scenario(source: str | os.PathLike[str] | Mapping[str, Any]) -> Scenario:
    """Read and validate a scenario file, or a scenario document already in memory.

    Parameters
    ----------
    source
        The JSON scenario file, or its parsed document (a dict, as in the file; a relative
        ``instance`` path is then resolved against the working directory).

    Returns
    -------
    Scenario
        The typed scenario; its instance is the base instance as read (the applications at
        their positions at ``t = 0``).

    Raises
    ------
    InputError
        With a one-line message naming the file (``<dict>`` for a document), the field path
        and the problem.

    Examples
    --------
    >>> from skyhaul_opt.adaptation.read import read_scenario
    >>> scenario = read_scenario("instances/scenarios/exp1.json")
    >>> scenario.name, scenario.instance.name, scenario.duration_s
    ('exp1', 'exp1-near', 360.0)
    >>> x, y = scenario.tracks["APP1"].position(300.0)  # out at 360 m, still at 90 deg
    >>> round(x, 6), round(y, 6)
    (0.0, 360.0)
    >>> read_scenario({"name": "s", "instance": "instances/paper/exp1-near.json",
    ...                "duration_s": 60, "controller": {"th_a": 1.5}})
    Traceback (most recent call last):
    ...
    skyhaul_opt.errors.InputError: <dict>: controller.th_a: must be <= 1, got 1.5
    """
    document, name, folder = read_source(source)
    return scenario_from_document(document, source=name, base_dir=folder)


def scenario_from_document(
    document: Any, source: str = "<document>", base_dir: str | os.PathLike[str] = "."
) -> Scenario:
    """Validate a parsed scenario document (layers 2 and 3).

    Parameters
    ----------
    document
        The parsed JSON document.
    source
        Name used in error messages.
    base_dir
        Directory that a relative ``instance`` path is resolved against.

    Returns
    -------
    Scenario
        The typed scenario.

    Raises
    ------
    InputError
        On the first problem found.

    Examples
    --------
    >>> import json, pathlib
    >>> from skyhaul_opt.adaptation.read import scenario_from_document
    >>> document = json.loads(pathlib.Path("instances/scenarios/exp1.json").read_text())
    >>> document["tracks"]["APP1"][2]["t_s"] = 140  # 210 m in 20 s
    >>> scenario_from_document(document, "fast.json", "instances/scenarios")
    Traceback (most recent call last):
    ...
    skyhaul_opt.errors.InputError: fast.json: tracks.APP1[2]: the leg ... at 10.5 m/s, faster ...
    """
    spec = validate(ScenarioFile, document, source)
    instance = _instance(spec.instance, source, Path(base_dir))
    duration = spec.duration_s
    tracks = {
        app: _track(app, waypoints, instance, duration, source)
        for app, waypoints in spec.tracks.items()
    }
    for name, events in (
        ("demands", spec.demands),
        ("retasks", spec.retasks),
        ("failures", spec.failures),
        ("gs_outages", spec.gs_outages),
    ):
        _check_times(events, name, duration, source)
    for i, demand in enumerate(spec.demands):
        _check_app(demand.app, instance, source, f"demands[{i}].app")
    for i, retask in enumerate(spec.retasks):
        _check_retask(retask.app, retask.t_s, tracks, instance, source, f"retasks[{i}].app")
    _check_relay_ids([f.uav for f in spec.failures], instance, source)
    _check_outages([o.gs for o in spec.gs_outages], instance, source)
    battery = None
    if spec.battery is not None:
        b = spec.battery
        battery = Battery(b.capacity_min, b.hover_drain_per_min, b.flight_drain_per_m, b.spares)
    return Scenario(
        name=spec.name,
        instance=instance,
        duration_s=duration,
        tracks=tracks,
        demands=tuple(DemandChange(d.t_s, d.app, d.demand_mbps) for d in spec.demands),
        retasks=tuple(Retask(r.t_s, r.app) for r in spec.retasks),
        failures=tuple(RelayFailure(f.t_s, f.uav) for f in spec.failures),
        gs_outages=tuple(GsOutage(o.t_s, o.gs) for o in spec.gs_outages),
        battery=battery,
        controller=_controller(spec.controller, source),
        description=spec.description,
        source=source,
    )


def _instance(reference: str | dict[str, Any], source: str, base_dir: Path) -> Instance:
    if isinstance(reference, dict):
        try:
            return instance_from_document(reference, source=source, base_dir=base_dir)
        except InputError as error:
            if error.source != source:  # a profile file it refers to
                raise
            path = f"instance.{error.path}" if error.path else "instance"
            raise InputError(source, path, error.problem) from None
    target = base_dir / reference
    if not target.exists():
        raise InputError(source, "instance", f"no such instance file: {reference}")
    if target.is_dir():
        raise InputError(source, "instance", f"is a directory, not an instance file: {reference}")
    return read_instance(target)


def _position(spec: WaypointSpec) -> tuple[float, float]:
    """``(x, y)`` of a waypoint, converted from r/theta as instance applications are."""
    if spec.x_m is not None and spec.y_m is not None:
        return float(spec.x_m), float(spec.y_m)
    assert spec.r_m is not None and spec.theta_deg is not None
    theta = math.radians(spec.theta_deg)
    return float(spec.r_m * math.cos(theta)), float(spec.r_m * math.sin(theta))


def _track(
    app: str, specs: list[WaypointSpec], instance: Instance, duration: float, source: str
) -> Track:
    _check_app(app, instance, source, f"tracks.{app}")
    start = instance.application_index[app]
    limit = instance.flight.horizontal_speed
    safety = instance.flight.safety_distance
    waypoints: list[Waypoint] = []
    for i, spec in enumerate(specs):
        where = f"tracks.{app}[{i}]"
        t = spec.t_s
        if t > duration:
            problem = f"must be <= duration_s ({show_number(duration)}), got {show_number(t)}"
            raise InputError(source, f"{where}.t_s", problem)
        if i == 0 and t != 0:
            problem = (
                "the first waypoint must be at 0 (the instance fixes the start),"
                f" got {show_number(t)}"
            )
            raise InputError(source, f"{where}.t_s", problem)
        if i > 0 and t <= waypoints[-1].t_s:
            before = show_number(waypoints[-1].t_s)
            problem = f"must be after the previous waypoint's t_s ({before}), got {show_number(t)}"
            raise InputError(source, f"{where}.t_s", problem)
        x, y = _position(spec)
        if i == 0:
            if math.hypot(x - start.x, y - start.y) > START_TOLERANCE_M:
                problem = (
                    f"must be where the instance puts {app}, ({start.x:.3f}, {start.y:.3f}),"
                    f" got ({x:.3f}, {y:.3f}) (the instance fixes the start)"
                )
                raise InputError(source, where, problem)
            x, y = start.x, start.y  # exactly the instance's, so hovering compares equal
        for site in instance.sites:
            radius = math.hypot(x - site.x, y - site.y)
            if radius < safety:
                problem = (
                    f"{radius:.2f} m from {_gs_name(instance, site.id)}, closer than the safety"
                    f" distance {safety:g} m"
                )
                raise InputError(source, where, problem)
        if waypoints:
            leg = (waypoints[-1], Waypoint(t, x, y))
            _check_leg(*leg, i, limit, safety, instance, source, where)
        waypoints.append(Waypoint(t, x, y))
    return Track(tuple(waypoints))


def _gs_name(instance: Instance, site: str) -> str:
    """How a message names a GS site: "the ground station" when there is one."""
    return f"ground station {site}" if instance.multi_gs else "the ground station"


def _check_leg(
    a: Waypoint,
    b: Waypoint,
    i: int,
    limit: float,
    safety: float,
    instance: Instance,
    source: str,
    where: str,
) -> None:
    """The leg from ``a`` to waypoint ``i`` (``b``): within the flight limit, clear of the GSs."""
    length = math.hypot(b.x - a.x, b.y - a.y)
    speed = length / (b.t_s - a.t_s)
    if speed > limit * (1 + SPEED_SLACK):
        problem = (
            f"the leg from waypoint {i - 1} flies at {speed:.3g} m/s, faster than the"
            f" instance's horizontal speed {limit:g} m/s"
        )
        raise InputError(source, where, problem)
    if length == 0:
        return
    for site in instance.sites:
        # nearest point of the segment to the site
        ax, ay = a.x - site.x, a.y - site.y
        share = min(1.0, max(0.0, -(ax * (b.x - a.x) + ay * (b.y - a.y)) / length**2))
        gap = math.hypot(ax + share * (b.x - a.x), ay + share * (b.y - a.y))
        if gap < safety:
            problem = (
                f"the leg from waypoint {i - 1} passes {gap:.2f} m from"
                f" {_gs_name(instance, site.id)}, closer than the safety distance {safety:g} m"
            )
            raise InputError(source, where, problem)


def _known(ids: Sequence[str], shown: int = 6) -> str:
    listed = ", ".join(ids[:shown])
    return listed + (f", ... ({len(ids)} in all)" if len(ids) > shown else "")


def _check_app(app: str, instance: Instance, source: str, where: str) -> None:
    if app not in instance.application_index:
        ids = [a.id for a in instance.applications]
        problem = f'unknown application "{show_text(app)}" (the instance has {_known(ids)})'
        raise InputError(source, where, problem)


def _check_times(events: Sequence[_Timed], name: str, duration: float, source: str) -> None:
    """Each event within ``[0, duration]`` and not before the one listed before it."""
    for i, event in enumerate(events):
        t = event.t_s
        if t > duration:
            problem = f"must be <= duration_s ({show_number(duration)}), got {show_number(t)}"
            raise InputError(source, f"{name}[{i}].t_s", problem)
        if i > 0 and t < events[i - 1].t_s:
            before = show_number(events[i - 1].t_s)
            problem = (
                f"must not be before {name}[{i - 1}].t_s ({before}), got {show_number(t)}"
                f" ({name} are listed in time order)"
            )
            raise InputError(source, f"{name}[{i}].t_s", problem)


def _check_retask(
    app: str, t_s: float, tracks: Mapping[str, Track], instance: Instance, source: str, where: str
) -> None:
    """A retask sends its application somewhere: its track must move after ``t_s``."""
    _check_app(app, instance, source, where)
    track = tracks.get(app)
    if track is None:
        after = show_number(t_s)
        problem = f"{app} has no track: a retask needs a track that moves after t_s {after}"
        raise InputError(source, where, problem)
    here = track.position(t_s)
    if not any(w.t_s > t_s and (w.x, w.y) != here for w in track.waypoints):
        problem = f"{app}'s track does not move after the retask's t_s {show_number(t_s)}"
        raise InputError(source, where, problem)


def _check_relay_ids(uavs: Sequence[str], instance: Instance, source: str) -> None:
    """Each lost UAV is named as the solvers name relays (:mod:`skyhaul_opt.instance.naming`)."""
    prefix = relay_prefix(a.id for a in instance.applications)
    relay = re.compile(re.escape(prefix) + r"[1-9][0-9]*")
    for i, uav in enumerate(uavs):
        if not relay.fullmatch(uav):
            problem = f'must be a relay id ({prefix}1, {prefix}2, ...), got "{show_text(uav)}"'
            raise InputError(source, f"failures[{i}].uav", problem)


def _check_outages(sites: Sequence[str], instance: Instance, source: str) -> None:
    """Each outage names a site of a multi-GS instance, once; at least one site stays up."""
    if sites and not instance.multi_gs:
        problem = "needs an instance with ground_stations (the one GS cannot go down)"
        raise InputError(source, "gs_outages", problem)
    ids = [s.id for s in instance.sites]
    for i, site in enumerate(sites):
        where = f"gs_outages[{i}].gs"
        if site not in instance.site_index:
            problem = f'unknown GS site "{show_text(site)}" (the instance has {_known(ids)})'
            raise InputError(source, where, problem)
        if site in sites[:i]:
            raise InputError(source, where, f'"{site}" is already down from an earlier outage')
    if len(set(sites)) == len(ids):
        problem = f"every GS site ({_known(ids)}) would be down: leave at least one"
        raise InputError(source, "gs_outages", problem)


def _controller(keywords: Mapping[str, Any], source: str) -> ControllerParams:
    try:
        return ControllerParams.from_keywords(keywords)
    except InputError as error:
        raise InputError(source, f"controller.{error.path}", error.problem) from None
