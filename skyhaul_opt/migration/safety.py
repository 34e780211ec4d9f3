"""Independent safety checker: the exact minimum 3-D separation of timed trajectories.

Each trajectory is piecewise linear in time: breakpoints ``(t, x, y, z)``, the vehicle holding
its last position afterwards. Between consecutive breakpoints of a pair's two trajectories,
both vehicles move linearly, so the squared distance of the pair is a quadratic in time whose
minimum on the interval is found in closed form. Every pair and every interval is checked; the
checker knows nothing of how the plan was made.

With an altitude error ``e`` (each vehicle may be up to ``e`` above or below where it was
told to fly, ``altitude.error_m``), a pair counts as close as it could be: its vertical
distance less ``2 e`` (never below zero). That shrunk vertical distance is piecewise linear in
time, with kinks where the true one is ``+-2 e``, so each interval is split there and each
piece is again a quadratic minimised in closed form: the check stays exact.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Violation:
    """Two vehicles closer than the safety distance."""

    first: str
    second: str
    time: float
    distance: float


@dataclass
class SafetyReport:
    """The closest approach of any two vehicles, and every violation.

    With ``altitude_error`` > 0 the distances are the worst case over each vehicle being up to
    that far above or below its trajectory.
    """

    min_separation: float
    closest: tuple[str, str] | None
    time: float | None
    safety: float
    violations: list[Violation] = field(default_factory=list)
    altitude_error: float = 0.0

    @property
    def safe(self) -> bool:
        """No pair comes closer than the safety distance."""
        return not self.violations


def positions_at(trajectory: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Interpolated positions ``(*times.shape, 3)`` of one trajectory (held outside its span)."""
    t = trajectory[:, 0]
    return np.stack([np.interp(times, t, trajectory[:, k]) for k in (1, 2, 3)], axis=-1)


def check_separation(
    trajectories: dict[str, np.ndarray],
    safety: float,
    tolerance: float = 1e-6,
    involving: str | None = None,
    altitude_error: float = 0.0,
) -> SafetyReport:
    """Exact minimum pairwise separation of timed piecewise-linear trajectories.

    Parameters
    ----------
    trajectories
        Per vehicle, an array of rows ``(t, x, y, z)`` with non-decreasing ``t``.
    safety
        The distance no two vehicles may come closer than.
    tolerance
        Slack below the safety distance before a violation is reported.
    involving
        Check only the pairs with this vehicle (the others are known to be apart: a check of
        one vehicle flown differently, as the mission export's start skews are).
    altitude_error
        How far (m) each vehicle may be above or below its trajectory: every pair's vertical
        distance counts ``2 * altitude_error`` less (never below zero).

    Returns
    -------
    SafetyReport
        The minimum separation, where and when, and every violating pair (its closest
        approach).
    """
    if altitude_error < 0:
        raise ValueError(f"altitude_error must be non-negative, got {altitude_error}")
    names = sorted(trajectories)
    if len(names) < 2:
        return SafetyReport(float("inf"), None, None, safety, altitude_error=altitude_error)
    a, b = np.triu_indices(len(names), k=1)
    if involving is not None:
        k = names.index(involving)
        mine = (a == k) | (b == k)
        a, b = a[mine], b[mine]
    times = _pair_times([trajectories[n][:, 0] for n in names], a, b)  # (T, P)
    relative = _positions(trajectories, names, a, times) - _positions(
        trajectories, names, b, times
    )  # (T, P, 3)
    start, end = relative[:-1], relative[1:]  # at the start and end of each interval
    if altitude_error > 0:
        gap, s = _closest_with_vertical_slack(start, end, 2.0 * altitude_error)
    else:
        gap, s = _closest(start, end)
    when = times[:-1] + s * np.diff(times, axis=0)
    pair_min = gap.min(axis=0)
    pair_arg = gap.argmin(axis=0)
    best = int(np.argmin(pair_min))
    violations = [
        Violation(names[a[p]], names[b[p]], float(when[pair_arg[p], p]), float(pair_min[p]))
        for p in np.flatnonzero(pair_min < safety - tolerance)
    ]
    return SafetyReport(
        min_separation=float(pair_min[best]),
        closest=(names[a[best]], names[b[best]]),
        time=float(when[pair_arg[best], best]),
        safety=safety,
        violations=violations,
        altitude_error=altitude_error,
    )


def _pair_times(breakpoints: list[np.ndarray], a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``(T, P)``: per pair ``(a[p], b[p])``, the sorted breakpoint times of both vehicles.

    Between consecutive ones both move linearly (each holds outside its own span), so these
    are all the times a pair's closest approach needs. Shorter columns are padded by repeating
    their last time, which adds intervals of length zero and changes no minimum.
    """
    padded = np.empty((len(breakpoints), max(len(t) for t in breakpoints)))
    for row, t in zip(padded, breakpoints, strict=True):
        row[: len(t)], row[len(t) :] = t, t[-1]
    # at least two rows (one per vehicle), so two single instants give one zero-length interval
    return np.sort(np.concatenate([padded[a], padded[b]], axis=1), axis=1).T


def _positions(
    trajectories: dict[str, np.ndarray], names: list[str], which: np.ndarray, times: np.ndarray
) -> np.ndarray:
    """``(T, P, 3)``: the position of vehicle ``names[which[p]]`` at each time of column p."""
    out = np.empty((*times.shape, 3))
    order = np.argsort(which, kind="stable")
    vehicles, first = np.unique(which[order], return_index=True)
    for vehicle, columns in zip(vehicles, np.split(order, first[1:]), strict=True):
        out[:, columns] = positions_at(trajectories[names[vehicle]], times[:, columns])
    return out


def _closest(start: np.ndarray, end: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least norm of ``start + s (end - start)`` over ``s`` in [0, 1], and its ``s``."""
    velocity = end - start
    vv = np.sum(velocity * velocity, axis=-1)
    sv = np.sum(start * velocity, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(vv > 0, np.clip(-sv / vv, 0.0, 1.0), 0.0)
    closest = start + velocity * s[..., None]
    return np.sqrt(np.sum(closest * closest, axis=-1)), s


def _shrunk(relative: np.ndarray, slack: float) -> np.ndarray:
    """``relative`` with its vertical part moved ``slack`` towards zero (not past it)."""
    out = relative.copy()
    z = relative[..., 2]
    out[..., 2] = np.sign(z) * np.maximum(np.abs(z) - slack, 0.0)
    return out


def _closest_with_vertical_slack(
    start: np.ndarray, end: np.ndarray, slack: float
) -> tuple[np.ndarray, np.ndarray]:
    """As :func:`_closest` for the relative position with its vertical part shrunk by ``slack``.

    The shrunk vertical part is linear between the times the true one crosses ``-slack`` and
    ``+slack``; on each of those (at most three) pieces the closest approach is closed-form.
    """
    dz0, dz = start[..., 2], end[..., 2] - start[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        low = np.where(dz != 0, np.clip((-slack - dz0) / dz, 0.0, 1.0), 0.0)
        high = np.where(dz != 0, np.clip((slack - dz0) / dz, 0.0, 1.0), 0.0)
    cuts = [np.zeros_like(dz0), np.minimum(low, high), np.maximum(low, high), np.ones_like(dz0)]
    velocity = end - start
    best_gap = np.full(dz0.shape, np.inf)
    best_s = np.zeros_like(dz0)
    for u, v in itertools.pairwise(cuts):
        first = _shrunk(start + velocity * u[..., None], slack)
        last = _shrunk(start + velocity * v[..., None], slack)
        gap, s = _closest(first, last)
        better = gap < best_gap
        best_gap = np.where(better, gap, best_gap)
        best_s = np.where(better, u + s * (v - u), best_s)
    return best_gap, best_s
