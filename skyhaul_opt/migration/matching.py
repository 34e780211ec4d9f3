"""M2BM: min-max (bottleneck) bipartite matching of old relay positions to new ones.

Relays are interchangeable, so moving the fleet from one configuration to the next is an
assignment; the migration lasts as long as its longest flight, so the assignment minimizes
the longest distance (the bottleneck). Three implementations:

- :func:`bottleneck_paper`: the paper's Alg. 2, step 1, literally: sort the edges by weight,
  add them one at a time to a flow network, and re-run max-flow (networkx) until the matching is
  perfect. The reference.
- :func:`bottleneck_threshold`: the fast default: a binary search over the sorted distinct
  distances between a lower bound (every old and every new position needs some edge) and an
  upper bound (the longest edge of a minimum-total assignment), each step a maximum bipartite
  matching on the edges at or below the threshold. The matching is a unit-capacity max-flow
  solved by Dinic's algorithm (``scipy.sparse.csgraph.maximum_flow``), which on these graphs
  is as fast as scipy's Hopcroft-Karp at its best and far steadier.
- :func:`min_total_at_bottleneck`: the second pass: among the matchings that reach the optimal
  bottleneck, the one of least total distance (a linear assignment restricted to the edges at or
  below the bottleneck).

References
----------
R. K. Sheshadri et al., "SkyHaul", Alg. 2 "De-conflicted Configuration Migration".
R. E. Burkard, M. Dell'Amico, S. Martello, *Assignment Problems* (SIAM 2009), section 6.2
(threshold algorithms for the linear bottleneck assignment problem).
"""

from __future__ import annotations

from dataclasses import dataclass

import networkx as nx
import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import maximum_flow

METHODS = ("threshold", "paper")


@dataclass(frozen=True)
class Matching:
    """A perfect matching: ``target[i]`` is the new position of old position ``i``."""

    target: np.ndarray
    bottleneck: float
    total: float


def distances(old: np.ndarray, new: np.ndarray) -> np.ndarray:
    """Euclidean distance matrix, shape ``(len(old), len(new))``."""
    old, new = np.atleast_2d(np.asarray(old, float)), np.atleast_2d(np.asarray(new, float))
    delta = old[:, None, :] - new[None, :, :]
    return np.sqrt(np.sum(delta * delta, axis=-1))


def _matching(cost: np.ndarray, target: np.ndarray) -> Matching:
    chosen = cost[np.arange(len(target)), target]
    return Matching(target.astype(int), float(chosen.max(initial=0.0)), float(chosen.sum()))


def bottleneck_paper(cost: np.ndarray) -> Matching:
    """The paper's algorithm: add edges in increasing weight, re-run max-flow each time.

    Parameters
    ----------
    cost
        Square distance matrix.

    Returns
    -------
    Matching
        A bottleneck-optimal perfect matching.
    """
    n = len(cost)
    if n == 0:
        return Matching(np.zeros(0, int), 0.0, 0.0)
    order = np.argsort(cost, axis=None, kind="stable")
    graph = nx.DiGraph()
    for i in range(n):
        graph.add_edge("s", ("o", i), capacity=1)
        graph.add_edge(("n", i), "t", capacity=1)
    for flat in order:
        i, j = divmod(int(flat), n)
        graph.add_edge(("o", i), ("n", j), capacity=1)
        value, flow = nx.maximum_flow(graph, "s", "t")
        if value == n:
            target = np.empty(n, dtype=int)
            for a in range(n):
                for (_, b), f in flow[("o", a)].items():
                    if f > 0.5:
                        target[a] = b
            return _matching(cost, target)
    raise AssertionError("a complete bipartite graph always has a perfect matching")


def _perfect_at(cost: np.ndarray, threshold: float) -> np.ndarray | None:
    """A perfect matching using only edges of cost <= threshold, or None.

    The test is a unit-capacity max-flow (Dinic's algorithm in scipy); on these graphs it is
    steadier than scipy's Hopcroft-Karp, whose time varies by a factor of thirty between
    neighbouring thresholds.
    """
    n = len(cost)
    rows, cols = np.nonzero(cost <= threshold)
    source, sink = 2 * n, 2 * n + 1
    tails = np.concatenate([np.full(n, source), rows, n + np.arange(n)])
    heads = np.concatenate([np.arange(n), n + cols, np.full(n, sink)])
    graph = csr_matrix(
        (np.ones(len(tails), dtype=np.int32), (tails, heads)), shape=(2 * n + 2, 2 * n + 2)
    )
    result = maximum_flow(graph, source, sink, method="dinic")
    if result.flow_value < n:
        return None
    flow = result.flow.tocoo()
    used = (flow.data > 0) & (flow.row < n) & (flow.col >= n) & (flow.col < 2 * n)
    target = np.empty(n, dtype=int)
    target[flow.row[used]] = flow.col[used] - n
    return target


def bottleneck_threshold(cost: np.ndarray) -> Matching:
    """Bottleneck-optimal perfect matching by threshold binary search (max-flow per step).

    Parameters
    ----------
    cost
        Square distance matrix.

    Returns
    -------
    Matching
        A bottleneck-optimal perfect matching (not yet of least total distance).
    """
    n = len(cost)
    if n == 0:
        return Matching(np.zeros(0, int), 0.0, 0.0)
    lower = max(float(cost.min(axis=1).max()), float(cost.min(axis=0).max()))
    rows, cols = linear_sum_assignment(cost)
    upper_target = cols[np.argsort(rows)]
    upper = float(cost[np.arange(n), upper_target].max())
    values = np.unique(cost[(cost >= lower) & (cost <= upper)])
    best = upper_target
    lo, hi = 0, len(values) - 1  # values[hi] is feasible (the assignment's bottleneck)
    while lo < hi:
        mid = (lo + hi) // 2
        found = _perfect_at(cost, values[mid])
        if found is None:
            lo = mid + 1
        else:
            hi, best = mid, found
    return _matching(cost, np.asarray(best))


def min_total_at_bottleneck(cost: np.ndarray, bottleneck: float) -> Matching:
    """Least total distance among the perfect matchings whose longest edge <= ``bottleneck``."""
    n = len(cost)
    if n == 0:
        return Matching(np.zeros(0, int), 0.0, 0.0)
    # exact: the bottleneck is an entry of ``cost`` (the longest edge of a matching), so no
    # tolerance is needed, and one would admit edges a hair longer than the bottleneck
    allowed = np.where(cost <= bottleneck, cost, np.inf)
    rows, cols = linear_sum_assignment(allowed)
    return _matching(cost, cols[np.argsort(rows)])


def m2bm(cost: np.ndarray, method: str = "threshold") -> Matching:
    """Bottleneck-optimal matching of least total distance.

    Parameters
    ----------
    cost
        Square distance matrix.
    method
        ``"threshold"`` (fast, default) or ``"paper"`` (the reference) for the first pass.
    """
    if method not in METHODS:
        raise ValueError(f"unknown M2BM method {method!r} (known: {', '.join(METHODS)})")
    first = bottleneck_paper(cost) if method == "paper" else bottleneck_threshold(cost)
    return min_total_at_bottleneck(cost, first.bottleneck)
