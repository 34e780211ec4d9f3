"""The replay: a discrete-event simulation of the adaptation loop on a scenario's clock.

The clock visits every monitoring tick (``period_s`` apart), every scenario event (demand
change, re-tasking, relay failure, GS outage) and the end of every migration and
re-association. At each time the applications are where their tracks put them; the active
configuration is evaluated by the verifier; sessions inside an outage (:mod:`.outage`) carry
nothing; the controller (:func:`.controller.decide`) acts when no migration is under way.

At the start the method's configuration for the instance is in place (the paper's experiments
begin with the backhaul deployed). Every configuration the replay adopts has passed the
verifier (through :func:`skyhaul_opt.solve` or :func:`skyhaul_opt.verify`), and every
migration passed the safety check of :func:`skyhaul_opt.plan_migration`.
"""

from __future__ import annotations

import dataclasses
import heapq
from collections.abc import Callable
from dataclasses import dataclass, field

from skyhaul_opt.adaptation.controller import (
    Decision,
    LoopState,
    Observation,
    decide,
    replan_target,
)
from skyhaul_opt.adaptation.model import Battery, Scenario
from skyhaul_opt.adaptation.outage import migration_outage, yaw_outage
from skyhaul_opt.adaptation.world import (
    instance_at,
    planning_instance,
    with_applications_at,
    without_relay,
)
from skyhaul_opt.configuration.model import Configuration, Solution
from skyhaul_opt.errors import NoSolutionError
from skyhaul_opt.instance.single_gs import require_single_gs
from skyhaul_opt.methods import METHODS
from skyhaul_opt.migration.plan import MigrationPlan
from skyhaul_opt.solving import json_safe, solve
from skyhaul_opt.verifier import VerificationReport, verify

Progress = Callable[[float], None]


@dataclass(frozen=True)
class Sample:
    """One row of the timeline: the network at ``t_s`` for one method."""

    t_s: float
    throughput: dict[str, float]  # delivered Mbps per session
    demand: dict[str, float]
    relays_aloft: int
    configuration: int
    event: str = ""

    @property
    def aggregate(self) -> float:
        """Delivered Mbps over all sessions."""
        return sum(self.throughput.values())

    @property
    def lam(self) -> float:
        """The lowest delivered satisfaction (delivered over demand, at most 1)."""
        shares = [min(1.0, self.throughput[s] / d) for s, d in self.demand.items() if d > 0]
        return min(shares, default=1.0)


@dataclass(frozen=True)
class Event:
    """A trigger and the response: what the events file records."""

    t_s: float
    trigger: str
    action: str
    note: str
    configuration: int
    relays_before: int
    relays_after: int
    makespan_s: float | None = None
    min_separation_m: float | None = None
    layers: tuple[int, ...] = ()


@dataclass
class Replay:
    """The replay of one scenario with one method."""

    scenario: str
    method: str
    samples: list[Sample] = field(default_factory=list)
    events: list[Event] = field(default_factory=list)
    solutions: list[Solution] = field(default_factory=list)  # every configuration adopted
    plans: list[tuple[int, MigrationPlan]] = field(default_factory=list)  # (target config, plan)

    @property
    def configurations(self) -> list[Configuration]:
        """Every configuration adopted, the first the one in place at the start."""
        return [s.configuration for s in self.solutions]


@dataclass
class _Change:
    """A migration or yaw change under way: the old configuration carries the others."""

    new: Configuration
    new_id: int
    ends_s: float  # the last phase ends (the new configuration is in place)
    quiet_until_s: float  # the affected sessions' links are back
    affected: set[str]
    relays_aloft: int
    renamed: dict[str, str | None]  # old relay ids -> their new ids (None: flying home)
    switched: bool = False  # the new configuration is in place


def _initial(scenario: Scenario, method: str) -> Solution:
    instance = planning_instance(instance_at(scenario, 0.0))
    result = solve(instance, method, replan_target(method, scenario.controller))
    if result.solution is None:
        raise NoSolutionError(f"{scenario.source}: {method} finds no configuration at t = 0 s")
    return result.solution


def _times(scenario: Scenario) -> list[float]:
    period = scenario.controller.period_s
    ticks = int(scenario.duration_s // period)
    times = {k * period for k in range(ticks + 1)} | {scenario.duration_s}
    times |= {e.t_s for e in scenario.demands} | {e.t_s for e in scenario.retasks}
    times |= {e.t_s for e in scenario.failures} | {e.t_s for e in scenario.gs_outages}
    return sorted(times)


def replay(scenario: Scenario, method: str, progress: Progress | None = None) -> Replay:
    """Run the adaptation loop over ``scenario`` with ``method`` for every re-plan.

    Parameters
    ----------
    scenario
        The scenario (its controller parameters included).
    method
        The method of the initial configuration and of every full re-plan (the scenario's
        ``controller.method`` is the default the command line passes).
    progress
        Called with the simulated time after each step.

    Returns
    -------
    Replay
        The timeline, the events, every configuration adopted and every migration plan.

    Raises
    ------
    NoSolutionError
        When the method finds no configuration at the start.
    InputError
        On a multi-GS scenario, for a method that plans for one GS.
    """
    if method in METHODS and not METHODS[method].multi_gs:  # solve names an unknown one
        require_single_gs(scenario.instance, f'method "{method}"')
    params = dataclasses.replace(scenario.controller, method=method)
    run = Replay(scenario.name, method)
    run.solutions.append(_initial(scenario, method))
    active = run.solutions[0].configuration
    active_id = 0
    batteries = _Batteries.of(scenario, active)
    fleet = scenario.instance.max_relays
    state, change = LoopState(), None
    queue = [(t, k) for k, t in enumerate(_times(scenario))]
    heapq.heapify(queue)
    seen: set[float] = set()
    while queue:
        t, _ = heapq.heappop(queue)
        if t in seen or t > scenario.duration_s:
            continue
        seen.add(t)
        notes = []
        if change is not None and not change.switched and t >= change.ends_s - 1e-9:
            # the migration's last phase is over: the new configuration is in place
            active, active_id, change.switched = change.new, change.new_id, True
        batteries.drain_to(t)
        empty = [(uav, "battery empty") for uav in batteries.empty()]
        failures = [(f.uav, "lost") for f in scenario.failures if f.t_s == t]
        for uav, why in [*failures, *empty]:
            if not any(r.id == uav for r in active.relays):
                notes.append(f"{uav} {why}, but no such relay is aloft")
                continue
            active = without_relay(active, uav)
            batteries.left.pop(uav, None)
            if change is not None and not change.switched:
                arriving = change.renamed.get(uav)  # None: it was flying home
                if arriving is not None:
                    change.new = without_relay(change.new, arriving)  # it will not arrive
            fleet = None if fleet is None else max(0, fleet - 1)
            state = dataclasses.replace(
                state, immediate=(*state.immediate, f"{uav} {why}"), retry_at=None
            )
            notes.append(f"{uav} {why}")
        for outage in (o for o in scenario.gs_outages if o.t_s == t):
            state = dataclasses.replace(
                state, immediate=(*state.immediate, f"{outage.gs} down"), retry_at=None
            )
            notes.append(f"{outage.gs} down")
        for retask in (r for r in scenario.retasks if r.t_s == t):
            state = dataclasses.replace(
                state, immediate=(*state.immediate, f"{retask.app} re-tasked"), retry_at=None
            )
            notes.append(f"{retask.app} re-tasked")
        instance = instance_at(scenario, t, fleet)
        current = with_applications_at(active, instance)
        report = verify(instance, current, target=0.0)
        affected: set[str] = set()
        if change is not None:
            affected = change.affected if t < change.quiet_until_s - 1e-9 else set()
            if t >= change.quiet_until_s - 1e-9:
                change = None
        if change is None:
            observed = Observation(
                t, instance, current, report, batteries.shares(), batteries.spares
            )
            decision = decide(state, observed, params)
            state = decision.state
            if decision.configuration is not None:
                change, event = _adopt(run, decision, current, instance, t, params.reassociation_s)
                batteries.adopt(decision)
                affected = change.affected
                if change.ends_s <= t:  # a yaw-only repair: in place at once
                    active, active_id, change.switched = change.new, change.new_id, True
                for moment in (change.ends_s, change.quiet_until_s):
                    if t < moment <= scenario.duration_s:
                        heapq.heappush(queue, (moment, len(seen) + len(queue)))
                notes.append(f"{event.action}: {event.note}")
            elif decision.action == "keep":
                notes.append(f"{decision.trigger}: {decision.note}")
                run.events.append(_event(decision, t, active_id, current))
        aloft = len(active.relays)
        if change is not None and not change.switched:
            aloft = change.relays_aloft  # launched and returning relays are in the air too
        run.samples.append(_sample(t, report, affected, aloft, active_id, "; ".join(notes)))
        if progress is not None:
            progress(t)
    return run


@dataclass
class _Batteries:
    """Each relay's battery (minutes of hover left, by its id in the active configuration).

    Empty without battery facts. Relays launched from the depot start full; a relay's battery
    drains by ``hover_drain_per_min`` per minute aloft and ``flight_drain_per_m`` per metre of a
    migration's horizontal leg; a relief replaces the tired relay's battery by a spare's.
    """

    battery: Battery | None
    left: dict[str, float]
    spares: int
    clock_s: float = 0.0

    @classmethod
    def of(cls, scenario: Scenario, configuration: Configuration) -> _Batteries:
        battery = scenario.battery
        if battery is None:
            return cls(None, {}, 0)
        full = {r.id: battery.capacity_min for r in configuration.relays}
        return cls(battery, full, battery.spares)

    def drain_to(self, t_s: float) -> None:
        """Hover drain from the last call to ``t_s``."""
        if self.battery is not None:
            minutes = (t_s - self.clock_s) / 60.0
            for uav in self.left:
                self.left[uav] -= minutes * self.battery.hover_drain_per_min
        self.clock_s = t_s

    def empty(self) -> list[str]:
        """Relays whose battery is spent: they must land (the replay counts them as lost)."""
        return sorted(uav for uav, left in self.left.items() if left <= 0.0)

    def shares(self) -> dict[str, float]:
        """Each relay's battery as a share of a full one."""
        if self.battery is None:
            return {}
        return {uav: max(0.0, left) / self.battery.capacity_min for uav, left in self.left.items()}

    def adopt(self, decision: Decision) -> None:
        """Carry the batteries over a migration or a relief (renamed, launched, relieved)."""
        if self.battery is None or decision.plan is None:
            return
        flown = {}
        for move in decision.plan.moves.relay_moves:
            if move.to_id is None:
                continue  # flying home
            if move.from_id is None:  # from the depot: a full battery
                left = self.battery.capacity_min
                if decision.action == "relief":
                    self.spares -= 1
            else:
                left = self.left.get(move.from_id, self.battery.capacity_min)
            flown[move.to_id] = left - move.length * self.battery.flight_drain_per_m
        self.left = flown


def _sample(t, report: VerificationReport, affected, aloft, active: int, event: str) -> Sample:
    throughput = {s.id: (0.0 if s.id in affected else s.throughput) for s in report.sessions}
    demand = {s.id: s.demand for s in report.sessions}
    return Sample(t, throughput, demand, aloft, active, event)


def _event(decision: Decision, t: float, configuration: int, current: Configuration) -> Event:
    return Event(
        t,
        decision.trigger or "",
        decision.action,
        decision.note,
        configuration,
        len(current.relays),
        len(current.relays),
    )


def _adopt(run: Replay, decision: Decision, current, instance, t: float, reassociation: float):
    """Start the change a decision asks for; record its configuration, plan and event."""
    new, report = decision.configuration, decision.report
    assert new is not None and report is not None  # the caller checked
    record = {"time_s": t, "action": decision.action, "trigger": decision.trigger}
    repairs = ("yaw repair", "chain repair", "relief")
    label = decision.action if decision.action in repairs else run.method
    # a GS whose uplink is down has an infinite utilization: null in the files
    metrics = json_safe(report.metrics())
    run.solutions.append(Solution(instance.name, new, label, 0.0, record, metrics))
    new_id = len(run.solutions) - 1
    plan = decision.plan
    if plan is None:  # a yaw-only repair: nothing moves, the turned links re-associate
        affected = yaw_outage(current, new)
        ends, aloft = t, len(new.relays)
        makespan = separation = None
        layers: tuple[int, ...] = ()
    else:
        affected = migration_outage(current, new, plan)
        ends = t + plan.makespan
        aloft = len(plan.moves.relay_moves)
        makespan, separation = plan.makespan, plan.safety.min_separation
        layers = tuple(plan.layers_used)
        run.plans.append((new_id, plan))
    event = Event(
        t,
        decision.trigger or "",
        decision.action,
        decision.note,
        new_id,
        len(current.relays),
        len(new.relays),
        makespan,
        separation,
        layers,
    )
    run.events.append(event)
    renamed: dict[str, str | None] = {}
    if plan is not None:
        renamed = {m.from_id: m.to_id for m in plan.moves.relay_moves if m.from_id is not None}
    change = _Change(new, new_id, ends, ends + reassociation, affected, aloft, renamed)
    return change, event
