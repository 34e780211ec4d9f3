"""Conflict colouring: the count against brute-force chromatic numbers, and which method decided."""

from __future__ import annotations

import itertools

import networkx as nx
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from skyhaul_opt.migration.coloring import colour_conflicts
from skyhaul_opt.migration.conflicts import ConflictGraph
from skyhaul_opt.migration.moves import Move

PROVEN = {"dsatur (meets the clique bound)", "dsatur (proven optimal by the milp)", "exact milp"}


def conflicts(count, edges, near=None):
    """A conflict graph of ``count`` moves with the given edges and near-stay marks."""
    moves = [Move(f"V{k}", "relay", (0.0, 0.0), (1.0, 0.0)) for k in range(count)]
    return ConflictGraph(moves, list(edges), list(near or [False] * count))


def with_stay(graph):
    """(vertices, edges) with the STAY vertex as vertex 0 and move k as vertex k + 1."""
    edges = [(a + 1, b + 1) for a, b in graph.edges]
    edges += [(0, v + 1) for v, near in enumerate(graph.near_stay) if near]
    return len(graph.moves) + 1, edges


def chromatic_number(vertices, edges):
    """The least number of colours of a proper colouring, by backtracking."""
    neighbours = [set() for _ in range(vertices)]
    for a, b in edges:
        neighbours[a].add(b)
        neighbours[b].add(a)

    def colourable(k, colour, v):
        if v == vertices:
            return True
        for c in range(min(k, max(colour[:v], default=-1) + 2)):  # symmetry: new colour <= max+1
            if all(colour[u] != c for u in neighbours[v] if u < v):
                colour[v] = c
                if colourable(k, colour, v + 1):
                    return True
        colour[v] = -1
        return False

    return next(k for k in range(1, vertices + 1) if colourable(k, [-1] * vertices, 0))


def clique_number(vertices, edges):
    """The size of a largest clique, by enumerating vertex subsets."""
    adjacent = {frozenset(e) for e in edges}
    for size in range(vertices, 0, -1):
        for subset in itertools.combinations(range(vertices), size):
            if all(frozenset(p) in adjacent for p in itertools.combinations(subset, 2)):
                return size
    return 0


def assert_proper(graph, result):
    """Adjacent moves differ, moves near a staying UAV avoid colour 0, colours are 0..k-1."""
    assert len(result.colour) == len(graph.moves)
    for a, b in graph.edges:
        assert result.colour[a] != result.colour[b]
    for v, near in enumerate(graph.near_stay):
        if near:
            assert result.colour[v] != 0
    used = set(result.colour) | {0}  # colour 0 is the STAY vertex's
    assert used == set(range(result.colours))


@st.composite
def small_graphs(draw):
    """Conflict graphs of up to 7 moves, any density, some moves near a staying UAV."""
    count = draw(st.integers(0, 7))
    pairs = list(itertools.combinations(range(count), 2))
    keep = draw(st.lists(st.booleans(), min_size=len(pairs), max_size=len(pairs)))
    edges = [p for p, k in zip(pairs, keep, strict=True) if k]
    near = draw(st.lists(st.booleans(), min_size=count, max_size=count))
    return conflicts(count, edges, near)


@settings(max_examples=200, deadline=None)
@given(small_graphs())
def test_colour_count_is_the_brute_force_chromatic_number(graph):
    """Up to 7 moves: proper, count = chromatic number, bound = clique number, method honest.

    The graph has 8 vertices with STAY; the method string must name the proof that was used.
    """
    result = colour_conflicts(graph)
    vertices, edges = with_stay(graph)
    assert_proper(graph, result)
    assert result.colours == chromatic_number(vertices, edges)
    assert result.lower_bound == clique_number(vertices, edges)
    assert result.optimal and result.method in PROVEN
    if result.method == "dsatur (meets the clique bound)":
        assert result.colours == result.lower_bound
    if result.method == "dsatur (proven optimal by the milp)":
        assert result.colours > result.lower_bound


def test_the_milp_beats_dsatur_on_a_graph_where_dsatur_is_suboptimal():
    """DSATUR needs 4 colours on this 7-move graph; the exact MILP finds 3 and says so.

    3 is the brute-force chromatic number.
    """
    edges = [(0, 3), (0, 5), (1, 2), (1, 4), (2, 5), (3, 4), (3, 5), (3, 6), (4, 5), (4, 6)]
    near = [False, True, True, False, False, False, True]
    graph = conflicts(7, edges, near)
    vertices, stay_edges = with_stay(graph)
    dsatur = nx.greedy_color(
        nx.Graph(stay_edges), strategy="saturation_largest_first"
    )  # the heuristic alone
    assert max(dsatur.values()) + 1 == 4
    result = colour_conflicts(graph)
    assert_proper(graph, result)
    assert result.colours == chromatic_number(vertices, stay_edges) == 3
    assert (result.method, result.optimal, result.lower_bound) == ("exact milp", True, 3)


def five_cycle():
    """C5: clique number 2, chromatic number 3 -- DSATUR cannot meet the clique bound."""
    return conflicts(5, [(k, (k + 1) % 5) for k in range(5)])


def test_the_milp_proves_dsatur_optimal_when_no_smaller_count_exists():
    """C5: DSATUR's 3 colours are proven optimal by the MILP (2 colours infeasible)."""
    result = colour_conflicts(five_cycle())
    assert_proper(five_cycle(), result)
    assert (result.colours, result.lower_bound, result.optimal) == (3, 2, True)
    assert result.method == "dsatur (proven optimal by the milp)"


def test_beyond_the_exact_limit_dsatur_decides_without_a_proof():
    """C5 with exact_limit=3, C71 with the default 60: DSATUR decides, unproven, bound shown."""
    cycle71 = conflicts(71, [(k, (k + 1) % 71) for k in range(71)])
    for graph, limit in ((five_cycle(), 3), (cycle71, 60)):
        result = colour_conflicts(graph, exact_limit=limit)
        assert_proper(graph, result)
        assert (result.method, result.optimal) == ("dsatur", False)
        assert (result.colours, result.lower_bound) == (3, 2)


def test_a_milp_out_of_time_falls_back_to_dsatur():
    """time_limit=0: the MILP cannot finish, DSATUR's colouring is used and marked unproven."""
    result = colour_conflicts(five_cycle(), time_limit=0.0)
    assert_proper(five_cycle(), result)
    assert result.method == "dsatur (the milp did not finish in time)"
    assert not result.optimal and result.colours == 3


def test_no_moves_need_only_the_operating_altitude():
    """Nothing flies: one colour (the STAY vertex's), an empty colouring."""
    result = colour_conflicts(conflicts(0, []))
    assert (result.colour, result.colours, result.lower_bound) == ([], 1, 1)
    assert result.optimal


def test_a_move_near_a_staying_uav_alone_leaves_colour_0():
    """A single move passing a hovering UAV takes colour 1, so two colours are needed."""
    result = colour_conflicts(conflicts(1, [], [True]))
    assert (result.colour, result.colours) == ([1], 2)


@pytest.mark.parametrize("size", [3, 6])
def test_a_clique_of_moves_gets_one_colour_each(size):
    """K_n of moves, none near a stayer: n colours, meeting the clique bound."""
    graph = conflicts(size, itertools.combinations(range(size), 2))
    result = colour_conflicts(graph)
    assert_proper(graph, result)
    assert result.colours == size
    assert result.method == "dsatur (meets the clique bound)"
