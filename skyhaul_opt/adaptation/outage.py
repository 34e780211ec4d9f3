"""Which sessions carry nothing while the network changes (the replay's throughput model).

A session whose path uses a UAV that moves or turns, before or after the change, carries
nothing from the change's start until the migration's last phase ends and its links have
re-associated (``reassociation_s`` later); every other session keeps its rate. This is the
paper's "sharp throughput degradation that results from disconnection as well as
re-connection" made explicit: 802.11ad links re-train their beams after a turn, and a moving
UAV's links are not aimed while it flies.
"""

from __future__ import annotations

import math

from skyhaul_opt.configuration.model import Configuration
from skyhaul_opt.migration.plan import MigrationPlan

TURN_RAD = 1e-9  # a yaw change above this re-associates the node's links


def _turned(before: float, after: float) -> bool:
    return abs(math.remainder(after - before, 2 * math.pi)) > TURN_RAD


def _sessions_through(configuration: Configuration, nodes: set[str]) -> set[str]:
    return {
        sid
        for sid, shares in configuration.routes.items()
        if any(node in nodes for share in shares for node in share.path)
    }


def migration_outage(old: Configuration, new: Configuration, plan: MigrationPlan) -> set[str]:
    """Sessions that carry nothing during ``plan`` (a UAV on their old or new path changes)."""
    before: set[str] = set()
    after: set[str] = set()
    for move in plan.moves.moves:
        if move.moves or _turned(move.yaw_start, move.yaw_end):
            if move.from_id is not None:
                before.add(move.from_id)
            if move.to_id is not None:
                after.add(move.to_id)
    return _sessions_through(old, before) | _sessions_through(new, after)


def yaw_outage(old: Configuration, new: Configuration) -> set[str]:
    """Sessions that carry nothing while a yaw-only change re-associates their links."""
    poses = {p.id: p.yaw for p in (*old.ground_stations, *old.relays, *old.applications)}
    turned = {
        p.id
        for p in (*new.ground_stations, *new.relays, *new.applications)
        if p.id in poses and _turned(poses[p.id], p.yaw)
    }
    return _sessions_through(old, turned) | _sessions_through(new, turned)
