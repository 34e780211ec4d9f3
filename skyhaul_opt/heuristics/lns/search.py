"""``lns``: two-step's configuration, improved by verified moves until none helps (anytime).

From two-step's configuration (and then, while time is left, from Air-Part's, keeping the
better result), rounds of moves run until a round changes nothing or the time limit passes:

1. re-chain every application behind its last shared node with hops sized to its radios
   (:func:`.moves.rechain`);
2. give two applications a shared trunk (:func:`.trunks.trunk_trials`), while one helps;
3. remove each relay in turn (:func:`.moves.remove_relay`), farthest from the GS first;
4. merge any two relays (the contraction of the angular step on every pair, not only pairs
   that carry different sessions);
5. only when 1-4 changed nothing: remove each relay again, its relay neighbours relocated
   (continuous, :func:`.relocate.remove_and_relocate`), the costliest move.

When the rounds change nothing, the large moves (if given) run on the best configuration of
both seeds: each returns a verified configuration with fewer relays or ``None``, and after one
that helps the rounds run again. The command line's ``lns`` gives the MILP window move
(:mod:`skyhaul_opt.formulations.milp_window`: a fine local grid in a window, everything else
fixed, the restricted DCR MILP seeded with the incumbent); it is passed in, not imported, so
that the heuristics do not depend on the MILP.

A trial is kept only when the verifier accepts it at the target and it has fewer relays, so
the search holds a verified configuration at every step and stops with the best one (below the
target, "the target" is the level two-step reached); every move's trials are bounded (a few
per application, two per relay, contraction passes until no pair merges: each pass that merges
removes a relay), and ``progress`` gets the incumbent every few seconds.

This goes beyond the paper's model: two-step keeps uniform hops per chain (the paper's
Init_Deploy), while a chain here has a short first hop where its first radio is shared and
long hops where the radios are its own (DESIGN's capacity model is unchanged).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Protocol, cast

import numpy as np

from skyhaul_opt.configuration.model import Configuration, SolverOutput
from skyhaul_opt.errors import NoSolutionError, SkyhaulError, TargetNotMetError
from skyhaul_opt.heuristics.clock import STOPPED, RunClock
from skyhaul_opt.heuristics.contraction import Contractor
from skyhaul_opt.heuristics.lns.moves import rechain, remove_relay
from skyhaul_opt.heuristics.lns.relocate import remove_and_relocate
from skyhaul_opt.heuristics.lns.trunks import trunk_trials
from skyhaul_opt.heuristics.two_step import solve_two_step
from skyhaul_opt.heuristics.working import Working
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.verifier import verify
from skyhaul_opt.workload import DEFAULT_LIMITS, WorkLimits

#: Default time limit of the run (seconds): the search stops here, after the seeds (which run to
#: the end, as two-step's own limit is soft until its first configuration is verified).
DEFAULT_TIME_LIMIT_S = 25.0


class LargeMove(Protocol):
    """A move that re-solves part of a configuration: fewer relays, or ``None``.

    Its configuration must have one path per session; the search verifies it before keeping
    it. A move with a ``statistics()`` method has its record copied into the run's statistics.
    """

    def __call__(
        self, instance: Instance, incumbent: Configuration, target: float, clock: RunClock
    ) -> Configuration | None:
        """A verified configuration with fewer relays than ``incumbent``, or ``None``."""


@dataclass
class SearchStats:
    """What the local search did (accepted moves per kind)."""

    rounds: int = 0
    rechained: int = 0
    trunks: int = 0
    removed: int = 0
    relocated: int = 0
    merged: int = 0
    large: int = 0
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
            if self.clock.expired():
                self.stats.stopped = True
                return None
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
            if len(working.relays) == before:
                working = self._relocations(working)
            self.stats.rounds += 1
            self.stats.history.append(len(working.relays))
            if len(working.relays) == before:
                break
        return working

    def _relocations(self, working: Working) -> Working:
        """Removals repaired by relocating the neighbours: the costlier move, once stuck."""

        def trials(current: Working, relay: str) -> Iterable[Working]:
            return remove_and_relocate(current, relay, self.target)

        return self._each_relay(working, trials, "relocate", "relocated")

    def _each_relay(
        self,
        working: Working,
        trials: Callable[[Working, str], Iterable[Working]],
        move: str,
        counter: str,
    ) -> Working:
        """``trials`` on each relay in turn, farthest from the GS first; the first kept each."""
        order = sorted(working.relays, key=lambda r: -float(np.hypot(*working.position[r])))
        for relay in order:
            if relay not in working.relays:
                continue
            if self._out_of_time(working):
                return working
            found = self._first_accepted(trials(working, relay), working)
            if found is not None:
                working = self._accepted(move, found)
                setattr(self.stats, counter, getattr(self.stats, counter) + 1)
        return working

    def run_large(self, working: Working, moves: Sequence[LargeMove]) -> Working:
        """Large moves until none helps, each success followed by :meth:`run`."""
        while moves and not self._out_of_time(working):
            found = None
            for move in moves:
                candidate = move(self.instance, working.configuration(), self.target, self.clock)
                if candidate is not None:
                    trial = Working(self.instance, candidate)
                    if self._accepts(trial, working):
                        found = trial
                        break
                if self._out_of_time(working):
                    break
            if found is None:
                break
            working = self._accepted("large", found)
            self.stats.large += 1
            self.stats.history.append(len(working.relays))
            working = self.run(working)
        return working

    def _round(self, working: Working) -> Working:
        for app in [a.id for a in self.instance.applications]:
            if self._out_of_time(working):
                return working
            found = self._first_accepted(rechain(working, app, self.target), working)
            if found is not None:
                working = self._accepted("rechain", found)
                self.stats.rechained += 1
        while not self._out_of_time(working):
            found = self._first_accepted(trunk_trials(working, self.target), working)
            if found is None:
                break
            working = self._accepted("trunk", found)
            self.stats.trunks += 1
        working = self._each_relay(working, remove_relay, "remove", "removed")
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
    large_moves: Sequence[LargeMove] = (),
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
    large_moves
        Tried when the rounds change nothing (see the module); none by default.

    Returns
    -------
    tuple
        The best configuration found and the statistics.
    """
    search = LocalSearch(instance, target, clock or RunClock(), on_accept)
    working = search.run(Working(instance, configuration))
    working = search.run_large(working, large_moves)
    return working.configuration(), search.stats


def _two_step_seed(
    instance: Instance,
    target: float,
    progress: Callable[[str], None] | None,
    limits: WorkLimits,
) -> tuple[Configuration, float, TargetNotMetError | None]:
    """Two-step's configuration (run to the end), the level it reaches, and its error.

    Below the target it is two-step's best configuration at the highest level it reaches.
    """
    try:
        output = solve_two_step(instance, target, progress=progress, limits=limits)
    except TargetNotMetError as error:
        if error.output is None:
            raise NoSolutionError(_as_lns(error)) from None
        level = float(error.output.statistics.get("reached_target", 0.0))
        return error.output.configuration, level, error
    except NoSolutionError as error:
        raise NoSolutionError(_as_lns(error)) from None
    return output.configuration, target, None


def _as_lns(error: Exception) -> str:
    """The seed's message, naming the method the user ran."""
    return str(error).replace("two-step:", "lns (two-step seed):", 1)


def _air_part_seed(instance, level, time_left, limits) -> Configuration | None:
    """Air-Part's configuration at ``level`` (``None`` if it has none: two-step's stands)."""
    try:
        output = solve_two_step(
            instance, level, contract=False, time_limit=time_left, limits=limits
        )
    except SkyhaulError:
        return None
    return output.configuration


def solve_lns(
    instance: Instance,
    target_lambda: float = 1.0,
    time_limit: float | None = DEFAULT_TIME_LIMIT_S,
    progress: Callable[[str], None] | None = None,
    limits: WorkLimits = DEFAULT_LIMITS,
    large_moves: Sequence[LargeMove] = (),
) -> SolverOutput:
    """Two-step and Air-Part, each improved by the local search; the one with fewer relays.

    Parameters
    ----------
    instance
        The instance.
    target_lambda
        The satisfaction every session must reach.
    time_limit
        Seconds from the start; at the limit the search returns the best verified
        configuration so far. Two-step's seed is computed to the end first (so lns never
        returns more relays than two-step); Air-Part's seed and its search only run while
        time is left. ``None``: until no move helps.
    progress
        Called with a short line every few seconds (``None``: silent).
    limits
        Work limits checked before any work (those of two-step).
    large_moves
        Run on the better of the two results while time is left (see the module); the
        registered method ``lns`` passes the MILP window move.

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
    seed, level, error = _two_step_seed(instance, target_lambda, progress, limits)
    statistics: dict = {"two_step_relays": seed.relay_count}
    configuration, stats = improve(instance, seed, level, clock)
    best = (configuration, "two-step", stats)
    # Air-Part reaches the target exactly where two-step does (the same radial step)
    if error is None and not clock.expired():
        # the clock has a deadline exactly when it has a time limit
        left = (
            None if clock.deadline is None else max(cast(float, time_limit) - clock.elapsed(), 0.0)
        )
        air_part = _air_part_seed(instance, level, left, limits)
        if air_part is not None:
            statistics["air_part_relays"] = air_part.relay_count
            configuration, stats = improve(instance, air_part, level, clock)
            if configuration.relay_count < best[0].relay_count:
                best = (configuration, "air-part", stats)
    configuration, seed_name, stats = best
    if large_moves and not clock.expired():
        search = LocalSearch(instance, level, clock)
        search.stats = stats  # the polish continues the winning seed's record
        polished = search.run_large(Working(instance, configuration), large_moves)
        configuration = polished.configuration()
    statistics.update(
        seed=seed_name,
        rounds=stats.rounds,
        rechained=stats.rechained,
        trunks=stats.trunks,
        removed=stats.removed,
        relocated=stats.relocated,
        merged=stats.merged,
        large_moves=stats.large,
        trials=stats.trials,
        relays_by_round=stats.history,
    )
    for move in large_moves:
        if hasattr(move, "statistics"):
            statistics.update(move.statistics())
    if clock.stopped:
        statistics["stopped"] = STOPPED
    output = SolverOutput(configuration, parameters, statistics)
    if error is not None:
        statistics.update(target_met=False, reached_target=level)
        raise TargetNotMetError(_as_lns(error), output)
    return output
