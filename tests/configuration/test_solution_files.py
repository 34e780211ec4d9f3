"""Configurations and solution files: lossless JSON round trips and validation errors."""

from __future__ import annotations

import json
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from skyhaul_opt.configuration import (
    Configuration,
    NodePose,
    PathShare,
    Solution,
    configuration_document,
    read_solution,
    solution_document,
    solution_from_document,
    write_solution,
)
from skyhaul_opt.errors import InputError
from skyhaul_opt.fileio import dumps_json

coordinate = st.floats(-5000, 5000, allow_nan=False)
yaw = st.floats(-20, 20, allow_nan=False)


@st.composite
def configurations(draw):
    """Random configurations with relays, apps, routes and split flows."""
    relays = [
        NodePose(f"R{i}", draw(coordinate), draw(coordinate), draw(yaw))
        for i in range(draw(st.integers(0, 4)))
    ]
    apps = [
        NodePose(f"A{i}", draw(coordinate), draw(coordinate), draw(yaw))
        for i in range(draw(st.integers(1, 4)))
    ]
    routes = {}
    for app in apps:
        via = [r.id for r in relays[: draw(st.integers(0, len(relays)))]]
        if draw(st.booleans()) or not relays:
            routes[app.id] = (PathShare((app.id, *via, "GS"), 1.0),)
        else:
            share = draw(st.floats(0.01, 0.99))
            routes[app.id] = (
                PathShare((app.id, "GS"), share),
                PathShare((app.id, relays[0].id, "GS"), 1.0 - share),
            )
    gs = NodePose("GS", 0.0, 0.0, draw(yaw))
    return Configuration(gs, tuple(relays), tuple(apps), routes)


@given(configurations())
@settings(max_examples=200, deadline=None)
def test_configuration_survives_json_bit_for_bit(configuration):
    """configuration -> JSON text -> configuration is the identity (floats and yaws exact)."""
    solution = Solution("x", configuration, method="m", target_lambda=0.5)
    text = dumps_json(solution_document(solution))
    back = solution_from_document(json.loads(text))
    assert back.configuration == configuration
    assert [p.yaw for p in back.configuration.nodes.values()] == [
        p.yaw for p in configuration.nodes.values()
    ]


def test_solution_file_keeps_method_parameters_metrics_statistics(tmp_path):
    """write_solution / read_solution keep every recorded field."""
    configuration = Configuration.with_paths(
        NodePose("GS", 0, 0, 1.0),
        [NodePose("R1", 10, 20, 0.3)],
        [NodePose("A", 30, 40, 2.0)],
        {"A": ["A", "R1", "GS"]},
    )
    solution = Solution(
        "inst",
        configuration,
        method="min-drone",
        target_lambda=0.75,
        parameters={"grid": 5},
        metrics={"lambda": 0.8},
        statistics={"solve_seconds": 0.1},
    )
    write_solution(solution, tmp_path / "s.json")
    assert read_solution(tmp_path / "s.json") == solution
    assert not list(tmp_path.glob(".*tmp*"))  # the atomic write left no temporary file


def test_a_bare_configuration_is_a_valid_file():
    """Only 'configuration' is required; the target defaults to 1."""
    document = {
        "configuration": {
            "ground_station": {"id": "GS", "x": 0, "y": 0, "yaw_deg": 84},
            "applications": [{"id": "APP1", "x": 0, "y": 150, "yaw_deg": 270}],
            "routes": {"APP1": ["APP1", "GS"]},
        }
    }
    solution = solution_from_document(document)
    assert solution.target_lambda == 1.0 and solution.method == "manual"
    assert solution.configuration.ground_station.yaw == pytest.approx(math.radians(84))
    assert configuration_document(solution.configuration)["routes"] == {"APP1": ["APP1", "GS"]}


def test_non_finite_numbers_in_the_free_form_records_are_refused():
    """NaN or Infinity inside parameters, metrics or statistics: one line naming the place."""
    configuration = {
        "ground_station": {"id": "GS", "x": 0, "y": 0},
        "applications": [{"id": "APP1", "x": 0, "y": 150}],
        "routes": {"APP1": ["APP1", "GS"]},
    }
    for record in ("parameters", "metrics", "statistics"):
        document = {"configuration": configuration, record: {"a": [1.0, {"b": math.nan}]}}
        with pytest.raises(InputError, match=rf"s.json: {record}: at a\[1\]\.b: must be a finite"):
            solution_from_document(document, source="s.json")


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda c: c["ground_station"].update(id="G"), 'ground_station.id: must be "GS"'),
        (
            lambda c: c.update(relays=[{"id": "APP1", "x": 1, "y": 1}]),
            "applications\\[0\\].id: duplicate id",
        ),
        (
            lambda c: c.update(flows={"APP1": [{"path": ["APP1", "GS"], "fraction": 1}]}),
            "either in routes or in flows",
        ),
        (lambda c: c["applications"][0].update(yaw_deg="north"), "must be a number"),
        (lambda c: c["routes"].update(APP1=["APP1"]), "routes.APP1"),
        (lambda c: c["applications"][0].update(yaw_deg=1e308), "yaw_deg: must be <= 3600"),
        (lambda c: c["ground_station"].update(x=-1e308), "x: must be >= -100000"),
        (lambda c: c["applications"][0].update(y=2e5), "y: must be <= 100000"),
    ],
)
def test_malformed_configurations_name_the_field(mutate, message):
    """Bad solution files give one-line errors with the field path."""
    configuration = {
        "ground_station": {"id": "GS", "x": 0, "y": 0},
        "applications": [{"id": "APP1", "x": 0, "y": 150}],
        "routes": {"APP1": ["APP1", "GS"]},
    }
    mutate(configuration)
    with pytest.raises(InputError, match=message):
        solution_from_document({"configuration": configuration}, source="s.json")
