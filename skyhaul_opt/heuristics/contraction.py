"""The angular step of SkyHaul (Alg. 1, lines 15-37): contract pairs of relays into one.

Within each GS sector, and then within each pair of adjacent sectors, every pair of relays
that carry different sessions is tried: can one relay ``l`` replace both? The contraction
region is the intersection of one disc per neighbour of the pair, centred on the neighbour
with radius ``max_range`` of the traffic on its link (perfect alignment assumed); the
candidate points are the region's vertices and their centroid (the paper's Fig. "Bounding
feasible region for contraction"). Candidates are tried closest to the sessions' applications
first (the paper's rule); a candidate is kept when Solve_Orient finds yaws for ``l`` and all its
neighbours that carry the traffic, which the verifier then confirms on the whole
configuration. An accepted contraction re-routes the sessions, re-aims the neighbours and
restarts the scan; a pair that fails is not tried again (``Con(i, j) = 0``). The step ends when
no pair contracts.

Beyond the paper, when no vertex or centroid works, ``refine=True`` (the default) also tries
the point of the region that maximizes ``l``'s own Solve_Orient ``lambda`` (a Nelder-Mead
search from the best of the candidates and a 5 x 5 probe of the region's bounding box, when
that point reaches 70 % of the target), which
recovers contractions that the few boundary points miss, e.g. the single relay of the paper's
experiment 1 at 360 m.

References
----------
R. K. Sheshadri et al., "SkyHaul", section "SkyHaul Design", angular optimization.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from skyhaul_opt.heuristics.clock import RunClock
from skyhaul_opt.heuristics.contraction_region import INSIDE_TOL, contraction_points
from skyhaul_opt.heuristics.neighbourhood import best_lambda_on_grid
from skyhaul_opt.heuristics.solve_orient import orientation_lambda, solve_orient
from skyhaul_opt.heuristics.working import Working
from skyhaul_opt.verifier import verify

# refine a region only when its best probe point already reaches this share of the target
REFINE_FROM = 0.7
REFINE_STEPS = 80
PROBE = 5  # probe points per axis
REFINE_YAWS = 72
# candidates whose coarse-grid lambda is below this share of the target are skipped
SCREEN = 0.85
# a link this far below the threshold (Mbps) is below it by any rounding of its angles
LOST_LINK_MARGIN_MBPS = 1e-6


@dataclass
class ContractionStats:
    """What the angular step did."""

    pairs_tried: int = 0
    candidates_tried: int = 0
    contractions: int = 0
    refined: int = 0
    screened: int = 0
    stopped: bool = False


class Contractor:
    """Runs the contraction loop on a working configuration."""

    def __init__(
        self,
        working: Working,
        target: float,
        sector_of_app: dict[str, int],
        refine: bool = True,
        clock: RunClock | None = None,
        any_pair: bool = False,
    ) -> None:
        self.working = working
        self.any_pair = any_pair  # also pairs that carry the same sessions (beyond the paper)
        self.instance = working.instance
        self.target = target
        self.sector_of_app = sector_of_app
        self.refine = refine
        self.stats = ContractionStats()
        self.failed: set[frozenset[str]] = set()
        self.clock = clock or RunClock()

    def sectors(self, relay: str) -> set[int]:
        """GS sectors of the applications whose sessions use a relay."""
        w = self.working
        return {self.sector_of_app[w.app_of[s]] for s in w.sessions_through(relay)}

    def run(self, groups: list[set[int]]) -> None:
        """Contract within each group of sectors in turn (until the clock's time limit).

        Every accepted contraction leaves a verified configuration, so stopping between two
        tries keeps a valid one.
        """
        for group in groups:
            while not self.stats.stopped and self._one_pass(group):
                pass

    def _one_pass(self, group: set[int]) -> bool:
        w = self.working
        relays = [r for r in w.relays if self.sectors(r) & group]
        pairs = []
        for i, j in itertools.combinations(sorted(relays), 2):
            key = frozenset((i, j))
            if key in self.failed:
                continue
            if not self.any_pair and w.sessions_through(i) == w.sessions_through(j):
                continue
            gap = float(np.hypot(*(w.position[i] - w.position[j])))
            pairs.append((gap, i, j))
        empty = self._empty_regions(relays)
        for _, i, j in sorted(pairs):
            if self.clock.expired():
                self.stats.stopped = True
                return False
            if self.clock.due():
                self.clock.report(
                    f"contraction: {len(w.relays)} relays, {self.stats.contractions}"
                    f" contractions, {self.stats.pairs_tried} pairs tried"
                )
            self.stats.pairs_tried += 1
            if (i, j) in empty or (j, i) in empty:
                self.stats.screened += 1
            elif self.try_pair(i, j):
                self.stats.contractions += 1
                return True
            self.failed.add(frozenset((i, j)))
        return False

    def _empty_regions(self, relays: list[str]) -> set[tuple[str, str]]:
        """Non-adjacent relay pairs whose contraction region is provably empty.

        A necessary condition for a point within reach of every neighbour of ``i`` and ``j``
        is that every two of the neighbours' discs meet. Tested at once for all pairs, with each
        link's own load (a shared neighbour's summed load only shrinks its disc), this rules out
        most pairs before the exact region is built. Adjacent pairs are left to the exact test,
        since the link between them does not count.
        """
        w = self.working
        owners, centres, loads, adjacent = [], [], [], set()
        for k, relay in enumerate(relays):
            for other, load in w.neighbours(relay).items():
                owners.append(k)
                centres.append(w.position[other])
                loads.append(load)
                adjacent.add((relay, other))
        if not owners:
            return set()
        owners_arr = np.asarray(owners)
        centres_arr = np.asarray(centres, dtype=float)
        reach = np.asarray(self.instance.profile.max_range(self.target * np.asarray(loads)))
        reach = np.where(np.isfinite(reach), reach, -np.inf)  # no disc: nothing meets it
        gaps = np.hypot(
            centres_arr[:, None, 0] - centres_arr[None, :, 0],
            centres_arr[:, None, 1] - centres_arr[None, :, 1],
        )
        apart = (gaps > reach[:, None] + reach[None, :] + 1e-6).astype(np.int32)
        # any disjoint pair of discs between the neighbours of relay a and of relay b
        by_owner = np.zeros((len(relays), len(owners)), dtype=np.int32)
        by_owner[owners_arr, np.arange(len(owners))] = 1
        blocked = (by_owner @ apart @ by_owner.T) > 0
        own = blocked.diagonal()
        first, second = np.nonzero(np.triu(blocked | own[:, None] | own[None, :], k=1))
        out = set()
        for a, b in zip(first.tolist(), second.tolist(), strict=True):
            i, j = relays[a], relays[b]
            if (i, j) not in adjacent and (j, i) not in adjacent:
                out.add((i, j))
        return out

    def _region(self, i: str, j: str):
        w = self.working
        around: dict[str, float] = {}
        for node in (i, j):
            for other, load in w.neighbours(node).items():
                if other not in (i, j):
                    around[other] = around.get(other, 0.0) + load
        names = sorted(around)
        centres = np.array([w.position[n] for n in names])
        loads = np.array([around[n] for n in names])
        reach = np.asarray(self.instance.profile.max_range(self.target * loads), dtype=float)
        return names, centres, reach, loads

    def _coarse(self, points: np.ndarray, region) -> np.ndarray:
        """Per point, the optimistic lambda on a coarse yaw grid (a quick estimate from below)."""
        _, centres, _, loads = region
        layout = self.instance.relay_radios
        yaws = np.linspace(0.0, layout.period, REFINE_YAWS, endpoint=False)
        return best_lambda_on_grid(points, yaws, layout, centres, loads, self.instance.profile)

    def _optimistic(self, point: np.ndarray, region) -> float:
        """Solve_Orient lambda of a relay at ``point`` if its neighbours aimed back at it."""
        _, centres, _, loads = region
        result = solve_orient(
            point,
            self.instance.relay_radios,
            centres,
            np.zeros(len(centres)),
            loads,
            self.instance.profile,
        )
        return float(result.lam)

    def _candidates(self, i: str, j: str) -> tuple[np.ndarray, tuple] | None:
        region = self._region(i, j)
        _, centres, reach, _ = region
        if np.any(~np.isfinite(reach)):
            return None
        points = np.asarray(contraction_points(centres, reach), dtype=float).reshape(-1, 2)
        points = points[self._clear(points, self._stayers({i, j}))]
        if not len(points):
            return None
        w = self.working
        apps = np.array(
            [w.position[w.app_of[s]] for s in w.sessions_through(i) | w.sessions_through(j)]
        )
        score = ((points[:, None, :] - apps[None, :, :]) ** 2).sum(axis=(1, 2))
        return points[np.argsort(score, kind="stable")], region

    def _stayers(self, removed: set[str]) -> np.ndarray:
        """Positions of every UAV that stays when ``removed`` are replaced, shape ``(n, 2)``."""
        w = self.working
        return np.array([p for n, p in w.position.items() if n not in removed]).reshape(-1, 2)

    def _clear(self, points: np.ndarray, stayers: np.ndarray) -> np.ndarray:
        """Per point (rows of ``points``), whether it keeps the safety distance from ``stayers``."""
        points = np.atleast_2d(points)
        gaps = np.hypot(
            points[:, None, 0] - stayers[None, :, 0], points[:, None, 1] - stayers[None, :, 1]
        )
        return np.all(gaps >= self.instance.flight.safety_distance, axis=1)

    def try_pair(self, i: str, j: str) -> bool:
        """Try to replace relays ``i`` and ``j`` by one; on success :attr:`working` has it."""
        found = self._candidates(i, j)
        if found is None:
            return False
        points, region = found
        best_point, best_lam = points[0], -1.0
        for point, coarse in zip(points, self._coarse(points, region).tolist(), strict=True):
            self.stats.candidates_tried += 1
            if coarse > best_lam:
                best_point, best_lam = point, coarse
            if coarse < SCREEN * self.target:
                continue  # clearly short of the target even at the best grid yaw
            lam = self._optimistic(point, region)
            if lam >= self.target - 1e-9 and self._accept(i, j, point):
                return True
        if self.refine:
            best_point, best_lam = self._probe(i, j, points, region, best_point, best_lam)
            if best_lam >= REFINE_FROM * self.target:
                point = self._refined_point(i, j, best_point, region)
                if point is not None and self._accept(i, j, point):
                    self.stats.refined += 1
                    return True
        return False

    def _probe(self, i, j, points, region, best_point, best_lam):
        """A small grid over the region's bounding box: a better start for the refinement."""
        _, centres, reach, _ = region
        low, high = points.min(axis=0), points.max(axis=0)
        xs, ys = np.meshgrid(
            np.linspace(low[0], high[0], PROBE),
            np.linspace(low[1], high[1], PROBE),
            indexing="ij",  # x outer, y inner: the scan order breaks ties
        )
        grid = np.column_stack([xs.ravel(), ys.ravel()])
        gaps = np.hypot(
            grid[:, None, 0] - centres[None, :, 0], grid[:, None, 1] - centres[None, :, 1]
        )
        inside = np.all(gaps <= reach + INSIDE_TOL, axis=1)
        grid = grid[inside]
        grid = grid[self._clear(grid, self._stayers({i, j}))]
        for point, coarse in zip(grid, self._coarse(grid, region).tolist(), strict=True):
            if coarse > best_lam:
                best_point, best_lam = point, coarse
        return best_point, best_lam

    def _trial(self, i: str, j: str, point: np.ndarray) -> tuple[Working, str]:
        trial = self.working.copy()
        new = trial.add_relay(point)
        trial.replace({i, j}, new)
        return trial, new

    def _accept(self, i: str, j: str, point: np.ndarray) -> bool:
        trial, new = self._trial(i, j, point)
        trial.orient(new, optimistic=True)
        trial.aim_applications()
        around = sorted(trial.neighbours(new))
        for k, other in enumerate(around):
            trial.orient(other)
            if self._lost_link(trial, other, {new, *around[k + 1 :]}):
                return False  # the verifier would reject it: no need to orient the rest
        trial.orient(new)
        configuration = trial.configuration()
        if not verify(self.instance, configuration, target=self.target, fairness=False).feasible:
            return False
        self.working = trial
        return True

    def _lost_link(self, trial: Working, node: str, unsettled: set[str]) -> bool:
        """Whether a link of ``node`` to a node whose yaw is final is clearly below threshold.

        Such a link keeps its capacity through the rest of the acceptance (neither end turns
        again), and the verifier rejects a configuration with a link below the threshold; the
        margin keeps rounding differences from deciding.
        """
        floor = self.instance.profile.threshold - LOST_LINK_MARGIN_MBPS
        return any(
            trial.raw_capacity(node, other) < floor
            for other in sorted(trial.neighbours(node))
            if other not in unsettled
        )

    def _refined_point(self, i: str, j: str, start: np.ndarray, region) -> np.ndarray | None:
        """The point of the region maximizing the new relay's optimistic lambda."""
        _, centres, reach, _ = region

        _, _, _, loads = region
        layout = self.instance.relay_radios
        yaws = np.linspace(0.0, layout.period, REFINE_YAWS, endpoint=False)
        stayers = self._stayers({i, j})

        def score(point: np.ndarray) -> float:
            outside = np.maximum(np.hypot(*(centres - point).T) - reach, 0.0).sum()
            if outside > 0 or not self._clear(point, stayers)[0]:
                return 1.0 + outside
            # a coarse yaw grid guides the search; the point found is then checked exactly
            lam = orientation_lambda(
                yaws, point, layout, centres, np.zeros(len(centres)), loads, self.instance.profile
            )
            return -min(float(lam.max()), 2.0)

        best = minimize(
            score,
            np.asarray(start, dtype=float),
            method="Nelder-Mead",
            options={"xatol": 1.0, "fatol": 1e-4, "maxiter": REFINE_STEPS},
        )
        point = np.asarray(best.x, dtype=float)
        if best.fun >= 1.0 or self._optimistic(point, region) < self.target - 1e-9:
            return None
        return point


def angular_step(
    working: Working,
    target: float,
    sector_of_app: dict[str, int],
    sector_count: int,
    refine: bool = True,
    clock: RunClock | None = None,
) -> tuple[Working, ContractionStats]:
    """Contract within each sector, then within each pair of adjacent sectors.

    Parameters
    ----------
    working
        The radial step's configuration.
    target
        The satisfaction every session must keep.
    sector_of_app
        GS sector of every application (one shared value for an unlimited GS).
    sector_count
        Number of GS radios (1 for an unlimited GS).
    refine
        Also try the best point of a contraction region (beyond the paper).
    clock
        Time limit and progress lines; at the limit the step stops with the configuration
        it has (every accepted contraction was verified), ``stats.stopped`` set.

    Returns
    -------
    tuple
        The contracted configuration and statistics.
    """
    contractor = Contractor(working, target, sector_of_app, refine, clock)
    used = sorted(set(sector_of_app.values()))
    groups = [{m} for m in used]
    if sector_count > 1:
        for m in range(sector_count):
            pair = {m, (m + 1) % sector_count}
            if len(pair) == 2 and pair & set(used) and pair not in groups:
                groups.append(pair)
    contractor.run(groups)
    return contractor.working, contractor.stats
