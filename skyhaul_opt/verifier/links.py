"""Evaluate the links that routes use: geometry, serving radios, capacity, load, air-time."""

from __future__ import annotations

import itertools
import math
from collections import defaultdict

import numpy as np

from skyhaul_opt.configuration.model import Configuration
from skyhaul_opt.geometry import serving_radio
from skyhaul_opt.instance.model import APP_RADIOS, GS_ID, Instance, RadioLayout
from skyhaul_opt.verifier.report import LinkReport


def node_layout(instance: Instance, configuration: Configuration, node: str) -> RadioLayout:
    """The radio layout of a node of the configuration."""
    if node == GS_ID and not instance.multi_gs:
        return instance.ground_station
    if node in instance.site_index and any(g.id == node for g in configuration.ground_stations):
        return instance.site_index[node].radios
    if node in instance.application_index:
        return APP_RADIOS
    return instance.relay_radios


def link_loads(
    instance: Instance, configuration: Configuration, broken: set[str]
) -> dict[tuple[str, str], tuple[float, list[str]]]:
    """Load (Mbps) and sessions of every undirected link that a valid route uses.

    Links are keyed by their first-seen direction; the load sums, over sessions, the demand
    times the fraction of the session on paths through the link, in either direction.
    """
    loads: dict[tuple[str, str], list] = {}
    canonical: dict[frozenset[str], tuple[str, str]] = {}
    for session in instance.sessions:
        if session.id in broken:
            continue
        for share in configuration.routes[session.id]:
            for u, v in itertools.pairwise(share.path):
                key = canonical.setdefault(frozenset((u, v)), (u, v))
                entry = loads.setdefault(key, [0.0, []])
                entry[0] += session.demand * share.fraction
                if session.id not in entry[1]:
                    entry[1].append(session.id)
    return {key: (load, sessions) for key, (load, sessions) in loads.items()}


def _ends(
    layouts: list[RadioLayout], bearings: np.ndarray, yaws: np.ndarray
) -> tuple[list[int | None], np.ndarray]:
    radios: list[int | None] = [None] * len(layouts)
    alphas = np.zeros(len(layouts))
    for layout in {id(x): x for x in layouts}.values():
        mask = np.array([x is layout for x in layouts])
        if layout.unlimited:
            continue  # a dedicated radio per link, aimed exactly
        radio, alpha = serving_radio(bearings[mask], yaws[mask], layout.offsets_array)
        alphas[mask] = alpha
        for index, value in zip(np.flatnonzero(mask), radio, strict=True):
            radios[index] = int(value)
    return radios, alphas


def evaluate_links(
    instance: Instance, configuration: Configuration, broken: set[str]
) -> list[LinkReport]:
    """Evaluate every link of every valid route, vectorized over links."""
    loads = link_loads(instance, configuration, broken)
    if not loads:
        return []
    keys = list(loads)
    nodes = configuration.nodes
    pu = np.array([[nodes[u].x, nodes[u].y] for u, _ in keys])
    pv = np.array([[nodes[v].x, nodes[v].y] for _, v in keys])
    delta = pv - pu
    dist = np.hypot(delta[:, 0], delta[:, 1])
    bearing_uv = np.arctan2(delta[:, 1], delta[:, 0])
    bearing_vu = np.arctan2(-delta[:, 1], -delta[:, 0])
    yaw_u = np.array([nodes[u].yaw for u, _ in keys])
    yaw_v = np.array([nodes[v].yaw for _, v in keys])
    layouts_u = [node_layout(instance, configuration, u) for u, _ in keys]
    layouts_v = [node_layout(instance, configuration, v) for _, v in keys]
    radio_u, alpha_u = _ends(layouts_u, bearing_uv, yaw_u)
    radio_v, alpha_v = _ends(layouts_v, bearing_vu, yaw_v)
    capacity = instance.profile.capacity(dist, alpha_u, alpha_v)
    reports = []
    for i, (u, v) in enumerate(keys):
        load, sessions = loads[(u, v)]
        cap = float(capacity[i])
        reports.append(
            LinkReport(
                u=u,
                v=v,
                distance=float(dist[i]),
                radio_u=radio_u[i],
                radio_v=radio_v[i],
                alpha_u=float(alpha_u[i]),
                alpha_v=float(alpha_v[i]),
                capacity=cap,
                load=load,
                airtime=load / cap if cap > 0 else math.inf,
                sessions=tuple(sessions),
            )
        )
    return reports


def zero_capacity_reason(instance: Instance, link: LinkReport) -> str:
    """Why a link has no capacity: out of range, or too far off boresight."""
    reach = instance.profile.max_range(instance.profile.threshold)
    name = f"link {link.u}-{link.v}"
    if link.distance > reach:
        return f"{name}: {link.distance:.1f} m is out of range (aligned range {reach:.1f} m)"
    return (
        f"{name}: below the {instance.profile.threshold:g} Mbps threshold at {link.distance:.1f} m"
        f" with off-boresight angles {math.degrees(link.alpha_u):.1f} and"
        f" {math.degrees(link.alpha_v):.1f} deg"
    )


def group_radios(links: list[LinkReport]) -> dict[tuple[str, int | None, int], list[int]]:
    """Indices of the links each radio serves, keyed by ``(node, radio, dedicated index)``.

    A dedicated (unlimited GS) radio serves one link, so its key carries the link index; a
    regular radio's key carries ``-1``.
    """
    groups: dict[tuple[str, int | None, int], list[int]] = defaultdict(list)
    for index, link in enumerate(links):
        for node, radio in ((link.u, link.radio_u), (link.v, link.radio_v)):
            groups[(node, radio, index if radio is None else -1)].append(index)
    return groups
