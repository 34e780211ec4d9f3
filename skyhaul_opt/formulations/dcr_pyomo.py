r"""The DCR program as a Pyomo model: the readable formal statement (DESIGN §3).

Symbols (paper, section "SkyHaul Design", program DCR; DESIGN §3):

- ``N``: nodes; ``0`` is the GS UAV, ``K_apps`` the application UAVs, ``P`` candidate sites.
- ``K``: sessions ``k`` with demand ``T_k``, source and sink (the application and node 0,
  reversed for a downstream session).
- ``Y_i``: yaw set of node ``i`` (GS and sites); applications aim at their neighbour.
- ``E``: links ``{i, j}`` within range; ``G``: yaw combinations ``(i, o, j, p)`` of a link
  with capacity ``C[i,o,j,p] = Cap(D_ij, alpha_i(o), alpha_j(p))``.
- ``R``: radios ``(i, o, m)``: radio ``m`` of node ``i`` at yaw ``o``.

Variables:

- ``z[i,o]`` binary: node ``i`` operates at yaw ``o``; ``u[p] = sum_o z[p,o]`` deploys a
  relay at site ``p``;
- ``x[k,i,j]`` binary (continuous when splittable): session ``k`` uses arc ``i -> j``
  (the paper's ``x^k_{ij}``);
- ``g[i,o,j,p]`` in ``[0, 1]``: time share of link ``{i, j}`` at yaws ``(o, p)`` (the
  paper's ``gamma_{ij}``; in- and out-directions are one time share because the radios are
  half-duplex and the capacity is symmetric);
- budget variant: ``lam`` in ``[lambda_floor, 1]`` (positive: with ``lam = 0`` every
  capacity row would hold and routes could use links that do not exist; see
  :func:`~.matrix_model.lambda_floor`) and ``w[k,i,j] = lam * x[k,i,j]`` (McCormick).

Constraints and the paper's equations:

======================  ==========================================================
``gs_yaw``              ``sum_o z[0,o] = 1`` (the GS operates at one yaw)
``one_yaw[p]``          ``sum_o z[p,o] <= 1``
``origination[k]``      ``sum_i x[k,src,i] = 1``          (paper: ``sum_i x^k_{ki} = 1``)
``termination[k]``      ``sum_i x[k,i,snk] = 1``          (paper: ``sum_i x^k_{i0} = 1``)
``conservation[k,p]``   ``sum_v x[k,v,p] = sum_u x[k,p,u]`` (paper: third constraint)
``deployed[k,p]``       ``sum_v x[k,v,p] <= u[p]``  (simple paths through deployed relays)
``capacity[i,j]``       ``sum_{o,p} C g >= lam sum_k T_k (x[k,i,j] + x[k,j,i])``
                        (paper: ``gamma C >= sum_k lambda T_k x``, last two constraints)
``time_sharing[r]``     ``sum of g on radio (i,o,m) <= z[i,o]``
                        (paper: ``sum gamma s + sum gamma s <= 1``, third-last constraint)
``mccormick_*``         ``w <= x, w <= lam, w >= lam - 1 + x`` (budget, non-splittable)
``aim[a]``              an application with two sessions (splittable: every one) aims at one
                        neighbour
``separation[p,q]``     ``u[p] + u[q] <= 1`` for sites closer than the safety distance
``fleet``               ``sum_p u[p] <=`` the fleet size (and the budget)
``relay_floor``         ``sum_p u[p] >=`` a proven lower bound (optional, min-relay only)
======================  ==========================================================

Objective: ``min sum_p u[p]`` at ``lam = target`` (the paper's DCR), or ``max lam`` with at
most ``budget`` relays.

The model is built from the same :class:`~.tables.Tables` as the matrix model
(:mod:`.matrix_model`) and has the same variables and constraints;
``tests/formulations/test_build_paths.py`` checks that both give the same optimum. As there,
:func:`build_pyomo_model` calls one helper per constraint family, with the same names.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from typing import Any

import pyomo.environ as pyo

from skyhaul_opt.formulations.kinds import GS, SITE
from skyhaul_opt.formulations.tables import Tables
from skyhaul_opt.formulations.variant import (
    ColumnLayout,
    Variant,
    fleet_limit,
    lambda_floor,
    layout_columns,
    terminals,
)


def node_names(tables: Tables) -> list[str]:
    """Readable node names: GS site ids (``GS``), application ids, ``s<index>`` for sites."""
    names = [site.id for site in tables.instance.sites]
    names += [a.id for a in tables.instance.applications]
    names += [f"s{int(tables.site_of[n])}" for n in range(len(names), len(tables.kind))]
    return names


def yaw_labels(tables: Tables) -> list[int]:
    """Local index ``o`` of every yaw variable within its node's yaw set."""
    labels: list[int] = []
    seen: defaultdict[int, int] = defaultdict(int)
    for node in tables.yaw_node:
        labels.append(seen[int(node)])
        seen[int(node)] += 1
    return labels


@dataclass
class PyomoDCR:
    """A Pyomo DCR model and the keys of its variables, in the matrix model's column order."""

    model: pyo.ConcreteModel
    yaw_keys: list[tuple]
    arc_keys: list[tuple]
    combo_keys: list[tuple]
    columns: ColumnLayout


def build_pyomo_model(
    tables: Tables,
    variant: Variant,
    relay_limit: int | None = None,
    relay_floor: int | None = None,
) -> PyomoDCR:
    """The DCR MILP as a Pyomo ``ConcreteModel``.

    Parameters
    ----------
    tables
        Precomputed model data.
    variant
        Fixed-``lambda`` or budget, splittable or not.
    relay_limit
        Allow at most this many relays (e.g. the relays of a seed).
    relay_floor
        A proven lower bound on the relays (minimum-relay variant only).

    Returns
    -------
    PyomoDCR
        The model; its indices are readable tuples, ``z[i,o]``, ``x[k,i,j]``, ``g[i,o,j,p]``,
        with node names and local yaw indices.
    """
    build = _Build.of(tables, variant)
    _variables(build)
    _yaw_choice(build)
    _flow(build)
    _capacity(build)
    _linearized_load(build)
    _radio_time_sharing(build)
    _aim(build)
    _separation(build)
    _relay_count(build, relay_limit, relay_floor)
    # last, though matrix_model.py starts with it: the objective stays the last component
    _objective(build)
    return PyomoDCR(build.m, build.yaw_key, build.arc_key, build.combo_key, build.cols)


@dataclass(frozen=True)
class _Build:
    """What every constraint family needs: the tables, the variant, the model and its keys."""

    tables: Tables
    variant: Variant
    cols: ColumnLayout
    m: pyo.ConcreteModel
    name: list[str]  # node names
    sessions: list[str]  # session ids
    yaw_key: list[tuple[str, int]]  # (i, o) of every yaw variable, in column order
    arc_key: list[tuple[str, str, str]]  # (k, i, j) of every arc
    combo_key: list[tuple[str, int, str, int]]  # (i, o, j, p) of every yaw combination
    link_key: list[tuple[str, str]]  # (i, j) of every link
    link_index: dict[tuple[str, str], int]
    z_of_site: defaultdict[str, list[tuple[str, int]]]  # per site, the z keys of u[p]

    @property
    def budget(self) -> bool:
        return self.variant.target is None

    @classmethod
    def of(cls, tables: Tables, variant: Variant) -> _Build:
        """The readable keys of the tables' variables, and an empty model."""
        name = node_names(tables)
        local = yaw_labels(tables)
        sessions = [s.id for s in tables.sessions]
        yaw_key = [(name[n], local[v]) for v, n in enumerate(tables.yaw_node)]
        arc_key = [
            (sessions[s], name[t], name[h])
            for s, t, h in zip(tables.arc_session, tables.arc_tail, tables.arc_head, strict=True)
        ]

        def end_label(link: int, variable: int, end: int) -> tuple[str, int]:
            node = tables.link_ends[link, end]
            return name[node], (local[variable] if variable >= 0 else 0)

        combo_key = [
            (*end_label(e, yi, 0), *end_label(e, yj, 1))
            for e, yi, yj in zip(
                tables.combo_link, tables.combo_yaw_i, tables.combo_yaw_j, strict=True
            )
        ]
        z_of_site: defaultdict[str, list[tuple[str, int]]] = defaultdict(list)
        for v, n in enumerate(tables.yaw_node):
            if tables.kind[n] == SITE:
                z_of_site[name[n]].append(yaw_key[v])
        link_key = [(name[i], name[j]) for i, j in tables.link_ends]
        return cls(
            tables=tables,
            variant=variant,
            cols=layout_columns(tables, variant),
            m=pyo.ConcreteModel(name="DCR"),
            name=name,
            sessions=sessions,
            yaw_key=yaw_key,
            arc_key=arc_key,
            combo_key=combo_key,
            link_key=link_key,
            link_index={key: e for e, key in enumerate(link_key)},
            z_of_site=z_of_site,
        )


def _variables(b: _Build) -> None:
    """The variables of DESIGN §3: ``z``, ``x``, ``g`` (budget: ``lam``, ``w``) and ``u``."""
    tables, variant, m, name = b.tables, b.variant, b.m, b.name
    m.Z = pyo.Set(initialize=b.yaw_key, dimen=2, ordered=True, doc="yaw choices (i, o)")
    m.A = pyo.Set(initialize=b.arc_key, dimen=3, ordered=True, doc="arcs (k, i, j)")
    m.G = pyo.Set(initialize=b.combo_key, dimen=4, ordered=True, doc="link yaw pairs (i,o,j,p)")
    m.K = pyo.Set(initialize=b.sessions, ordered=True, doc="sessions")
    site_nodes = sorted({int(n) for n in tables.yaw_node if tables.kind[n] == SITE})
    m.P = pyo.Set(initialize=[name[n] for n in site_nodes], ordered=True, doc="sites")

    m.z = pyo.Var(m.Z, domain=pyo.Binary, doc="node i operates at yaw o")
    m.x = pyo.Var(
        m.A,
        domain=pyo.UnitInterval if variant.splittable else pyo.Binary,
        doc="session k uses arc i -> j",
    )
    m.g = pyo.Var(m.G, bounds=(0, 1), doc="time share of link {i,j} at yaws (o,p)")
    if b.budget:
        m.lam = pyo.Var(bounds=(lambda_floor(tables), 1), doc="common satisfaction (> 0)")
        if not variant.splittable:
            m.w = pyo.Var(m.A, bounds=(0, 1), doc="lambda * x")

    z_of_site = b.z_of_site
    m.u = pyo.Expression(
        m.P,
        rule=lambda m, p: sum(m.z[k] for k in z_of_site[p]),
        doc="a relay is deployed at site p",
    )


def _yaw_choice(b: _Build) -> None:
    """The ``z`` variables: exactly one GS yaw (``gs_yaw``), at most one per site (``one_yaw``)."""
    tables, m = b.tables, b.m
    gs_keys = [b.yaw_key[v] for v, n in enumerate(tables.yaw_node) if tables.kind[n] == GS]
    if gs_keys:
        m.gs_yaw = pyo.Constraint(expr=sum(m.z[k] for k in gs_keys) == 1)
    m.one_yaw = pyo.Constraint(m.P, rule=lambda m, p: m.u[p] <= 1)


def _flow(b: _Build) -> None:
    """1. Flow: leave the source, reach the sink, conserve at sites, use only deployed sites."""
    m, name, sessions, z_of_site = b.m, b.name, b.sessions, b.z_of_site
    sources, sinks = terminals(b.tables)
    flow = m.lam if (b.budget and b.variant.splittable) else 1
    out_of: defaultdict[tuple[str, str], list[tuple[str, str, str]]] = defaultdict(list)
    into: defaultdict[tuple[str, str], list[tuple[str, str, str]]] = defaultdict(list)
    for key in b.arc_key:
        k, i, j = key
        out_of[(k, i)].append(key)
        into[(k, j)].append(key)
    m.origination = pyo.Constraint(
        m.K,
        rule=lambda m, k: (
            sum(m.x[a] for a in out_of[(k, name[sources[sessions.index(k)]])]) == flow
        ),
    )
    m.termination = pyo.Constraint(
        m.K,
        rule=lambda m, k: sum(m.x[a] for a in into[(k, name[sinks[sessions.index(k)]])]) == flow,
    )
    # the rules' lookups add keys to these defaultdicts: keep each index set below after the
    # constraints above it (``entered`` also holds every ``transit`` key)
    transit = sorted({(k, p) for (k, p) in list(out_of) + list(into) if p in z_of_site})
    m.conservation = pyo.Constraint(
        transit,
        rule=lambda m, k, p: (
            sum(m.x[a] for a in into[(k, p)]) == sum(m.x[a] for a in out_of[(k, p)])
        ),
    )
    entered = sorted({(k, p) for (k, p) in into if p in z_of_site})
    m.deployed = pyo.Constraint(
        entered, rule=lambda m, k, p: sum(m.x[a] for a in into[(k, p)]) <= m.u[p]
    )


def _capacity(b: _Build) -> None:
    """2. Capacity per link: ``sum C g >= lambda * sum_k T_k x`` (both directions)."""
    tables, variant, m = b.tables, b.variant, b.m
    arc_key, combo_key, link_index = b.arc_key, b.combo_key, b.link_index
    budget = b.budget
    demand = {s.id: s.demand for s in tables.sessions}
    combos_of: defaultdict[int, list[int]] = defaultdict(list)
    for c, e in enumerate(tables.combo_link):
        combos_of[int(e)].append(c)
    arcs_of: defaultdict[int, list[int]] = defaultdict(list)
    for a, e in enumerate(tables.arc_link):
        arcs_of[int(e)].append(a)
    capacity = tables.combo_capacity

    def capacity_rule(m: pyo.ConcreteModel, i: str, j: str) -> Any:
        e = link_index[(i, j)]
        supply = sum(capacity[c] * m.g[combo_key[c]] for c in combos_of[e])
        if budget and not variant.splittable:
            load = sum(demand[arc_key[a][0]] * m.w[arc_key[a]] for a in arcs_of[e])
            return supply >= load
        if budget:
            return supply >= sum(demand[arc_key[a][0]] * m.x[arc_key[a]] for a in arcs_of[e])
        assert variant.target is not None  # not the budget variant
        return supply >= variant.target * sum(
            demand[arc_key[a][0]] * m.x[arc_key[a]] for a in arcs_of[e]
        )

    m.E = pyo.Set(initialize=b.link_key, dimen=2, ordered=True, doc="links {i, j}")
    m.capacity = pyo.Constraint(m.E, rule=capacity_rule)


def _linearized_load(b: _Build) -> None:
    """4. The budget variant's McCormick envelope of ``w = lambda x`` for binary ``x``."""
    if not b.budget or b.variant.splittable:
        return
    m = b.m
    m.mccormick_x = pyo.Constraint(m.A, rule=lambda m, *a: m.w[a] <= m.x[a])
    m.mccormick_lam = pyo.Constraint(m.A, rule=lambda m, *a: m.w[a] <= m.lam)
    m.mccormick_low = pyo.Constraint(m.A, rule=lambda m, *a: m.w[a] >= m.lam - 1 + m.x[a])


def _radio_time_sharing(b: _Build) -> None:
    """3. Radio time-sharing: the ``g`` on a radio sum to at most the ``z`` of its yaw (or 1)."""
    tables, m, yaw_key, combo_key = b.tables, b.m, b.yaw_key, b.combo_key
    on_radio: defaultdict[int, list[int]] = defaultdict(list)
    for c in range(len(combo_key)):
        on_radio[int(tables.combo_radio_i[c])].append(c)
        on_radio[int(tables.combo_radio_j[c])].append(c)
    m.R = pyo.Set(initialize=range(len(tables.radio_node)), doc="radios (i, o, m)")

    def sharing_rule(m: pyo.ConcreteModel, r: int) -> Any:
        used = sum(m.g[combo_key[c]] for c in on_radio[r])
        yaw = int(tables.radio_yaw[r])
        return used <= (m.z[yaw_key[yaw]] if yaw >= 0 else 1)

    m.time_sharing = pyo.Constraint(m.R, rule=sharing_rule)


def _aim(b: _Build) -> None:
    """Applications with two sessions (every one, when splittable) aim at one neighbour."""
    cols, m, name, link_index = b.cols, b.m, b.name, b.link_index
    if cols.v is None:
        return
    aims = [(name[a], b.link_key[e]) for a, e in zip(cols.aim_app, cols.aim_link, strict=True)]
    m.V = pyo.Set(initialize=[(a, *e) for a, e in aims], dimen=3, ordered=True)
    m.v = pyo.Var(m.V, domain=pyo.Binary, doc="application a aims along link {i, j}")
    apps = sorted({a for a, _ in aims})
    m.aim_once = pyo.Constraint(
        apps, rule=lambda m, a: sum(m.v[key] for key in m.V if key[0] == a) <= 1
    )
    pairs = []
    for a_key in b.arc_key:
        _, i, j = a_key
        for app in (i, j):
            key = (app, *((i, j) if (i, j) in link_index else (j, i)))
            if key in m.V:
                pairs.append((a_key, key))
    m.aim_arc = pyo.Constraint(
        range(len(pairs)), rule=lambda m, n: m.x[pairs[n][0]] <= m.v[pairs[n][1]]
    )


def _separation(b: _Build) -> None:
    """Relays closer than the safety distance exclude each other: ``u[p] + u[q] <= 1``."""
    conflicts = [(b.name[p], b.name[q]) for p, q in b.tables.conflicts]
    b.m.separation = pyo.Constraint(conflicts, rule=lambda m, p, q: m.u[p] + m.u[q] <= 1)


def _relay_count(b: _Build, relay_limit: int | None, relay_floor: int | None) -> None:
    """The fleet, the budget and a relay limit cap the relays; a proven floor bounds them."""
    m = b.m
    limit = fleet_limit(b.tables, b.variant, relay_limit)
    if limit is not None:
        m.fleet = pyo.Constraint(expr=sum(m.u[p] for p in m.P) <= limit)

    if relay_floor is not None and not b.budget and relay_floor > 0:
        m.relay_floor = pyo.Constraint(expr=sum(m.u[p] for p in m.P) >= relay_floor)


def _objective(b: _Build) -> None:
    """4. Objective: ``min sum_p u[p]`` (the paper's DCR), or ``max lambda`` (budget)."""
    m = b.m
    if b.budget:
        m.satisfaction = pyo.Objective(expr=m.lam, sense=pyo.maximize)
    else:
        m.relays = pyo.Objective(expr=sum(m.u[p] for p in m.P), sense=pyo.minimize)
