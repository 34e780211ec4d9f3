"""When the vehicles of a migration meet: the phase barriers, and whether the plan leaves time.

Barrier ``k`` (``k = 1, 2, 3``) is barrier ``k - 1`` plus the phase's length (the plan's, or the
longest a vehicle needs at its firmware's speeds) plus a margin, rounded up to whole seconds
(:mod:`.build` says how the missions wait for them).
"""

from __future__ import annotations

import datetime as dt
import math
from dataclasses import dataclass

from skyhaul_opt.errors import InputError
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.migration.plan_file import PlanFile, VehicleSpec

TIME_TOLERANCE_S = 1e-6


@dataclass(frozen=True)
class Barrier:
    """A synchronization point: seconds after the start, and its UTC time if any."""

    name: str
    at_s: float
    utc: dt.datetime | None = None


def barriers(
    plan: PlanFile, margin_s: float, start_utc: dt.datetime | None, lengths: list[float]
) -> list[Barrier]:
    """The start and the ends of the three movement phases, each with its margin.

    ``lengths`` are the phases' durations the vehicles need (at least the plan's): barrier
    ``k`` is barrier ``k - 1`` plus phase ``k``'s length plus the margin, rounded up to a
    whole second.
    """
    if len(plan.phases) != 4:
        raise InputError(plan.instance, "phases", f"expected 4 phases, got {len(plan.phases)}")
    out = [Barrier("start", 0.0)]
    for phase, length in zip(plan.phases[:3], lengths, strict=True):
        out.append(Barrier(phase.name, float(math.ceil(out[-1].at_s + length + margin_s))))
    if start_utc is not None:
        start = start_utc.replace(microsecond=0)
        if start < start_utc:
            start += dt.timedelta(seconds=1)
        return [Barrier(b.name, b.at_s, start + dt.timedelta(seconds=b.at_s)) for b in out]
    return out


def _own_durations(
    vehicle: VehicleSpec, instance: Instance, operating: float, lift: float = 0.0
) -> list[float]:
    """The vehicle's climb, flight and descent times (s).

    ``lift`` is its home's elevation above the GS take-off point: a vehicle launched from a
    lower home climbs farther.
    """
    flight = instance.flight
    z0 = lift if vehicle.start.on_ground else operating
    z1 = 0.0 if vehicle.end.on_ground else operating
    layer = vehicle.layer_altitude_m
    return [
        abs(layer - z0) / flight.climb_rate,
        vehicle.distance_m / flight.horizontal_speed,
        abs(layer - z1) / flight.climb_rate,
    ]


def check_plan_timing(
    plan: PlanFile, instance: Instance, lifts: dict[str, float] | None = None
) -> None:
    """The plan's phases must leave every vehicle time for its own moves at these speeds.

    ``lifts`` gives, per vehicle, its home's elevation above the GS take-off point (0 when
    missing): a launch from a lower home needs a longer climb.
    """
    lifts = lifts or {}
    for vehicle in plan.vehicles:
        own = _own_durations(
            vehicle, instance, plan.operating_altitude_m, lifts.get(vehicle.id, 0.0)
        )
        for k, (phase, need) in enumerate(zip(plan.phases[:3], own, strict=True)):
            length = phase.end_s - phase.start_s
            if need > length + TIME_TOLERANCE_S:
                raise InputError(
                    plan.instance,
                    f"phases[{k}]",
                    f"lasts {length:.1f} s but {vehicle.id} needs {need:.1f} s at the"
                    f" instance's speeds ({instance.source}) from its home: plan, instance and"
                    " homes do not match",
                )
