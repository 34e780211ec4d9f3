"""Solution files: JSON format, reading (three layers) and atomic writing.

Format::

    {"format": "skyhaul-solution", "version": 1, "instance": "exp1-near",
     "method": "min-drone", "target_lambda": 0.0, "parameters": {...},
     "configuration": {
        "ground_station": {"id": "GS", "x": 0, "y": 0, "yaw_deg": 84.0},
        "relays": [{"id": "R1", "x": 10.0, "y": 160.0, "yaw_deg": 90.0}],
        "applications": [{"id": "APP1", "x": 0.0, "y": 360.0, "yaw_deg": 270.0}],
        "routes": {"APP1": ["APP1", "R1", "GS"]},
        "flows": {"APP2": [{"path": ["APP2", "GS"], "fraction": 0.5}, ...]}},
     "metrics": {...}, "statistics": {...}}

``routes`` holds non-splittable sessions, ``flows`` split ones; a session is in one of them.
A multi-GS instance's configuration lists the GS UAVs it uses as ``ground_stations`` (a list
of poses, ids of the instance's sites) instead of ``ground_station``.
Only ``configuration`` is required, so a hand-written configuration is a valid file. Yaws are
written with :func:`~skyhaul_opt.geometry.degrees_exact`, so that a configuration survives a
write and a read bit for bit.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Annotated, Any, Literal

import pydantic

from skyhaul_opt import limits
from skyhaul_opt.configuration.model import Configuration, NodePose, PathShare, Solution
from skyhaul_opt.errors import InputError
from skyhaul_opt.fileio import dumps_json, read_json
from skyhaul_opt.geometry import degrees_exact
from skyhaul_opt.instance.model import GS_ID
from skyhaul_opt.instance.schema import GS_SECTIONS
from skyhaul_opt.safe_output import atomic_write_text
from skyhaul_opt.validation import ID_PATTERN, finite_everywhere, refuse_null, validate

_STRICT = pydantic.ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


class PoseSpec(pydantic.BaseModel):
    """A UAV's position (m) and yaw (degrees, counter-clockwise from east)."""

    model_config = _STRICT
    id: str = pydantic.Field(pattern=ID_PATTERN)
    x: float = pydantic.Field(ge=-limits.MAX_COORDINATE_M, le=limits.MAX_COORDINATE_M)
    y: float = pydantic.Field(ge=-limits.MAX_COORDINATE_M, le=limits.MAX_COORDINATE_M)
    yaw_deg: float = pydantic.Field(default=0.0, ge=-limits.MAX_YAW_DEG, le=limits.MAX_YAW_DEG)


class FlowPathSpec(pydantic.BaseModel):
    """One path of a split session."""

    model_config = _STRICT
    path: list[str] = pydantic.Field(min_length=2)
    fraction: float = pydantic.Field(gt=0, le=1)


class ConfigurationSpec(pydantic.BaseModel):
    """Positions, yaws and routes."""

    model_config = _STRICT
    ground_station: PoseSpec | None = None
    ground_stations: list[PoseSpec] | None = pydantic.Field(
        default=None, min_length=1, max_length=limits.MAX_GROUND_STATIONS
    )

    _no_null_gs = refuse_null(GS_SECTIONS)

    relays: list[PoseSpec] = pydantic.Field(default_factory=list)
    applications: list[PoseSpec]
    routes: dict[str, Annotated[list[str], pydantic.Field(min_length=2)]] = pydantic.Field(
        default_factory=dict
    )
    flows: dict[str, list[FlowPathSpec]] = pydantic.Field(default_factory=dict)


class SolutionFile(pydantic.BaseModel):
    """A skyhaul_opt solution file."""

    model_config = pydantic.ConfigDict(
        extra="forbid", strict=True, allow_inf_nan=False, title="skyhaul_opt solution"
    )
    format: Literal["skyhaul-solution"] = "skyhaul-solution"
    version: Literal[1] = 1
    instance: str = ""
    method: str = "manual"
    target_lambda: float = pydantic.Field(default=1.0, ge=0, le=1)
    parameters: dict[str, Any] = pydantic.Field(default_factory=dict)
    configuration: ConfigurationSpec
    metrics: dict[str, Any] = pydantic.Field(default_factory=dict)
    statistics: dict[str, Any] = pydantic.Field(default_factory=dict)

    _finite_records = pydantic.field_validator("parameters", "metrics", "statistics")(
        finite_everywhere
    )


def _pose(spec: PoseSpec) -> NodePose:
    return NodePose(spec.id, spec.x, spec.y, math.radians(spec.yaw_deg))


def _pose_document(pose: NodePose) -> dict[str, Any]:
    return {"id": pose.id, "x": pose.x, "y": pose.y, "yaw_deg": degrees_exact(pose.yaw)}


def configuration_from_spec(spec: ConfigurationSpec, source: str) -> Configuration:
    """Build a configuration from its validated file model (ids must be unique)."""
    if spec.ground_station is not None and spec.ground_stations is not None:
        problem = "give ground_station or ground_stations, not both"
        raise InputError(source, "configuration.ground_stations", problem)
    if spec.ground_station is None and spec.ground_stations is None:
        problem = "required field is missing (or ground_stations, on a multi-GS instance)"
        raise InputError(source, "configuration.ground_station", problem)
    seen: dict[str, str] = {}
    if spec.ground_station is not None:
        if spec.ground_station.id != GS_ID:
            problem = f'must be "{GS_ID}", got "{spec.ground_station.id}"'
            raise InputError(source, "configuration.ground_station.id", problem)
        stations = [spec.ground_station]
        seen[GS_ID] = "configuration.ground_station"
    else:
        assert spec.ground_stations is not None
        stations = spec.ground_stations
    groups = {
        "ground_stations": spec.ground_stations or [],
        "relays": spec.relays,
        "applications": spec.applications,
    }
    for group, poses in groups.items():
        for index, pose in enumerate(poses):
            where = f"configuration.{group}[{index}]"
            if pose.id in seen:
                raise InputError(
                    source, f"{where}.id", f'duplicate id "{pose.id}" ({seen[pose.id]})'
                )
            seen[pose.id] = where
    for session in spec.routes.keys() & spec.flows.keys():
        problem = "a session is either in routes or in flows, not both"
        raise InputError(source, f"configuration.flows.{session}", problem)
    routes: dict[str, tuple[PathShare, ...]] = {
        sid: (PathShare(tuple(path), 1.0),) for sid, path in spec.routes.items()
    }
    for sid, shares in spec.flows.items():
        routes[sid] = tuple(PathShare(tuple(s.path), s.fraction) for s in shares)
    return Configuration(
        ground_station=_pose(stations[0]),
        relays=tuple(_pose(p) for p in spec.relays),
        applications=tuple(_pose(p) for p in spec.applications),
        routes=routes,
        other_ground_stations=tuple(_pose(p) for p in stations[1:]),
    )


def configuration_document(configuration: Configuration) -> dict[str, Any]:
    """The JSON document of a configuration."""
    routes: dict[str, list[str]] = {}
    flows: dict[str, list[dict[str, Any]]] = {}
    for sid, shares in configuration.routes.items():
        if len(shares) == 1 and shares[0].fraction == 1.0:
            routes[sid] = list(shares[0].path)
        else:
            flows[sid] = [{"path": list(s.path), "fraction": s.fraction} for s in shares]
    document: dict[str, Any] = {}
    if configuration.other_ground_stations or configuration.ground_station.id != GS_ID:
        document["ground_stations"] = [_pose_document(p) for p in configuration.ground_stations]
    else:
        document["ground_station"] = _pose_document(configuration.ground_station)
    document |= {
        "relays": [_pose_document(p) for p in configuration.relays],
        "applications": [_pose_document(p) for p in configuration.applications],
        "routes": routes,
    }
    if flows:
        document["flows"] = flows
    return document


def solution_document(solution: Solution) -> dict[str, Any]:
    """The JSON document of a solution file."""
    return {
        "format": "skyhaul-solution",
        "version": 1,
        "instance": solution.instance,
        "method": solution.method,
        "target_lambda": solution.target_lambda,
        "parameters": solution.parameters,
        "configuration": configuration_document(solution.configuration),
        "metrics": solution.metrics,
        "statistics": solution.statistics,
    }


def solution_from_document(raw: Any, source: str = "<document>") -> Solution:
    """Validate a parsed solution document."""
    spec = validate(SolutionFile, raw, source)
    return Solution(
        instance=spec.instance,
        configuration=configuration_from_spec(spec.configuration, source),
        method=spec.method,
        target_lambda=spec.target_lambda,
        parameters=spec.parameters,
        metrics=spec.metrics,
        statistics=spec.statistics,
    )


def read_solution(path: str | os.PathLike[str]) -> Solution:
    """Read and validate a solution (or bare configuration) file.

    Raises
    ------
    InputError
        With a one-line message naming the file, the field path and the problem.

    Examples
    --------
    >>> import tempfile
    >>> import skyhaul_opt as sk
    >>> inst = sk.read_instance("instances/paper/exp1-near.json")
    >>> res = sk.solve(inst, "two-step")
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     sk.write_solution(res.to_solution(), f"{folder}/s.json")
    ...     back = sk.read_solution(f"{folder}/s.json")
    >>> back.configuration == res.configuration, back.method
    (True, 'two-step')
    """
    return solution_from_document(read_json(path), source=Path(path).name)


def write_solution(
    solution: Solution,
    path: str | os.PathLike[str],
    *,
    option: str = "",
    allow_stdout: bool = False,
) -> None:
    """Write a solution file atomically.

    ``path``, ``option`` (the command-line option that named it, for messages) and
    ``allow_stdout`` (whether ``"-"`` means standard output) are those of
    :func:`skyhaul_opt.safe_output.atomic_write_text`.

    Examples
    --------
    >>> import json, tempfile
    >>> import skyhaul_opt as sk
    >>> res = sk.solve(sk.read_instance("instances/paper/exp1-near.json"), "min-drone")
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     sk.write_solution(res.to_solution(), f"{folder}/s.json")
    ...     document = json.load(open(f"{folder}/s.json"))
    >>> document["method"], document["metrics"]["feasible"]
    ('min-drone', True)
    """
    text = dumps_json(solution_document(solution))
    atomic_write_text(path, text, option=option, allow_stdout=allow_stdout)
