"""The radial step's GS yaw search, pruned by sector bounds computed once per member set.

As the GS yaw turns, the partition of the applications into GS sectors changes only where a
sector boundary crosses an application's bearing: at most ``K`` partitions per period for
``K`` applications (``K M`` for uneven layouts). A radio keeps the same members over a run of
consecutive candidate yaws, so a lower bound on its relays over that whole run of boresights
(:func:`~skyhaul_opt.heuristics.sector_bounds.sector_relay_bound`) is computed **once per
(radio, member set)** and cached; a partition's bound is the sum over its radios.

Candidate yaws are then taken best first: each enters a priority queue with its partition's
bound, gets the tighter bound at its own boresights when it reaches the front, and is planned
when it reaches the front with that bound; the search ends when the smallest bound left
exceeds the best relay count verified. Every
yaw that is planned is planned, realized and verified exactly as by the exhaustive search of
:func:`~skyhaul_opt.heuristics.radial.radial_step` (``search="exhaustive"``), and both keep
the yaw of smallest ``(relays, -lambda, yaw)``; since a yaw is skipped only when a valid
lower bound exceeds a count already verified, the two return the same configuration.

Why the deployments themselves are not cached per member set: a sector's chains depend on its
boresight (each first hop's angle off it), which differs at every candidate yaw, so only the
yaw-independent work (the bound over the run) can be shared without changing the result.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from skyhaul_opt.geometry import serving_radio
from skyhaul_opt.heuristics.clock import RunClock
from skyhaul_opt.heuristics.sector_bounds import sector_relay_bound
from skyhaul_opt.heuristics.sector_planner import SectorPlanner
from skyhaul_opt.heuristics.zigzag import half_turn
from skyhaul_opt.instance.model import Instance


@dataclass(frozen=True)
class YawOutcome:
    """One planned GS yaw's verified configuration, and the key the search minimizes."""

    key: tuple[int, float, float]  # (relays, -lambda, yaw)
    value: Any  # what the caller's evaluation returned


@dataclass
class SearchStats:
    """How much of the search ran: yaws, partitions, bounds and plans."""

    yaws: int = 0
    member_sets: int = 0
    bounded: int = 0  # yaws that got their own bound (the others: their partition's)
    planned: int = 0


class PartitionBounds:
    """Per candidate yaw, the sum of its radios' bounds over their member sets' runs."""

    def __init__(self, instance: Instance, yaws: np.ndarray, target: float) -> None:
        layout = instance.ground_station
        thetas = np.array([a.theta for a in instance.applications])
        self.radio, _ = serving_radio(thetas[None, :], yaws[:, None], layout.offsets_array)
        self.instance = instance
        self.target = target
        offsets = layout.offsets_array
        total = np.zeros(len(yaws))
        cache: dict[tuple[int, tuple[np.intp, ...]], float] = {}  # keys: radio, member indices
        for m, offset in enumerate(offsets):
            members = [tuple(np.flatnonzero(row == m)) for row in self.radio]
            runs: dict[tuple[np.intp, ...], list[float]] = {}
            for yaw, key in zip(yaws, members, strict=True):
                runs.setdefault(key, []).append(float(yaw))
            for key, seen in runs.items():
                apps = [instance.applications[k] for k in key]
                low, high = min(seen) + offset, max(seen) + offset
                cache[(m, key)] = sector_relay_bound(instance, apps, target, (low, high))
            total += np.array([cache[(m, key)] for key in members])
        self.bound = total
        self.member_sets = len(cache)

    def at_yaw(self, index: int, yaw: float) -> dict[int, float]:
        """The tighter bound at one yaw per GS radio: at its own boresight and bend sides.

        Stops at the first radio whose sector cannot be served (its bound is ``inf``).
        """
        delta = half_turn(self.instance.relay_radios)
        offsets = self.instance.ground_station.offsets_array
        parts: dict[int, float] = {}
        for m, offset in enumerate(offsets):
            row = self.radio[index]
            apps = [a for a, r in zip(self.instance.applications, row, strict=True) if r == m]
            boresight = yaw + float(offset)
            planner = SectorPlanner(self.instance, apps, boresight, self.target, delta)
            sides = [planner.side(a) for a in apps]
            parts[m] = sector_relay_bound(
                self.instance, apps, self.target, (boresight, boresight), sides
            )
            if math.isinf(parts[m]):
                break
        return parts


def cached_search(
    instance: Instance,
    yaws: list[float],
    target: float,
    evaluate: Callable[[float, int | None, dict[int, float]], YawOutcome | None],
    clock: RunClock,
    first: bool = False,
) -> tuple[YawOutcome | None, SearchStats]:
    """The yaw of smallest ``(relays, -lambda, yaw)``, pruned by the partition bounds.

    Parameters
    ----------
    instance
        The instance (a GS with finitely many radios).
    yaws
        The candidate yaws (:func:`~skyhaul_opt.heuristics.radial.yaw_candidates`).
    target
        The satisfaction every session must reach.
    evaluate
        Plans, realizes and verifies one yaw, given the best relay count so far and the
        yaw's lower bound per GS radio (a yaw whose plan needs more relays than the best may
        be given up as soon as that is certain); ``None`` when it yields no configuration.
    clock
        Time limit and progress: at the limit the best outcome so far is kept.
    first
        Stop at the first outcome (the one of smallest bound), not the best.

    Returns
    -------
    tuple
        The best outcome (``None`` when no yaw gives one) and the search's statistics.
    """
    stats = SearchStats(yaws=len(yaws))
    bounds = PartitionBounds(instance, np.asarray(yaws, dtype=float), target)
    stats.member_sets = bounds.member_sets
    # best first: a yaw enters with its partition's bound and is planned only once its own,
    # tighter bound is the smallest left; ties go to the smaller yaw
    queue = [(float(bounds.bound[j]), yaws[j], j, False) for j in range(len(yaws))]
    heapq.heapify(queue)
    best: YawOutcome | None = None
    parts: dict[int, dict[int, float]] = {}
    while queue:
        bound, yaw, j, exact = heapq.heappop(queue)
        if math.isinf(bound) or (best is not None and bound > best.key[0]):
            break  # no yaw left can use as few relays as the best one found
        if best is not None and clock.expired():
            break
        if clock.due():
            found = "none yet" if best is None else f"{best.key[0]} relays"
            clock.report(f"radial: GS yaws, {stats.planned} planned, best {found}")
        if not exact:
            parts[j] = bounds.at_yaw(j, yaw)
            heapq.heappush(queue, (sum(parts[j].values()), yaw, j, True))
            continue
        outcome = evaluate(yaw, None if best is None else best.key[0], parts[j])
        stats.planned += 1
        if outcome is not None and (best is None or outcome.key < best.key):
            best = outcome
            if first:
                break
    stats.bounded = stats.yaws - sum(1 for item in queue if not item[3])
    return best, stats
