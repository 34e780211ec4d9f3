"""The angular step's geometry: disc vertices, the batched yaw screen, the pair pre-screen."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from skyhaul_opt.heuristics.contraction import Contractor
from skyhaul_opt.heuristics.contraction_region import (
    INSIDE_TOL,
    contraction_points,
    disc_vertices,
)
from skyhaul_opt.heuristics.neighbourhood import best_lambda_on_grid
from skyhaul_opt.heuristics.radial import radial_step
from skyhaul_opt.heuristics.solve_orient import orientation_lambda
from skyhaul_opt.heuristics.working import Working
from skyhaul_opt.instance import RadioLayout, instance_from_document
from skyhaul_opt.instance.random_instances import random_document


def reference_vertices(centres, radii):
    """Pairwise circle crossings inside every disc, one pair at a time (the textbook way)."""
    kept = []
    for a, b in itertools.combinations(range(len(centres)), 2):
        (xa, ya), (xb, yb) = centres[a], centres[b]
        gap = math.hypot(xb - xa, yb - ya)
        ra, rb = radii[a], radii[b]
        if gap == 0 or gap > ra + rb or gap < abs(ra - rb):
            continue
        along = (ra * ra - rb * rb + gap * gap) / (2 * gap)
        height = math.sqrt(max(ra * ra - along * along, 0.0))
        mx, my = xa + along * (xb - xa) / gap, ya + along * (yb - ya) / gap
        for sign in (1, -1):
            p = (mx - sign * height * (yb - ya) / gap, my + sign * height * (xb - xa) / gap)
            if all(
                math.hypot(p[0] - cx, p[1] - cy) <= r + INSIDE_TOL
                for (cx, cy), r in zip(centres, radii, strict=True)
            ):
                kept.append(p)
    return np.array(kept).reshape(-1, 2)


def test_disc_vertices_match_the_pairwise_reference_on_random_discs():
    """The vectorized crossings equal a scalar reference, in the same order, on 300 cases."""
    rng = np.random.default_rng(7)
    for _ in range(300):
        n = int(rng.integers(1, 7))
        centres = rng.uniform(-300, 300, (n, 2))
        radii = rng.uniform(50, 500, n)
        np.testing.assert_allclose(
            disc_vertices(centres, radii), reference_vertices(centres, radii), atol=1e-9
        )


@pytest.mark.parametrize("radios", [None, 1, 3, 4])
def test_batched_yaw_screen_equals_orientation_lambda_point_by_point(radios, profile):
    """best_lambda_on_grid gives, per point, the max of orientation_lambda over the same yaws."""
    rng = np.random.default_rng(11 + (radios or 0))
    layout = RadioLayout(None) if radios is None else RadioLayout.equally_spaced(radios)
    yaws = np.linspace(0.0, 2 * math.pi / (radios or 1), 36, endpoint=False)
    for _ in range(40):
        n = int(rng.integers(1, 6))
        neighbours = rng.uniform(-250, 250, (n, 2))
        loads = rng.uniform(50, 600, n)
        points = rng.uniform(-150, 150, (int(rng.integers(1, 9)), 2))
        batched = best_lambda_on_grid(points, yaws, layout, neighbours, loads, profile)
        one_by_one = [
            orientation_lambda(yaws, p, layout, neighbours, np.zeros(n), loads, profile).max()
            for p in points
        ]
        np.testing.assert_allclose(batched, one_by_one, rtol=1e-12)


@pytest.mark.parametrize("seed", [3, 4, 5])
def test_pair_prescreen_only_rules_out_pairs_whose_region_is_empty(seed):
    """Every relay pair that the vectorized pre-screen drops has no contraction candidate."""
    rng = np.random.default_rng(seed)
    document = random_document(rng, f"screen-{seed}", 12, 900.0, gs_radios="unlimited")
    instance = instance_from_document(document)
    radial = radial_step(instance, 1.0)
    assert radial is not None
    contractor = Contractor(Working(instance, radial.configuration), 1.0, radial.sector, True)
    relays = sorted(contractor.working.relays)
    screened = contractor._empty_regions(relays)
    assert screened, "the pre-screen should rule out some pairs on a 12-app instance"
    for i, j in screened:
        _, centres, reach, _ = contractor._region(i, j)
        assert not np.all(np.isfinite(reach)) or len(contraction_points(centres, reach)) == 0


@pytest.mark.parametrize("seed", range(4))
def test_working_raw_capacity_is_the_verifiers_link_capacity(seed):
    """The acceptance's early exit prices links as the verifier does.

    ``Working.raw_capacity``, clipped by the profile, equals the capacity the verifier reports
    for every link of a radial configuration (3-radio GS, random yaws), so a link the early
    exit finds clearly below the threshold is one the verifier rejects.
    """
    from skyhaul_opt.verifier import verify

    rng = np.random.default_rng(seed)
    document = random_document(rng, f"raw-{seed}", 6, 600.0, gs_radios=3, demand_mbps=(50, 300))
    instance = instance_from_document(document)
    radial = radial_step(instance, 0.5)
    assert radial is not None
    working = Working(instance, radial.configuration)
    for node in working.relays:
        working.yaw[node] = float(rng.uniform(0, 2 * math.pi))  # links off boresight too
    report = verify(instance, working.configuration(), target=0.5, fairness=False)
    where = {tuple(working.position[r]): r for r in working.relays}
    rename = {r.id: where[(r.x, r.y)] for r in working.configuration().relays}
    assert report.links
    for link in report.links:
        u, v = rename.get(link.u, link.u), rename.get(link.v, link.v)
        raw = working.raw_capacity(u, v)
        assert float(instance.profile.clip(raw)) == pytest.approx(link.capacity, abs=1e-9)
