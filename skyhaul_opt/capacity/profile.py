"""The yaw- and distance-dependent 60 GHz link capacity model (DESIGN §2).

The paper fits ``C = a D^2 + b dphi^2 + c dphi D + d D + e dphi + f`` to measurements where
one end of the link was rotated and the other kept aligned. With both ends off boresight the
angular terms apply once per end, because antenna gains add per end::

    Cap(D, alpha_u, alpha_v) = f + d D + a D^2 + g(alpha_u, D) + g(alpha_v, D)
    g(alpha, D)              = b alpha^2 + c |alpha| D + e |alpha|        (alpha in degrees)

then ``Cap = 0`` below the connectivity threshold and ``Cap = min(Cap, cap)`` above it.

References
----------
R. K. Sheshadri, E. Chai, K. Sundaresan, S. Rangarajan, "SkyHaul: An Autonomous Gigabit
Network Fabric In The Sky", section "Characterizing 60GHz UAV Links".
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize_scalar

_DEG_PER_RAD = 180.0 / math.pi
MAX_ANGLE_DEG = 180.0

# Sane ranges of a profile (docs/formats.md): a 60 GHz radio is far from every one of them.
MAX_CAP_MBPS = 100_000.0
"""Largest threshold or cap a profile may have (Mbps)."""
MAX_COEFFICIENT = 1e6
"""Largest magnitude of a coefficient ``a..f``."""
MAX_RANGE_M = 100_000.0
"""Longest aligned range at the threshold a profile may have (metres; 100 km)."""


@dataclass(frozen=True)
class RadioProfile:
    """Coefficients of the capacity model for one radio type.

    Parameters
    ----------
    name
        A short name, e.g. ``"wap60g-paper"``.
    a, b, c, d, e, f
        Model coefficients: distance in metres, angles in degrees, capacity in Mbps.
    threshold
        Connectivity threshold (Mbps): below it a link does not exist.
    cap
        Capacity ceiling (Mbps), e.g. the gigabit Ethernet behind the radio.
    description
        Where the coefficients come from.
    """

    name: str
    a: float
    b: float
    c: float
    d: float
    e: float
    f: float
    threshold: float = 100.0
    cap: float = 1000.0
    description: str = field(default="", compare=False)

    def problems(self) -> list[tuple[str, str]]:
        """Reasons why the profile cannot describe a radio, as ``(field, problem)`` pairs.

        A usable profile has finite coefficients of magnitude at most
        :data:`MAX_COEFFICIENT`, ``0 < threshold < cap <= MAX_CAP_MBPS``, a capacity that
        eventually decreases with distance (``a < 0``, or ``a == 0`` and ``d < 0``; otherwise
        links would have unbounded range) and a positive aligned range at the threshold (some
        distance beyond 0 where the aligned capacity reaches it) of at most
        :data:`MAX_RANGE_M`.
        """
        found: list[tuple[str, str]] = []
        keys = {"threshold": "threshold_mbps", "cap": "cap_mbps"}
        for key in ("a", "b", "c", "d", "e", "f", "threshold", "cap"):
            name = keys.get(key, f"coefficients.{key}")
            value = getattr(self, key)
            if not math.isfinite(value):
                found.append((name, f"must be finite, got {value}"))
            elif key in "abcdef" and abs(value) > MAX_COEFFICIENT:
                found.append(
                    (
                        name,
                        f"must lie in [-{MAX_COEFFICIENT:g}, {MAX_COEFFICIENT:g}], got {value:g}",
                    )
                )
        if found:
            return found
        if self.threshold <= 0:
            found.append(("threshold_mbps", f"must be > 0, got {self.threshold:g}"))
        if self.cap <= self.threshold:
            found.append(
                ("cap_mbps", f"must be above threshold_mbps ({self.threshold:g}), got {self.cap:g}")
            )
        elif self.cap > MAX_CAP_MBPS:
            found.append(("cap_mbps", f"must be <= {MAX_CAP_MBPS:g}, got {self.cap:g}"))
        if not (self.a < 0 or (self.a == 0 and self.d < 0)):
            found.append(
                (
                    "coefficients",
                    "capacity must decrease with distance (need a < 0, or a = 0 and d < 0)",
                )
            )
        elif not found:
            reach = self.max_range(self.threshold)
            if math.isnan(reach) or reach <= 0:
                found.append(("coefficients", "no aligned distance reaches the threshold"))
            elif reach > MAX_RANGE_M:
                problem = (
                    f"the aligned range at the threshold is {reach:.4g} m,"
                    f" more than {MAX_RANGE_M:g} m"
                )
                found.append(("coefficients", problem))
        return found

    def raw(self, dist: ArrayLike, alpha_u_deg: ArrayLike, alpha_v_deg: ArrayLike) -> NDArray:
        """The fitted surface before threshold and cap, angles in degrees."""
        dist = np.asarray(dist, dtype=float)
        u = np.abs(np.asarray(alpha_u_deg, dtype=float))
        v = np.abs(np.asarray(alpha_v_deg, dtype=float))
        # far beyond any range (1e154 m) the quadratic overflows to -inf: no capacity, as it
        # should be, so the overflow is no news to report
        with np.errstate(over="ignore", invalid="ignore"):
            angular = self.b * (u * u + v * v) + (self.c * dist + self.e) * (u + v)
            value = self.f + (self.d + self.a * dist) * dist + angular
        return np.where(np.isnan(value), -np.inf, value)

    def clip(self, raw: ArrayLike) -> NDArray:
        """Apply the connectivity threshold and the cap to raw model values."""
        raw = np.asarray(raw, dtype=float)
        return np.where(raw >= self.threshold, np.minimum(raw, self.cap), 0.0)

    def capacity(self, dist: ArrayLike, alpha_u: ArrayLike, alpha_v: ArrayLike) -> NDArray:
        """Link capacity in Mbps.

        Parameters
        ----------
        dist
            Link length in metres.
        alpha_u, alpha_v
            Off-boresight angles at the two ends, in radians (the sign does not matter).

        Returns
        -------
        numpy.ndarray
            Capacity in Mbps, 0 where the link is below the threshold; the broadcast shape of
            the arguments.
        """
        raw = self.raw(
            dist,
            np.asarray(alpha_u, dtype=float) * _DEG_PER_RAD,
            np.asarray(alpha_v, dtype=float) * _DEG_PER_RAD,
        )
        return self.clip(raw)

    def aligned(self, dist: ArrayLike) -> NDArray:
        """Capacity with both ends on boresight."""
        return self.capacity(dist, 0.0, 0.0)

    def max_range(self, demand: ArrayLike) -> NDArray | float:
        """Largest aligned distance whose capacity carries ``demand``.

        Parameters
        ----------
        demand
            Traffic in Mbps. Demands below the threshold need the threshold anyway.

        Returns
        -------
        float or numpy.ndarray
            Distance in metres; ``nan`` where no distance carries the demand (above the cap,
            or above the best aligned capacity).
        """
        demand = np.asarray(demand, dtype=float)
        result = np.where(demand <= self.cap, self.raw_range(demand), np.nan)
        return float(result) if result.ndim == 0 else result

    def raw_range(self, level: ArrayLike) -> NDArray | float:
        """Largest aligned distance whose raw (unclipped) capacity is at least ``level``.

        Unlike :meth:`max_range`, ``level`` may exceed the cap: a solver that wants the raw
        capacity some margin above a demand at the cap asks for it here.

        Parameters
        ----------
        level
            Mbps; levels below the threshold count as the threshold.

        Returns
        -------
        float or numpy.ndarray
            Distance in metres; ``nan`` where even distance 0 falls short.
        """
        need = np.maximum(np.asarray(level, dtype=float), self.threshold)
        if self.a < 0:
            disc = self.d * self.d - 4.0 * self.a * (self.f - need)
            with np.errstate(invalid="ignore"):
                root = (-self.d - np.sqrt(disc)) / (2.0 * self.a)
            ok = disc >= 0
        elif self.a == 0 and self.d < 0:
            root = (need - self.f) / self.d
            ok = np.ones_like(need, dtype=bool)
        else:
            root = np.full_like(need, np.inf)
            ok = np.ones_like(need, dtype=bool)
        result = np.where(ok & (root >= 0), root, np.nan)
        return float(result) if result.ndim == 0 else result

    def best_capacity(self) -> float:
        """The largest capacity any link can offer, over all distances and angles.

        A session whose demand exceeds it cannot be served by any configuration. The angular
        terms are maximized in closed form for each distance, then the distance by a grid
        and a bounded 1-D refinement.
        """

        def angular_best(dist: NDArray) -> NDArray:
            slope = self.c * dist + self.e
            if self.b < 0:
                u = np.clip(-slope / (2.0 * self.b), 0.0, MAX_ANGLE_DEG)
                return self.b * u * u + slope * u
            return np.maximum(0.0, self.b * MAX_ANGLE_DEG**2 + slope * MAX_ANGLE_DEG)

        def best_raw(dist: NDArray) -> NDArray:
            return self.f + (self.d + self.a * dist) * dist + 2.0 * angular_best(dist)

        reach = self.max_range(self.threshold)
        upper = 2.0 * (reach if math.isfinite(reach) else 1000.0) + 1.0
        grid = np.linspace(0.0, upper, 4001)
        values = best_raw(grid)
        index = int(np.argmax(values))
        low, high = grid[max(index - 1, 0)], grid[min(index + 1, len(grid) - 1)]
        refined = minimize_scalar(
            lambda x: -float(best_raw(np.asarray(x))),
            bounds=(low, high),
            method="bounded",
            options={"xatol": 1e-9},
        )
        best = max(float(values[index]), -float(refined.fun))
        return float(self.clip(best))
