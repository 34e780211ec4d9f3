"""Migration plan files: the JSON that ``skyhaul migrate`` writes and ``export-mission`` reads."""

from __future__ import annotations

import itertools
import math
import os
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pydantic

from skyhaul_opt.fileio import atomic_write_text, dumps_json, read_json
from skyhaul_opt.migration.plan import MigrationPlan
from skyhaul_opt.validation import ID_PATTERN, validate

_STRICT = pydantic.ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


class EndSpec(pydantic.BaseModel):
    """Where a vehicle starts or ends (metres; on the ground at a depot slot or airborne)."""

    model_config = _STRICT
    x: float
    y: float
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
    layer: int
    layer_altitude_m: float
    yaw_start_deg: float
    yaw_end_deg: float
    distance_m: float = pydantic.Field(ge=0)
    trajectory: list[list[float]] = pydantic.Field(min_length=1)

    @pydantic.field_validator("trajectory")
    @classmethod
    def _rows(cls, rows: list[list[float]]) -> list[list[float]]:
        for row in rows:
            if len(row) != 4:
                raise ValueError("every trajectory row must be [t, x, y, z]")
        times = [r[0] for r in rows]
        if any(b < a for a, b in itertools.pairwise(times)):
            raise ValueError("trajectory times must not decrease")
        return rows


class PhaseSpec(pydantic.BaseModel):
    """A phase between two synchronization barriers."""

    model_config = _STRICT
    name: str
    start_s: float = pydantic.Field(ge=0)
    end_s: float = pydantic.Field(ge=0)


class PlanFile(pydantic.BaseModel):
    """A skyhaul_opt migration plan."""

    model_config = pydantic.ConfigDict(
        extra="forbid", strict=True, allow_inf_nan=False, title="skyhaul_opt migration plan"
    )
    format: Literal["skyhaul-migration"]
    version: Literal[1]
    instance: str
    operating_altitude_m: float
    parameters: dict[str, Any] = pydantic.Field(default_factory=dict)
    matching: dict[str, Any]
    colouring: dict[str, Any]
    phases: list[PhaseSpec] = pydantic.Field(min_length=1)
    makespan_s: float = pydantic.Field(ge=0)
    safety: dict[str, Any]
    vehicles: list[VehicleSpec] = pydantic.Field(min_length=1)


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
            "violations": [],
        },
        "vehicles": vehicles,
    }


def write_plan(plan: MigrationPlan, path: str | os.PathLike[str]) -> None:
    """Write a plan file atomically."""
    atomic_write_text(path, dumps_json(plan_document(plan)))


def read_plan(path: str | os.PathLike[str]) -> PlanFile:
    """Read and validate a plan file (one-line errors naming the field)."""
    return validate(PlanFile, read_json(path), Path(path).name)


def trajectories(plan: PlanFile) -> dict[str, np.ndarray]:
    """Per vehicle, its trajectory as an array of rows ``(t, x, y, z)``."""
    return {v.id: np.array(v.trajectory, dtype=float) for v in plan.vehicles}
