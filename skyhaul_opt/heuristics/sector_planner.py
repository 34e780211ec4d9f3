"""Init_Deploy for one GS sector: how many hops each session's chain gets.

The sessions of a sector share its GS radio through their chains' first hops. Init_Deploy's
relaxation (:mod:`.init_deploy`) gives continuous hop lengths, which are rounded up to whole
hops and repaired (a hop added to the session on the fullest radio or with too long a hop)
until the sector carries every session; hops are then taken away again while it still does.

Margins (:mod:`skyhaul_opt.margins`): every hop is at most ``safe_range`` of its load (the
capacity margin above the load and the threshold), and a sector's GS radio is planned on
``planned_capacity`` (each first hop's raw capacity less the margin, at most the cap), so that
no plan sits exactly on a capacity edge while a demand at the cap still fits.

References
----------
R. K. Sheshadri et al., "SkyHaul", section "SkyHaul Design", radial optimization.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from skyhaul_opt.geometry import wrap_angle
from skyhaul_opt.heuristics.init_deploy import FirstHops, current_relaxation
from skyhaul_opt.heuristics.zigzag import first_hop_bearing, hop_length
from skyhaul_opt.instance.model import Application, Instance
from skyhaul_opt.margins import CAPACITY_MARGIN_MBPS as CAPACITY
from skyhaul_opt.margins import planned_capacity, safe_range


@dataclass(frozen=True)
class ChainPlan:
    """One session's chain: its number of hops and on which side the first segment bends."""

    hops: int
    side: int = 1

    @property
    def relays(self) -> int:
        """Relays on the chain."""
        return self.hops - 1


class SectorPlanner:
    """Chains for the applications of one GS sector, whose first hops share its radio."""

    def __init__(
        self,
        instance: Instance,
        apps: list[Application],
        boresight: float | None,
        target: float,
        delta: float,
        memo: bool = True,
    ) -> None:
        self.instance = instance
        self.apps = apps
        self.boresight = boresight  # None: every link has its own aligned GS radio
        self.delta = delta
        profile = instance.profile
        self.loads = np.array([target * instance.app_load(a.id) for a in apps])
        self.reach = np.asarray(safe_range(profile, self.loads), dtype=float)
        # the repairs re-read every share after each change: memoized, each is computed once
        self._share_memo: dict[tuple[int, int, int], float] | None = {} if memo else None

    def side(self, app: Application) -> int:
        """Bend the first segment towards the boresight (smaller GS angle)."""
        if self.boresight is None or self.delta == 0:
            return 1
        plus = abs(float(wrap_angle(app.theta + self.delta - self.boresight)))
        minus = abs(float(wrap_angle(app.theta - self.delta - self.boresight)))
        return 1 if plus <= minus else -1

    def first_hop(self, app: Application, plan: ChainPlan) -> tuple[float, float]:
        """Length and GS off-boresight angle of a chain's first hop."""
        if plan.hops <= 1:
            length, bearing = app.radius, app.theta
        else:
            length = hop_length(app.radius, plan.hops, self.delta)
            bearing = first_hop_bearing(app.theta, plan.hops, self.delta, plan.side)
        alpha = 0.0 if self.boresight is None else float(wrap_angle(bearing - self.boresight))
        return length, alpha

    def shares(self, plans: list[ChainPlan]) -> np.ndarray:
        """GS radio time each chain's first hop needs (inf where it has no link).

        A first hop without the capacity margin above the threshold counts as no link.
        """
        return np.array([self.share(k, plan) for k, plan in enumerate(plans)], dtype=float)

    def share(self, k: int, plan: ChainPlan) -> float:
        """GS radio time chain ``k``'s first hop needs under ``plan`` (memoized per plan)."""
        key = (k, plan.hops, plan.side)
        found = None if self._share_memo is None else self._share_memo.get(key)
        if found is None:
            length, alpha = self.first_hop(self.apps[k], plan)
            raw = float(self.instance.profile.raw(length, math.degrees(alpha), 0.0))
            capacity = float(planned_capacity(self.instance.profile, raw))
            found = self.loads[k] / capacity if capacity > 0 else math.inf
            if self._share_memo is not None:
                self._share_memo[key] = found
        return found

    def interior_ok(self, k: int, plan: ChainPlan) -> bool:
        """Every later hop (aligned) carries the load."""
        if plan.hops <= 1:
            return True
        return hop_length(self.apps[k].radius, plan.hops, self.delta) <= self.reach[k] * (1 + 1e-12)

    def plan(self) -> list[ChainPlan] | None:
        """Hops per session: Init_Deploy's relaxation, rounded up, then repaired if needed."""
        if not len(self.apps):
            return []
        if np.any(~np.isfinite(self.reach)):
            return None
        shortest = max(self.instance.flight.safety_distance, 1.0)
        cos_d = math.cos(self.delta)
        weight = np.array([a.radius / cos_d for a in self.apps])
        longest = np.minimum(self.reach, weight)
        plans = [ChainPlan(1, self.side(a)) for a in self.apps]
        if self.boresight is None:
            h = longest
        else:
            alphas = np.array(
                [
                    self.first_hop(a, ChainPlan(2, p.side))[1]
                    for a, p in zip(self.apps, plans, strict=True)
                ]
            )
            # the relaxation sizes the hops; the shares below check them with the margin
            hops = FirstHops(weight, self.loads, alphas, longest, self.instance.profile)
            h = current_relaxation()(hops, shortest, CAPACITY)
            if h is None:
                return None
        plans = [
            ChainPlan(max(1, math.ceil(w / x - 1e-9)), p.side)
            for w, x, p in zip(weight, h, plans, strict=True)
        ]
        limit = [max(2, math.ceil(a.radius / shortest)) for a in self.apps]
        for _ in range(sum(limit)):
            short = [k for k, p in enumerate(plans) if not self.interior_ok(k, p)]
            shares = self.shares(plans)
            if not short and shares.sum() <= 1.0:
                return self._fewer_hops(plans)
            k = short[0] if short else int(np.argmax(shares))
            if plans[k].hops >= limit[k]:
                return None
            plans[k] = ChainPlan(plans[k].hops + 1, plans[k].side)
        return None

    def _fewer_hops(self, plans: list[ChainPlan]) -> list[ChainPlan]:
        """Take hops away while the sector still carries every session.

        The relaxation prices every first hop as a zig-zag one, ``delta`` off the application's
        bearing; a chain of one hop is straight, so rounding can leave a hop too many (for
        example a relay for an application the GS reaches directly).
        """
        plans = list(plans)
        for k in range(len(plans)):
            while plans[k].hops > 1:
                fewer = ChainPlan(plans[k].hops - 1, plans[k].side)
                trial = [*plans[:k], fewer, *plans[k + 1 :]]
                if not self.interior_ok(k, fewer) or self.shares(trial).sum() > 1.0:
                    break
                plans[k] = fewer
        return plans
