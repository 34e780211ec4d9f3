"""How much work a method is about to do, estimated before it builds anything, and the limits.

Every estimate is cheap (closed form, or one pass over the applications) and computed in
floating point, so that an application 1e308 m away gives a finite (or infinite) estimate
instead of a loop or a huge integer. A run whose estimate exceeds its limit is refused with
one line (:class:`WorkLimitError`, exit 2) naming the estimate, the limit and the option that
raises it. The default limits (:class:`WorkLimits`) keep a run within minutes and a few GiB
(an application 1e5 m away, estimate ~320, ~580 relays placed, takes two-step ~13 s on one
core; at 3e5 m, estimate ~960, air-part took 23 s and two-step over 4 minutes, and
milp-steiner's grid of 144,000 points took 2 minutes):

========================  =========  ==========================================================
option                    default    what it bounds
========================  =========  ==========================================================
``max_estimated_relays``  500        relays a chain method must place: the sum over sessions of
                                     the hops their chains need at least (two-step, air-part,
                                     maxcap), or along the farthest tree path (steiner-mst)
``max_yaw_candidates``    100000     GS yaws the radial step (and maxcap's search) may try
``max_grid_points``       100000     candidate points the MILP grid generator creates (before
                                     the corridor filter)
``max_table_mib``         1024       peak memory (MiB) of the grid filter and of the MILP's
                                     pair and yaw-combination tables (milp, milp-steiner)
========================  =========  ==========================================================

``relays.max_fleet`` is not a work limit: when the chain bound of :mod:`skyhaul_opt.bounds`
(a proven lower bound on every configuration's relays) exceeds the fleet, no configuration
exists and :func:`check_fleet` raises :class:`~skyhaul_opt.errors.InfeasibleInstanceError`
(exit 3, like any other instance no configuration can serve).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from skyhaul_opt.errors import InfeasibleInstanceError, InputError
from skyhaul_opt.instance.model import Instance, RadioLayout

# Bytes per candidate point in the grid filter (points, the (P, K) segment projections).
GRID_BYTES_PER_POINT_APP = 48
# Bytes per node pair in the MILP tables' candidate-link arrays (indices, deltas, lengths).
TABLE_BYTES_PER_PAIR = 56
# Bytes per yaw combination of a link (link, yaw and radio ids at both ends, angles, capacity).
TABLE_BYTES_PER_COMBO = 96


class WorkLimitError(InputError):
    """A run whose estimated size exceeds a work limit (exit 2, one line)."""


@dataclass(frozen=True)
class WorkLimits:
    """The limits a run's estimates must meet (see the module docstring).

    Parameters
    ----------
    max_estimated_relays
        Relays a chain method must place at least.
    max_yaw_candidates
        GS yaws a radial yaw search may try.
    max_grid_points
        Candidate points the MILP grid generator creates.
    max_table_mib
        Peak memory of the MILP's grid filter and tables, MiB.
    """

    max_estimated_relays: float = 500
    max_yaw_candidates: float = 100_000
    max_grid_points: float = 100_000
    max_table_mib: float = 1024

    def __post_init__(self) -> None:
        for item in fields(self):
            value = getattr(self, item.name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
                raise InputError("<argument>", item.name, f"must be > 0, got {value}")

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The option names (keyword arguments of :func:`skyhaul_opt.solve`)."""
        return tuple(item.name for item in fields(cls))

    @classmethod
    def pop_from(cls, options: dict[str, Any]) -> WorkLimits:
        """The limits given in a method-options dict (removed from it); defaults otherwise."""
        given = {n: options.pop(n) for n in cls.names() if options.get(n) is not None}
        for n in cls.names():
            options.pop(n, None)
        return cls(**given)


DEFAULT_LIMITS = WorkLimits()


def show(value: float) -> str:
    """A number for a one-line message: never hundreds of digits."""
    if not math.isfinite(value):
        return "unbounded"
    if abs(value) < 1e7 and value == round(value):
        return f"{value:.0f}"
    return f"{value:.3g}"


def _refuse(instance: Instance, method: str, what: str, estimate: float, limit: float, option):
    if estimate > limit:
        raise WorkLimitError(
            instance.source,
            "",
            f"{method}: {what} is {show(estimate)}, more than the limit of {show(limit)};"
            f" raise it with {option}",
        )


def farthest(instance: Instance) -> float:
    """Distance of the farthest application from the GS, m."""
    return max(a.radius for a in instance.applications)


def chain_relays_estimate(instance: Instance, target: float, turn: float = 0.0) -> float:
    """Relays one chain per session needs at least: ``sum_k ceil(r_k / hop_k) - 1``.

    ``hop_k`` is the aligned range at the session's demand times ``target`` (at least the
    threshold), shortened along the ray by ``cos(turn)`` for zig-zag chains. This is the
    radial step's relay count before any sharing (air-part and maxcap never share).

    Returns
    -------
    float
        The estimate; sessions without any aligned range are left out (the method itself
        reports them).
    """
    total = 0.0
    along = max(math.cos(turn), 1e-3)
    for app in instance.applications:
        reach = float(instance.profile.max_range(target * instance.app_load(app.id)))
        if not (math.isfinite(reach) and reach > 0):
            continue
        total += max(0.0, math.ceil(min(app.radius / (reach * along), 1e300) - 1e-9) - 1.0)
    return total


def yaw_candidates_estimate(instance: Instance, yaw_step_deg: float) -> float:
    """GS yaws of the radial step's search (:func:`~.heuristics.radial.yaw_candidates`)."""
    layout = instance.ground_station
    if layout.unlimited:
        return 1.0
    special = 6.0 * len(instance.applications) * len(layout.offsets_array)
    if yaw_step_deg <= 0:
        return special
    return special + math.degrees(layout.period) / yaw_step_deg


def check_chain_method(
    instance: Instance,
    method: str,
    target: float,
    yaw_step_deg: float,
    turn: float,
    limits: WorkLimits = DEFAULT_LIMITS,
) -> None:
    """Refuse a radial-step run (two-step, air-part, maxcap) whose estimates exceed the limits.

    Raises
    ------
    WorkLimitError
        Naming the estimate, the limit and the option that raises it.
    """
    relays = chain_relays_estimate(instance, max(target, 0.0), turn)
    what = f"the chain bound (farthest application {show(farthest(instance))} m)"
    _refuse(instance, method, what, relays, limits.max_estimated_relays, "max_estimated_relays")
    yaws = yaw_candidates_estimate(instance, yaw_step_deg)
    what = f"the number of GS yaw candidates (yaw step {yaw_step_deg:g} deg)"
    _refuse(instance, method, what, yaws, limits.max_yaw_candidates, "max_yaw_candidates")


def check_tree_method(
    instance: Instance, method: str, max_hop_m: float, limits: WorkLimits = DEFAULT_LIMITS
) -> None:
    """Refuse a Steiner-MST run whose farthest application needs too many relays."""
    relays = max(0.0, math.ceil(min(farthest(instance) / max_hop_m, 1e300) - 1e-9) - 1.0)
    what = f"the relays to the farthest application ({show(farthest(instance))} m)"
    _refuse(instance, method, what, relays, limits.max_estimated_relays, "max_estimated_relays")


def grid_points_estimate(instance: Instance, grid: Any) -> float:
    """Candidate points the grid generator creates before filtering (float, no allocation).

    Parameters
    ----------
    grid
        :class:`~skyhaul_opt.formulations.grid.GridParameters`.
    """
    count = 0.0
    for site in instance.sites:  # one grid around every GS site (one site: the origin)
        gaps = [
            math.hypot(a.x - site.x, a.y - site.y) if instance.multi_gs else a.radius
            for a in instance.applications
        ]
        radius = max(gaps) + grid.ring_step_m
        if grid.kind == "polar":
            count += (radius / grid.ring_step_m) * (360.0 / grid.angle_step_deg)
        else:
            count += (2.0 * radius / grid.square_step_m + 1.0) ** 2
        if grid.segment_step_m > 0:
            count += sum(gaps) / grid.segment_step_m
    return count


def check_grid(
    instance: Instance, method: str, grid: Any, limits: WorkLimits = DEFAULT_LIMITS
) -> None:
    """Refuse a grid too large to generate and filter (before any array is allocated)."""
    points = grid_points_estimate(instance, grid)
    what = "the number of grid points"
    _refuse(instance, method, what, points, limits.max_grid_points, "max_grid_points")
    mib = points * len(instance.applications) * GRID_BYTES_PER_POINT_APP / 2**20
    what = "the grid filter's memory (MiB)"
    _refuse(instance, method, what, mib, limits.max_table_mib, "max_table_mib")


def _yaws(layout: RadioLayout, count: int) -> int:
    return 1 if layout.unlimited else count


def table_mib_estimate(instance: Instance, sites: np.ndarray, site_yaws: int, gs_yaws: int):
    """Peak memory (MiB) of the MILP tables for these sites: node pairs and yaw combinations.

    The candidate-link step holds every node pair; the combos are, per link within the aligned
    range at the threshold, the product of the yaw counts at its ends (every pair counted as a
    site-site link: an upper bound).
    """
    nodes = len(sites) + len(instance.applications) + len(instance.sites)
    pairs = nodes * (nodes - 1) / 2.0
    reach = float(instance.profile.max_range(instance.profile.threshold))
    links = _links_within(instance, sites, reach)
    combos = links * float(max(site_yaws, gs_yaws)) ** 2
    return (pairs * TABLE_BYTES_PER_PAIR + combos * TABLE_BYTES_PER_COMBO) / 2**20


def _links_within(instance: Instance, sites: np.ndarray, reach: float) -> float:
    """Node pairs closer than ``reach`` (a k-d tree count: no pair array is built)."""
    from scipy.spatial import cKDTree

    stations = [[s.x, s.y] for s in instance.sites]
    points = np.vstack([stations, instance.app_positions, np.asarray(sites).reshape(-1, 2)])
    if not math.isfinite(reach):
        return len(points) * (len(points) - 1) / 2.0
    tree = cKDTree(points)
    return (float(tree.count_neighbors(tree, reach)) - len(points)) / 2.0


def check_tables(
    instance: Instance,
    method: str,
    sites: np.ndarray,
    site_yaws: int,
    gs_yaws: int,
    limits: WorkLimits = DEFAULT_LIMITS,
) -> None:
    """Refuse MILP tables too large for memory (after the grid, before the tables)."""
    mib = table_mib_estimate(instance, sites, site_yaws, gs_yaws)
    what = f"the MILP tables' memory (MiB, {len(sites)} sites)"
    _refuse(instance, method, what, mib, limits.max_table_mib, "max_table_mib")


def check_fleet(instance: Instance, target: float) -> None:
    """Refuse an instance whose chain bound exceeds ``relays.max_fleet`` (exit 3).

    The bound is taken at ``target`` (demands below the threshold need the threshold): every
    configuration reaching the target has at least that many relays.

    Raises
    ------
    InfeasibleInstanceError
        ``<file>: relays.max_fleet: ...`` naming the bound and the fleet.
    """
    fleet = instance.max_relays
    if fleet is None:
        return
    bound = chain_lower_bound_at(instance, target)
    if bound is not None and bound > fleet:
        raise InfeasibleInstanceError(
            f"{instance.source}: relays.max_fleet: no configuration within the fleet: every"
            f" configuration needs at least {show(bound)} relays (the chain bound), the fleet"
            f" has {fleet}"
        )


def chain_lower_bound_at(instance: Instance, target: float) -> float | None:
    """The chain bound of :mod:`skyhaul_opt.bounds` with demands scaled by ``target``.

    ``max_k ceil(r_k / max_range(target T_k)) - 1`` over sessions, in floating point;
    ``None`` when some session has no aligned range (the feasibility check reports it).
    """
    best = 0.0
    for session in instance.sessions:
        reach = float(instance.profile.max_range(target * session.demand))
        if not (math.isfinite(reach) and reach > 0):
            return None
        radius = instance.gs_distance(session.app)  # every route ends at some GS
        best = max(best, math.ceil(min(radius / reach, 1e300) - 1e-9) - 1.0)
    return best
