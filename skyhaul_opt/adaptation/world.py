"""The world at a time: the instance with the applications where their tracks put them.

The controller sees the network as the GS would measure it: the active configuration, its
application UAVs moved to their current positions (their yaws as the configuration left them),
evaluated by the verifier on the instance of the moment (positions and demands at ``t``).
"""

from __future__ import annotations

import dataclasses
import math

from skyhaul_opt.adaptation.model import Scenario
from skyhaul_opt.configuration.model import Configuration, NodePose
from skyhaul_opt.instance.model import Instance


def instance_at(scenario: Scenario, t_s: float, max_relays: int | None = None) -> Instance:
    """The base instance with every application at its position and demand at ``t_s``.

    Parameters
    ----------
    scenario
        The scenario.
    t_s
        Seconds from the start.
    max_relays
        The fleet limit now (relays lost reduce it); ``None``: the instance's.

    A GS site that is down at ``t_s`` (:attr:`Scenario.gs_outages`) stays, as a candidate
    whose uplink has capacity 0: what its GS UAV carries reaches nobody.
    """
    applications = []
    for app in scenario.instance.applications:
        track = scenario.tracks.get(app.id)
        x, y = track.position(t_s) if track is not None else (app.x, app.y)
        demand = scenario.demand(app.id, t_s)
        applications.append(dataclasses.replace(app, x=x, y=y, demand=demand))
    fleet = scenario.instance.max_relays if max_relays is None else max_relays
    down = scenario.sites_down(t_s)
    sites = tuple(
        dataclasses.replace(site, uplink=0.0, fixed=False) if site.id in down else site
        for site in scenario.instance.ground_stations
    )
    return dataclasses.replace(
        scenario.instance,
        name=f"{scenario.instance.name}@{t_s:g}s",
        applications=tuple(applications),
        max_relays=fleet,
        ground_stations=sites,
    )


def planning_instance(instance: Instance) -> Instance:
    """What a re-plan solves: ``instance`` without the GS sites that are down.

    A site whose uplink is down (capacity 0, see :func:`instance_at`) stays in the instance of
    the moment, so that the verifier sees its GS UAV carry nothing and a migration lands it;
    a method must not choose it, so the instance it solves leaves it out.
    """
    down = [s for s in instance.ground_stations if s.uplink is not None and s.uplink <= 0]
    if not down:
        return instance
    kept = tuple(s for s in instance.ground_stations if s not in down)
    return dataclasses.replace(instance, ground_stations=kept)


def with_applications_at(configuration: Configuration, instance: Instance) -> Configuration:
    """``configuration`` with its application UAVs at ``instance``'s positions, yaws kept."""
    index = instance.application_index
    moved = tuple(
        NodePose(a.id, index[a.id].x, index[a.id].y, a.yaw) for a in configuration.applications
    )
    return dataclasses.replace(configuration, applications=moved)


def without_relay(configuration: Configuration, relay: str) -> Configuration:
    """``configuration`` after relay ``relay`` is lost: routes through it stay, and break."""
    kept = tuple(r for r in configuration.relays if r.id != relay)
    return dataclasses.replace(configuration, relays=kept)


def crowding(instance: Instance) -> str | None:
    """Why no configuration is placeable now (two applications, or one and the GS, too close).

    ``None`` when every application keeps the safety distance from the others and every GS
    site.
    The scenario's tracks may bring two applications that close; every method would then
    search in vain (the verifier rejects any configuration), so the controller waits instead.
    """
    limit = instance.flight.safety_distance
    apps = instance.applications
    for i, app in enumerate(apps):
        for site in instance.sites:
            gap = math.hypot(app.x - site.x, app.y - site.y)
            if gap < limit:
                name = site.id if instance.multi_gs else "the GS"
                return f"{app.id} is {gap:.1f} m from {name} (safety distance {limit:g} m)"
        for other in apps[:i]:
            gap = math.hypot(app.x - other.x, app.y - other.y)
            if gap < limit:
                return (
                    f"{other.id} and {app.id} are {gap:.1f} m apart (safety distance {limit:g} m)"
                )
    return None
