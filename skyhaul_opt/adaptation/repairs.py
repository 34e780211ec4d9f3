"""What the controller can do about a trigger: a yaw-only repair or a full re-plan.

A yaw-only repair re-aims (Solve_Orient) the UAVs that carry the affected sessions, no UAV
moving; a full re-plan solves the instance of the moment with the chosen method and plans the
migration to it. Both are verified; the controller (:mod:`.controller`) decides which to adopt.
The chain repair between them is in :mod:`.chain_repair`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass

from skyhaul_opt.adaptation.params import ControllerParams
from skyhaul_opt.adaptation.world import crowding, planning_instance
from skyhaul_opt.configuration.model import Configuration
from skyhaul_opt.errors import InputError, SkyhaulError
from skyhaul_opt.heuristics.orient_all import orient_configuration
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.methods import METHODS
from skyhaul_opt.migration.plan import MigrationPlan, UnsafePlanError, plan_migration
from skyhaul_opt.solving import solve
from skyhaul_opt.verifier import VerificationReport, verify


@dataclass(frozen=True)
class Observation:
    """What the loop sees at ``t_s``.

    The active configuration (applications where they are), the instance of the moment, the
    verifier's report of the one on the other, each relay's battery (share of a full one, by
    relay id; empty without battery facts) and the charged spares at the depot.
    """

    t_s: float
    instance: Instance
    configuration: Configuration
    report: VerificationReport
    energy: Mapping[str, float] = dataclasses.field(default_factory=dict)
    spares: int = 0


def worst_satisfaction(report: VerificationReport) -> float:
    """The lowest session satisfaction (max-min fair throughput over demand)."""
    return min((s.satisfaction for s in report.sessions), default=1.0)


def affected_sessions(report: VerificationReport, threshold: float) -> list[str]:
    """Sessions whose satisfaction is below ``threshold``."""
    return [s.id for s in report.sessions if s.satisfaction < threshold - 1e-12]


def _carriers(configuration: Configuration, sessions: list[str]) -> set[str]:
    """Every UAV on a path of one of ``sessions``."""
    return {
        node
        for sid in sessions
        for share in configuration.routes.get(sid, ())
        for node in share.path
    }


def intact(observation: Observation) -> bool:
    """Whether every UAV on the routes is there (not after a lost relay)."""
    configuration, instance = observation.configuration, observation.instance
    stations = (g.id for g in configuration.ground_stations)
    present = {*stations, *(r.id for r in configuration.relays), *instance.application_index}
    return _carriers(configuration, list(configuration.routes)) <= present


def yaw_repair(
    observation: Observation, sessions: list[str]
) -> tuple[Configuration, VerificationReport] | None:
    """Solve_Orient on the UAVs that carry ``sessions``; the others keep their yaws.

    Returns
    -------
    tuple or None
        The repaired configuration and its report, or ``None`` when the routes need a UAV that
        is gone (a lost relay: only a re-plan helps), or on a multi-GS instance (Solve_Orient
        over a whole configuration, :mod:`skyhaul_opt.heuristics.orient_all`, has one GS).
    """
    configuration, instance = observation.configuration, observation.instance
    if instance.multi_gs or not intact(observation):
        return None
    oriented = orient_configuration(instance, list(configuration.relays), configuration.routes)
    carriers = _carriers(configuration, sessions)
    old = {p.id: p.yaw for p in (configuration.ground_station, *configuration.relays)}
    old.update({p.id: p.yaw for p in configuration.applications})

    def kept(pose):
        return pose if pose.id in carriers else dataclasses.replace(pose, yaw=old[pose.id])

    repaired = Configuration(
        kept(oriented.ground_station),
        tuple(kept(r) for r in oriented.relays),
        tuple(kept(a) for a in oriented.applications),
        oriented.routes,
    )
    return repaired, verify(instance, repaired, target=0.0)


def replan_target(method: str, params: ControllerParams) -> float | None:
    """The target of a re-plan: ``replan_target``, or the method's own for fixed-budget ones.

    MinDrone places no relay and maximizes ``lambda``: it has no target to meet.
    """
    return None if METHODS[method].measures_lambda else params.replan_target


def full_replan(
    observation: Observation, params: ControllerParams
) -> tuple[Configuration, VerificationReport, MigrationPlan] | str:
    """A new configuration from the chosen method, and the migration to it.

    Returns
    -------
    tuple or str
        The configuration (solved on the instance of the moment without the GS sites that are
        down, verified by :func:`skyhaul_opt.solve`, and checked again at the instance of the
        moment for its placements), its report and the safety-checked
        migration plan; otherwise one line saying why there is none: the method found no
        configuration, or refused the instance of the moment, or no safe migration starts
        from where the UAVs are (e.g. an application has flown within the safety distance of
        a relay: the loop does not steer relays out of its way yet).
    """
    crowded = crowding(observation.instance)
    if crowded is not None:
        return f"no configuration is placeable while {crowded}"
    try:
        # a GS site that is down stays in the instance of the moment, not in what is solved
        planned = planning_instance(observation.instance)
        result = solve(planned, params.method, replan_target(params.method, params))
    except SkyhaulError as error:
        return f"{params.method} refused the instance now: {error}"
    if result.configuration is None:
        return f"{params.method} finds no configuration"
    report = verify(observation.instance, result.configuration, target=0.0)
    if not report.feasible:
        return f"{params.method}'s configuration is not placeable now: {report.reasons[0]}"
    try:
        plan = plan_migration(observation.instance, observation.configuration, result.configuration)
    except (UnsafePlanError, InputError) as error:
        return f"no safe migration: {error}"
    return result.configuration, report, plan
