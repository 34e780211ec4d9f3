"""Pictures of the capacity model: the fitted surface with its data, and range curves."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from skyhaul_opt.capacity.measurements import Measurements
from skyhaul_opt.capacity.profile import RadioProfile

if TYPE_CHECKING:
    from mpl_toolkits.mplot3d import Axes3D


def plot_capacity_surface(
    profile: RadioProfile, data: Measurements | None = None, ax: Axes3D | None = None
) -> Axes3D:
    """Capacity over distance and off-boresight angle (other end aligned), with samples.

    Parameters
    ----------
    profile
        The model to draw (threshold and cap applied).
    data
        Measurements to scatter over the surface; zero samples (no link) are drawn grey.
    ax
        A 3-D axes; a new figure when ``None``.

    Returns
    -------
    matplotlib.axes.Axes
        The 3-D axes drawn on.
    """
    if ax is None:
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=(9, 6))
        ax = fig.add_subplot(projection="3d")
    reach = profile.max_range(profile.threshold)
    top = max(float(data.distance.max()) if data is not None else 0.0, reach * 1.05)
    dist, angle = np.meshgrid(np.linspace(0.0, top, 60), np.linspace(-100, 100, 61))
    surface = profile.capacity(dist, np.radians(angle), 0.0)
    ax.plot_surface(dist, angle, surface, cmap="viridis", alpha=0.6, linewidth=0)
    if data is not None:
        linked = data.throughput > 0
        ax.scatter(
            data.distance[linked],
            data.angle_deg[linked],
            data.throughput[linked],
            s=4,
            color="tab:red",
            label="samples",
        )
        ax.scatter(
            data.distance[~linked],
            data.angle_deg[~linked],
            data.throughput[~linked],
            s=4,
            color="grey",
            label="no link",
        )
        ax.legend(loc="upper right")
    ax.set_xlabel("distance (m)")
    ax.set_ylabel("off-boresight angle (deg)")
    ax.set_zlabel("throughput (Mbps)")
    ax.set_title(f"capacity model {profile.name}")
    return ax
