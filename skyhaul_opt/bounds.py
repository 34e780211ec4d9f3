"""Bounds on the relay count and on lambda, and what each one is a bound for.

- :func:`chain_lower_bound`, ``max_k ceil(r_k / max_range(T_k)) - 1``: a **rigorous lower bound
  for the continuous problem**, ``r_k`` the distance to the nearest GS site. Every link of
  session ``k``'s route carries ``T_k`` for a time share of at most 1, so its capacity is at
  least ``T_k``, so it is no longer than the aligned range ``max_range(T_k)`` (no yaw gives
  more than the aligned capacity). A route from an application at distance ``r_k`` needs at
  least ``ceil(r_k / max_range(T_k))`` hops, hence one relay fewer; relays may be shared
  between sessions, so the bound is the maximum over sessions, not the sum.
- The grid Steiner optimum (:func:`skyhaul_opt.formulations.steiner.grid_steiner`): the fewest
  relays on the MILP's candidate sites that connect every application within its aligned range,
  capacities ignored. A lower bound for the DCR MILP **on the same grid** (every DCR solution on
  that grid is Steiner-feasible), **not** for the continuous problem: relays between grid
  points may need fewer.
- The Steiner-MST relay count (``--method steiner-mst``), which the paper calls its bound:
  **not a lower bound** for anything. It is the relay count of one feasible connectivity
  construction (an MST with relays inserted on long edges), so it bounds the connectivity-only
  problem from above; DCR can need more (capacities) or, with relays placed off the tree's
  edges, fewer.
- :func:`gs_capacity_bound`, an **upper bound on the max-min satisfaction** ``lambda``
  (rigorous for the continuous problem: no relays, positions, yaws or routes exceed it).
  Every session's traffic crosses exactly one link at the GS, and the verifier's radios are
  half-duplex: a radio's links share its time, each link busy ``load / capacity``, at most 1
  in all. No GS link is shorter than the safety distance (the verifier keeps every pair of
  UAVs that far apart, the GS and applications included), so none has more capacity than
  ``C*``, the profile's best over lengths at least the safety distance and every
  off-boresight angle a radio can have (the aligned capacity for the usual profiles, whose
  angular terms only lose). Hence ``lambda * total_demand <= M * C*`` for a GS with ``M``
  radios (none for an unlimited GS), and likewise ``lambda * load <= C*`` at each application's
  single radio. The bound may exceed 1 and usually does when the GS has "enough" radios by
  construction, so it proves a target unreachable only when the GS radios are too few or an
  application's load exceeds what one radio carries. It is **not** a per-sector bound: relay
  chains can bend into any sector of the GS, so a session need not enter the GS through the
  radio whose sector holds its bearing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from skyhaul_opt.capacity.profile import MAX_ANGLE_DEG, RadioProfile
from skyhaul_opt.instance.model import APP_RADIOS, Instance


def chain_lower_bound(instance: Instance) -> int | None:
    """``max_k ceil(r_k / max_range(T_k)) - 1``: no configuration has fewer relays.

    Parameters
    ----------
    instance
        The instance.

    Returns
    -------
    int or None
        The bound; ``None`` when some session has no aligned range at all (no configuration
        serves it).
    """
    bound = 0
    for session in instance.sessions:
        # every route ends at some GS
        relays = chain_relays(instance.profile, instance.gs_distance(session.app), session.demand)
        if relays is None:
            return None
        bound = max(bound, relays)
    return bound


def chain_relays(profile: RadioProfile, distance: float, load: float) -> int | None:
    """Relays a chain over ``distance`` needs at least when every hop carries ``load``.

    ``ceil(distance / max_range(load)) - 1`` (0 for one hop); ``None`` when no link carries
    ``load`` at all.
    """
    reach = float(profile.max_range(load))
    if not math.isfinite(reach) or reach <= 0:
        return None
    # a relative tolerance keeps r = n * reach (exactly n hops) from rounding up
    return max(1, math.ceil(distance / reach - 1e-9)) - 1


def best_link_capacity(profile: RadioProfile, min_distance: float, free_ends: int = 2) -> float:
    """The largest capacity of any link at least ``min_distance`` long.

    The supremum of :meth:`RadioProfile.capacity` over lengths ``D >= min_distance`` and
    off-boresight angles anywhere in ``[0, 180]`` deg at ``free_ends`` of the two ends (the
    others on boresight), computed exactly rather than on a grid. For a fixed ``D`` the best
    angle of a free end is in closed form (the angular term ``b u^2 + (c D + e) u`` is a
    quadratic in ``u``), so the raw surface is a piecewise quadratic in ``D`` with at most
    three pieces, each maximal at an end or at its vertex. Threshold and cap are monotone, so
    the supremum of the capacity is the clipped supremum of the raw value: the cap when the
    raw value grows without bound.

    Parameters
    ----------
    profile
        The capacity model.
    min_distance
        The shortest admissible link length (metres, >= 0).
    free_ends
        How many ends may be off boresight: 2, 1 (the other end has an aimed radio, as an
        unlimited GS does) or 0 (the aligned capacity).

    Returns
    -------
    float
        Mbps; 0 when no admissible link reaches the threshold.
    """
    a, b, c, d, e = profile.a, profile.b, profile.c, profile.d, profile.e
    top = MAX_ANGLE_DEG

    def best_angle(slope: float) -> float:
        # argmax of b u^2 + slope u over [0, top]
        if b < 0:
            return min(max(-slope / (2.0 * b), 0.0), top)
        return top if b * top * top + slope * top > 0 else 0.0

    def raw(dist: float) -> float:
        u = best_angle(c * dist + e)
        ends = (u if free_ends >= 1 else 0.0, u if free_ends >= 2 else 0.0)
        return float(profile.raw(dist, *ends))

    # the best angle changes regime where the slope c D + e crosses these levels
    levels = (0.0, -2.0 * b * top) if b < 0 else (-b * top,)
    breaks = [] if free_ends == 0 or c == 0 else [(t - e) / c for t in levels]
    points = sorted({min_distance, *(x for x in breaks if x > min_distance)})
    best = -math.inf
    for i, low in enumerate(points):
        high = points[i + 1] if i + 1 < len(points) else math.inf
        slope = c * (0.5 * (low + high) if math.isfinite(high) else low + 1.0) + e
        u = best_angle(slope)
        if free_ends == 0 or u == 0.0:
            quad, lin = a, d
        elif u == top:  # the angular term is linear in D: b top^2 + (c D + e) top
            quad, lin = a, d + free_ends * c * top
        else:  # interior: -(c D + e)^2 / (4 b)
            quad, lin = a - free_ends * c * c / (4.0 * b), d - free_ends * c * e / (2.0 * b)
        if not math.isfinite(high) and (quad > 0 or (quad == 0 and lin > 0)):
            return float(profile.cap)  # the raw value grows without bound
        candidates = [low] + ([high] if math.isfinite(high) else [])
        if quad < 0 and low < -lin / (2.0 * quad) < high:
            candidates.append(-lin / (2.0 * quad))
        best = max(best, *(raw(x) for x in candidates))
    return float(profile.clip(best))


@dataclass(frozen=True)
class RadioLimit:
    """Radios that some traffic must cross: ``lambda * load <= radios * capacity``.

    Attributes
    ----------
    name
        ``"gs radios"`` or ``"application <id>"``.
    radios
        How many radios share the load.
    capacity
        The best capacity any link of those radios can have (Mbps).
    load
        The demand that must cross them at ``lambda = 1`` (Mbps).
    """

    name: str
    radios: int
    capacity: float
    load: float

    @property
    def lam(self) -> float:
        """``radios * capacity / load``; infinite without load."""
        return self.radios * self.capacity / self.load if self.load > 0 else math.inf


@dataclass(frozen=True)
class GsCapacityBound:
    """An upper bound on ``lambda`` from the radio capacity at the GS and the applications.

    Attributes
    ----------
    lam
        The bound, the smallest ``lam`` of ``parts``; may exceed 1; ``math.inf`` when nothing
        limits.
    limit
        The name of the limiting part (``"gs radios"``, ``"application A3"``), ``"nothing"``
        when ``lam`` is infinite.
    gs_radios
        ``M``, the GS's radio count; ``None`` for an unlimited GS (no GS part then).
    best_first_hop
        ``C*``: the largest capacity any GS link can have (Mbps).
    total_demand
        The demand of all sessions (Mbps).
    parts
        Every limit, the GS's first (when its radios are limited), then one per application.
    """

    lam: float
    limit: str
    gs_radios: int | None
    best_first_hop: float
    total_demand: float
    parts: tuple[RadioLimit, ...]

    def describe(self) -> str:
        """One line for messages, e.g. ``lambda <= 0.93 (3 GS radios x 1000 Mbps ...)``."""
        part = next((p for p in self.parts if p.name == self.limit), None)
        if part is None or not math.isfinite(self.lam):
            return "lambda is not limited by radio capacity (unlimited GS radios, no load)"
        plural = "" if part.radios == 1 else "s"
        if part.name == "gs radios":
            what = (
                f"{part.radios} GS radio{plural} x {part.capacity:.6g} Mbps best first hop"
                f" / {part.load:.6g} Mbps total demand"
            )
        else:
            what = (
                f"{part.name}: {part.radios} radio{plural} x {part.capacity:.6g} Mbps best"
                f" link / {part.load:.6g} Mbps load"
            )
        return f"lambda <= {self.lam:.4g} ({what})"

    def proves_unreachable(self, target: float, tolerance: float = 1e-9) -> bool:
        """Whether no configuration reaches ``target``: ``lam < target - tolerance``.

        The default tolerance asks about the exact ``lambda``. The verifier accepts
        ``lambda >= target - Tolerances.lambda_abs``; pass that as ``tolerance`` to ask whether
        it can accept any configuration at ``target``.
        """
        return self.lam < target - tolerance


def _sites_limits(instance: Instance, total: float) -> list[RadioLimit]:
    """The GS parts of a multi-GS instance: all sites' radios together, all uplinks together.

    Every path ends at one GS, so the GS links of all sites carry the total demand between
    them (``lambda * total <= sum_s M_s C*``, no limit when a site is unlimited), and so do the
    uplinks (``lambda * total <= sum of uplink_mbps``, no limit when one is unlimited).
    """
    sites = instance.sites
    parts = []
    if all(s.radios.count is not None for s in sites):
        best = best_link_capacity(instance.profile, instance.flight.safety_distance, 2)
        radios = sum(s.radios.count or 0 for s in sites)
        parts.append(RadioLimit("gs radios (all sites)", radios, best, total))
    if all(s.uplink is not None for s in sites):
        uplinks = float(sum(s.uplink or 0.0 for s in sites))
        parts.append(RadioLimit("gs uplinks (all sites)", 1, uplinks, total))
    return parts


def gs_capacity_bound(instance: Instance) -> GsCapacityBound:
    """An upper bound on ``lambda`` that no configuration exceeds.

    What the verifier enforces, and why each part bounds every configuration it accepts:

    - Routes: a path runs from its session's source to its sink and passes only through
      relays, visiting no node twice. So each path has exactly one link at the GS and one at
      its application, and no other session's traffic crosses that application.
    - Radios: half-duplex; a radio time-shares all its links (both directions), its
      utilization is the sum of ``load / capacity`` over them, and
      ``lambda = min(1, 1 / max utilization)``. So every radio has
      ``lambda * sum(load / capacity) <= 1``, hence ``lambda * (its links' load) <= C`` when
      none of its links has more capacity than ``C``.
    - Lengths: every pair of UAVs (GS, relays, applications) is at least the safety distance
      apart, and instances place applications at least that far from the GS; so every link
      at the GS or an application is at least that long, whether it ends at a relay or at an
      application. Its capacity is at most :func:`best_link_capacity` over those lengths,
      with every angle the radios allow (an unlimited GS aims its own radio: angle 0 there).
    - The GS part (limited GS, ``M`` radios): the loads of its links add up to the total
      demand (one GS link per path, fractions summing to 1), so
      ``lambda * total <= M * C*``. An unlimited GS gives every link its own radio: no
      limit from it.
    - One part per application (one radio, :data:`~skyhaul_opt.instance.model.APP_RADIOS`):
      all its sessions cross it, so ``lambda * app_load <= C*_app``.

    Not a bound: splitting the GS part by sectors (a session served by the GS radio whose
    sector holds its bearing). A relay chain can bend into any sector, so any GS radio can
    carry any session. The bound holds up to the verifier's tolerance on path fractions
    (they sum to 1 within ``Tolerances.fraction_abs``).

    Parameters
    ----------
    instance
        The instance.

    Returns
    -------
    GsCapacityBound
        The bound, the limiting part and every part.
    """
    profile = instance.profile
    shortest = instance.flight.safety_distance
    gs = instance.ground_station
    first_hop = best_link_capacity(profile, shortest, 1 if gs.unlimited else 2)
    app_link = best_link_capacity(profile, shortest, 2)
    total = float(sum(s.demand for s in instance.sessions))
    parts = []
    if instance.multi_gs:
        parts += _sites_limits(instance, total)
    elif gs.count is not None:
        parts.append(RadioLimit("gs radios", gs.count, first_hop, total))
    app_radios = APP_RADIOS.count or 1
    for app in instance.applications:
        load = float(instance.app_load(app.id))
        parts.append(RadioLimit(f"application {app.id}", app_radios, app_link, load))
    limiting = min(parts, key=lambda p: p.lam, default=None)
    lam = limiting.lam if limiting is not None else math.inf
    name = limiting.name if limiting is not None and math.isfinite(lam) else "nothing"
    radios = gs.count
    if instance.multi_gs:  # every site's radios together, or unlimited
        counts = [s.radios.count for s in instance.sites]
        radios = None if None in counts else sum(c or 0 for c in counts)
    return GsCapacityBound(lam, name, radios, first_hop, total, tuple(parts))
