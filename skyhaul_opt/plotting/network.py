"""Map of a configuration: UAVs, radio sectors, links coloured by air-time, and routes.

Routes have one colour per session; on a multi-GS instance, one colour per GS in use (each
share of a split session in the colour of the GS it uses), with the GS marker edged in it.
"""

from __future__ import annotations

import itertools
import math

import matplotlib as mpl
import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.lines import Line2D
from matplotlib.patches import Wedge
from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

from skyhaul_opt.configuration.model import Configuration, NodePose
from skyhaul_opt.geometry import sector_boundaries
from skyhaul_opt.instance.model import APP_RADIOS, Instance, RadioLayout
from skyhaul_opt.verifier.links import node_layout
from skyhaul_opt.verifier.report import VerificationReport

_MARKERS = {
    "gs": {"marker": "s", "color": "black", "label": "ground station"},
    "relay": {"marker": "^", "color": "tab:blue", "label": "relay UAV"},
    "app": {"marker": "o", "color": "tab:red", "label": "application UAV"},
}
_SESSION_COLOURS: tuple[tuple[float, float, float], ...]  # tab10's RGB triples
_SESSION_COLOURS = mpl.colormaps["tab10"].colors  # type: ignore[attr-defined]  # a ListedColormap
_GREY = (0.5, 0.5, 0.5)


def _nice_length(extent: float) -> float:
    """A round length of about a fifth of ``extent``."""
    raw = max(extent / 5.0, 1e-9)
    power = 10 ** math.floor(math.log10(raw))
    return min((m * power for m in (1, 2, 5, 10)), key=lambda v: abs(v - raw))


def _draw_radios(ax: Axes, pose: NodePose, layout: RadioLayout, size: float, colour) -> None:
    if layout.unlimited:
        ax.add_patch(Wedge((pose.x, pose.y), size, 0, 360, color=colour, alpha=0.06, lw=0))
        return
    offsets = layout.offsets_array
    edges = sector_boundaries(offsets)
    for index, offset in enumerate(offsets):
        boresight = pose.yaw + offset
        ax.plot(
            [pose.x, pose.x + size * math.cos(boresight)],
            [pose.y, pose.y + size * math.sin(boresight)],
            color=colour,
            lw=1.2,
            alpha=0.9,
        )
        if len(offsets) > 1:
            # the sector spans the boundaries on either side of this boresight
            rel = np.mod(edges - offset, 2 * math.pi)
            before = offset - (2 * math.pi - rel.max())
            after = offset + rel.min()
            ax.add_patch(
                Wedge(
                    (pose.x, pose.y),
                    size,
                    math.degrees(pose.yaw + before),
                    math.degrees(pose.yaw + after),
                    color=colour,
                    alpha=0.05 if index % 2 else 0.13,
                    lw=0,
                )
            )


def _gs_end(path: tuple[str, ...], stations: set[str]) -> str:
    """The GS a path reaches (upstream) or leaves (downstream)."""
    return path[-1] if path[-1] in stations else path[0]


def _gs_colours(instance: Instance, configuration: Configuration) -> dict[str, tuple]:
    """One route colour per GS in use on a multi-GS instance (empty on a single-GS one)."""
    if not instance.multi_gs:
        return {}
    return {
        g.id: _SESSION_COLOURS[k % len(_SESSION_COLOURS)]
        for k, g in enumerate(configuration.ground_stations)
    }


def plot_network(
    instance: Instance,
    configuration: Configuration,
    report: VerificationReport | None = None,
    ax: Axes | None = None,
) -> Axes:
    """Draw a configuration on a map.

    Parameters
    ----------
    instance
        The instance (radio layouts).
    configuration
        Positions, yaws and routes.
    report
        The verifier's report on the configuration; links are coloured by their air-time
        (``load / capacity``) when given.
    ax
        Axes to draw on; a new figure when ``None``.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.

    Examples
    --------
    >>> import skyhaul_opt as sk
    >>> inst = sk.read_instance("instances/paper/exp1-far.json")
    >>> res = sk.solve(inst, "two-step")
    >>> ax = sk.plot_network(inst, res.configuration, res.report)
    >>> ax.get_aspect(), len(ax.get_title()) >= 0
    (1.0, True)
    """
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(8, 8))
    nodes = configuration.nodes
    used = {g.id for g in configuration.ground_stations}
    unused = [s for s in instance.ground_stations if s.id not in used]
    # the picture spans every node and every unused candidate site
    xy = np.array([[n.x, n.y] for n in nodes.values()] + [[s.x, s.y] for s in unused])
    extent = float(np.ptp(xy, axis=0).max()) if len(xy) > 1 else 100.0
    extent = max(extent, 50.0)
    size = 0.1 * extent

    # radios and sectors
    for gs in configuration.ground_stations:
        _draw_radios(ax, gs, node_layout(instance, configuration, gs.id), size, "black")
    for relay in configuration.relays:
        _draw_radios(ax, relay, instance.relay_radios, size, "tab:blue")
    for app in configuration.applications:
        _draw_radios(ax, app, APP_RADIOS, size, "tab:red")

    # links coloured by air-time
    if report is not None and report.links:
        segments = [
            [(nodes[link.u].x, nodes[link.u].y), (nodes[link.v].x, nodes[link.v].y)]
            for link in report.links
        ]
        airtime = np.array([min(link.airtime, 1.5) for link in report.links])
        lines = LineCollection(
            segments, cmap="plasma_r", norm=mpl.colors.Normalize(0, 1.0), lw=5, alpha=0.7
        )
        lines.set_array(airtime)
        ax.add_collection(lines)
        colourbar = ax.figure.colorbar(lines, ax=ax, shrink=0.6, pad=0.02)
        colourbar.set_label("link air-time (load / capacity)")

    # routes, slightly offset so that shared links stay readable: one colour per session, or
    # on a multi-GS instance one per GS (the GS a share of the session reaches or leaves)
    handles = []
    offset_step = 0.006 * extent
    gs_colour = _gs_colours(instance, configuration)
    for index, (sid, shares) in enumerate(configuration.routes.items()):
        colour = _SESSION_COLOURS[index % len(_SESSION_COLOURS)]
        shift = (index - (len(configuration.routes) - 1) / 2) * offset_step
        for share in shares:
            if gs_colour:  # a route that reaches no GS in use (a broken one) is grey
                colour = gs_colour.get(_gs_end(share.path, used), _GREY)
            points = [nodes[n] for n in share.path if n in nodes]
            for a, b in itertools.pairwise(points):
                dx, dy = b.x - a.x, b.y - a.y
                norm = math.hypot(dx, dy) or 1.0
                nx, ny = -dy / norm * shift, dx / norm * shift
                ax.annotate(
                    "",
                    xy=(b.x + nx, b.y + ny),
                    xytext=(a.x + nx, a.y + ny),
                    arrowprops={"arrowstyle": "->", "color": colour, "lw": 1.3, "ls": "--"},
                )
        if not gs_colour:
            label = f"route {sid}" + (" (split)" if len(shares) > 1 else "")
            handles.append(Line2D([], [], color=colour, ls="--", label=label))
    for station, colour in gs_colour.items():
        handles.append(Line2D([], [], color=colour, ls="--", label=f"routes via {station}"))

    # UAV markers and labels
    groups = {
        "gs": list(configuration.ground_stations),
        "relay": list(configuration.relays),
        "app": list(configuration.applications),
    }
    for kind, poses in groups.items():
        if not poses:
            continue
        style = _MARKERS[kind]
        edges: dict = {"edgecolor": "white"}
        if gs_colour and kind == "gs":  # each GS edged in its routes' colour
            edges = {"edgecolor": [gs_colour[p.id] for p in poses], "linewidths": 2.5}
        ax.scatter(
            [p.x for p in poses],
            [p.y for p in poses],
            marker=style["marker"],
            color=style["color"],
            s=90,
            zorder=5,
            **edges,
        )
        for pose in poses:
            ax.annotate(pose.id, (pose.x, pose.y), xytext=(6, 6), textcoords="offset points")
        handles.insert(
            0,
            Line2D(
                [], [], ls="", marker=style["marker"], color=style["color"], label=style["label"]
            ),
        )

    if unused:  # candidate sites the configuration leaves out: hollow squares
        ax.scatter(
            [s.x for s in unused],
            [s.y for s in unused],
            marker="s",
            facecolors="none",
            edgecolors="black",
            s=90,
            zorder=5,
        )
        for site in unused:
            ax.annotate(site.id, (site.x, site.y), xytext=(6, 6), textcoords="offset points")
        handles.insert(
            0,
            Line2D([], [], ls="", marker="s", mfc="none", color="black", label="unused GS site"),
        )

    centre = (xy.min(axis=0) + xy.max(axis=0)) / 2
    half = 0.5 * extent + 0.15 * extent
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_aspect("equal")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    length = _nice_length(extent)
    ax.add_artist(
        AnchoredSizeBar(ax.transData, length, f"{length:g} m", "lower left", frameon=False)
    )
    ax.legend(handles=handles, loc="best", fontsize="small", framealpha=0.8)
    title = instance.name
    if report is not None:
        relays = "relay" if report.relay_count == 1 else "relays"
        title += f": {report.relay_count} {relays}, lambda = {report.lam:.3f}"
        if not report.feasible:
            title += " (infeasible)"
    ax.set_title(title)
    return ax
