"""Migration plan files: the JSON that ``skyhaul migrate`` writes and ``export-mission`` reads."""

from __future__ import annotations

import itertools
import math
import os
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import pydantic

from skyhaul_opt import limits
from skyhaul_opt.errors import InputError
from skyhaul_opt.fileio import dumps_json, read_json
from skyhaul_opt.migration.plan import MigrationPlan
from skyhaul_opt.safe_output import atomic_write_text
from skyhaul_opt.validation import ID_PATTERN, finite_everywhere, validate

_STRICT = pydantic.ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)
_TIME_TOLERANCE = 1e-6  # s
_POSITION_TOLERANCE = 1e-6  # m


Coordinate = Annotated[
    float, pydantic.Field(ge=-limits.MAX_COORDINATE_M, le=limits.MAX_COORDINATE_M)
]
Yaw = Annotated[float, pydantic.Field(ge=-limits.MAX_YAW_DEG, le=limits.MAX_YAW_DEG)]


class EndSpec(pydantic.BaseModel):
    """Where a vehicle starts or ends (metres; on the ground at a depot slot or airborne)."""

    model_config = _STRICT
    x: Coordinate
    y: Coordinate
    on_ground: bool = False


class VehicleSpec(pydantic.BaseModel):
    """One vehicle's leg of the plan."""

    model_config = _STRICT
    id: str = pydantic.Field(pattern=ID_PATTERN)
    role: Literal["relay", "application", "gs"]
    from_id: str | None = None
    to_id: str | None = None
    start: EndSpec
    end: EndSpec
    layer: int = pydantic.Field(ge=-limits.MAX_LAYER_INDEX, le=limits.MAX_LAYER_INDEX)
    layer_altitude_m: float = pydantic.Field(ge=0, le=limits.MAX_ALTITUDE_M)
    yaw_start_deg: Yaw
    yaw_end_deg: Yaw
    distance_m: float = pydantic.Field(ge=0, le=4 * limits.MAX_COORDINATE_M)
    trajectory: list[list[float]] = pydantic.Field(min_length=1)

    @pydantic.field_validator("trajectory")
    @classmethod
    def _rows(cls, rows: list[list[float]]) -> list[list[float]]:
        for row in rows:
            if len(row) != 4:
                raise ValueError("every trajectory row must be [t, x, y, z]")
        times = [r[0] for r in rows]
        for k, (a, b) in enumerate(itertools.pairwise(times), start=1):
            if b < a:
                raise ValueError(f"trajectory times must not decrease (row {k}: {b} after {a})")
        for k, row in enumerate(rows):
            if row[0] < 0:
                raise ValueError(f"row {k}: time {row[0]} s is before the start (t = 0)")
            if row[3] < 0:
                raise ValueError(f"row {k}: altitude {row[3]} m is below the ground")
            if row[0] > limits.MAX_PLAN_TIME_S:
                raise ValueError(f"row {k}: time {row[0]:g} s is more than a day")
            if max(abs(row[1]), abs(row[2])) > limits.MAX_COORDINATE_M:
                raise ValueError(
                    f"row {k}: position beyond {limits.MAX_COORDINATE_M:g} m of the GS"
                )
            if row[3] > limits.MAX_ALTITUDE_M:
                raise ValueError(
                    f"row {k}: altitude {row[3]:g} m is above {limits.MAX_ALTITUDE_M:g} m"
                )
        return rows


class PhaseSpec(pydantic.BaseModel):
    """A phase between two synchronization barriers."""

    model_config = _STRICT
    name: str
    start_s: float = pydantic.Field(ge=0, le=limits.MAX_PLAN_TIME_S)
    end_s: float = pydantic.Field(ge=0, le=limits.MAX_PLAN_TIME_S)

    @pydantic.model_validator(mode="after")
    def _ordered(self) -> PhaseSpec:
        if self.end_s < self.start_s:
            raise ValueError(f"ends at {self.end_s} s, before it starts ({self.start_s} s)")
        return self


class PlanFile(pydantic.BaseModel):
    """A skyhaul_opt migration plan."""

    model_config = pydantic.ConfigDict(
        extra="forbid", strict=True, allow_inf_nan=False, title="skyhaul_opt migration plan"
    )
    format: Literal["skyhaul-migration"]
    version: Literal[1]
    instance: str
    operating_altitude_m: float = pydantic.Field(gt=0, le=limits.MAX_ALTITUDE_M)
    parameters: dict[str, Any] = pydantic.Field(default_factory=dict)
    matching: dict[str, Any]
    colouring: dict[str, Any]
    phases: list[PhaseSpec] = pydantic.Field(min_length=4, max_length=4)
    makespan_s: float = pydantic.Field(ge=0, le=limits.MAX_PLAN_TIME_S)
    safety: dict[str, Any]
    vehicles: list[VehicleSpec] = pydantic.Field(min_length=1)

    _finite_records = pydantic.field_validator("parameters", "matching", "colouring", "safety")(
        finite_everywhere
    )


def plan_document(plan: MigrationPlan) -> dict[str, Any]:
    """The JSON document of a plan."""
    vehicles = []
    for leg in plan.legs:
        move = leg.move
        vehicles.append(
            {
                "id": move.vehicle,
                "role": move.role,
                "from_id": move.from_id,
                "to_id": move.to_id,
                "start": {
                    "x": move.start[0],
                    "y": move.start[1],
                    "on_ground": move.start_on_ground,
                },
                "end": {"x": move.end[0], "y": move.end[1], "on_ground": move.end_on_ground},
                "layer": leg.layer,
                "layer_altitude_m": leg.layer_altitude,
                "yaw_start_deg": math.degrees(move.yaw_start),
                "yaw_end_deg": math.degrees(move.yaw_end),
                "distance_m": move.length,
                "trajectory": [[float(v) for v in row] for row in leg.trajectory],
            }
        )
    safety = plan.safety
    return {
        "format": "skyhaul-migration",
        "version": 1,
        "instance": plan.instance,
        "operating_altitude_m": plan.operating_altitude,
        "parameters": plan.parameters,
        "matching": {
            "method": plan.moves.method,
            "bottleneck_m": plan.moves.matching.bottleneck,
            "total_m": plan.moves.matching.total,
        },
        "colouring": {
            "method": plan.colouring.method,
            "colours": plan.colouring.colours,
            "optimal": plan.colouring.optimal,
            "lower_bound": plan.colouring.lower_bound,
            "layers": plan.layers_used,
        },
        "phases": [{"name": n, "start_s": a, "end_s": b} for n, a, b in plan.phases],
        "makespan_s": plan.makespan,
        "safety": {
            "min_separation_m": safety.min_separation
            if math.isfinite(safety.min_separation)
            else None,
            "closest": list(safety.closest) if safety.closest else None,
            "time_s": safety.time,
            "safety_distance_m": safety.safety,
            "altitude_error_m": safety.altitude_error,
            "violations": [],
        },
        "vehicles": vehicles,
    }


def write_plan(
    plan: MigrationPlan,
    path: str | os.PathLike[str],
    *,
    option: str = "",
    allow_stdout: bool = False,
) -> None:
    """Write a plan file atomically.

    ``path``, ``option`` (the command-line option that named it, for messages) and
    ``allow_stdout`` (whether ``"-"`` means standard output) are those of
    :func:`skyhaul_opt.safe_output.atomic_write_text`.
    """
    text = dumps_json(plan_document(plan))
    atomic_write_text(path, text, option=option, allow_stdout=allow_stdout)


def read_plan(path: str | os.PathLike[str]) -> PlanFile:
    """Read and validate a plan file (one-line errors naming the field).

    Beyond each field's own checks, the parts that must agree are cross-checked: vehicle ids
    are unique, the phases follow each other and end at the makespan, and every vehicle's
    trajectory starts at its start, ends at its end, and flies only at the ground, the
    operating altitude or its layer (the missions are built from start, end and layer, the
    safety re-check from the trajectories, so the two must be the same plan).

    Raises
    ------
    InputError
        Naming the file and the field.
    """
    return plan_from_document(read_json(path), Path(path).name)


def plan_from_document(document: Any, source: str = "<document>") -> PlanFile:
    """Validate a plan document as :func:`read_plan` validates a file (one-line errors)."""
    plan = validate(PlanFile, document, source)
    _check_consistency(plan, source)
    return plan


def _check_consistency(plan: PlanFile, source: str) -> None:
    seen: set[str] = set()
    for k, vehicle in enumerate(plan.vehicles):
        if vehicle.id in seen:
            raise InputError(source, f"vehicles[{k}].id", f"duplicate vehicle id {vehicle.id!r}")
        seen.add(vehicle.id)
    for k in range(1, len(plan.phases)):
        if abs(plan.phases[k].start_s - plan.phases[k - 1].end_s) > _TIME_TOLERANCE:
            raise InputError(
                source, f"phases[{k}].start_s", "must equal the previous phase's end_s"
            )
    if abs(plan.makespan_s - plan.phases[-1].end_s) > _TIME_TOLERANCE:
        raise InputError(source, "makespan_s", "must equal the last phase's end_s")
    operating = plan.operating_altitude_m
    for k, vehicle in enumerate(plan.vehicles):
        where = f"vehicles[{k}]"
        rows = np.array(vehicle.trajectory, dtype=float)
        for label, row, end in (("start", rows[0], vehicle.start), ("end", rows[-1], vehicle.end)):
            altitude = 0.0 if end.on_ground else operating
            if math.dist(row[1:3], (end.x, end.y)) > _POSITION_TOLERANCE or (
                abs(row[3] - altitude) > _POSITION_TOLERANCE
            ):
                raise InputError(
                    source,
                    where,
                    f"the trajectory's {label} ({row[1]:g}, {row[2]:g}, {row[3]:g}) is not the"
                    f" vehicle's {label} ({end.x:g}, {end.y:g}, {altitude:g})",
                )
        if (vehicle.layer == 0) != (abs(vehicle.layer_altitude_m - operating) <= 1e-9):
            raise InputError(
                source, f"{where}.layer", "layer 0 is the operating altitude, and only it"
            )
        allowed = np.array([0.0, operating, vehicle.layer_altitude_m])
        off = np.min(np.abs(rows[:, 3:4] - allowed[None, :]), axis=1) > _POSITION_TOLERANCE
        if off.any():
            row = int(np.argmax(off))
            raise InputError(
                source,
                f"{where}.trajectory",
                f"row {row} flies at {rows[row, 3]:g} m, neither the ground, the operating"
                f" altitude nor the vehicle's layer ({vehicle.layer_altitude_m:g} m)",
            )
        distance = math.dist((vehicle.start.x, vehicle.start.y), (vehicle.end.x, vehicle.end.y))
        if abs(vehicle.distance_m - distance) > _POSITION_TOLERANCE:
            raise InputError(
                source, f"{where}.distance_m", f"must be the start-end distance ({distance:g} m)"
            )
        if rows[-1, 0] > plan.makespan_s + _TIME_TOLERANCE:
            raise InputError(source, f"{where}.trajectory", "ends after the makespan")


def trajectories(plan: PlanFile) -> dict[str, np.ndarray]:
    """Per vehicle, its trajectory as an array of rows ``(t, x, y, z)``."""
    return {v.id: np.array(v.trajectory, dtype=float) for v in plan.vehicles}
