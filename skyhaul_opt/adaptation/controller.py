"""The controller: from what the loop observes to what it does (a pure function of the state).

SkyHaul's "Performance Monitoring and Adaptation": the loop triggers a configuration update
when (a) a session's satisfaction falls below ``Th_a``, (b) a UAV needs energy, or (c) an
application is re-tasked; a lost relay triggers one too. It first tries a yaw-only repair
(Solve_Orient on the UAVs that carry the affected sessions, no UAV moves) and adopts it when
the verifier gives at least ``repair_lambda``; otherwise it rebuilds the affected applications'
own chains, every other UAV staying put (:mod:`.chain_repair`, beyond the paper; adopted at
``repair_lambda`` too), and otherwise re-plans in full with the chosen method. Every move is
planned as a migration (M2BM with altitude layers, safety-checked). The repairs themselves
are in :mod:`.repairs` and :mod:`.chain_repair`; this module decides. On a multi-GS instance
both repairs have one GS and are skipped: every trigger goes to a full re-plan (a GS site
going down is an immediate trigger, like a lost relay).

:func:`decide` takes the loop's state and one observation and returns a :class:`Decision`
with the next state; it reads no clock and writes nothing, so the replay drives it on the
scenario's clock and live telemetry could drive it the same way.

References
----------
R. K. Sheshadri et al., "SkyHaul", sections "SkyHaul Overview" (the operating control loop)
and "Performance Monitoring and Adaptation".
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from skyhaul_opt.adaptation.chain_repair import chain_repair
from skyhaul_opt.adaptation.params import ControllerParams
from skyhaul_opt.adaptation.repairs import (
    Observation,
    affected_sessions,
    full_replan,
    intact,
    replan_target,
    worst_satisfaction,
    yaw_repair,
)
from skyhaul_opt.adaptation.world import crowding
from skyhaul_opt.configuration.model import Configuration
from skyhaul_opt.errors import InputError
from skyhaul_opt.methods import METHODS
from skyhaul_opt.migration.moves import relief_moves
from skyhaul_opt.migration.plan import (
    MigrationPlan,
    UnsafePlanError,
    schedule_moves,
)
from skyhaul_opt.verifier import VerificationReport

LAMBDA_SLACK = 1e-9  # a re-plan must beat the active lambda by more than this to be adopted
# after a re-plan found nothing better, trigger (a) waits until the worst session is this much
# worse (or recovers above Th_a): the same world gives the same answer, and re-planning it every
# debounce period would only fill the event log
RETRY_DROP = 0.02
RETRY_S = 60.0  # ... or until this long has passed (a lost path is never left for good)
MIN_SURPLUS = 2  # relays: one extra relay is not worth a fleet-wide migration


@dataclass(frozen=True)
class LoopState:
    """What the controller remembers between observations.

    Attributes
    ----------
    below_since
        When the worst session's satisfaction fell below ``Th_a`` (``None``: it is not).
    immediate
        Triggers that act at once, without debounce: re-tasking and lost relays.
    kept_at, retry_at
        The worst satisfaction when an attempt last changed nothing, and the time from which
        the loop tries again (``None``: since then it recovered above ``Th_a``, or no attempt
        failed). After "nothing better" it waits ``RETRY_S``; after a transient refusal (no
        safe migration while an application flies past a relay, say) one debounce period,
        doubled after each further refusal up to ``RETRY_S``.
    refusals
        Transient refusals in a row (the back-off's exponent).
    relief_s
        When a battery relief was last impossible (no spare, no safe plan): retried after
        ``RETRY_S``.
    reference
        The relay count the surplus trigger measures from: that of the last full re-plan (or
        of the configuration first observed, or the count a consolidating re-plan could not
        improve on). ``None`` until the first observation.
    surplus_s
        When a surplus re-plan last could not run or had no safe migration (retried after
        ``RETRY_S``).
    """

    below_since: float | None = None
    immediate: tuple[str, ...] = ()
    kept_at: float | None = None
    retry_at: float | None = None
    relief_s: float | None = None
    refusals: int = 0
    reference: int | None = None
    surplus_s: float | None = None


@dataclass(frozen=True)
class Decision:
    """What the controller does after one observation.

    Attributes
    ----------
    action
        ``"none"``, ``"wait"`` (under ``Th_a``, debouncing), ``"yaw repair"``,
        ``"chain repair"``, ``"re-plan"``,
        ``"relief"`` (a spare takes a tired relay's place) or ``"keep"`` (an attempt found
        nothing better than the active configuration).
    trigger
        Why it acted (``None`` when it did not).
    state
        The state for the next observation.
    configuration, report
        The configuration to adopt and the verifier's report of it now (``None`` unless the
        action is a repair or a re-plan).
    plan
        The migration to it (a chain repair or a re-plan; ``None`` for a yaw repair).
    note
        One line for the event log.
    """

    action: str
    trigger: str | None
    state: LoopState
    configuration: Configuration | None = None
    report: VerificationReport | None = None
    plan: MigrationPlan | None = None
    note: str = ""


def _trigger(state: LoopState, observation: Observation, params: ControllerParams):
    """The trigger that fires now (or ``None``), and the state without it."""
    worst = worst_satisfaction(observation.report)
    below_since, kept_at, retry_at = state.below_since, state.kept_at, state.retry_at
    if worst < params.th_a - 1e-12:
        below_since = observation.t_s if below_since is None else below_since
    else:
        below_since = kept_at = retry_at = None
    refusals = state.refusals if below_since is not None else 0
    waiting = dataclasses.replace(
        state, below_since=below_since, kept_at=kept_at, retry_at=retry_at, refusals=refusals
    )
    # after an attempt that changed nothing, wait until the worst session is clearly worse
    # or RETRY_S has passed: the same world gives the same answer
    retry = retry_at is None or observation.t_s >= retry_at - 1e-9
    if state.immediate and retry:
        return "; ".join(state.immediate), waiting
    debounced = (
        below_since is not None and observation.t_s - below_since >= params.debounce_s - 1e-9
    )
    if debounced and (retry or kept_at is None or worst < kept_at - RETRY_DROP):
        return f"satisfaction {worst:.3f} < Th_a {params.th_a:g}", waiting
    return None, waiting


def _relief(state: LoopState, observation: Observation, params: ControllerParams):
    """Trigger (b): the relay with the emptiest battery under ``Th_e``, relieved by a spare."""
    tired = sorted((share, uav) for uav, share in observation.energy.items() if share < params.th_e)
    if not tired:
        return None
    share, uav = tired[0]
    if state.relief_s is not None and observation.t_s - state.relief_s < RETRY_S - 1e-9:
        return None
    trigger = f"{uav} battery {100 * share:.0f} % < Th_e {100 * params.th_e:.0f} %"
    failed = dataclasses.replace(state, relief_s=observation.t_s)
    if observation.spares < 1:
        return Decision("keep", trigger, failed, note="no charged spare at the depot")
    try:
        moves = relief_moves(observation.instance, observation.configuration, uav)
        plan = schedule_moves(observation.instance, moves)
    except (UnsafePlanError, InputError) as error:
        return Decision("keep", trigger, failed, note=f"no safe relief: {error}")
    note = f"a spare relieves {uav}; {plan.makespan:.0f} s"
    configuration, report = observation.configuration, observation.report
    relieved = dataclasses.replace(state, relief_s=None)
    return Decision("relief", trigger, relieved, configuration, report, plan, note)


def _surplus(state: LoopState, observation: Observation, params: ControllerParams):
    """Trigger (d), beyond the paper: more relays aloft than a full re-plan would need.

    Chain repairs add relays; when every session is at or above ``Th_a`` (nothing else to do)
    and the relays aloft exceed ``state.reference`` by more than ``params.surplus`` (a share of
    it) and by at least ``MIN_SURPLUS``, a full re-plan runs and is adopted when it needs fewer
    relays at no lower ``lambda``. When it needs as many, the count aloft becomes the
    reference, so the next attempt waits for that much more growth; when it could not run or
    had no safe migration, it is tried again after ``RETRY_S``.
    """
    relays = len(observation.configuration.relays)
    reference = state.reference
    if not params.chain_repair or reference is None:
        return None  # without chain repairs, only full re-plans change the relay count
    if state.below_since is not None or state.immediate:
        return None  # a session needs attention first: the other triggers handle it
    if state.surplus_s is not None and observation.t_s < state.surplus_s + RETRY_S - 1e-9:
        return None
    extra = relays - reference
    if extra < MIN_SURPLUS or extra <= params.surplus * reference + 1e-9:
        return None
    trigger = f"{relays} relays aloft, {reference} after the last full re-plan"
    replanned = full_replan(observation, params)
    if not isinstance(replanned, tuple):
        later = dataclasses.replace(state, surplus_s=observation.t_s)
        return Decision("keep", trigger, later, note=replanned)
    configuration, report, plan = replanned
    if len(configuration.relays) < relays and report.lam >= observation.report.lam - LAMBDA_SLACK:
        note = (
            f"{params.method}: {relays} -> {len(configuration.relays)} relays, lambda"
            f" {observation.report.lam:.3f} -> {report.lam:.3f}; migration {plan.makespan:.0f} s"
        )
        cleared = LoopState(relief_s=state.relief_s, reference=len(configuration.relays))
        return Decision("re-plan", trigger, cleared, configuration, report, plan, note)
    why = f"{params.method} needs {len(configuration.relays)} relays at lambda {report.lam:.3f}"
    return Decision("keep", trigger, dataclasses.replace(state, reference=relays), note=why)


def _repair(trigger, state, current, configuration, report) -> Decision:
    note = f"yaw-only repair: lambda {current:.3f} -> {report.lam:.3f}, no UAV moves"
    return Decision("yaw repair", trigger, state, configuration, report, None, note)


def _chain_repair(trigger, state, observation, params, sessions) -> Decision | None:
    """A chain repair reaching ``repair_lambda``, as a decision (``None``: there is none)."""
    if not params.chain_repair or METHODS[params.method].measures_lambda:
        return None  # MinDrone (or a fixed budget) places no relay of its own choosing
    if observation.instance.multi_gs:
        return None  # the chain repair rebuilds chains to the one GS at the origin
    if not intact(observation) or crowding(observation.instance) is not None:
        return None
    repaired = chain_repair(
        observation.instance,
        observation.configuration,
        sessions,
        params.replan_target,
        params.repair_lambda,
    )
    if repaired is None:
        return None
    configuration, report, plan = repaired
    note = (
        f"chain repair: lambda {observation.report.lam:.3f} -> {report.lam:.3f} with"
        f" {len(configuration.relays)} relays; migration {plan.makespan:.0f} s"
    )
    cleared = LoopState(relief_s=state.relief_s, reference=state.reference)
    return Decision("chain repair", trigger, cleared, configuration, report, plan, note)


def _served(report: VerificationReport) -> int:
    return sum(s.valid and s.throughput > 0 for s in report.sessions)


def decide(state: LoopState, observation: Observation, params: ControllerParams) -> Decision:
    """The controller's response to one observation (see the module docstring).

    A configuration is adopted only when the verifier accepts its placements at the instance
    of the moment (target 0) and it beats the active one: a higher ``lambda``, or more
    sessions served when a session has lost its path.

    Parameters
    ----------
    state
        What the controller remembers (debounce clock, pending immediate triggers, the last
        attempt that changed nothing).
    observation
        The network now.
    params
        ``Th_a``, the debounce, the re-plan method and target, the repair's acceptance level.

    Returns
    -------
    Decision
        The action, the configuration to adopt (with its report and migration) and the next
        state.
    """
    if state.reference is None:
        state = dataclasses.replace(state, reference=len(observation.configuration.relays))
    relief = _relief(state, observation, params)
    if relief is not None:
        return relief
    trigger, waiting = _trigger(state, observation, params)
    if trigger is None:
        surplus = _surplus(waiting, observation, params)
        if surplus is not None:
            return surplus
        action = "wait" if waiting.below_since is not None else "none"
        return Decision(action, None, waiting)
    cleared = LoopState(relief_s=state.relief_s, reference=state.reference)
    current = observation.report.lam
    repaired = None
    if not state.immediate:  # trigger (a): a yaw-only repair first
        sessions = affected_sessions(observation.report, params.th_a)
        repaired = yaw_repair(observation, sessions)
        if repaired is not None and not repaired[1].feasible:
            repaired = None  # e.g. an application has flown too close to a relay
        if repaired is not None and repaired[1].lam >= params.repair_lambda - 1e-12:
            return _repair(trigger, cleared, current, *repaired)
        rebuilt = _chain_repair(trigger, state, observation, params, sessions)
        if rebuilt is not None:
            return rebuilt
    replanned = full_replan(observation, params)
    if isinstance(replanned, tuple):
        configuration, report, plan = replanned
        lost = any(not s.valid for s in observation.report.sessions)
        better = report.lam > current + LAMBDA_SLACK
        if better or (lost and _served(report) > _served(observation.report)):
            note = (
                f"{params.method}: lambda {current:.3f} -> {report.lam:.3f} with"
                f" {len(configuration.relays)} relays; migration {plan.makespan:.0f} s"
            )
            cleared = LoopState(relief_s=state.relief_s, reference=len(configuration.relays))
            return Decision("re-plan", trigger, cleared, configuration, report, plan, note)
        why = f"{params.method} finds lambda {report.lam:.3f}, not above {current:.3f}"
        pending: tuple[str, ...] = ()
        wait, refusals = RETRY_S, 0
    else:  # nothing to compare (e.g. no safe migration yet): try again soon, backing off
        why, pending, refusals = replanned, state.immediate, state.refusals + 1
        wait = min(RETRY_S, params.debounce_s * 2 ** (refusals - 1))
    if repaired is not None and repaired[1].lam > current + LAMBDA_SLACK:
        return _repair(trigger, cleared, current, *repaired)  # better than nothing
    worst = worst_satisfaction(observation.report)
    retry = observation.t_s + max(wait, params.period_s)
    kept = dataclasses.replace(
        waiting, immediate=pending, kept_at=worst, retry_at=retry, refusals=refusals
    )
    return Decision("keep", trigger, kept, note=why)


__all__ = [
    "Decision",
    "LoopState",
    "Observation",
    "affected_sessions",
    "decide",
    "full_replan",
    "replan_target",
    "worst_satisfaction",
    "yaw_repair",
]
