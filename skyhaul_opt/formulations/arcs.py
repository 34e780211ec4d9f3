"""Arcs of the DCR MILP: per session, the directed links it may use.

An arc ``i -> j`` of session ``k`` runs from its source or a site to a site or its sink (a
session's GS end is any GS site: a GS is a terminal, never a transit node), over
a link whose best capacity carries ``target * T_k``, and lies on a source-sink path of finite
length (at most ``relay_limit + 1`` hops when a relay limit is known: a simple path through
``h`` relays uses ``h`` distinct sites). A session restricted to some nodes (a neighbourhood
search's fixing) gets only the arcs between them.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import shortest_path

from skyhaul_opt.formulations.kinds import GS, SITE
from skyhaul_opt.formulations.nodes import terminal_nodes


def session_arcs(
    instance, kind, links, c_link, c_cap, demands, need, relay_limit, session_nodes=None
):
    """Per session: directed links it may use, on a short enough source-sink path."""
    best = np.zeros(len(links))
    np.maximum.at(best, c_link, c_cap)
    app_node = terminal_nodes(instance)
    n = len(kind)
    stations = np.flatnonzero(kind == GS)
    found = [[], [], [], []]
    for s, session in enumerate(instance.sessions):
        app = np.array([app_node[session.app]])
        sources, sinks = (app, stations) if session.direction == "upstream" else (stations, app)
        is_source, is_sink = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
        is_source[sources] = is_sink[sinks] = True
        carries = best >= need * demands[s] * (1 - 1e-12)
        if need == 0:
            carries = best > 0
        allowed = None if session_nodes is None else session_nodes[s]
        if allowed is not None:
            carries = carries & allowed[links[:, 0]] & allowed[links[:, 1]]
        tails = []
        for tail_end in (0, 1):
            tail, head = links[:, tail_end], links[:, 1 - tail_end]
            ok = carries & (is_source[tail] | (kind[tail] == SITE))
            ok &= is_sink[head] | (kind[head] == SITE)
            tails.append(np.flatnonzero(ok))
        link_ids = np.concatenate(tails)
        tail = np.concatenate([links[tails[0], 0], links[tails[1], 1]])
        head = np.concatenate([links[tails[0], 1], links[tails[1], 0]])
        graph = coo_matrix((np.ones(len(tail)), (tail, head)), shape=(n, n)).tocsr()
        from_source = shortest_path(graph, indices=sources, unweighted=True).min(axis=0)
        to_sink = shortest_path(graph.T.tocsr(), indices=sinks, unweighted=True).min(axis=0)
        hops = from_source[tail] + 1 + to_sink[head]
        on_path = np.isfinite(hops) & (hops <= (np.inf if relay_limit is None else relay_limit + 1))
        found[0].append(np.full(int(on_path.sum()), s))
        found[1].append(link_ids[on_path])
        found[2].append(tail[on_path])
        found[3].append(head[on_path])
    return tuple(np.concatenate(f).astype(int) if f else np.zeros(0, int) for f in found)
