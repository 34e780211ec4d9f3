"""The independent verifier: the single source of truth for every configuration (DESIGN §6).

It recomputes everything from positions, yaws and routes, using only the instance, the
capacity model and the geometry; it never trusts a solver's own accounting.

For a configuration, each link's load is the sum of the demands routed over it (either
direction: the radios are half-duplex and time-share their links), each radio's utilization
is the sum over its links of ``load / capacity``, and the common satisfaction is
``lambda = min(1, min over radios 1 / utilization)``. On a multi-GS instance a session may end
at any GS the configuration uses (split sessions may end at several), and a GS with a finite
``uplink_mbps`` is one more shared resource: its utilization is the traffic its paths bring
over its uplink capacity, and ``lambda`` is at most its inverse too. Per session, the max-min
fair throughput comes from progressive filling by LP (:mod:`.fairness`).

A configuration is feasible when every UAV is where it must be, every route is a simple path
from its source to its sink through deployed relays over links with positive capacity, no
radio is overloaded at the target, and ``lambda`` reaches the target.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from skyhaul_opt.configuration.model import Configuration
from skyhaul_opt.instance.model import Instance, Session
from skyhaul_opt.verifier.fairness import max_min_fair
from skyhaul_opt.verifier.links import evaluate_links, group_radios, zero_capacity_reason
from skyhaul_opt.verifier.report import (
    RadioReport,
    SessionReport,
    UplinkReport,
    VerificationReport,
)
from skyhaul_opt.verifier.structure import duplicate_ids, placement_problems, route_problems
from skyhaul_opt.verifier.tolerances import DEFAULT_TOLERANCES, Tolerances


def verify(
    instance: Instance,
    configuration: Configuration,
    target: float = 1.0,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
    fairness: bool = True,
) -> VerificationReport:
    """Check a configuration and measure what it achieves.

    Parameters
    ----------
    instance
        The instance the configuration is for.
    configuration
        Positions, yaws and routes.
    target
        The satisfaction ``lambda`` the configuration must reach, in ``[0, 1]``.
    tolerances
        Numerical slack.
    fairness
        Compute the max-min fair throughput per session (one small LP per filling round);
        turn off for a faster feasibility check.

    Returns
    -------
    VerificationReport
        Per-link, per-radio and per-session results, ``lambda``, and every reason the
        configuration is infeasible. A broken route makes ``lambda`` 0; its reason says why,
        without a second "below the target" reason.

    Raises
    ------
    ValueError
        When ``target`` is outside ``[0, 1]``.

    Examples
    --------
    >>> import skyhaul_opt as sk
    >>> inst = sk.read_instance("instances/paper/exp1-near.json")
    >>> report = sk.verify(inst, sk.solve(inst, "min-drone").configuration, target=0.75)
    >>> report.feasible, report.relay_count, round(report.lam, 4)
    (True, 0, 0.8982)
    """
    if not 0.0 <= target <= 1.0:
        raise ValueError(f"target must lie in [0, 1], got {target}")
    duplicated = duplicate_ids(configuration)
    if duplicated:
        # Positions are ambiguous: report the ids and evaluate nothing else.
        reasons = [f'id "{i}" is used by more than one UAV' for i in duplicated]
        everyone = {s.id for s in instance.sessions}
        sessions = _sessions(instance, configuration, [], [], everyone, False, tolerances, [])
        return VerificationReport(
            False,
            0.0,
            target,
            configuration.relay_count,
            sessions=sessions,
            reasons=reasons,
            multi_gs=instance.multi_gs,
        )
    reasons = placement_problems(instance, configuration, tolerances)
    problems, broken = route_problems(instance, configuration, tolerances)
    reasons += problems
    warnings = [
        f"relay {r} is deployed but no route uses it"
        for r in sorted({r.id for r in configuration.relays} - configuration.used_relays())
    ]

    links = evaluate_links(instance, configuration, broken)
    for link in links:
        if link.capacity <= 0:
            reasons.append(zero_capacity_reason(instance, link))
            broken.update(link.sessions)

    radios = []
    for (node, radio, _), indices in group_radios(links).items():
        utilization = sum(links[i].airtime for i in indices)
        edges = tuple((links[i].u, links[i].v) for i in indices)
        overloaded = utilization * target > 1 + tolerances.utilization_abs
        radios.append(RadioReport(node, radio, edges, utilization, overloaded))
        if overloaded and math.isfinite(utilization):
            at = f" at target {target:g}" if target != 1 else ""
            reasons.append(
                f"radio {radios[-1].label} is overloaded: utilization {utilization:.4f}{at}"
            )
    uplinks = _uplinks(instance, configuration, broken, target, tolerances)
    for uplink in uplinks:
        if uplink.overloaded:
            at = f" at target {target:g}" if target != 1 else ""
            state = "down" if uplink.capacity <= 0 else "overloaded"
            reasons.append(
                f"ground station {uplink.ground_station}'s uplink is {state}:"
                f" {uplink.carried:.1f} Mbps on {uplink.capacity:g} Mbps{at}"
            )
    utilizations = [r.utilization for r in radios] + [u.utilization for u in uplinks]
    worst = max(utilizations, default=0.0)
    lam = 0.0 if broken else (1.0 if worst <= 0 else min(1.0, 1.0 / worst))
    if lam < target - tolerances.lambda_abs and not broken:
        reasons.append(f"lambda {lam:.6f} is below the target {target:g}")

    sessions = _sessions(
        instance, configuration, links, radios, broken, fairness, tolerances, uplinks
    )
    satisfaction = None
    if fairness:
        total = sum(s.demand for s in sessions)
        satisfaction = sum(s.throughput for s in sessions) / total if total else 1.0
        valid = [s.satisfaction for s in sessions if s.valid]
        if not broken and valid and abs(min(valid) - lam) > 1e-6:
            raise RuntimeError(
                f"verifier inconsistency: lambda {lam} but the first filling level is {min(valid)}"
            )
    return VerificationReport(
        feasible=not reasons,
        lam=lam,
        target=target,
        relay_count=configuration.relay_count,
        links=links,
        radios=radios,
        sessions=sessions,
        traffic_satisfaction=satisfaction,
        reasons=reasons,
        warnings=warnings,
        uplinks=uplinks,
        multi_gs=instance.multi_gs,
    )


def _gs_end(session: Session, path: tuple[str, ...]) -> str:
    """The GS a path of the session ends at (upstream) or starts from (downstream)."""
    return path[-1] if session.direction == "upstream" else path[0]


def _uplinks(instance, configuration, broken, target, tolerances) -> list[UplinkReport]:
    """Per GS with a finite uplink: the traffic its sessions' paths bring at full demand."""
    finite = {s.id: s.uplink for s in instance.sites if s.uplink is not None}
    if not finite:
        return []
    carried = dict.fromkeys(finite, 0.0)
    for session in instance.sessions:
        if session.id in broken:
            continue
        for share in configuration.routes[session.id]:
            end = _gs_end(session, share.path)
            if end in carried:
                carried[end] += session.demand * share.fraction
    reports = []
    for gs, capacity in finite.items():
        if gs not in {n.id for n in configuration.ground_stations}:
            continue
        if capacity > 0:
            utilization = carried[gs] / capacity
        else:  # a GS whose uplink is down (the adaptation loop's GS outage) carries nothing
            utilization = math.inf if carried[gs] > 0 else 0.0
        overloaded = utilization * target > 1 + tolerances.utilization_abs
        reports.append(UplinkReport(gs, carried[gs], capacity, utilization, overloaded))
    return reports


def _sessions(instance, configuration, links, radios, broken, fairness, tolerances, uplinks):
    down = {u.ground_station for u in uplinks if u.capacity <= 0}
    # a session with a share through a GS whose uplink is down carries nothing (its shares
    # are fixed fractions); the others share the network by progressive filling
    valid = [s for s in instance.sessions if s.id not in broken]
    if down:
        routes = configuration.routes
        valid = [s for s in valid if all(_gs_end(s, p.path) not in down for p in routes[s.id])]
        uplinks = [u for u in uplinks if u.capacity > 0]
    levels = {}
    if fairness and valid:
        link_index = {frozenset((link.u, link.v)): i for i, link in enumerate(links)}
        radio_of_link = {}
        for r, radio in enumerate(radios):
            for u, v in radio.links:
                radio_of_link.setdefault(link_index[frozenset((u, v))], []).append(r)
        load = np.zeros((len(radios), len(valid)))
        for k, session in enumerate(valid):
            for share in configuration.routes[session.id]:
                for u, v in itertools.pairwise(share.path):
                    i = link_index[frozenset((u, v))]
                    for r in radio_of_link[i]:
                        load[r, k] += session.demand * share.fraction / links[i].capacity
        if uplinks:  # each finite uplink is one more shared resource, like a radio
            rows = np.zeros((len(uplinks), len(valid)))
            row_of = {u.ground_station: i for i, u in enumerate(uplinks)}
            for k, session in enumerate(valid):
                for share in configuration.routes[session.id]:
                    gs = _gs_end(session, share.path)
                    if gs in row_of:
                        capacity = uplinks[row_of[gs]].capacity
                        rows[row_of[gs], k] += session.demand * share.fraction / capacity
            load = np.vstack([load, rows])
        satisfaction = max_min_fair(load, tolerances.saturation_abs)
        levels = {s.id: float(x) for s, x in zip(valid, satisfaction, strict=True)}
    reports = []
    for session in instance.sessions:
        shares = configuration.routes.get(session.id, ())
        level = levels.get(session.id, 0.0)
        reports.append(
            SessionReport(
                id=session.id,
                demand=session.demand,
                paths=tuple((s.path, s.fraction) for s in shares),
                valid=session.id not in broken,
                throughput=level * session.demand,
                satisfaction=level,
                ground_stations=tuple(_gs_end(session, s.path) for s in shares)
                if session.id not in broken
                else (),
            )
        )
    return reports
