"""Who flies where in a migration: matched relays, launches and returns, applications, the GS.

Relays are interchangeable: the old relays are matched to the new relay positions by M2BM
(:mod:`.matching`). With unequal fleets, extra relays launch from, or return to, the depot
(default: the GS take-off point), each at its own slot on the ground. Slots are taken on rings
around the depot (the first two safety distances out, the next ones 1.5 safety distances
further, points 1.5 safety distances apart on each ring, starting east and turning
counter-clockwise), skipping every point within 1.5 safety distances of a position of either
configuration (the GS included) or of a slot already taken: a vehicle climbing or landing at a
slot passes through the operating altitude, so no UAV may hover above or beside it. Application
UAVs keep their identity (their moves are given by the two configurations); the GS UAV stays.
With several GSs, each GS's depot offers slots and the GS UAVs launch or land at their sites
(:mod:`.ground_stations`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from skyhaul_opt.configuration.model import Configuration, NodePose
from skyhaul_opt.errors import InputError
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.migration.ground_stations import (
    depots_of,
    gs_moves,
    nearest_depot,
    site_of,
    with_dummies,
)
from skyhaul_opt.migration.matching import Matching, distances, m2bm
from skyhaul_opt.migration.move import Move

__all__ = ["GROUND", "Move", "MovePlan", "depot_slots", "plan_moves", "relief_moves"]

GROUND = 0.0


SLOT_CLEARANCE = 1.5  # safety distances between a slot and any UAV position or other slot
MAX_RINGS = 10_000


def depot_slots(
    instance: Instance,
    depot: tuple[float, float],
    count: int,
    occupied: np.ndarray | list | tuple = (),
) -> list[tuple[float, float]]:
    """``count`` ground slots around the depot, clear of each other and of ``occupied``.

    Parameters
    ----------
    instance
        Gives the safety distance.
    depot
        The ground point the slots gather around.
    count
        How many slots.
    occupied
        ``(x, y)`` positions where UAVs hover (both configurations, the GS included).
    """
    safety = instance.flight.safety_distance
    gap = SLOT_CLEARANCE * safety
    taken = np.array(occupied, dtype=float).reshape(-1, 2)
    slots: list[tuple[float, float]] = []
    for ring in range(MAX_RINGS):
        if len(slots) == count:
            break
        radius = (2.0 + SLOT_CLEARANCE * ring) * safety
        points = max(1, int(2 * math.pi * radius / gap))
        for k in range(points):
            if len(slots) == count:
                break
            angle = 2 * math.pi * k / points
            point = (depot[0] + radius * math.cos(angle), depot[1] + radius * math.sin(angle))
            others = np.vstack([taken, np.array(slots).reshape(-1, 2)])
            if len(others) and np.min(np.hypot(*(others - point).T)) < gap - 1e-9:
                continue
            slots.append(point)
    return slots


@dataclass
class MovePlan:
    """All moves and how the relays were matched."""

    moves: list[Move]
    matching: Matching
    method: str

    @property
    def relay_moves(self) -> list[Move]:
        """The relays' moves."""
        return [m for m in self.moves if m.role == "relay"]


def _check_apps(old: Configuration | None, new: Configuration) -> None:
    if old is None:
        return
    before = {a.id for a in old.applications}
    after = {a.id for a in new.applications}
    if before != after:
        problem = f"the configurations have different applications ({sorted(before ^ after)})"
        raise InputError("<configurations>", "applications", problem)


def plan_moves(
    instance: Instance,
    old: Configuration | None,
    new: Configuration,
    depot: tuple[float, float] | None = None,
    method: str = "threshold",
    keep: frozenset[str] = frozenset(),
) -> MovePlan:
    """Match old relays to new positions and list every vehicle's move.

    Parameters
    ----------
    instance
        Gives the safety distance (for depot slots).
    old
        The configuration the fleet is in; ``None`` for an initial deployment from the ground
        (every relay and application then launches from the depot).
    new
        The configuration to reach.
    depot
        Ground point that extra relays launch from or return to; ``None``: the GS take-off
        point, or with several GSs, the depot of whichever GS in use (its site) the matching
        prefers (:mod:`.ground_stations`).
    method
        ``"threshold"`` (fast) or ``"paper"`` for the bottleneck pass.
    keep
        Relay ids of both configurations, at the same place in both, that stay matched to
        themselves (a local repair keeps them; M2BM alone may swap a relay that need not
        move for a shorter bottleneck). Only the other relays are matched.

    Raises
    ------
    InputError
        A kept relay that is missing from either configuration or not at the same place.
    """
    _check_apps(old, new)
    old_relays = list(old.relays) if old is not None else []
    new_relays = list(new.relays)
    stay = _kept(old_relays, new_relays, keep)
    old_relays = [r for r in old_relays if r.id not in keep]
    new_relays = [r for r in new_relays if r.id not in keep]
    launches = max(0, len(new_relays) - len(old_relays))
    returns = max(0, len(old_relays) - len(new_relays))
    launch_apps = old is None
    depots = [depot] if depot is not None else depots_of(instance, new)
    occupied = [
        site_of(instance, g.id, g) for c in (old, new) if c is not None for g in c.ground_stations
    ]
    for configuration in (old, new):
        if configuration is not None:
            occupied += [(n.x, n.y) for n in (*configuration.relays, *configuration.applications)]
    # every depot offers slots for all the launches and returns; an application launching
    # from the ground takes a slot at the depot nearest its position
    home = [nearest_depot(depots, (a.x, a.y)) for a in new.applications]
    launch_slots: list[tuple[float, float]] = []
    return_slots: list[tuple[float, float]] = []
    app_slot: dict[int, tuple[float, float]] = {}
    for k, point in enumerate(depots):
        mine = [i for i, h in enumerate(home) if h == k] if launch_apps else []
        slots = depot_slots(instance, point, launches + returns + len(mine), occupied)
        occupied += slots
        launch_slots += slots[:launches]
        return_slots += slots[launches : launches + returns]
        app_slot.update(zip(mine, slots[launches + returns :], strict=True))

    sources = [(r.x, r.y) for r in old_relays] + launch_slots
    targets = [(r.x, r.y) for r in new_relays] + return_slots
    cost = distances(np.array(sources).reshape(-1, 2), np.array(targets).reshape(-1, 2))
    square, n_sources, n_targets = with_dummies(cost, len(old_relays), len(new_relays))
    matching = m2bm(square, method)

    taken = {g.id for c in (old, new) if c is not None for g in c.ground_stations} | {
        n.id
        for configuration in (old, new)
        if configuration is not None
        for n in (*configuration.relays, *configuration.applications)
    }
    moves: list[Move] = []
    for i, j in enumerate(matching.target):
        if i >= n_sources or j >= n_targets:
            continue  # a dummy and the slot it leaves unused
        start_pose: NodePose | None = old_relays[i] if i < len(old_relays) else None
        end_pose: NodePose | None = new_relays[j] if j < len(new_relays) else None
        if start_pose is not None:
            vehicle = start_pose.id
        else:  # a launched relay: new-<id>, prefixed again while that names another vehicle
            # launch slots come only with more new relays than old, hence no return slots
            assert end_pose is not None
            vehicle = f"new-{end_pose.id}"
            while vehicle in taken:
                vehicle = f"new-{vehicle}"
            taken.add(vehicle)
        moves.append(
            Move(
                vehicle=vehicle,
                role="relay",
                start=sources[i],
                end=targets[j],
                start_on_ground=start_pose is None,
                end_on_ground=end_pose is None,
                yaw_start=start_pose.yaw if start_pose else (end_pose.yaw if end_pose else 0.0),
                yaw_end=end_pose.yaw if end_pose else (start_pose.yaw if start_pose else 0.0),
                from_id=start_pose.id if start_pose else None,
                to_id=end_pose.id if end_pose else None,
            )
        )
    moves += stay
    old_apps = {a.id: a for a in old.applications} if old is not None else {}
    for k, app in enumerate(new.applications):
        before = old_apps.get(app.id)
        start = (before.x, before.y) if before is not None else app_slot[k]
        moves.append(
            Move(
                vehicle=app.id,
                role="application",
                start=start,
                end=(app.x, app.y),
                start_on_ground=before is None,
                yaw_start=before.yaw if before is not None else app.yaw,
                yaw_end=app.yaw,
                from_id=app.id if before is not None else None,
                to_id=app.id,
            )
        )
    moves += gs_moves(instance, old, new)
    return MovePlan(moves, matching, method)


def _kept(old: list[NodePose], new: list[NodePose], keep: frozenset[str]) -> list[Move]:
    """The moves of relays that stay (their yaw may change)."""
    before, after = {r.id: r for r in old}, {r.id: r for r in new}
    moves = []
    for rid in sorted(keep):
        start, end = before.get(rid), after.get(rid)
        if start is None or end is None or math.dist((start.x, start.y), (end.x, end.y)) > 1e-9:
            raise InputError(
                "<argument>", "keep", f"relay {rid} is not at one place in both configurations"
            )
        position = (start.x, start.y)
        moves.append(
            Move(
                rid,
                "relay",
                position,
                position,
                yaw_start=start.yaw,
                yaw_end=end.yaw,
                from_id=rid,
                to_id=rid,
            )
        )
    return moves


def relief_moves(
    instance: Instance,
    configuration: Configuration,
    tired: str,
    depot: tuple[float, float] | None = None,
) -> MovePlan:
    """A battery relief: a spare flies from the depot to relay ``tired``'s place, which flies home.

    Every other vehicle stays. The configuration is the same before and after; only the
    vehicle that holds relay ``tired``'s place changes (``new-<tired>``). The depot is, by
    default, that of the configuration's GS nearest the tired relay (with one GS: the origin).

    Raises
    ------
    KeyError
        When ``configuration`` has no relay ``tired``.
    """
    pose = next(r for r in configuration.relays if r.id == tired)
    stations = [(g.x, g.y) for g in configuration.ground_stations]
    if depot is None:
        depot = stations[nearest_depot(stations, (pose.x, pose.y))]
    stay = plan_moves(instance, configuration, configuration, depot)
    occupied = [
        *stations,
        *((n.x, n.y) for n in (*configuration.relays, *configuration.applications)),
    ]
    home, launch = depot_slots(instance, depot, 2, occupied)
    taken = {m.vehicle for m in stay.moves}
    spare = f"new-{tired}"
    while spare in taken:
        spare = f"new-{spare}"
    relief = [
        Move(
            tired,
            "relay",
            (pose.x, pose.y),
            home,
            end_on_ground=True,
            yaw_start=pose.yaw,
            yaw_end=pose.yaw,
            from_id=tired,
            to_id=None,
        ),
        Move(
            spare,
            "relay",
            launch,
            (pose.x, pose.y),
            start_on_ground=True,
            yaw_start=pose.yaw,
            yaw_end=pose.yaw,
            from_id=None,
            to_id=tired,
        ),
    ]
    kept = [m for m in stay.moves if m.from_id != tired]
    return MovePlan([*relief, *kept], stay.matching, "relief")
