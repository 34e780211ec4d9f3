"""Colour the conflict graph with the fewest colours (Alg. 2, step 2).

Colour 0 is the operating altitude, where the UAVs that stay hover: a special vertex ``STAY``,
adjacent to every move that passes near one of them, is given colour 0, so such moves take
another colour. Methods:

- a clique lower bound (``networkx.max_weight_clique``) and DSATUR
  (``networkx.greedy_color(strategy="saturation_largest_first")``): when DSATUR meets the bound,
  its colouring is optimal;
- otherwise, up to ``exact_limit`` vertices, an assignment MILP with symmetry breaking, solved by
  HiGHS: ``x[v,c]`` binary, ``sum_c x[v,c] = 1``, ``x[u,c] + x[v,c] <= w[c]`` on every edge,
  ``w[c] >= w[c+1]``, minimize ``sum_c w[c]``;
- beyond the limit, or if the MILP does not finish in ``time_limit``, DSATUR's colouring.

The result says which method decided, and whether the count is proven optimal.
"""

from __future__ import annotations

from dataclasses import dataclass

import networkx as nx
import numpy as np

from skyhaul_opt.migration.conflicts import ConflictGraph
from skyhaul_opt.mip.binary import BinaryProgram
from skyhaul_opt.mip.highs import SolverSettings, solve_matrix_model

STAY = "STAY"
EXACT_LIMIT = 60


@dataclass(frozen=True)
class Colouring:
    """Colour per move (0: the operating altitude), the count, and how it was found."""

    colour: list[int]
    colours: int
    method: str
    optimal: bool
    lower_bound: int


def _graph(conflicts: ConflictGraph) -> nx.Graph:
    graph = nx.Graph()
    graph.add_nodes_from(range(len(conflicts.moves)))
    graph.add_edges_from(conflicts.edges)
    graph.add_node(STAY)
    graph.add_edges_from((STAY, v) for v, near in enumerate(conflicts.near_stay) if near)
    return graph


def _normalized(graph: nx.Graph, colour: dict) -> dict:
    """Relabel colours so that STAY has colour 0 and colours are 0..k-1 by first use."""
    order = {colour[STAY]: 0}
    for node in sorted((n for n in graph if n != STAY), key=int):
        order.setdefault(colour[node], len(order))
    return {node: order[c] for node, c in colour.items()}


def _milp(graph: nx.Graph, colours: int, time_limit: float) -> tuple[str, dict | None]:
    """Colour with at most ``colours`` colours.

    Returns ``("optimal", colouring)``, ``("infeasible", None)``, or ``("unknown", None)`` at
    the time limit.
    """
    nodes = [STAY, *sorted((n for n in graph if n != STAY), key=int)]
    index = {n: k for k, n in enumerate(nodes)}
    n, k = len(nodes), colours
    x = lambda v, c: v * k + c  # noqa: E731 - column of x[v, c]
    w = lambda c: n * k + c  # noqa: E731 - column of w[c]
    program = BinaryProgram(n * k + k)
    program.cost[n * k :] = 1.0
    for v in range(n):
        program.add([(x(v, c), 1.0) for c in range(k)], 1, 1)
    for a, b in graph.edges:
        for c in range(k):
            program.add([(x(index[a], c), 1.0), (x(index[b], c), 1.0), (w(c), -1.0)], -np.inf, 0)
    for c in range(k - 1):
        program.add([(w(c), 1.0), (w(c + 1), -1.0)], 0, np.inf)
    program.add([(x(0, 0), 1.0)], 1, 1)  # STAY takes colour 0
    outcome = solve_matrix_model(program.model(), SolverSettings(time_limit=time_limit))
    if outcome.status == "infeasible":
        return "infeasible", None
    if outcome.status != "optimal" or outcome.values is None:
        return "unknown", None
    values = outcome.values[: n * k].reshape(n, k)
    return "optimal", {node: int(np.argmax(values[index[node]])) for node in nodes}


def colour_conflicts(
    conflicts: ConflictGraph, exact_limit: int = EXACT_LIMIT, time_limit: float = 10.0
) -> Colouring:
    """Colour the moves with the fewest colours (colour 0 = the operating altitude).

    Parameters
    ----------
    conflicts
        The conflict graph.
    exact_limit
        Most moves (vertices of the conflict graph) given to the exact MILP.
    time_limit
        Seconds allowed to the MILP.
    """
    graph = _graph(conflicts)
    clique, _ = nx.max_weight_clique(graph, weight=None)
    bound = max(1, len(clique))
    greedy = _normalized(graph, nx.greedy_color(graph, strategy="saturation_largest_first"))
    colours = max(greedy.values()) + 1
    method, optimal, chosen = "dsatur", colours == bound, greedy
    if optimal:
        method = "dsatur (meets the clique bound)"
    elif len(conflicts.moves) <= exact_limit:  # moves only, not the STAY vertex
        for k in range(bound, colours):
            status, exact = _milp(graph, k, time_limit)
            if status == "optimal":
                assert exact is not None  # _milp returns a colouring with "optimal"
                chosen = _normalized(graph, exact)
                method, optimal = "exact milp", True
                break
            if status == "unknown":
                method = "dsatur (the milp did not finish in time)"
                break
        else:  # every smaller count is infeasible: DSATUR's count is optimal
            method, optimal = "dsatur (proven optimal by the milp)", True
    colour = [chosen[v] for v in range(len(conflicts.moves))]
    return Colouring(colour, max(chosen.values()) + 1, method, optimal, bound)
