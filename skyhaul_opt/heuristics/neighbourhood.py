"""The neighbourhood of one UAV: its neighbours' bearings, distances, far-end angles and loads.

Evaluating ``min_m lambda_m`` (the worst sector's satisfaction, DESIGN §4) for many yaws at
once is the inner loop of Solve_Orient, so it is vectorized over yaws and neighbours.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skyhaul_opt.capacity.profile import RadioProfile
from skyhaul_opt.geometry import serving_radio
from skyhaul_opt.instance.model import RadioLayout


@dataclass(frozen=True)
class Neighbourhood:
    """One UAV's neighbours as Solve_Orient sees them (arrays indexed by neighbour)."""

    layout: RadioLayout
    profile: RadioProfile
    bearings: np.ndarray  # from the UAV to each neighbour
    distances: np.ndarray
    far_alpha: np.ndarray  # off-boresight at the neighbours' ends
    loads: np.ndarray

    def links(self, yaws: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Radio, alpha and capacity, shape ``(len(yaws), N)``."""
        if self.layout.unlimited:
            shape = (len(yaws), len(self.bearings))
            radio = np.full(shape, -1)
            alpha = np.zeros(shape)
        else:
            radio, alpha = serving_radio(
                self.bearings[None, :], yaws[:, None], self.layout.offsets_array
            )
        capacity = self.profile.capacity(self.distances[None, :], alpha, self.far_alpha[None, :])
        return radio, alpha, capacity

    def lam(self, yaws: np.ndarray) -> np.ndarray:
        """``min_m lambda_m`` for each yaw."""
        radio, _, capacity = self.links(yaws)
        return worst_sector(radio, capacity, self.loads)[0]


def worst_sector(
    radio: np.ndarray, capacity: np.ndarray, loads: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``min_m lambda_m`` per row, and each neighbour's own sector lambda."""
    with np.errstate(divide="ignore"):
        ratio = np.where(capacity > 0, loads / np.where(capacity > 0, capacity, 1.0), np.inf)
    own = np.empty_like(ratio)
    # every radio index from the lowest to the highest in use (an absent one changes nothing)
    for m in range(int(radio.min()), int(radio.max()) + 1) if radio.size else ():
        in_sector = radio == m
        if m < 0:  # dedicated radios: each link is its own sector
            own = np.where(in_sector, ratio, own)
            continue
        total = np.where(in_sector, ratio, 0.0).sum(axis=-1, keepdims=True)
        own = np.where(in_sector, total, own)
    with np.errstate(divide="ignore"):
        own_lambda = 1.0 / own
    worst = own_lambda.min(axis=-1) if own_lambda.shape[-1] else np.full(radio.shape[:-1], np.inf)
    return worst, own_lambda


def neighbourhood(position, layout, neighbours, far_alpha, loads, profile) -> Neighbourhood:
    """Bearings and distances from ``position`` to each neighbour, with the other data."""
    position = np.asarray(position, dtype=float)
    neighbours = np.asarray(neighbours, dtype=float).reshape(-1, 2)
    delta = neighbours - position
    return Neighbourhood(
        layout=layout,
        profile=profile,
        bearings=np.arctan2(delta[:, 1], delta[:, 0]),
        distances=np.hypot(delta[:, 0], delta[:, 1]),
        far_alpha=np.asarray(far_alpha, dtype=float).reshape(-1),
        loads=np.asarray(loads, dtype=float).reshape(-1),
    )


def best_lambda_on_grid(
    points: np.ndarray,
    yaws: np.ndarray,
    layout: RadioLayout,
    neighbours: np.ndarray,
    loads: np.ndarray,
    profile: RadioProfile,
) -> np.ndarray:
    """For each candidate position, the best ``min_m lambda_m`` over a yaw grid.

    The neighbours aim straight back (zero far-end angle). Vectorized over positions, yaws
    and neighbours at once: this screens many candidate relay sites in one call.

    Returns
    -------
    numpy.ndarray
        Shape ``(len(points),)``.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    neighbours = np.asarray(neighbours, dtype=float).reshape(-1, 2)
    delta = neighbours[None, :, :] - points[:, None, :]
    bearings = np.arctan2(delta[..., 1], delta[..., 0])[:, None, :]  # (P, 1, N)
    distances = np.hypot(delta[..., 0], delta[..., 1])[:, None, :]
    shape = (len(points), len(yaws), len(neighbours))
    if layout.unlimited:
        radio, alpha = np.full(shape, -1), np.zeros(shape)
    else:
        radio, alpha = serving_radio(bearings, yaws[None, :, None], layout.offsets_array)
    capacity = profile.capacity(np.broadcast_to(distances, shape), alpha, np.zeros(shape))
    worst, _ = worst_sector(radio, capacity, np.asarray(loads, dtype=float))
    return worst.max(axis=-1) if worst.size else np.full(len(points), np.inf)
