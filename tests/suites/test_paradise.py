"""The ``paradise`` suite: 420 deterministic instances on 14 synthetic zones of a 6 x 8 km box."""

from __future__ import annotations

import itertools
import json
import math
import re

import numpy as np
import pytest
from scipy.spatial import cKDTree

from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.suites.paradise import (
    BOX_M,
    RASTER_M,
    SIZES,
    TOPOLOGIES,
    ZONES,
    make_zones,
    paradise_document,
    paradise_documents,
)

NAME = re.compile(r"paradise-z(\d\d)-t(\d\d)-a(\d\d)")
COLUMNS = round(BOX_M[0] / RASTER_M)
ROWS = round(BOX_M[1] / RASTER_M)


@pytest.fixture(scope="module")
def zones():
    """The zones of seed 1."""
    return make_zones(1)


@pytest.fixture(scope="module")
def documents():
    """All 420 documents of seed 1 (about 1.5 s)."""
    return paradise_documents(1)


def parse(document) -> tuple[int, int, int]:
    """(zone index from 0, topology index from 0, size) from the instance name."""
    zone, topology, size = map(int, NAME.fullmatch(document["name"]).groups())
    return zone - 1, topology - 1, size


def test_the_suite_is_420_instances_3_sizes_x_14_zones_x_10_topologies(documents):
    """420 uniquely named instances, every (size, zone, topology) once, in that order."""
    assert len(documents) == 420 == len(SIZES) * ZONES * TOPOLOGIES
    assert SIZES == (5, 10, 20) and ZONES == 14 and TOPOLOGIES == 10
    keys = [parse(d) for d in documents]
    expected = [(z, t, s) for s in SIZES for z in range(ZONES) for t in range(TOPOLOGIES)]
    assert keys == expected
    assert len({d["name"] for d in documents}) == 420


def test_same_seed_gives_identical_documents(documents):
    """paradise_documents(1) again: the same JSON, byte for byte, for every instance."""
    again = paradise_documents(1)
    assert [json.dumps(d, sort_keys=True) for d in again] == [
        json.dumps(d, sort_keys=True) for d in documents
    ]


def test_a_different_seed_gives_different_zones_and_documents(zones, documents):
    """Seed 2 draws other zones, and other applications for the same (zone, topology, size)."""
    other = make_zones(2)
    assert not np.allclose(other.centroids, zones.centroids)
    for index in (0, 57, 211, 419):
        zone, topology, size = parse(documents[index])
        moved = paradise_document(2, other, zone, topology, size)
        assert moved["name"] == documents[index]["name"]
        assert moved["applications"] != documents[index]["applications"]


def test_single_documents_match_the_suite(zones, documents):
    """paradise_document for one (zone, topology, size) is the suite's instance (own stream)."""
    for index in (3, 150, 400):
        zone, topology, size = parse(documents[index])
        assert paradise_document(1, zones, zone, topology, size) == documents[index]


def test_the_zones_tile_the_6_by_8_km_box(zones):
    """14 non-empty zones on a 10 m raster of the box; their areas sum to 48 km^2."""
    assert zones.cells.shape == (COLUMNS * ROWS, 2) and zones.label.shape == (COLUMNS * ROWS,)
    assert zones.cells.min(axis=0).tolist() == [RASTER_M / 2, RASTER_M / 2]
    assert zones.cells.max(axis=0).tolist() == [BOX_M[0] - RASTER_M / 2, BOX_M[1] - RASTER_M / 2]
    assert set(np.unique(zones.label).tolist()) == set(range(ZONES))
    areas = [zones.area_km2(z) for z in range(ZONES)]
    assert math.isclose(sum(areas), 48.0, rel_tol=1e-12)
    assert min(areas) > 0.5  # Lloyd iterations make the cells compact, none tiny


def test_every_centroid_lies_inside_its_zone(zones):
    """A zone's centroid is nearest its own generator and sits in a raster cell of the zone."""
    assert zones.centroids.shape == (ZONES, 2) and zones.generators.shape == (ZONES, 2)
    assert cKDTree(zones.generators).query(zones.centroids)[1].tolist() == list(range(ZONES))
    for zone, (cx, cy) in enumerate(zones.centroids):
        assert 0 < cx < BOX_M[0] and 0 < cy < BOX_M[1]
        assert zones.label[int(cy // RASTER_M) * COLUMNS + int(cx // RASTER_M)] == zone


def test_zone_sizes_are_as_documented(zones):
    """instances/README.md: zones cover 2.5-4.8 km^2 and reach 1.2-1.7 km from the centroid."""
    for zone in range(ZONES):
        assert 2.45 <= zones.area_km2(zone) < 4.85
        offsets = zones.cells[zones.label == zone] - zones.centroids[zone]
        assert 1.2 <= np.hypot(offsets[:, 0], offsets[:, 1]).max() / 1000 < 1.75


def in_zone(zones, zone: int, px: float, py: float) -> bool:
    """Whether (px, py) falls in a raster cell labelled ``zone`` (rounding slack on edges)."""
    slack = 2e-3
    columns = {int((px + d) // RASTER_M) for d in (-slack, slack)}
    rows = {int((py + d) // RASTER_M) for d in (-slack, slack)}
    return any(
        0 <= i < COLUMNS and 0 <= j < ROWS and zones.label[j * COLUMNS + i] == zone
        for i in columns
        for j in rows
    )


def test_applications_lie_in_their_zone_away_from_the_gs_and_from_each_other(zones, documents):
    """Each app (GS centroid + (x, y)) is in its zone's cells, >= 50 m from the GS, 30 m apart."""
    for document in documents:
        zone, _, size = parse(document)
        apps = document["applications"]
        assert len(apps) == size
        assert [a["id"] for a in apps] == [f"A{k + 1}" for k in range(size)]
        cx, cy = zones.centroids[zone]
        for a in apps:
            assert in_zone(zones, zone, cx + a["x"], cy + a["y"]), (document["name"], a)
            assert math.hypot(a["x"], a["y"]) >= 50.0 - 1e-3, (document["name"], a)
        for a, b in itertools.combinations(apps, 2):
            gap = math.hypot(a["x"] - b["x"], a["y"] - b["y"])
            assert gap >= 30.0 - 2e-3, (document["name"], a, b)


def test_radios_and_demands_are_as_in_the_paper(documents):
    """3-radio relays, an unlimited GS, the paper's profile and integer demands in 100-1000."""
    for document in documents:
        assert document["relays"] == {"radios": 3}
        assert document["ground_station"] == {"radios": "unlimited"}
        assert document["radio_profile"] == "wap60g-paper"
        for a in document["applications"]:
            assert isinstance(a["demand_mbps"], int) and 100 <= a["demand_mbps"] <= 1000


def test_the_description_names_the_zone_and_its_area(zones, documents):
    """The description records the seed, the zone, its area and the topology."""
    for index in (0, 419):
        zone, topology, size = parse(documents[index])
        text = documents[index]["description"]
        assert text.startswith("skyhaul generate paradise --seed 1:")
        assert f"synthetic zone {zone + 1} of 14 ({zones.area_km2(zone):.2f} km^2" in text
        assert f"topology {topology + 1}, {size} applications" in text


def test_every_document_is_a_valid_instance(documents):
    """All 420 documents pass instance_from_document; the instance keeps the apps and radios."""
    for document in documents:
        instance = instance_from_document(document, source=document["name"])
        assert instance.name == document["name"]
        assert len(instance.applications) == len(document["applications"])
        assert instance.relay_radios.count == 3 and instance.ground_station.unlimited
