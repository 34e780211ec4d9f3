"""The de-conflicted three-phase migration (Alg. 2): layers, timed trajectories, safety.

Steps: match relays (M2BM, :mod:`.moves`), build and colour the conflict graph
(:mod:`.conflicts`, :mod:`.coloring`), map colours to altitude layers, then fly in phases
separated by synchronization barriers:

1. every vehicle climbs or descends vertically to its layer (launches climb from the ground);
2. every vehicle flies horizontally to its target at its layer;
3. every vehicle returns vertically to the operating altitude (returns land at their slot);
4. every vehicle turns to its new yaw.

Colour 0 is the operating altitude; the others alternate above and below it, one layer spacing
apart (``+1, -1, +2, -2, ...``), inside ``[floor, ceiling]``. The layer spacing must be at least
the safety distance plus twice the altitude error (``altitude.error_m``), so that moves on
different layers never come too close even with both vehicles off their altitude the wrong
way. A plan is checked by the independent safety checker (:mod:`.safety`), with that altitude
error, before it is returned.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from skyhaul_opt.configuration.model import Configuration
from skyhaul_opt.errors import InputError, SkyhaulError
from skyhaul_opt.geometry import wrap_angle
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.migration.coloring import Colouring, colour_conflicts
from skyhaul_opt.migration.conflicts import conflict_graph
from skyhaul_opt.migration.ground_stations import above_gs_columns
from skyhaul_opt.migration.moves import GROUND, Move, MovePlan, plan_moves
from skyhaul_opt.migration.safety import SafetyReport, check_separation

YAW_RATE_DEG_S = 30.0


class UnsafePlanError(SkyhaulError):
    """The safety checker found two vehicles too close: a planning bug, never written."""

    exit_code = 4


@dataclass
class VehicleLeg:
    """One vehicle's part of the plan."""

    move: Move
    layer: int
    layer_altitude: float
    trajectory: np.ndarray  # rows (t, x, y, z)


@dataclass
class MigrationPlan:
    """A complete, checked migration plan."""

    instance: str
    legs: list[VehicleLeg]
    moves: MovePlan
    colouring: Colouring
    phases: list[tuple[str, float, float]]
    safety: SafetyReport
    operating_altitude: float
    parameters: dict = field(default_factory=dict)

    @property
    def makespan(self) -> float:
        """Time until the last vehicle is in place and turned (s)."""
        return self.phases[-1][2]

    @property
    def layers_used(self) -> list[int]:
        """Distinct layers of the moving vehicles."""
        return sorted({leg.layer for leg in self.legs if leg.move.length > 1e-9})


def layer_sequence(instance: Instance, count: int) -> list[int]:
    """Layers for colours 0..count-1: 0, then +1, -1, +2, -2, ... inside the altitude band.

    Raises
    ------
    InputError
        When the band cannot hold ``count`` layers.
    """
    band = instance.altitude
    layers = [0]
    step = 1
    limit = int((band.ceiling - band.floor) / band.layer_spacing) + 2
    while len(layers) < count and step <= limit:
        for j in (step, -step):
            altitude = band.operating + j * band.layer_spacing
            if band.floor - 1e-9 <= altitude <= band.ceiling + 1e-9 and len(layers) < count:
                layers.append(j)
        step += 1
    if len(layers) < count:
        raise InputError(
            instance.source,
            "altitude",
            f"the band {band.floor:g}-{band.ceiling:g} m holds {len(layers)} layers"
            f" {band.layer_spacing:g} m apart around {band.operating:g} m; the migration needs"
            f" {count}",
        )
    return layers


def _trajectory(move: Move, z_layer: float, operating: float, times: dict) -> np.ndarray:
    """Breakpoints of one vehicle through the four phases."""
    climb, speed = times["climb"], times["speed"]
    t1, t2, t3, t4 = times["t1"], times["t2"], times["t3"], times["t4"]
    z0 = GROUND if move.start_on_ground else operating
    z_end = GROUND if move.end_on_ground else operating
    (x0, y0), (x1, y1) = move.start, move.end
    points = [
        (0.0, x0, y0, z0),
        (abs(z_layer - z0) / climb, x0, y0, z_layer),
        (t1, x0, y0, z_layer),
    ]
    points += [(t1 + move.length / speed, x1, y1, z_layer), (t2, x1, y1, z_layer)]
    points += [(t2 + abs(z_layer - z_end) / climb, x1, y1, z_end), (t3, x1, y1, z_end)]
    points.append((t4, x1, y1, z_end))
    out = [points[0]]
    for point in points[1:]:
        if point[0] > out[-1][0] + 1e-12 or point[1:] != out[-1][1:]:
            out.append((max(point[0], out[-1][0]), *point[1:]))
    return np.array(out, dtype=float)


def plan_migration(
    instance: Instance,
    old: Configuration | None,
    new: Configuration,
    depot: tuple[float, float] | None = None,
    matching: str = "threshold",
    exact_limit: int = 60,
) -> MigrationPlan:
    """Plan a collision-free migration from ``old`` to ``new`` (``old=None``: from the ground).

    ``depot`` is where extra relays launch or land; ``None``: the GS take-off point, or with
    several GSs, the depot of the GS in use that the matching prefers.

    Raises
    ------
    InputError
        When the altitude band holds too few layers, or the layer spacing is below the safety
        distance.
    UnsafePlanError
        When the independent safety checker finds a violation (a bug; nothing is written).

    Examples
    --------
    >>> import skyhaul_opt as sk
    >>> after = sk.read_instance("instances/paper/exp3-after.json")
    >>> old = sk.solve(sk.read_instance("instances/paper/exp3-before.json")).configuration
    >>> plan = sk.plan_migration(after, old, sk.solve(after).configuration)
    >>> plan.safety.safe, len(plan.moves.moves), plan.layers_used
    (True, 4, [0, 1])
    """
    moves = plan_moves(instance, old, new, depot, matching)
    if depot is None and not instance.multi_gs:
        depot = (0.0, 0.0)  # the one GS's take-off point, as plan files have always said
    return schedule_moves(instance, moves, depot, matching, exact_limit)


def schedule_moves(
    instance: Instance,
    moves: MovePlan,
    depot: tuple[float, float] | None = (0.0, 0.0),
    matching: str = "threshold",
    exact_limit: int = 60,
) -> MigrationPlan:
    """Layers, phases and the safety check for given moves (the second half of a migration).

    :func:`plan_migration` gives it the M2BM moves; a battery relief
    (:func:`skyhaul_opt.migration.moves.relief_moves`) gives it its own.

    Raises
    ------
    InputError, UnsafePlanError
        As :func:`plan_migration`.
    """
    band, flight = instance.altitude, instance.flight
    least = flight.safety_distance + 2.0 * band.error
    if band.layer_spacing < least - 1e-9:
        raise InputError(
            instance.source,
            "altitude.layer_spacing_m",
            f"must be at least the safety distance plus twice altitude.error_m ({least:g} m)"
            f" so that layers keep vehicles apart, got {band.layer_spacing:g}",
        )
    conflicts = conflict_graph(moves.moves, flight.safety_distance)
    colouring = colour_conflicts(conflicts, exact_limit=exact_limit)
    layers = layer_sequence(instance, colouring.colours)
    layer_of = {id(m): layers[c] for m, c in zip(conflicts.moves, colouring.colour, strict=True)}
    layer_of = above_gs_columns(instance, moves.moves, layer_of)

    operating = band.operating
    altitude = {}
    for move in moves.moves:
        j = layer_of.get(id(move), 0)
        altitude[id(move)] = (j, operating + j * band.layer_spacing)
    climb, speed = flight.climb_rate, flight.horizontal_speed
    t1 = max(
        abs(altitude[id(m)][1] - (GROUND if m.start_on_ground else operating)) / climb
        for m in moves.moves
    )
    t2 = t1 + max(m.length for m in moves.moves) / speed
    t3 = t2 + max(
        abs(altitude[id(m)][1] - (GROUND if m.end_on_ground else operating)) / climb
        for m in moves.moves
    )
    turn = max(abs(math.degrees(float(wrap_angle(m.yaw_end - m.yaw_start)))) for m in moves.moves)
    t4 = t3 + turn / YAW_RATE_DEG_S
    times = {"climb": climb, "speed": speed, "t1": t1, "t2": t2, "t3": t3, "t4": t4}
    legs = [
        VehicleLeg(
            m,
            altitude[id(m)][0],
            altitude[id(m)][1],
            _trajectory(m, altitude[id(m)][1], operating, times),
        )
        for m in moves.moves
    ]
    report = check_separation(
        {leg.move.vehicle: leg.trajectory for leg in legs},
        flight.safety_distance,
        altitude_error=band.error,
    )
    if not report.safe:
        first = report.violations[0]
        raise UnsafePlanError(
            f"{instance.source}: migration plan is unsafe: {first.first} and {first.second}"
            f" come {first.distance:.2f} m apart at t = {first.time:.1f} s"
        )
    phases = [
        ("to layers", 0.0, t1),
        ("horizontal", t1, t2),
        ("to operating altitude", t2, t3),
        ("yaw", t3, t4),
    ]
    return MigrationPlan(
        instance=instance.name,
        legs=legs,
        moves=moves,
        colouring=colouring,
        phases=phases,
        safety=report,
        operating_altitude=operating,
        parameters={
            "depot": None if depot is None else list(depot),
            "matching": matching,
            "exact_limit": exact_limit,
            "yaw_rate_deg_s": YAW_RATE_DEG_S,
        },
    )
