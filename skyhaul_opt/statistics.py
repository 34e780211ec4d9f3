"""Typed views of a run's statistics, one class per method family.

A solver returns its statistics as a mapping (written as such into solution files); each
registered method names the class here that reads the fields its family records, so that a
Python user gets ``result.statistics.bound`` rather than ``statistics["bound"]``. Every class
keeps the whole mapping as ``record``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any, TypeVar

S = TypeVar("S", bound="Statistics")


@dataclass(frozen=True)
class Statistics:
    """What every run records.

    Attributes
    ----------
    seconds
        Wall time of the solve, verification excluded (``solve_seconds`` in the file).
    record
        Every statistic, as written into the solution file.
    """

    seconds: float | None = None
    record: Mapping[str, Any] = field(default_factory=dict, repr=False)

    @classmethod
    def from_record(cls: type[S], record: Mapping[str, Any]) -> S:
        """The typed view of a statistics mapping (missing fields are ``None``)."""
        names = {f.name for f in fields(cls)} - {"seconds", "record"}
        values = {name: record.get(name) for name in names}
        return cls(seconds=record.get("solve_seconds"), record=dict(record), **values)


@dataclass(frozen=True)
class BaselineStatistics(Statistics):
    """MaxCap, Steiner-MST and MinDrone: nothing beyond the common fields."""


@dataclass(frozen=True)
class RadialStatistics(Statistics):
    """Two-step and Air-Part (the radial step, then for two-step the angular contraction).

    Attributes
    ----------
    radial_relays
        Relays after the radial step.
    gs_yaw_candidates
        GS yaws the radial step tried.
    contractions
        Relay pairs merged by the angular step (two-step; ``None`` for Air-Part).
    """

    radial_relays: int | None = None
    gs_yaw_candidates: int | None = None
    contractions: int | None = None


@dataclass(frozen=True)
class SearchStatistics(Statistics):
    """``lns``: its seeds and the moves it accepted.

    Attributes
    ----------
    two_step_relays, air_part_relays
        Relays of the two seeds (Air-Part's only when it ran).
    seed
        The seed whose improved configuration was kept.
    rounds
        Rounds of moves.
    rechained, trunks, removed, relocated, merged, large_moves
        Accepted moves per kind.
    trials
        Configurations the verifier judged.
    """

    two_step_relays: int | None = None
    air_part_relays: int | None = None
    seed: str | None = None
    rounds: int | None = None
    rechained: int | None = None
    trunks: int | None = None
    removed: int | None = None
    relocated: int | None = None
    merged: int | None = None
    large_moves: int | None = None
    trials: int | None = None


@dataclass(frozen=True)
class MilpStatistics(Statistics):
    """The MILP and the grid Steiner bound.

    Attributes
    ----------
    status
        The solver's status (``optimal``, ``time_limit``, ...), on the grid.
    proven_optimal
        Whether the result is proven optimal on its grid.
    objective, bound, gap
        The incumbent's objective, the dual bound and the relative gap.
    nodes
        Branch-and-bound nodes.
    tables_seconds, build_seconds, handoff_seconds, milp_seconds
        Building the tables, building the model, handing it to the solver, solving.
    grid
        The discretization (its parameters and sizes).
    """

    status: str | None = None
    proven_optimal: bool | None = None
    objective: float | None = None
    bound: float | None = None
    gap: float | None = None
    nodes: int | None = None
    tables_seconds: float | None = None
    build_seconds: float | None = None
    handoff_seconds: float | None = None
    milp_seconds: float | None = None
    grid: Mapping[str, Any] | None = None
