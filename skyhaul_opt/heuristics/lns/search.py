"""``lns``: two-step's configuration, improved by verified moves until none helps (anytime).

From two-step's configuration (and from Air-Part's, keeping the better result), rounds of
moves run until a round changes nothing or the time limit passes:

1. re-chain every application behind its last shared node with hops sized to its radios
   (:func:`.moves.rechain`);
2. remove each relay in turn (:func:`.moves.remove_relay`), farthest from the GS first;
3. merge any two relays (the contraction of the angular step on every pair, not only pairs
   that carry different sessions).

A trial is kept only when the verifier accepts it at the target and it has fewer relays, so
the search holds a verified configuration at every step and stops with the best one; every
move's trials are bounded (a few per application, two per relay, one contraction scan per
round), and ``progress`` gets the incumbent every few seconds.

This goes beyond the paper's model: two-step keeps uniform hops per chain (the paper's
Init_Deploy), while a chain here has a short first hop where its first radio is shared and
long hops where the radios are its own (DESIGN's capacity model is unchanged).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np

from skyhaul_opt.configuration.model import Configuration, SolverOutput
from skyhaul_opt.errors import TargetNotMetError
from skyhaul_opt.heuristics.clock import STOPPED, RunClock
from skyhaul_opt.heuristics.contraction import Contractor
from skyhaul_opt.heuristics.lns.moves import rechain, remove_relay
from skyhaul_opt.heuristics.working import Working
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.verifier import verify
from skyhaul_opt.workload import DEFAULT_LIMITS, WorkLimits

#: Default time limit of the whole run (seconds), seeds included.
DEFAULT_TIME_LIMIT_S = 20.0


@dataclass
class SearchStats:
    """What the local search did (accepted moves per kind)."""

    rounds: int = 0
    rechained: int = 0
    removed: int = 0
    merged: int = 0
    trials: int = 0
    stopped: bool = False
    history: list[int] = field(default_factory=list)  # relays after each round


class LocalSearch:
    """The rounds of moves on one configuration (see the module)."""

    def __init__(
        self,
        instance: Instance,
        target: float,
        clock: RunClock,
        on_accept: Callable[[str, Configuration], None] | None = None,
    ) -> None:
        self.instance = instance
        self.target = target
        self.clock = clock
        self.stats = SearchStats()
        self.on_accept = on_accept  # called with the move's name and each accepted configuration

    def _accepted(self, move: str, working: Working) -> Working:
        if self.on_accept is not None:
            self.on_accept(move, working.configuration())
        return working

    def _accepts(self, trial: Working, incumbent: Working) -> bool:
        self.stats.trials += 1
        if len(trial.relays) >= len(incumbent.relays):
            return False
        report = verify(self.instance, trial.configuration(), target=self.target, fairness=False)
        return report.feasible

    def _first_accepted(self, trials: Iterable[Working], incumbent: Working) -> Working | None:
        for trial in trials:
            if self._accepts(trial, incumbent):
                return trial
        return None

    def _out_of_time(self, working: Working) -> bool:
        if self.clock.expired():
            self.stats.stopped = True
            return True
        if self.clock.due():
            self.clock.report(
                f"lns: round {self.stats.rounds + 1}, incumbent {len(working.relays)} relays"
            )
        return False

    def run(self, working: Working) -> Working:
        """Rounds of moves until one changes nothing (or the clock's time limit)."""
        while not self.stats.stopped:
            before = len(working.relays)
            working = self._round(working)
            self.stats.rounds += 1
            self.stats.history.append(len(working.relays))
            if len(working.relays) == before:
                break
        return working

    def _round(self, working: Working) -> Working:
        for app in [a.id for a in self.instance.applications]:
            if self._out_of_time(working):
                return working
            found = self._first_accepted(rechain(working, app, self.target), working)
            if found is not None:
                working = self._accepted("rechain", found)
                self.stats.rechained += 1
        order = sorted(working.relays, key=lambda r: -float(np.hypot(*working.position[r])))
        for relay in order:
            if relay not in working.relays:
                continue
            if self._out_of_time(working):
                return working
            found = self._first_accepted(remove_relay(working, relay), working)
            if found is not None:
                working = self._accepted("remove", found)
                self.stats.removed += 1
        if self._out_of_time(working):
            return working
        sector = {a.id: 0 for a in self.instance.applications}
        contractor = Contractor(working, self.target, sector, clock=self.clock, any_pair=True)
        contractor.run([{0}])
        self.stats.merged += contractor.stats.contractions
        self.stats.stopped = self.stats.stopped or contractor.stats.stopped
        if contractor.stats.contractions:
            return self._accepted("merge", contractor.working)
        return contractor.working


def improve(
    instance: Instance,
    configuration: Configuration,
    target: float,
    clock: RunClock | None = None,
    on_accept: Callable[[str, Configuration], None] | None = None,
) -> tuple[Configuration, SearchStats]:
    """The local search from one verified configuration.

    Parameters
    ----------
    instance
        The instance.
    configuration
        A configuration the verifier accepts at ``target``.
    target
        The satisfaction every session keeps.
    clock
        Time limit and progress (``None``: no limit).
    on_accept
        Called with the move's name and every configuration the search accepts.

    Returns
    -------
    tuple
        The best configuration found and the statistics.
    """
    search = LocalSearch(instance, target, clock or RunClock(), on_accept)
    working = search.run(Working(instance, configuration))
    return working.configuration(), search.stats


def _seeds(instance, target, clock, limits, budget_share):
    """Two-step's and Air-Part's configurations at the target (those that reach it)."""
    from skyhaul_opt.heuristics.two_step import solve_two_step

    seeds, error = {}, None
    for name, contract in (("two-step", True), ("air-part", False)):
        left = None if clock.deadline is None else max(budget_share * _left(clock), 0.0)
        try:
            output = solve_two_step(
                instance, target, contract=contract, time_limit=left, limits=limits
            )
        except TargetNotMetError as exc:
            error = error or exc
            continue
        seeds[name] = output
    return seeds, error


def _left(clock: RunClock) -> float:
    return clock.time_limit - clock.elapsed()


def solve_lns(
    instance: Instance,
    target_lambda: float = 1.0,
    time_limit: float | None = DEFAULT_TIME_LIMIT_S,
    progress: Callable[[str], None] | None = None,
    limits: WorkLimits = DEFAULT_LIMITS,
) -> SolverOutput:
    """Two-step and Air-Part, each improved by the local search; the one with fewer relays.

    Parameters
    ----------
    instance
        The instance.
    target_lambda
        The satisfaction every session must reach.
    time_limit
        Seconds for the whole run (seeds included); at the limit the best verified
        configuration is returned. ``None``: until no move helps.
    progress
        Called with a short line every few seconds (``None``: silent).
    limits
        Work limits checked before any work (those of two-step).

    Returns
    -------
    SolverOutput
        The configuration, its parameters and statistics (the seeds' relays, accepted moves).

    Raises
    ------
    TargetNotMetError
        When two-step does not reach the target: the local search then improves its best
        configuration at the level it reached, which the error carries.
    NoSolutionError
        When two-step finds no configuration.
    """
    clock = RunClock(time_limit, progress)
    parameters = {"time_limit": time_limit}
    seeds, error = _seeds(instance, target_lambda, clock, limits, 0.5)
    level = target_lambda
    if not seeds:
        output = error.output
        level = float(output.statistics.get("reached_target", 0.0))
        seeds = {"two-step": output}
    best = None
    statistics: dict = {}
    for name, output in seeds.items():
        statistics[f"{name.replace('-', '_')}_relays"] = output.configuration.relay_count
        configuration, stats = improve(instance, output.configuration, level, clock)
        if best is None or configuration.relay_count < best[0].relay_count:
            best = (configuration, name, stats)
    configuration, seed, stats = best
    statistics.update(
        seed=seed,
        rounds=stats.rounds,
        rechained=stats.rechained,
        removed=stats.removed,
        merged=stats.merged,
        trials=stats.trials,
        relays_by_round=stats.history,
    )
    if clock.stopped:
        statistics["stopped"] = STOPPED
    output = SolverOutput(configuration, parameters, statistics)
    if level < target_lambda:
        statistics.update(target_met=False, reached_target=level)
        raise TargetNotMetError(str(error), output)
    return output
