"""One GS site's own single-GS problem, and its solution lifted back into the instance.

A site's problem is the instance seen from the site: its GS UAV at the origin with the site's
radios, and the applications assigned to it, shifted by the site's position. Any single-GS
method solves it; :func:`lift` moves the configuration back, renames the GS to the site's id
and the relays to ids that are unique across sites, and :func:`merge_lifted` merges several
sites' solutions into one configuration of the whole instance (two-step-assign's sets, the
equal split's chains).
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Callable, Iterable, Sequence

from skyhaul_opt.configuration.model import Configuration, NodePose, PathShare
from skyhaul_opt.instance.model import GS_ID, GroundStationSite, Instance
from skyhaul_opt.instance.naming import relay_namer


def site_instance(instance: Instance, site: GroundStationSite, apps: Iterable[str]) -> Instance:
    """The single-GS instance of ``site`` with the applications ``apps``.

    Parameters
    ----------
    instance
        The multi-GS instance.
    site
        The GS site; it becomes the GS UAV at the origin.
    apps
        Ids of the applications assigned to the site (at least one).

    Returns
    -------
    Instance
        Positions relative to the site; the site's radios; no fleet limit (the fleet is
        checked on the merged configuration); no sites list.
    """
    wanted = set(apps)
    shifted = tuple(
        dataclasses.replace(a, x=a.x - site.x, y=a.y - site.y)
        for a in instance.applications
        if a.id in wanted
    )
    return dataclasses.replace(
        instance,
        name=f"{instance.name}@{site.id}",
        ground_station=site.radios,
        applications=shifted,
        max_relays=None,
        origin=None,
        ground_stations=(),
    )


def lift(
    configuration: Configuration, site: GroundStationSite, name_relay: Callable[[], str]
) -> tuple[NodePose, tuple[NodePose, ...], tuple[NodePose, ...], dict]:
    """A site problem's configuration in the instance's frame.

    Parameters
    ----------
    configuration
        The configuration of :func:`site_instance`'s instance.
    site
        Its site.
    name_relay
        Called once per relay for its new id (unique across sites).

    Returns
    -------
    tuple
        The site's GS pose, the relays, the applications, and the routes, all moved back by
        the site's position, with ``"GS"`` renamed to the site's id.
    """
    rename = {GS_ID: site.id}
    relays = []
    for relay in configuration.relays:
        rename[relay.id] = name_relay()
        relays.append(NodePose(rename[relay.id], relay.x + site.x, relay.y + site.y, relay.yaw))
    apps = tuple(
        NodePose(a.id, a.x + site.x, a.y + site.y, a.yaw) for a in configuration.applications
    )
    gs = configuration.ground_station
    routes = {
        sid: tuple(
            PathShare(tuple(rename.get(n, n) for n in share.path), share.fraction)
            for share in shares
        )
        for sid, shares in configuration.routes.items()
    }
    return NodePose(site.id, site.x, site.y, gs.yaw), tuple(relays), apps, routes


def merge_lifted(
    instance: Instance, parts: Sequence[tuple[GroundStationSite, Configuration | None]]
) -> Configuration:
    """Site problems' configurations lifted and merged into one of the whole instance.

    Parameters
    ----------
    instance
        The multi-GS instance.
    parts
        Per site in use, in order, its site problem's configuration, or ``None`` for a GS UAV
        that stands at its site with no route (a fixed site without applications).

    Returns
    -------
    Configuration
        The GS UAVs in the order of ``parts``; relays renamed to unique ids, numbered across
        the parts in order; each session's shares from every part that routes it, in order.
    """
    numbers = itertools.count(1)
    namer = relay_namer(instance)
    stations: list[NodePose] = []
    relays: list[NodePose] = []
    apps: dict[str, NodePose] = {}
    routes: dict[str, tuple[PathShare, ...]] = {}
    for site, configuration in parts:
        if configuration is None:
            stations.append(NodePose(site.id, site.x, site.y))
            continue
        gs, lifted, placed, paths = lift(configuration, site, lambda: namer(next(numbers)))
        stations.append(gs)
        relays += lifted
        apps.update({a.id: a for a in placed})
        for sid, shares in paths.items():
            routes[sid] = routes.get(sid, ()) + shares
    ordered = tuple(apps[a.id] for a in instance.applications)
    return Configuration(stations[0], tuple(relays), ordered, routes, tuple(stations[1:]))
