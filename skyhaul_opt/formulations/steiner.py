"""``--method milp-steiner``: the minimum number of Steiner points (relays) on the MILP's grid.

The DCR model with the capacity side removed: no yaws, no time sharing, no capacity rows.
An arc ``i -> j`` exists for session ``k`` when the aligned link can carry the session's
demand (``D_ij <= max_range(T_k)``); relays are the grid sites that the routes use, never two
closer than the safety distance. Minimizing relays gives the exact Steiner minimum *on this
grid*: a lower bound for DCR on the same grid (every DCR solution is Steiner-feasible), but
not for the continuous problem, where relays may sit between grid points.

The configuration it returns gets Solve_Orient yaws and goes through the verifier like any
other; its ``lambda`` is whatever the verifier measures (it ignores capacity sharing).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from skyhaul_opt.configuration.model import PathShare, SolverOutput
from skyhaul_opt.errors import NoSolutionError
from skyhaul_opt.formulations.grid import Discretization, GridParameters, discretize
from skyhaul_opt.heuristics.orient_all import orient_configuration
from skyhaul_opt.instance.model import GS_ID, Instance
from skyhaul_opt.instance.naming import relay_namer
from skyhaul_opt.mip.binary import BinaryProgram
from skyhaul_opt.mip.highs import SolverSettings, solve_matrix_model
from skyhaul_opt.workload import DEFAULT_LIMITS, WorkLimits, check_grid, check_tables


@dataclass
class SteinerResult:
    """The grid Steiner optimum: status, relays, bound, and the routes (node names)."""

    status: str
    relays: int | None
    bound: float | None
    sites: np.ndarray
    paths: dict[str, list[str]]
    seconds: float
    model_size: dict[str, int]


def grid_steiner(
    instance: Instance,
    grid: GridParameters | None = None,
    settings: SolverSettings | None = None,
    discretization: Discretization | None = None,
    limits: WorkLimits = DEFAULT_LIMITS,
) -> SteinerResult:
    """Solve the connectivity-only relay placement on the grid.

    Parameters
    ----------
    instance
        The instance.
    grid
        Grid parameters (the same generator as ``--method milp``).
    settings
        Solver limits.
    discretization
        Use these sites instead of generating them from ``grid``.
    limits
        Work limits on the grid and the distance table, checked before they are built.

    Returns
    -------
    SteinerResult
        ``relays`` is ``None`` when no solution was found.
    """
    begin = time.perf_counter()
    if discretization is None:
        check_grid(instance, "milp-steiner", grid or GridParameters(), limits)
        discretization = discretize(instance, grid or GridParameters())
    check_tables(instance, "milp-steiner", discretization.sites, 1, 1, limits)
    sites = discretization.sites
    apps = instance.app_positions
    positions = np.vstack([[0.0, 0.0], apps, sites])
    k_apps, n = len(apps), len(positions)
    first_site = 1 + k_apps
    delta = positions[:, None, :] - positions[None, :, :]
    dist = np.hypot(delta[..., 0], delta[..., 1])
    sessions = instance.sessions
    app_node = {a.id: i for i, a in enumerate(instance.applications, start=1)}

    tails, heads, owner = [], [], []
    for s, session in enumerate(sessions):
        reach = instance.profile.max_range(session.demand)
        reach = -1.0 if np.isnan(reach) else float(reach)
        app = app_node[session.app]
        source, sink = (app, 0) if session.direction == "upstream" else (0, app)
        allowed_tail = np.zeros(n, dtype=bool)
        allowed_tail[first_site:] = True
        allowed_tail[source] = True
        allowed_head = np.zeros(n, dtype=bool)
        allowed_head[first_site:] = True
        allowed_head[sink] = True
        ok = (dist <= reach) & allowed_tail[:, None] & allowed_head[None, :]
        np.fill_diagonal(ok, False)
        t, h = np.nonzero(ok)
        tails.append(t)
        heads.append(h)
        owner.append(np.full(len(t), s))
    tail, head, arc_s = (np.concatenate(v) for v in (tails, heads, owner))
    n_sites, n_arcs = len(sites), len(tail)
    u0, x0 = 0, n_sites  # columns: u (sites), x (arcs)
    count = n_sites + n_arcs

    program = BinaryProgram(count)
    add = program.add

    for s, session in enumerate(sessions):
        app = app_node[session.app]
        source, sink = (app, 0) if session.direction == "upstream" else (0, app)
        mine = np.flatnonzero(arc_s == s)
        add([(x0 + a, 1.0) for a in mine[tail[mine] == source]], 1, 1)
        add([(x0 + a, 1.0) for a in mine[head[mine] == sink]], 1, 1)
        for p in range(n_sites):
            node = first_site + p
            into = mine[head[mine] == node]
            out = mine[tail[mine] == node]
            if len(into) == 0 and len(out) == 0:
                continue
            add([(x0 + a, 1.0) for a in into] + [(x0 + a, -1.0) for a in out], 0, 0)
            add([(x0 + a, 1.0) for a in into] + [(u0 + p, -1.0)], -np.inf, 0)
    safety = instance.flight.safety_distance
    site_gap = dist[first_site:, first_site:]
    for p, q in zip(*np.nonzero(np.triu(site_gap < safety, k=1)), strict=True):
        add([(u0 + p, 1.0), (u0 + q, 1.0)], -np.inf, 1)
    if instance.max_relays is not None:
        add([(u0 + p, 1.0) for p in range(n_sites)], -np.inf, instance.max_relays)

    program.cost[:n_sites] = 1.0
    outcome = solve_matrix_model(program.model(), settings or SolverSettings())
    paths: dict[str, list[str]] = {}
    node_paths: dict[str, list[int]] = {}
    relays = None
    used = np.zeros(0, dtype=int)
    if outcome.values is not None:
        x = outcome.values[x0:]
        used_nodes: set[int] = set()
        for s, session in enumerate(sessions):
            app = app_node[session.app]
            source, sink = (app, 0) if session.direction == "upstream" else (0, app)
            nxt = {int(tail[a]): int(head[a]) for a in np.flatnonzero((arc_s == s) & (x > 0.5))}
            node_path = [source]
            while node_path[-1] != sink:
                node_path.append(nxt[node_path[-1]])
            used_nodes.update(v for v in node_path if v >= first_site)
            node_paths[session.id] = node_path
        used = np.array(sorted(used_nodes), dtype=int)
        relays = len(used)
        names = {0: GS_ID, **{i: a.id for i, a in enumerate(instance.applications, start=1)}}
        name = relay_namer(instance)
        names.update({int(v): name(k) for k, v in enumerate(used, start=1)})
        paths = {sid: [names[v] for v in p] for sid, p in node_paths.items()}
    return SteinerResult(
        status=outcome.status,
        relays=relays,
        bound=outcome.bound,
        sites=positions[used] if len(used) else np.zeros((0, 2)),
        paths=paths,
        seconds=time.perf_counter() - begin,
        model_size={"sites": n_sites, "arcs": n_arcs, "constraints": program.rows},
    )


def solve_milp_steiner(
    instance: Instance,
    grid: GridParameters | None = None,
    settings: SolverSettings | None = None,
    limits: WorkLimits = DEFAULT_LIMITS,
) -> SolverOutput:
    """``--method milp-steiner``: the grid Steiner optimum, oriented by Solve_Orient.

    Raises
    ------
    NoSolutionError
        When no Steiner solution was found on the grid.
    """
    result = grid_steiner(instance, grid, settings, limits=limits)
    if result.relays is None:
        raise NoSolutionError(f"{instance.source}: milp-steiner: {result.status} on this grid")
    name = relay_namer(instance)
    relays = [(name(k), float(x), float(y)) for k, (x, y) in enumerate(result.sites, start=1)]
    routes = {sid: (PathShare(tuple(path), 1.0),) for sid, path in result.paths.items()}
    configuration = orient_configuration(instance, relays, routes)
    proven = "proven optimal" if result.status == "optimal" else result.status
    statistics = {
        "status": result.status,
        "proven_optimal": result.status == "optimal",
        "note": f"the grid Steiner minimum is {result.relays} relay(s) ({proven})",
        "steiner_relays": result.relays,
        "bound": result.bound,
        "milp_seconds": result.seconds,
        "model": result.model_size,
    }
    parameters = {"grid": (grid or GridParameters()).record()}
    return SolverOutput(configuration, parameters=parameters, statistics=statistics)
