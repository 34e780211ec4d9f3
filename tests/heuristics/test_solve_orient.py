"""Solve_Orient: the closed form against an LP, and the exact yaw search against fine grids."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import linprog

from skyhaul_opt.geometry import sector_clearance
from skyhaul_opt.heuristics.neighbourhood import neighbourhood
from skyhaul_opt.heuristics.solve_orient import (
    evaluate_orientation,
    orientation_lambda,
    solve_orient,
)
from skyhaul_opt.instance import RadioLayout
from skyhaul_opt.margins import CAPACITY_MARGIN_MBPS, SECTOR_MARGIN_RAD


def random_case(rng, count=None):
    """A UAV at the origin with 1-6 neighbours within 40-300 m, random far-end angles."""
    n = count or int(rng.integers(1, 7))
    radius = rng.uniform(40, 300, n)
    theta = rng.uniform(0, 2 * np.pi, n)
    neighbours = np.column_stack([radius * np.cos(theta), radius * np.sin(theta)])
    far = np.radians(rng.uniform(-15, 15, n))
    loads = rng.uniform(50, 600, n)
    layout = RadioLayout.equally_spaced(int(rng.integers(1, 5)))
    return layout, neighbours, far, loads


def lp_lambda(capacity, radio, loads):
    """max lambda s.t. gamma_b C_b >= lambda T_b, sum_{b in sector} gamma_b <= 1 (HiGHS)."""
    n = len(loads)
    cost = np.zeros(n + 1)
    cost[-1] = -1.0
    rows, rhs = [], []
    for b in range(n):  # lambda T_b - gamma_b C_b <= 0
        row = np.zeros(n + 1)
        row[b], row[-1] = -capacity[b], loads[b]
        rows.append(row)
        rhs.append(0.0)
    for m in np.unique(radio):
        row = np.zeros(n + 1)
        row[:n] = radio == m
        rows.append(row)
        rhs.append(1.0)
    result = linprog(cost, A_ub=np.array(rows), b_ub=rhs, bounds=[(0, None)] * (n + 1))
    assert result.status == 0
    return result.x[-1]


def test_closed_form_matches_the_lp_on_600_random_cases(profile):
    """lambda = min_m 1 / sum T/C equals the LP optimum within 1e-6 relative (DESIGN §4)."""
    rng = np.random.default_rng(7)
    checked = 0
    while checked < 600:
        layout, neighbours, far, loads = random_case(rng)
        yaw = rng.uniform(0, 2 * np.pi)
        o = evaluate_orientation(yaw, (0, 0), layout, neighbours, far, loads, profile)
        if not np.all(o.capacity > 0):
            continue  # a lost link: both give 0, nothing to compare
        assert o.lam == pytest.approx(lp_lambda(o.capacity, o.radio, loads), rel=1e-6)
        # time shares fill each sector exactly and carry lambda_m T_b
        for m in np.unique(o.radio):
            assert o.time_share[o.radio == m].sum() == pytest.approx(1.0)
        checked += 1


def test_the_papers_printed_formula_is_the_inverse():
    """The paper's prod/sum expression equals 1 / sum C/T, not 1 / sum T/C (the misprint)."""
    ratios = np.array([0.3, 0.5, 0.2])  # T_b / C_b in one sector
    printed = np.prod(ratios) / np.sum(np.prod(ratios) / ratios)
    assert printed == pytest.approx(1 / np.sum(1 / ratios))
    assert printed != pytest.approx(1 / ratios.sum())


def _clear_yaws(yaws, layout, neighbours, far, loads, profile):
    """Yaws keeping the margins (sector margin; capacity margin when every link exists)."""
    bearings = np.arctan2(neighbours[:, 1], neighbours[:, 0])
    clearance = sector_clearance(bearings[None, :], yaws[:, None], layout.offsets_array)
    hood = neighbourhood((0, 0), layout, neighbours, far, loads, profile)
    _, _, capacity = hood.links(yaws)
    lost = (capacity <= 0).any(axis=1)
    above = (capacity >= profile.threshold + CAPACITY_MARGIN_MBPS * (1 - 1e-6)).all(axis=1)
    keep = (clearance.min(axis=1) >= SECTOR_MARGIN_RAD * (1 - 1e-6)) & (lost | above)
    return yaws[keep]


def test_exact_yaw_is_at_least_as_good_as_a_0_01_degree_grid(profile):
    """On random cases the continuous optimum matches the best of a 0.01 deg grid.

    Both are compared among the yaws that keep the margins (skyhaul_opt.margins): the search
    never returns a yaw closer than the sector margin to a sector boundary, nor one with a
    link within the capacity margin of the threshold.
    """
    rng = np.random.default_rng(11)
    refined = 0
    for _ in range(60):
        layout, neighbours, far, loads = random_case(rng)
        best = solve_orient((0, 0), layout, neighbours, far, loads, profile)
        case = (layout, neighbours, far, loads, profile)
        grid = _clear_yaws(np.radians(np.arange(0, math.degrees(layout.period), 0.01)), *case)
        values = orientation_lambda(grid, (0, 0), layout, neighbours, far, loads, profile)
        top = values.max()
        assert best.lam >= top * (1 - 1e-9) - 1e-12
        assert 0 <= best.yaw < layout.period
        assert top <= 0 or len(_clear_yaws(np.array([best.yaw]), *case)) == 1
        if top > 0:
            fine = best.yaw + np.radians(np.linspace(-0.02, 0.02, 4001))
            fine = _clear_yaws(fine, *case)
            local = orientation_lambda(fine, (0, 0), layout, neighbours, far, loads, profile)
            assert best.lam >= local.max() * (1 - 1e-9)
            refined += 1
    assert refined >= 30  # 39 of the 60 draws have a positive lambda on the grid today


def test_a_single_neighbour_is_aimed_at_exactly(profile):
    """One neighbour: the yaw puts it on a boresight and lambda = C / T."""
    layout = RadioLayout.equally_spaced(3)
    target = np.array([[100 * math.cos(0.7), 100 * math.sin(0.7)]])
    o = solve_orient((0, 0), layout, target, [0.0], [400.0], profile)
    assert abs(o.alpha[0]) < 1e-8
    assert o.lam == pytest.approx(float(profile.aligned(100.0)) / 400.0)


def test_unlimited_radios_need_no_yaw(profile):
    """An unlimited layout aims a dedicated radio at every neighbour."""
    rng = np.random.default_rng(3)
    _, neighbours, far, loads = random_case(rng, count=4)
    o = solve_orient((0, 0), RadioLayout(None), neighbours, far, loads, profile)
    caps = profile.capacity(np.hypot(*neighbours.T), 0.0, far)
    assert o.lam == pytest.approx(np.min(caps / loads))
    assert np.all(o.radio == -1)


def test_lost_links_give_zero(profile):
    """A neighbour beyond range makes every yaw worthless (lambda 0)."""
    o = solve_orient((0, 0), RadioLayout.equally_spaced(2), [[500, 0]], [0.0], [100.0], profile)
    assert o.lam == 0.0
