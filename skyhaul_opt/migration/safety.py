"""Independent safety checker: the exact minimum 3-D separation of timed trajectories.

Each trajectory is piecewise linear in time: breakpoints ``(t, x, y, z)``, the vehicle holding
its last position afterwards. Between consecutive breakpoints of the union of all trajectories,
every vehicle moves linearly, so the squared distance of a pair is a quadratic in time whose
minimum on the interval is found in closed form. Every pair and every interval is checked; the
checker knows nothing of how the plan was made.
"""

from __future__ import annotations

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
    """The closest approach of any two vehicles, and every violation."""

    min_separation: float
    closest: tuple[str, str] | None
    time: float | None
    safety: float
    violations: list[Violation] = field(default_factory=list)

    @property
    def safe(self) -> bool:
        """No pair comes closer than the safety distance."""
        return not self.violations


def positions_at(trajectory: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Interpolated positions ``(len(times), 3)`` of one trajectory (held outside its span)."""
    t = trajectory[:, 0]
    return np.column_stack([np.interp(times, t, trajectory[:, k]) for k in (1, 2, 3)])


def check_separation(
    trajectories: dict[str, np.ndarray],
    safety: float,
    tolerance: float = 1e-6,
    involving: str | None = None,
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

    Returns
    -------
    SafetyReport
        The minimum separation, where and when, and every violating pair (its closest
        approach).
    """
    names = sorted(trajectories)
    if len(names) < 2:
        return SafetyReport(float("inf"), None, None, safety)
    times = np.unique(np.concatenate([trajectories[n][:, 0] for n in names]))
    if len(times) == 1:
        times = np.array([times[0], times[0] + 1.0])
    pos = np.stack([positions_at(trajectories[n], times) for n in names], axis=1)  # (T, U, 3)
    a, b = np.triu_indices(len(names), k=1)
    if involving is not None:
        k = names.index(involving)
        mine = (a == k) | (b == k)
        a, b = a[mine], b[mine]
    start = pos[:-1, a, :] - pos[:-1, b, :]  # (T-1, P, 3) relative position at interval starts
    end = pos[1:, a, :] - pos[1:, b, :]
    velocity = end - start  # per unit of normalized interval time
    vv = np.sum(velocity * velocity, axis=-1)
    sv = np.sum(start * velocity, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(vv > 0, np.clip(-sv / vv, 0.0, 1.0), 0.0)
    closest = start + velocity * s[..., None]
    gap = np.sqrt(np.sum(closest * closest, axis=-1))  # (T-1, P)
    when = times[:-1, None] + s * np.diff(times)[:, None]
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
    )
