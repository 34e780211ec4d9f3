"""Plots: one function per picture, each taking ``ax=None``."""

from skyhaul_opt.plotting.capacity import plot_capacity_surface
from skyhaul_opt.plotting.network import plot_network

__all__ = ["plot_capacity_surface", "plot_network"]
