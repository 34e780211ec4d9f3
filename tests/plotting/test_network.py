"""``plot_network`` frames every UAV and unused candidate GS site, and colours routes by GS.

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


def test_routes_are_coloured_by_their_gs_on_a_multi_gs_instance():
    """two-clusters with both GSs: one route colour per GS, and a legend entry per GS.

    No legend entry per session is left.
    """
    instance = sk.read_instance(ROOT / "instances" / "multi-gs" / "two-clusters.json")
    solution = sk.read_solution(ROOT / "tests" / "data" / "multi_gs" / "two-clusters-both-gs.json")
    configuration = solution.configuration
    ax = sk.plot_network(instance, configuration, sk.verify(instance, configuration))
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "routes via GS" in labels and "routes via GS-EAST" in labels
    assert not any(label.startswith("route ") for label in labels)
    arrows = {
        tuple(a.arrow_patch.get_edgecolor()[:3]) for a in ax.texts if a.arrow_patch is not None
    }
    assert len(arrows) == 2  # GS's colour and GS-EAST's
    plt.close(ax.figure)
