"""The restricted grid of the MILP window move: the incumbent exactly, a lattice in the window.

It proves that every relay of the incumbent is a site at its exact position with its exact
yaw (so the incumbent is a point of the restricted MILP), that new sites lie only in the window
and keep the safety distance, that far relays and the GS keep only their yaws, and that a route
away from the window is fixed to its incumbent path's nodes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from skyhaul_opt.formulations.window_grid import Window, fixed_routes, window_discretization
from skyhaul_opt.heuristics.two_step import solve_two_step
from skyhaul_opt.instance import read_instance

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def incumbent():
    instance = read_instance(ROOT / "instances" / "medium" / "medium-a4-g3-r2.json")
    return instance, solve_two_step(instance, 1.0).configuration


def _window_at(configuration, index: int, radius: float) -> Window:
    relay = sorted(configuration.relays, key=lambda r: np.hypot(r.x, r.y))[index]
    return Window((relay.x, relay.y), radius)


def test_incumbent_relays_are_sites_with_their_exact_yaws(incumbent):
    """The incumbent's relays are the grid's last sites, exact, each with its own yaw."""
    instance, configuration = incumbent
    window = _window_at(configuration, 0, 80.0)
    grid = window_discretization(instance, configuration, window, step_m=25.0)
    count = len(configuration.relays)
    assert grid.seeded[-count:].all() and not grid.seeded[:-count].any()
    for relay, site, yaws in zip(
        configuration.relays, grid.sites[-count:], grid.site_yaws[-count:], strict=True
    ):
        assert site.tolist() == [relay.x, relay.y]
        period = instance.relay_radios.period
        assert np.isclose(np.mod(relay.yaw, period), yaws).any()
    assert np.isclose(
        configuration.ground_station.yaw % instance.ground_station.period, grid.gs_yaws
    ).any()


def test_lattice_sites_lie_in_the_window_and_keep_the_safety_distance(incumbent):
    """New sites: inside the disc, the safety distance from the GS and every application."""
    instance, configuration = incumbent
    window = _window_at(configuration, 1, 90.0)
    grid = window_discretization(instance, configuration, window, step_m=20.0)
    lattice = grid.sites[~grid.seeded]
    assert len(lattice) > 10
    assert window.contains(lattice).all()
    others = np.vstack([[0.0, 0.0], instance.app_positions])
    gaps = np.hypot(*(lattice[:, None, :] - others[None, :, :]).transpose(2, 0, 1))
    assert (gaps >= instance.flight.safety_distance).all()


def test_far_relays_keep_only_their_yaw_and_near_ones_may_turn(incumbent):
    """Relays beyond two radii have one yaw (fixed); those near the window get the lattice's."""
    instance, configuration = incumbent
    window = _window_at(configuration, 0, 60.0)
    grid = window_discretization(instance, configuration, window, step_m=20.0, yaw_count=4)
    count = len(configuration.relays)
    near = Window(window.centre, 2 * window.radius).contains(grid.sites[-count:])
    sizes = [len(y) for y in grid.site_yaws[-count:]]
    assert any(near) and not all(near)
    for close, size in zip(near, sizes, strict=True):
        assert (size >= 4) if close else (size == 1)


def test_routes_away_from_the_window_are_fixed_to_their_paths(incumbent):
    """A session with no node near the window may use exactly its incumbent path's nodes.

    The mask's nodes are checked by index: GS 0, applications in instance order, the
    incumbent's relays after the lattice sites.
    """
    instance, configuration = incumbent
    farthest = max(configuration.relays, key=lambda r: np.hypot(r.x, r.y))
    window = Window((farthest.x, farthest.y), 50.0)
    grid = window_discretization(instance, configuration, window, step_m=20.0)
    masks = fixed_routes(instance, configuration, window, grid)
    apps = [a.id for a in instance.applications]
    lattice = int((~grid.seeded).sum())
    node = {"GS": 0, **{a: k for k, a in enumerate(apps, start=1)}}
    node.update({r.id: 1 + len(apps) + lattice + j for j, r in enumerate(configuration.relays)})
    window_sites = 1 + len(apps) + np.flatnonzero(Window(window.centre, 100.0).contains(grid.sites))
    free = fixed = 0
    for session, mask in zip(instance.sessions, masks, strict=True):
        path = {n for share in configuration.routes[session.id] for n in share.path}
        expected = {node[n] for n in path}
        if mask[window_sites].all():
            free += 1
            assert set(np.flatnonzero(mask)) == expected | set(window_sites.tolist())
        else:
            fixed += 1
            assert set(np.flatnonzero(mask)) == expected
    assert free and fixed


def test_a_lattice_point_on_a_relay_is_dropped_and_relays_stay_last(incumbent):
    """A lattice point within half a step of a relay goes; the relays keep the last indices."""
    instance, configuration = incumbent
    relay = configuration.relays[0]
    window = Window((relay.x, relay.y), 60.0)  # the lattice has a point exactly on the relay
    grid = window_discretization(instance, configuration, window, step_m=20.0)
    lattice = grid.sites[~grid.seeded]
    assert np.hypot(*(lattice - [relay.x, relay.y]).T).min() >= 10.0
    assert grid.sites[-len(configuration.relays) :].tolist() == [
        [r.x, r.y] for r in configuration.relays
    ]


def test_a_bad_lattice_step_is_refused(incumbent):
    """A lattice step <= 0 is a programming error, not a silent empty grid."""
    instance, configuration = incumbent
    with pytest.raises(ValueError, match="step_m"):
        window_discretization(instance, configuration, Window((0.0, 0.0), 50.0), step_m=0.0)
