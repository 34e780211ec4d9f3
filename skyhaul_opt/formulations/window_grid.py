"""A restricted DCR grid: a fine local grid in a window, the incumbent fixed around it.

The grid of a large-neighbourhood MILP move (:mod:`.milp_window`). Inside a disc (the window)
the sites are a square lattice of spacing ``step_m`` plus the incumbent's relays there, each
with ``yaw_count`` uniform yaws (and the incumbent's own yaw). Outside the window the only
sites are the incumbent's relays, at their exact positions: those near the window (within one
more window radius of its centre) keep the uniform yaws too, so that they can turn towards a
relay placed in the window; the others keep only their incumbent yaw (fixed). The GS keeps its
incumbent yaw, with the uniform yaws added when the window is within two radii of it.

Routes are fixed too (:func:`fixed_routes`): every session may use the nodes of its incumbent
path, and a session whose path comes near the window (a relay or its application within two
radii of the centre) also every site there; so a route changes only near the window, and the
restricted model stays small on large instances.

Every site of the incumbent is in the grid with its exact yaw, so the incumbent is a feasible
point of the restricted MILP and warm-starts it (:func:`~.decode.warm_start`): the MILP can only
return a configuration with at most the incumbent's relays. The MILP may also leave a fixed site
unused, which is a relay removed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from skyhaul_opt.configuration.model import Configuration
from skyhaul_opt.formulations.grid import (
    Discretization,
    GridParameters,
    clear_of_terminals,
    square_lattice,
    uniform_yaws,
    with_yaws,
)
from skyhaul_opt.instance.model import GS_ID, Instance


@dataclass(frozen=True)
class Window:
    """A disc of the plane where the restricted MILP may place relays freely.

    Parameters
    ----------
    centre
        The disc's centre ``(x, y)`` in metres.
    radius
        Its radius in metres.
    """

    centre: tuple[float, float]
    radius: float

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Whether each point of ``points`` (shape ``(P, 2)``) is in the disc."""
        gaps = np.hypot(*(np.asarray(points, dtype=float).reshape(-1, 2) - self.centre).T)
        return gaps <= self.radius + 1e-9


def window_discretization(
    instance: Instance,
    incumbent: Configuration,
    window: Window,
    step_m: float,
    yaw_count: int = 4,
) -> Discretization:
    """The restricted grid of one window (see the module).

    Parameters
    ----------
    instance
        The instance.
    incumbent
        The configuration kept outside the window; all its relays are sites.
    window
        Where new relays may go.
    step_m
        Spacing of the local lattice, metres (> 0).
    yaw_count
        Uniform yaws per symmetry period at free sites.

    Returns
    -------
    Discretization
        Lattice sites first, then the incumbent's relays (``seeded``).
    """
    if not (math.isfinite(step_m) and step_m > 0):
        raise ValueError(f"step_m must be a finite number > 0, got {step_m}")
    fixed = np.array([[r.x, r.y] for r in incumbent.relays], dtype=float).reshape(-1, 2)
    points = clear_of_terminals(instance, square_lattice(step_m, window.radius) + window.centre)
    if len(points) and len(fixed):
        # a lattice point on top of a relay adds nothing the relay's own site does not give
        gaps = np.hypot(*(points[:, None, :] - fixed[None, :, :]).transpose(2, 0, 1))
        points = points[(gaps >= step_m / 2).all(axis=1)]

    layout = instance.relay_radios
    free = uniform_yaws(layout, yaw_count)
    near: np.ndarray | list[bool] = (
        Window(window.centre, 2 * window.radius).contains(fixed) if len(fixed) else []
    )
    site_yaws = [free.copy() for _ in points]
    for relay, turns in zip(incumbent.relays, near, strict=True):
        base = free if turns else np.zeros(0)
        site_yaws.append(with_yaws(base, [relay.yaw], layout.period))

    gs = instance.ground_station
    gs_yaws = uniform_yaws(gs, yaw_count)
    if not gs.unlimited:
        turns = math.hypot(*window.centre) <= 2 * window.radius
        gs_yaws = with_yaws(
            gs_yaws if turns else np.zeros(0), [incumbent.ground_station.yaw], gs.period
        )
    sites = np.vstack([points, fixed]) if len(fixed) else points
    seeded = np.concatenate([np.zeros(len(points), bool), np.ones(len(fixed), bool)])
    return Discretization(
        sites=sites.reshape(-1, 2),
        seeded=seeded,
        gs_yaws=gs_yaws,
        site_yaws=site_yaws,
        parameters=GridParameters(
            kind="square",
            square_step_m=step_m,
            segment_step_m=0.0,
            corridor_m=None,
            yaw_count=yaw_count,
        ),
        seed_count=1,
        notes=[
            f"window centre ({window.centre[0]:.1f}, {window.centre[1]:.1f}) m, "
            f"radius {window.radius:.1f} m"
        ],
    )


def fixed_routes(
    instance: Instance, incumbent: Configuration, window: Window, grid: Discretization
) -> list[np.ndarray | None]:
    """Per session, the nodes its routes may use in the restricted MILP (see the module).

    Parameters
    ----------
    instance
        The instance.
    incumbent
        The configuration whose routes are kept away from the window.
    window
        The window.
    grid
        Its restricted grid (:func:`window_discretization`: the incumbent's relays last).

    Returns
    -------
    list
        Per session of ``instance.sessions``, a boolean mask over the tables' nodes (GS,
        applications, then the grid's sites).
    """
    apps = [a.id for a in instance.applications]
    node_of = {GS_ID: 0, **{app: k for k, app in enumerate(apps, start=1)}}
    first = 1 + len(apps) + len(grid.sites) - len(incumbent.relays)
    node_of.update({relay.id: first + j for j, relay in enumerate(incumbent.relays)})
    positions = incumbent.nodes
    near = Window(window.centre, 2 * window.radius)
    inside = np.concatenate([np.zeros(1 + len(apps), dtype=bool), near.contains(grid.sites)])
    found: list[np.ndarray | None] = []
    for session in instance.sessions:
        path = {n for share in incumbent.routes[session.id] for n in share.path}
        mask = np.zeros(len(inside), dtype=bool)
        mask[[node_of[n] for n in path]] = True
        points = np.array([[positions[n].x, positions[n].y] for n in path if n != GS_ID])
        if near.contains(points).any():
            mask |= inside  # it may re-route through the window's sites
        found.append(mask)
    return found
