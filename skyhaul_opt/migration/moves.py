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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from skyhaul_opt.configuration.model import Configuration, NodePose
from skyhaul_opt.errors import InputError
from skyhaul_opt.instance.model import GS_ID, Instance
from skyhaul_opt.migration.matching import Matching, distances, m2bm

GROUND = 0.0


@dataclass(frozen=True)
class Move:
    """One vehicle's move.

    Attributes
    ----------
    vehicle
        Vehicle id: the old relay id for a relay already flying, ``new-<id>`` for a launch,
        the application id, or ``GS``.
    role
        ``"relay"``, ``"application"`` or ``"gs"``.
    start, end
        ``(x, y)`` in metres.
    start_on_ground, end_on_ground
        Launch from, or return to, a depot slot.
    yaw_start, yaw_end
        Yaws (radians) before and after.
    from_id, to_id
        The node ids in the old and new configurations (``None`` at the depot).
    """

    vehicle: str
    role: str
    start: tuple[float, float]
    end: tuple[float, float]
    start_on_ground: bool = False
    end_on_ground: bool = False
    yaw_start: float = 0.0
    yaw_end: float = 0.0
    from_id: str | None = None
    to_id: str | None = None

    @property
    def length(self) -> float:
        """Horizontal distance flown (m)."""
        return math.dist(self.start, self.end)

    @property
    def moves(self) -> bool:
        """Whether the vehicle leaves its place (horizontally, or to or from the ground)."""
        return self.length > 1e-9 or self.start_on_ground or self.end_on_ground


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
    depot: tuple[float, float] = (0.0, 0.0),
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
        Ground point that extra relays launch from or return to.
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
    slot_count = launches + returns + (len(new.applications) if launch_apps else 0)
    occupied = [(0.0, 0.0)]  # the GS
    for configuration in (old, new):
        if configuration is not None:
            occupied += [(n.x, n.y) for n in (*configuration.relays, *configuration.applications)]
    slots = depot_slots(instance, depot, slot_count, occupied)
    launch_slots, return_slots = slots[:launches], slots[launches : launches + returns]
    app_slots = slots[launches + returns :]

    sources = [(r.x, r.y) for r in old_relays] + launch_slots
    targets = [(r.x, r.y) for r in new_relays] + return_slots
    cost = distances(np.array(sources).reshape(-1, 2), np.array(targets).reshape(-1, 2))
    matching = m2bm(cost, method)

    taken = {GS_ID} | {
        n.id
        for configuration in (old, new)
        if configuration is not None
        for n in (*configuration.relays, *configuration.applications)
    }
    moves: list[Move] = []
    for i, j in enumerate(matching.target):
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
        start = (before.x, before.y) if before is not None else app_slots[k]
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
    gs_old = old.ground_station if old is not None else new.ground_station
    moves.append(
        Move(
            vehicle=GS_ID,
            role="gs",
            start=(0.0, 0.0),
            end=(0.0, 0.0),
            start_on_ground=old is None,
            yaw_start=gs_old.yaw,
            yaw_end=new.ground_station.yaw,
            from_id=GS_ID,
            to_id=GS_ID,
        )
    )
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
    depot: tuple[float, float] = (0.0, 0.0),
) -> MovePlan:
    """A battery relief: a spare flies from the depot to relay ``tired``'s place, which flies home.

    Every other vehicle stays. The configuration is the same before and after; only the
    vehicle that holds relay ``tired``'s place changes (``new-<tired>``).

    Raises
    ------
    KeyError
        When ``configuration`` has no relay ``tired``.
    """
    stay = plan_moves(instance, configuration, configuration, depot)
    pose = next(r for r in configuration.relays if r.id == tired)
    occupied = [
        (0.0, 0.0),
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
