"""The ``paradise-multi`` suite: paradise-enough's draws, the neighbouring zones' GSs as candidates.

The committed folder is what the generator writes (all 420 files, byte for byte), zone
adjacency is symmetric and real (the zones' raster cells touch), and every instance keeps its
paradise-enough twin's applications and GS radios, with one candidate per neighbouring zone.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from skyhaul_opt.fileio import dumps_json
from skyhaul_opt.instance import read_instance
from skyhaul_opt.suites.paradise import BOX_M, RASTER_M, ZONES, make_zones
from skyhaul_opt.suites.paradise_multi import paradise_multi_documents, zone_neighbours

INSTANCES = Path(__file__).resolve().parents[2] / "instances"
FOLDER = INSTANCES / "paradise-multi"


@pytest.fixture(scope="module")
def documents():
    """The suite's documents for seed 1."""
    return paradise_multi_documents(1)


@pytest.fixture(scope="module")
def zones():
    """The zones of seed 1 and their neighbours."""
    found = make_zones(1)
    return found, zone_neighbours(found)


def test_committed_files_are_what_the_generator_writes(documents):
    """420 files in the manifest's order, each the generator's text byte for byte."""
    manifest = json.loads((FOLDER / "suite.json").read_text())
    assert manifest["command"] == (
        "skyhaul generate paradise-multi --out instances/paradise-multi --seed 1"
    )
    assert manifest["instances"] == [f"{d['name']}.json" for d in documents]
    assert len(documents) == 420
    for document in documents:
        assert (FOLDER / f"{document['name']}.json").read_text() == dumps_json(document)


def test_neighbours_are_symmetric_and_their_cells_touch(zones):
    """b neighbours a iff a neighbours b; never itself; some raster cells of both are adjacent."""
    found, neighbours = zones
    columns = round(BOX_M[0] / RASTER_M)
    grid = found.label.reshape(-1, columns)
    for a in range(ZONES):
        assert neighbours[a] and a not in neighbours[a]
        for b in neighbours[a]:
            assert a in neighbours[b]
            west, east = grid[:, :-1], grid[:, 1:]
            south, north = grid[:-1, :], grid[1:, :]
            across = ((west == a) & (east == b)) | ((west == b) & (east == a))
            up = ((south == a) & (north == b)) | ((south == b) & (north == a))
            assert across.any() or up.any()


def test_each_instance_is_its_paradise_enough_twin_with_candidate_gss(documents, zones):
    """Same applications and radios as the twin, and a candidate per neighbouring zone.

    The zone's GS is fixed at the origin; each candidate sits at its zone's centroid in the
    zone's frame, with as many radios and no uplink limit.
    """
    found, neighbours = zones
    for document in documents[::37]:
        twin_name = document["name"].replace("paradise-multi", "paradise-enough")
        twin = read_instance(INSTANCES / "paradise-enough" / f"{twin_name}.json")
        instance = read_instance(FOLDER / f"{document['name']}.json")
        assert instance.applications == twin.applications
        zone = int(document["name"].split("-z")[1][:2]) - 1
        own, *candidates = instance.sites
        assert (own.id, own.x, own.y, own.fixed) == ("GS", 0.0, 0.0, True)
        assert own.radios == twin.ground_station
        assert [c.id for c in candidates] == [f"GS-Z{n + 1:02d}" for n in neighbours[zone]]
        for site, other in zip(candidates, neighbours[zone], strict=True):
            expected = found.centroids[other] - found.centroids[zone]
            assert np.allclose((site.x, site.y), expected, atol=1e-3)
            assert site.radios == own.radios and site.uplink is None and not site.fixed
