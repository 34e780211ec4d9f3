"""M2BM: bottleneck matchings checked against brute force and independent bounds."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import maximum_bipartite_matching

from skyhaul_opt.migration.matching import (
    bottleneck_paper,
    bottleneck_threshold,
    distances,
    m2bm,
    min_total_at_bottleneck,
)

FIRST_PASSES = {"threshold": bottleneck_threshold, "paper": bottleneck_paper}
TOL = 1e-9

coordinate = st.floats(-100, 100, allow_nan=False, allow_infinity=False, allow_subnormal=False)
float_point = st.tuples(coordinate, coordinate)
grid_point = st.tuples(st.integers(0, 3), st.integers(0, 3)).map(
    lambda p: (float(p[0]), float(p[1]))
)
coarse_point = st.tuples(st.integers(-4, 4), st.integers(-4, 4)).map(
    lambda p: (p[0] / 2.0, p[1] / 2.0)
)


@st.composite
def point_sets(draw, max_n=7):
    """Two point sets of equal size: float, integer-grid (many ties) or mixed coordinates."""
    n = draw(st.integers(1, max_n))
    kind = draw(st.sampled_from(["float", "grid", "coarse", "mixed"]))
    old_kind, new_kind = {
        "float": (float_point, float_point),
        "grid": (grid_point, grid_point),
        "coarse": (coarse_point, coarse_point),
        "mixed": (grid_point, float_point),
    }[kind]
    old = draw(st.lists(old_kind, min_size=n, max_size=n))
    new = draw(st.lists(new_kind, min_size=n, max_size=n))
    return np.array(old, dtype=float), np.array(new, dtype=float)


def all_permutations(n):
    """Every permutation of ``range(n)``, one per row."""
    return np.array(list(itertools.permutations(range(n))), dtype=int).reshape(-1, n)


def brute_force(cost):
    """(optimal bottleneck, least total among the permutations that reach it)."""
    n = len(cost)
    chosen = cost[np.arange(n), all_permutations(n)]
    longest = chosen.max(axis=1)
    bottleneck = longest.min()
    return float(bottleneck), float(chosen[longest <= bottleneck].sum(axis=1).min())


def assert_consistent(matching, cost):
    """The target is a permutation and the reported bottleneck and total are its own."""
    n = len(cost)
    target = np.asarray(matching.target)
    assert target.shape == (n,)
    assert sorted(target.tolist()) == list(range(n))
    chosen = cost[np.arange(n), target]
    assert matching.bottleneck == pytest.approx(chosen.max(initial=0.0), abs=TOL)
    assert matching.total == pytest.approx(chosen.sum(), abs=TOL)


@settings(max_examples=150, deadline=None)
@given(point_sets(max_n=7))
def test_both_first_passes_reach_the_brute_force_bottleneck(points):
    """Threshold search, the paper's algorithm and brute force agree on the bottleneck."""
    cost = distances(*points)
    optimum, _ = brute_force(cost)
    for first_pass in FIRST_PASSES.values():
        matching = first_pass(cost)
        assert_consistent(matching, cost)
        assert matching.bottleneck == pytest.approx(optimum, abs=TOL)


@settings(max_examples=150, deadline=None)
@given(point_sets(max_n=6))
def test_second_pass_is_the_least_total_among_bottleneck_optimal_matchings(points):
    """Second pass: bottleneck kept, total never longer, brute-force least at the bottleneck.

    Least total among the permutations that reach the optimal bottleneck, from either pass.
    """
    cost = distances(*points)
    optimum, least_total = brute_force(cost)
    for first_pass in FIRST_PASSES.values():
        first = first_pass(cost)
        second = min_total_at_bottleneck(cost, first.bottleneck)
        assert_consistent(second, cost)
        assert second.bottleneck <= first.bottleneck + TOL
        assert second.bottleneck == pytest.approx(optimum, abs=TOL)
        assert second.total <= first.total + TOL
        assert second.total == pytest.approx(least_total, abs=TOL)


@settings(max_examples=100, deadline=None)
@given(point_sets(max_n=7))
def test_m2bm_methods_agree_on_bottleneck_and_total(points):
    """m2bm(method="paper") and m2bm(method="threshold") give the same bottleneck and total."""
    cost = distances(*points)
    paper, threshold = m2bm(cost, method="paper"), m2bm(cost, method="threshold")
    assert_consistent(paper, cost)
    assert_consistent(threshold, cost)
    assert paper.bottleneck == pytest.approx(threshold.bottleneck, abs=TOL)
    assert paper.total == pytest.approx(threshold.total, abs=TOL)


def test_distances_is_the_euclidean_matrix():
    """distances(old, new)[i, j] is |old[i] - new[j]|, shape (len(old), len(new))."""
    old = np.array([[0.0, 0.0], [3.0, 4.0]])
    new = np.array([[3.0, 0.0], [0.0, 4.0], [6.0, 8.0]])
    assert distances(old, new).shape == (2, 3)
    assert distances(old, new) == pytest.approx(np.array([[3.0, 4.0, 10.0], [4.0, 3.0, 5.0]]))


@pytest.mark.parametrize("method", ["threshold", "paper"])
def test_no_positions_give_an_empty_matching(method):
    """n = 0: an empty target, bottleneck and total 0, for every pass."""
    cost = distances(np.zeros((0, 2)), np.zeros((0, 2)))
    assert cost.shape == (0, 0)
    for matching in (FIRST_PASSES[method](cost), m2bm(cost, method)):
        assert matching.target.shape == (0,)
        assert (matching.bottleneck, matching.total) == (0.0, 0.0)
    second = min_total_at_bottleneck(cost, 0.0)
    assert second.target.shape == (0,) and second.total == 0.0


@pytest.mark.parametrize("method", ["threshold", "paper"])
def test_one_position_is_matched_to_the_only_target(method):
    """n = 1: the single old position goes to the single new one; bottleneck = total = d."""
    cost = distances(np.array([[1.0, 2.0]]), np.array([[4.0, 6.0]]))
    for matching in (FIRST_PASSES[method](cost), m2bm(cost, method)):
        assert matching.target.tolist() == [0]
        assert matching.bottleneck == pytest.approx(5.0)
        assert matching.total == pytest.approx(5.0)


@pytest.mark.parametrize("method", ["threshold", "paper"])
def test_identical_positions_need_no_flight(method):
    """Old = new (in another order): bottleneck and total 0, each point matched to itself."""
    old = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0], [10.0, 10.0], [5.0, 5.0]])
    order = [3, 0, 4, 1, 2]
    matching = m2bm(distances(old, old[order]), method)
    assert (matching.bottleneck, matching.total) == (0.0, 0.0)
    assert [order[j] for j in matching.target] == list(range(5))


@pytest.mark.parametrize("method", ["threshold", "paper"])
def test_coincident_points_are_all_ties(method):
    """Every old point at one spot, every new point at another: any permutation is optimal."""
    old = np.zeros((4, 2))
    new = np.tile([3.0, 4.0], (4, 1))
    matching = m2bm(distances(old, new), method)
    assert_consistent(matching, distances(old, new))
    assert matching.bottleneck == pytest.approx(5.0)
    assert matching.total == pytest.approx(20.0)


def _large_cases():
    rng = np.random.default_rng(20240611)
    uniform = (rng.uniform(0, 1000, (200, 2)), rng.uniform(0, 1000, (200, 2)))
    lattice = (
        rng.integers(0, 15, (200, 2)).astype(float) * 10.0,
        rng.integers(0, 15, (200, 2)).astype(float) * 10.0,
    )
    return {"uniform": uniform, "lattice-ties": lattice}


@pytest.mark.parametrize("case", ["uniform", "lattice-ties"])
def test_threshold_at_n_200_is_optimal_by_independent_bounds(case):
    """n = 200: the threshold bottleneck is optimal, by bounds independent of the solver.

    It is at most the linear assignment's longest edge and at least the row/column bound, its
    matching reaches it, and the edges strictly below it admit no perfect matching (scipy's
    Hopcroft-Karp) -- so no matching has a shorter longest edge.
    """
    old, new = _large_cases()[case]
    cost = distances(old, new)
    n = len(cost)
    matching = bottleneck_threshold(cost)
    assert_consistent(matching, cost)
    rows, cols = linear_sum_assignment(cost)
    assert matching.bottleneck <= cost[rows, cols].max()
    assert matching.bottleneck >= max(cost.min(axis=1).max(), cost.min(axis=0).max())
    below = csr_matrix((cost < matching.bottleneck).astype(np.int8))
    matched = maximum_bipartite_matching(below, perm_type="column")
    assert np.count_nonzero(matched >= 0) < n
    at = csr_matrix((cost <= matching.bottleneck).astype(np.int8))
    assert np.count_nonzero(maximum_bipartite_matching(at, perm_type="column") >= 0) == n

    second = min_total_at_bottleneck(cost, matching.bottleneck)
    assert_consistent(second, cost)
    assert second.bottleneck <= matching.bottleneck
    assert second.total <= matching.total + TOL
    assert second.total >= cost[rows, cols].sum() - TOL  # no assignment beats the unrestricted one


@pytest.mark.parametrize("n", [12, 20])
def test_paper_and_threshold_agree_beyond_brute_force(n):
    """Beyond brute force (n = 12, 20; lattice ties), the paper and threshold passes agree."""
    rng = np.random.default_rng(n)
    cost = distances(
        rng.integers(0, 6, (n, 2)).astype(float), rng.integers(0, 6, (n, 2)).astype(float)
    )
    paper, threshold = bottleneck_paper(cost), bottleneck_threshold(cost)
    assert_consistent(paper, cost)
    assert_consistent(threshold, cost)
    assert paper.bottleneck == pytest.approx(threshold.bottleneck, abs=TOL)


def test_an_unknown_matching_method_is_refused():
    """m2bm(cost, method="hungarian") should be refused, not silently run the threshold pass."""
    cost = distances(np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([[0.0, 1.0], [1.0, 1.0]]))
    with pytest.raises(ValueError, match="hungarian"):
        m2bm(cost, method="hungarian")


def test_the_second_pass_admits_no_edge_a_hair_over_the_bottleneck():
    """Hypothesis' case: sources 1e-5 m apart, targets 7 m apart.

    The bottleneck is 7 (cross matching, total 7.00001); the straight matching's long edge is
    7.000000000007, a relative 1e-12 over it. A tolerance once admitted that edge and returned a
    matching above the bottleneck; the second pass now keeps edges <= the bottleneck exactly.
    """
    cost = distances(np.array([[0.0, 0.0], [0.0, 1e-5]]), np.array([[0.0, 0.0], [7.0, 0.0]]))
    matching = m2bm(cost)
    assert matching.bottleneck == 7.0 and matching.target.tolist() == [1, 0]
    assert matching.total == pytest.approx(7.00001, abs=1e-12)
