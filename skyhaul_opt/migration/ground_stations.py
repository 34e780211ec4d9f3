"""The GS UAVs' moves, and where launched relays come from, with one or several GSs.

With one GS, the GS UAV stays at the origin and extra relays launch from (or return to) one
depot, the GS take-off point by default. With several sites, each GS UAV stays at its site, a
candidate GS newly used launches at its site and one no longer used lands there; extra relays
launch from, or return to, the depot of whichever GS in use serves them best: every GS's depot
offers slots, and the bottleneck matching (:mod:`.matching`) picks among them, with zero-cost
dummy partners absorbing the slots it leaves unused.
"""

from __future__ import annotations

import math

import numpy as np

from skyhaul_opt.configuration.model import Configuration
from skyhaul_opt.errors import InputError
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.migration.move import Move

# Cost of pairing a real vehicle or position with a dummy: never chosen, since a perfect
# matching without such pairs always exists (a dummy only ever pairs with a slot).
FORBIDDEN = 1e12


def site_of(instance: Instance, gid: str, pose) -> tuple[float, float]:
    """Where a GS UAV stands: its site's position (the origin for the one GS)."""
    site = instance.site_index.get(gid)
    return (site.x, site.y) if site is not None else (pose.x, pose.y)


def depots_of(instance: Instance, new: Configuration) -> list[tuple[float, float]]:
    """The default depots: the site of every GS the new configuration uses."""
    return [site_of(instance, g.id, g) for g in new.ground_stations]


def nearest_depot(depots: list[tuple[float, float]], point: tuple[float, float]) -> int:
    """Index of the depot nearest ``point`` (the first of equals)."""
    return min(range(len(depots)), key=lambda k: math.dist(depots[k], point))


def gs_moves(instance: Instance, old: Configuration | None, new: Configuration) -> list[Move]:
    """Every GS UAV's move: staying (its yaw may change), launching or landing at its site.

    Parameters
    ----------
    instance
        Gives the sites' positions.
    old
        The configuration before (``None``: a deployment from the ground).
    new
        The configuration after.

    Returns
    -------
    list of Move
        In the order of ``new``'s GSs, then those only ``old`` uses.
    """
    before = {g.id: g for g in old.ground_stations} if old is not None else {}
    after = {g.id: g for g in new.ground_stations}
    moves = []
    for gid in [*after, *(g for g in before if g not in after)]:
        start, end = before.get(gid), after.get(gid)
        pose = end if end is not None else start
        assert pose is not None  # every id is in one of the two
        here = site_of(instance, gid, pose)
        launch_mid_migration = start is None and old is not None
        moves.append(
            Move(
                gid,
                "gs",
                here,
                here,
                start_on_ground=start is None,
                end_on_ground=end is None,
                yaw_start=(start or pose).yaw,
                yaw_end=pose.yaw,
                from_id=None if launch_mid_migration else gid,
                to_id=None if end is None else gid,
            )
        )
    return moves


def with_dummies(
    cost: np.ndarray, real_sources: int, real_targets: int
) -> tuple[np.ndarray, int, int]:
    """Square ``cost`` with dummy rows or columns that only slots may pair with, at zero cost.

    ``cost`` has the real sources (old relays) first, then launch slots; the real targets (new
    relay positions) first, then return slots. Dummy targets take the launch slots left
    unused; dummy sources the return slots left unused.

    Returns
    -------
    tuple
        The square matrix, and the counts of sources and targets before the dummies.
    """
    rows, cols = cost.shape
    if rows > cols:  # more launch slots than launches need
        extra = np.full((rows, rows - cols), FORBIDDEN)
        extra[real_sources:, :] = 0.0
        return np.hstack([cost, extra]), rows, cols
    if cols > rows:  # more return slots than returns need
        extra = np.full((cols - rows, cols), FORBIDDEN)
        extra[:, real_targets:] = 0.0
        return np.vstack([cost, extra]), rows, cols
    return cost, rows, cols


def above_gs_columns(
    instance: Instance, moves: list[Move], layer_of: dict[int, int]
) -> dict[int, int]:
    """Layers that keep moves clear of a GS climbing or landing at its site.

    A GS UAV that launches climbs from the ground to the operating altitude in phase 1; one
    that lands descends in phase 3. A vehicle that starts (phase 1) or ends (phase 3) within
    the safety distance of that column changes altitude there at the same time: on a layer at
    or below the operating altitude it would cross the GS. Each such move that has no layer
    above the operating altitude gets a layer of its own above every layer in use, so it only
    ever flies above the GS's column.

    Parameters
    ----------
    instance
        Gives the safety distance and the altitude band.
    moves
        Every vehicle's move.
    layer_of
        The layer of each move with a horizontal leg, by ``id(move)``.

    Returns
    -------
    dict
        ``layer_of`` with those moves lifted.

    Raises
    ------
    InputError
        When the band has no room above for them.
    """
    columns = [m.start for m in moves if m.role == "gs" and (m.start_on_ground or m.end_on_ground)]
    safety = instance.flight.safety_distance
    lifted = dict(layer_of)
    top = max([0, *layer_of.values()])
    band = instance.altitude
    for move in moves:
        if move.role == "gs" or lifted.get(id(move), 1) > 0:
            continue
        near = any(min(math.dist(move.start, c), math.dist(move.end, c)) < safety for c in columns)
        if not near:
            continue
        top += 1
        if band.operating + top * band.layer_spacing > band.ceiling + 1e-9:
            raise InputError(
                instance.source,
                "altitude",
                f"{move.vehicle} passes a ground station taking off or landing at its site and"
                f" must fly above it, but the band ends at {band.ceiling:g} m",
            )
        lifted[id(move)] = top
    return lifted
