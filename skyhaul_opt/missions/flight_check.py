"""Fly the mission files before writing them, in every case the export promises.

The cases (:func:`flight_cases`): the plan's speeds, the vehicles' model (the firmware's
defaults or the given parameters), and each vehicle starting up to the maximum skew late.
Every case goes through the independent safety checker with the instance's altitude error; a
case that loses separation, or a vehicle late at a UTC barrier, refuses the export with what
to change. :func:`auto_margin` is the least margin that covers the skew and the speeds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from skyhaul_opt.errors import SkyhaulError
from skyhaul_opt.migration.safety import check_separation
from skyhaul_opt.missions.autopilot import AutopilotModel
from skyhaul_opt.missions.build import start_position
from skyhaul_opt.missions.flight import LateAtBarrierError, flown_trajectory
from skyhaul_opt.missions.options import MIN_MARGIN_S


class UnsafeExportError(SkyhaulError):
    """The plan to export is unsafe or inconsistent: nothing is written."""

    exit_code = 4


@dataclass(frozen=True)
class FlightCase:
    """One way of flying the files: a model and one vehicle's start skew."""

    model: AutopilotModel
    late: str | None = None  # the vehicle that starts late (None: all at once)
    skew_s: float = 0.0

    def describe(self) -> str:
        """In words, for a refusal."""
        start = f", {self.late} starting {self.skew_s:g} s late" if self.late else ""
        return f"at {self.model.name}{start}"


def flight_cases(
    models: list[AutopilotModel], vehicles: list[str], max_skew_s: float
) -> list[FlightCase]:
    """Every model, with all vehicles on time and with each vehicle up to ``max_skew_s`` late.

    With hold sync a pair's separation depends only on the difference of its two start times,
    so one vehicle late at a time, in whole seconds up to the maximum (and the maximum), covers
    every pair's skews on that grid.
    """
    skews = sorted({*(float(k) for k in range(1, int(max_skew_s) + 1)), float(max_skew_s)})
    cases = []
    for model in models:
        cases.append(FlightCase(model))
        cases += [FlightCase(model, v, d) for v in vehicles for d in skews if d > 0]
    return cases


# per firmware, the speeds a vehicle flies by whatever the file says (the others it carries)
UNCARRIED = {
    "ardupilot": ("takeoff_mps", "takeoff_ramp_s"),
    "px4": ("climb_mps", "descent_mps", "takeoff_mps", "takeoff_ramp_s"),
}


def _advice(case: FlightCase, planned: AutopilotModel, margin_s: float) -> str:
    """What to change when ``case`` loses separation."""
    if case.late is not None:
        return (
            f"start every mission within {max(case.skew_s - 1, 0):g} s of the others, or raise"
            f" --margin above {margin_s:g} s"
        )
    if case.model is planned:
        return "the files do not fly the plan's trajectories: re-plan with skyhaul migrate"
    keys = [
        key
        for key in UNCARRIED[case.model.firmware]
        if getattr(case.model, key) != getattr(planned, key)
    ]
    differ = "; ".join(case.model.sources.get(key, key) for key in keys)
    return (
        f"the vehicles fly by {differ}: set them to the plan's speeds or give the vehicles'"
        f" parameters with --vehicle-params, or raise --margin above {margin_s:g} s"
    )


def check_flown(plan, instance, missions, options, models, margin_s) -> None:
    """Fly the files in every case and check them with the independent safety checker.

    Raises
    ------
    UnsafeExportError
        Naming the case, the vehicles, the time and distance, and what to change.
    """
    by_id = {v.id: v for v in plan.vehicles}
    origin = instance.origin.amsl
    starts = {m.vehicle: start_position(m, by_id[m.vehicle], plan, origin) for m in missions}
    by_name = {m.vehicle: m for m in missions}

    def fly(mission, model, skew):
        ground, air = starts[mission.vehicle]
        return flown_trajectory(mission, model, ground, air, options.start_utc, skew)

    base: dict[int, dict] = {}  # by id(model): models hold a mapping, so they do not hash
    names = [m.vehicle for m in missions]
    for case in flight_cases(models, names, options.max_start_skew_s):
        try:
            if id(case.model) not in base:
                base[id(case.model)] = {m.vehicle: fly(m, case.model, 0.0) for m in missions}
            flown = dict(base[id(case.model)])
            if case.late is not None:
                flown[case.late] = fly(by_name[case.late], case.model, case.skew_s)
        except LateAtBarrierError as late:
            raise UnsafeExportError(
                f"{plan.instance}: flying the files {case.describe()}, {late}; nothing written"
                f" ({_advice(case, models[0], margin_s)})"
            ) from None
        report = check_separation(
            flown,
            instance.flight.safety_distance,
            involving=case.late,
            altitude_error=instance.altitude.error,
        )
        if not report.safe:
            first = report.violations[0]
            error = instance.altitude.error
            off = f" (each up to {error:g} m off its altitude)" if error > 0 else ""
            raise UnsafeExportError(
                f"{plan.instance}: flying the files {case.describe()}, {first.first} and"
                f" {first.second} come {first.distance:.2f} m apart{off} at"
                f" t = {first.time:.1f} s; nothing written"
                f" ({_advice(case, models[0], margin_s)})"
            )


def auto_margin(
    own: dict[str, list[float]], plan_own: dict[str, list[float]], max_skew_s: float
) -> float:
    """The smallest margin that covers the skew and the speed differences (whole seconds).

    Each phase gets ``MIN_MARGIN_S`` (hold rounding), the largest start skew, and the largest
    difference, over vehicles and phases, between a phase's duration at the vehicle's speeds
    and at the plan's: a vehicle flying at the plan's speeds leaves that much earlier or later.
    """
    spread = max(
        (abs(a - b) for v in own for a, b in zip(own[v], plan_own[v], strict=True)), default=0.0
    )
    return float(math.ceil(MIN_MARGIN_S + max_skew_s + spread - 1e-9))
