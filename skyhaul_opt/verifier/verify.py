"""The independent verifier: the single source of truth for every configuration (DESIGN §6).

It recomputes everything from positions, yaws and routes, using only the instance, the
capacity model and the geometry; it never trusts a solver's own accounting.

For a configuration, each link's load is the sum of the demands routed over it (either
direction: the radios are half-duplex and time-share their links), each radio's utilization
is the sum over its links of ``load / capacity``, and the common satisfaction is
``lambda = min(1, min over radios 1 / utilization)``. Per session, the max-min fair
throughput comes from progressive filling by LP (:mod:`.fairness`).

A configuration is feasible when every UAV is where it must be, every route is a simple path
from its source to its sink through deployed relays over links with positive capacity, no
radio is overloaded at the target, and ``lambda`` reaches the target.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from skyhaul_opt.configuration.model import Configuration
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.verifier.fairness import max_min_fair
from skyhaul_opt.verifier.links import evaluate_links, group_radios, zero_capacity_reason
from skyhaul_opt.verifier.report import RadioReport, SessionReport, VerificationReport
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
        sessions = _sessions(
            instance, configuration, [], [], {s.id for s in instance.sessions}, False, tolerances
        )
        return VerificationReport(
            False, 0.0, target, configuration.relay_count, sessions=sessions, reasons=reasons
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
    worst = max((r.utilization for r in radios), default=0.0)
    lam = 0.0 if broken else (1.0 if worst <= 0 else min(1.0, 1.0 / worst))
    if lam < target - tolerances.lambda_abs and not broken:
        reasons.append(f"lambda {lam:.6f} is below the target {target:g}")

    sessions = _sessions(instance, configuration, links, radios, broken, fairness, tolerances)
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
    )


def _sessions(instance, configuration, links, radios, broken, fairness, tolerances):
    valid = [s for s in instance.sessions if s.id not in broken]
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
            )
        )
    return reports
