"""``plot_network`` frames every UAV and every unused candidate GS site.

A candidate site that the configuration leaves out is drawn as a hollow square; the axes must
span it as well as the configuration's nodes (once they did not: the limits were sized on the
nodes alone and only re-centred on the sites, so far-away candidates pushed the UAVs out of
the picture).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import pytest

import skyhaul_opt as sk

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", ["small-multi-a2-g3-00", "small-multi-a3-g3-01"])
def test_every_node_and_unused_site_is_inside_the_axes(name):
    """All GSs, relays, applications and unused sites lie within the plotted limits."""
    instance = sk.read_instance(ROOT / "instances" / "small-multi" / f"{name}.json")
    result = sk.solve(instance, "two-step-assign")
    configuration = result.configuration
    used = {g.id for g in configuration.ground_stations}
    unused = [s for s in instance.sites if s.id not in used]
    assert unused, "the case needs an unused candidate"
    ax = sk.plot_network(instance, configuration, result.report)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    points = [(n.x, n.y) for n in configuration.nodes.values()] + [(s.x, s.y) for s in unused]
    outside = [(x, y) for x, y in points if not (x0 <= x <= x1 and y0 <= y <= y1)]
    plt.close(ax.figure)
    assert outside == []
