"""The parameters of the heuristics and baselines, one frozen class per method.

Each field declares its default, unit, range and ``skyhaul solve`` flag
(:func:`skyhaul_opt.params.parameter`); :mod:`skyhaul_opt.methods` binds each class to its
method, and the command line generates the method's flags from it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from skyhaul_opt import limits
from skyhaul_opt.params import Params, parameter

MAX_RELAYS = 10_000
MAX_SECONDS = 7 * 24 * 3600.0  # a week


def budget() -> Any:
    """The ``budget`` field: maximize ``lambda`` with at most this many relays."""
    return parameter(
        None,
        help="maximize lambda with at most this many relays instead of minimizing relays at"
        " the target",
        minimum=0,
        maximum=MAX_RELAYS,
        integer=True,
    )


def yaw_step_deg() -> Any:
    """The ``yaw_step_deg`` field: the uniform part of the GS yaw search."""
    return parameter(
        1.0,
        help="spacing of the uniform part of the GS yaw search, in (0, 360] (the alignments and"
        " the midpoints between sector changes are always tried too)",
        unit="deg",
        flag="--yaw-step",
        above=0.0,
        maximum=360.0,
    )


INIT_DEPLOY_SOLVERS = ("multiplier", "convex")
GS_STOPS = ("demands", "utility")


def init_deploy() -> Any:
    """The ``init_deploy`` field: which solver sizes the hops of a sector's chains."""
    return parameter(
        "multiplier",
        help="Init_Deploy's relaxation solver: multiplier (the exact 1-D multiplier search,"
        " fast) or convex (the same convex program in cvxpy + Clarabel, the reference; slower)",
        choices=INIT_DEPLOY_SOLVERS,
    )


def time_limit(default: float | None, what: str) -> Any:
    """The ``time_limit`` field of a method that searches."""
    return parameter(
        default,
        help=f"time limit, > 0 and at most a week: {what}",
        unit="s",
        above=0.0,
        maximum=MAX_SECONDS,
    )


def refine() -> Any:
    """The angular step's refined contraction points (two-step and two-step-assign)."""
    return parameter(
        True,
        help="contract also at refined points between the paper's candidate points",
        negated=True,
        flag_help="contract only at the paper's candidate points",
    )


SEARCH_STOPS = "stop the search then and return the best verified configuration found"


@dataclass(frozen=True)
class TwoStepParams(Params):
    """Parameters of ``two-step`` (SkyHaul's Alg. 1: radial step, then angular contraction)."""

    budget: int | None = budget()
    yaw_step_deg: float = yaw_step_deg()
    init_deploy: str = init_deploy()
    refine: bool = refine()
    gs_stop: str = parameter(
        "demands",
        help="several GSs: add candidate GSs until the demands are met (demands, the paper's"
        " rule) or while the marginal utility rises (utility)",
        choices=GS_STOPS,
    )
    time_limit: float | None = time_limit(None, SEARCH_STOPS)


def gs_cost() -> Any:
    """What using a candidate ground station costs, in relays (multi-GS instances)."""
    return parameter(
        0.0,
        help="what using a candidate ground station costs, in relays (0: only relays count)",
        unit="relays",
        minimum=0.0,
        maximum=float(limits.MAX_FLEET),
    )


@dataclass(frozen=True)
class TwoStepAssignParams(Params):
    """Parameters of ``two-step-assign`` (several GSs: each application to one, two-step per GS)."""

    yaw_step_deg: float = yaw_step_deg()
    init_deploy: str = init_deploy()
    refine: bool = refine()
    gs_cost: float = gs_cost()
    time_limit: float | None = time_limit(None, "try no further candidate ground station")


@dataclass(frozen=True)
class AirPartParams(Params):
    """Parameters of ``air-part`` (the radial step alone, the paper's Air-Part baseline)."""

    budget: int | None = budget()
    yaw_step_deg: float = yaw_step_deg()
    init_deploy: str = init_deploy()
    time_limit: float | None = time_limit(None, SEARCH_STOPS)


@dataclass(frozen=True)
class MaxCapParams(Params):
    """Parameters of ``maxcap`` (one chain per session sized in isolation)."""

    yaw_step_deg: float = yaw_step_deg()
    init_deploy: str = init_deploy()
    time_limit: float | None = time_limit(None, SEARCH_STOPS)


@dataclass(frozen=True)
class LnsParams(Params):
    """Parameters of ``lns`` (two-step and Air-Part improved by verified moves)."""

    time_limit: float | None = time_limit(
        25.0,
        "counted from the start; the seeds (two-step, then Air-Part while time is left) always"
        " finish, then the search returns the best verified configuration found",
    )


@dataclass(frozen=True)
class SteinerMstParams(Params):
    """Parameters of ``steiner-mst`` (a spanning tree with relays on long edges)."""

    max_hop_m: float | None = parameter(
        None,
        help="longest link of the tree (default: the aligned range at the threshold)",
        unit="m",
        flag="--max-hop",
        above=0.0,
        maximum=limits.MAX_COORDINATE_M,
    )


@dataclass(frozen=True)
class MinDroneParams(Params):
    """``min-drone`` has no parameters (no relays; the GS yaw that maximizes ``lambda``)."""
