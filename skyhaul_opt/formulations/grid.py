"""Discretization of DCR: candidate relay sites and yaw sets (DESIGN §3).

Candidate sites come from a documented generator:

- a **polar grid** around the GS: rings every ``ring_step_m`` out to the farthest application
  plus one ring, with a point every ``angle_step_deg`` on each ring (or a **square grid** with
  spacing ``square_step_m``); on a multi-GS instance, one such grid around every GS site;
- **segment points** every ``segment_step_m`` along each GS-application segment (every
  site-application segment on a multi-GS instance);
- the relay positions of **seed** configurations, added exactly.

Grid and segment points are kept only within ``corridor_m`` of some GS-application segment
(when set) and farther than the safety distance from every GS and every application. Seed
sites are always kept, with their exact coordinates (a seed replaces a grid point within
1e-6 m of it).

Yaw sets: every GS and site gets ``yaw_count`` yaws spaced uniformly over its layout's symmetry
period, plus the seed yaws at that node (a GS site's seed yaw is that of the seed's GS UAV
with the site's id). Seeds thus make the MILP optimum never worse than the
seeded configuration.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from skyhaul_opt import limits
from skyhaul_opt.configuration.model import Configuration
from skyhaul_opt.instance.model import Instance, RadioLayout
from skyhaul_opt.params import Params, parameter

# Sites closer than this (m) are the same site.
SAME_SITE_M = 1e-6


# Grid spacings below these are no finer a discretization (sites closer than 10 cm, yaws
# closer than a hundredth of a degree are the same site and yaw to a 60 GHz link); the work
# estimate (skyhaul_opt/workload.py) then bounds what the spacings that remain would build.
MIN_GRID_STEP_M = 0.1
MIN_ANGLE_STEP_DEG = 0.01
MAX_YAWS = 360


@dataclass(frozen=True)
class GridParameters(Params):
    """Parameters of the candidate-site and yaw generator (recorded in solution files).

    Parameters
    ----------
    kind
        ``"polar"`` or ``"square"``.
    ring_step_m, angle_step_deg
        Polar grid: ring spacing and angular step.
    square_step_m
        Square grid spacing.
    segment_step_m
        Spacing of points along each GS-application segment; 0 for none.
    corridor_m
        Keep grid points within this distance of a GS-application segment; ``None`` keeps all
        points within the grid's radius.
    yaw_count
        Uniform yaws per symmetry period at the GS and at each site.
    """

    kind: str = parameter(
        "polar", help="the grid of candidate sites", flag="--grid", choices=("polar", "square")
    )
    ring_step_m: float = parameter(
        50.0,
        help="polar ring spacing",
        unit="m",
        flag="--ring-step",
        minimum=MIN_GRID_STEP_M,
        maximum=limits.MAX_COORDINATE_M,
    )
    angle_step_deg: float = parameter(
        15.0,
        help="polar angular step",
        unit="deg",
        flag="--angle-step",
        minimum=MIN_ANGLE_STEP_DEG,
        maximum=360.0,
    )
    square_step_m: float = parameter(
        50.0,
        help="square grid spacing",
        unit="m",
        flag="--square-step",
        minimum=MIN_GRID_STEP_M,
        maximum=limits.MAX_COORDINATE_M,
    )
    segment_step_m: float = parameter(
        50.0,
        help="points along each GS-application segment every this many m (0: none)",
        unit="m",
        flag="--segment-step",
        minimum=0.0,
        maximum=limits.MAX_COORDINATE_M,
    )
    corridor_m: float | None = parameter(
        150.0,
        help="keep grid points within this distance of a GS-application segment (0 on the"
        " command line, None in Python: keep all)",
        unit="m",
        flag="--corridor",
        minimum=0.0,
        maximum=limits.MAX_COORDINATE_M,
        optional=True,
        zero_is_none=True,
    )
    yaw_count: int = parameter(
        6,
        help="yaws per symmetry period at the GS and at each site",
        flag="--yaws",
        minimum=1,
        maximum=MAX_YAWS,
        integer=True,
    )

    def record(self) -> dict:
        """The parameters as a JSON-ready dict."""
        return asdict(self)


@dataclass
class Discretization:
    """Candidate sites and yaw sets.

    Attributes
    ----------
    sites
        Site positions, shape ``(P, 2)``.
    seeded
        Whether each site comes from a seed configuration.
    gs_yaws
        Yaws of the GS (one, 0, when its radios are unlimited); on a multi-GS instance, of
        the first site.
    site_yaws
        Yaws of each site.
    parameters
        The generator's parameters.
    ground_station_yaws
        Multi-GS instances: the yaws of every GS site, in ``instance.sites`` order; empty for
        one GS (``gs_yaws``).
    """

    sites: np.ndarray
    seeded: np.ndarray
    gs_yaws: np.ndarray
    site_yaws: list[np.ndarray]
    parameters: GridParameters
    seed_count: int = 0
    notes: list[str] = field(default_factory=list)
    ground_station_yaws: tuple[np.ndarray, ...] = ()

    def yaws_of_gs(self, index: int) -> np.ndarray:
        """The yaws of the GS site at ``index`` (``instance.sites`` order)."""
        if self.ground_station_yaws:
            return self.ground_station_yaws[index]
        return self.gs_yaws

    def record(self) -> dict:
        """What the solution file records about the grid."""
        return {
            **self.parameters.record(),
            "sites": len(self.sites),
            "seeded_sites": int(self.seeded.sum()),
            "seeds": self.seed_count,
            "gs_yaws": len(self.gs_yaws),
            "yaws_per_site_max": max((len(y) for y in self.site_yaws), default=0),
        }


def _polar_points(params: GridParameters, radius: float) -> np.ndarray:
    rings = np.arange(params.ring_step_m, radius + 1e-9, params.ring_step_m)
    angles = np.radians(np.arange(0.0, 360.0 - 1e-9, params.angle_step_deg))
    r, a = np.meshgrid(rings, angles, indexing="ij")
    return np.column_stack([(r * np.cos(a)).ravel(), (r * np.sin(a)).ravel()])


def _square_points(params: GridParameters, radius: float) -> np.ndarray:
    return square_lattice(params.square_step_m, radius)


def square_lattice(step: float, radius: float) -> np.ndarray:
    """The points of a square lattice of spacing ``step`` (one at the origin) within ``radius``."""
    count = math.ceil(radius / step)
    steps = np.arange(-count, count + 1) * step
    x, y = np.meshgrid(steps, steps, indexing="ij")
    points = np.column_stack([x.ravel(), y.ravel()])
    return points[np.hypot(points[:, 0], points[:, 1]) <= radius + 1e-9]


def site_positions(instance: Instance) -> np.ndarray:
    """The GS sites' positions, ``(G, 2)`` (the origin alone on a single-GS instance)."""
    return np.array([[s.x, s.y] for s in instance.sites], dtype=float)


def clear_of_terminals(instance: Instance, points: np.ndarray) -> np.ndarray:
    """The points at least the safety distance from every GS and from every application."""
    others = np.vstack([site_positions(instance), instance.app_positions])
    if not len(points):
        return points
    gaps = np.hypot(*(points[:, None, :] - others[None, :, :]).transpose(2, 0, 1))
    return points[(gaps >= instance.flight.safety_distance).all(axis=1)]


def _segment_points(params: GridParameters, apps: np.ndarray) -> np.ndarray:
    """Points along each segment from the origin (a GS site) to an application."""
    if params.segment_step_m == 0:
        return np.zeros((0, 2))
    found = []
    for app in apps:
        length = math.hypot(*app)
        for distance in np.arange(params.segment_step_m, length - 1e-9, params.segment_step_m):
            found.append(app * distance / length)
    return np.array(found).reshape(-1, 2)


def distance_to_segments(points: np.ndarray, apps: np.ndarray) -> np.ndarray:
    """Distance from each point to the nearest GS-application segment."""
    if len(apps) == 0:
        return np.full(len(points), np.inf)
    lengths2 = np.sum(apps * apps, axis=1)
    t = np.clip(points @ apps.T / lengths2, 0.0, 1.0)  # (P, K)
    nearest = t[:, :, None] * apps[None, :, :]
    gaps = np.hypot(*(points[:, None, :] - nearest).transpose(2, 0, 1))
    return gaps.min(axis=1)


def uniform_yaws(layout: RadioLayout, count: int) -> np.ndarray:
    """``count`` yaws spaced over the layout's period (a single 0 for unlimited radios)."""
    if layout.unlimited:
        return np.zeros(1)
    return np.arange(count) * (layout.period / count)


def with_yaws(base: np.ndarray, extra: list[float], period: float) -> np.ndarray:
    """The sorted union of ``base`` and the ``extra`` yaws taken modulo ``period``."""
    values = np.concatenate([base, np.mod(np.asarray(extra, dtype=float), period)])
    values = np.sort(values)
    keep = np.concatenate([[True], np.diff(values) > 1e-12])
    return values[keep]


def discretize(
    instance: Instance,
    params: GridParameters = GridParameters(),
    seeds: list[Configuration] | tuple[Configuration, ...] = (),
) -> Discretization:
    """Candidate sites and yaw sets for an instance.

    Parameters
    ----------
    instance
        The instance.
    params
        Generator parameters.
    seeds
        Configurations whose relay positions and yaws (and GS yaw) are added exactly.

    Returns
    -------
    Discretization
        Sites (grid and segment points first, then seed sites) and yaw sets.
    """
    points = clear_of_terminals(instance, _points_around_sites(instance, params))

    stations = [s.id for s in instance.sites]
    seed_sites, seed_yaws = [], []
    gs_seed_yaws: dict[str, list[float]] = {sid: [] for sid in stations}
    for seed in seeds:
        for station in seed.ground_stations:
            if station.id in gs_seed_yaws:
                gs_seed_yaws[station.id].append(station.yaw)
        for relay in seed.relays:
            seed_sites.append((relay.x, relay.y))
            seed_yaws.append(relay.yaw)

    sites: list[tuple[float, float]] = []
    seeded: list[bool] = []
    extra_yaws: list[list[float]] = []
    index_of: dict[tuple[int, int], int] = {}

    def add(point: tuple[float, float], from_seed: bool, yaw: float | None) -> None:
        key = (round(point[0] / SAME_SITE_M), round(point[1] / SAME_SITE_M))
        index = index_of.get(key)
        if from_seed:  # a seed keeps its exact coordinates, and may replace a grid point
            index = None
            for other, (x, y) in enumerate(sites):
                if math.hypot(point[0] - x, point[1] - y) < SAME_SITE_M:
                    index = other
                    sites[other] = (float(point[0]), float(point[1]))
                    break
        if index is None:
            index_of[key] = len(sites)
            sites.append((float(point[0]), float(point[1])))
            seeded.append(from_seed)
            extra_yaws.append([])
            index = len(sites) - 1
        seeded[index] = seeded[index] or from_seed
        if yaw is not None:
            extra_yaws[index].append(yaw)

    for point in points:
        add((point[0], point[1]), False, None)
    for point, yaw in zip(seed_sites, seed_yaws, strict=True):
        add(point, True, yaw)

    relay_layout = instance.relay_radios
    base = uniform_yaws(relay_layout, params.yaw_count)
    site_yaws = [with_yaws(base, extra, relay_layout.period) for extra in extra_yaws]
    station_yaws = []
    for site in instance.sites:
        yaws = uniform_yaws(site.radios, params.yaw_count)
        if not site.radios.unlimited:
            yaws = with_yaws(yaws, gs_seed_yaws[site.id], site.radios.period)
        station_yaws.append(yaws)
    return Discretization(
        sites=np.array(sites, dtype=float).reshape(-1, 2),
        seeded=np.array(seeded, dtype=bool),
        gs_yaws=station_yaws[0],
        site_yaws=site_yaws,
        parameters=params,
        seed_count=len(seeds),
        ground_station_yaws=tuple(station_yaws) if instance.multi_gs else (),
    )


def _points_around_sites(instance: Instance, params: GridParameters) -> np.ndarray:
    """Grid and segment points around every GS site, within the corridor of its segments.

    Each site's grid reaches its farthest application plus one ring; with one GS at the
    origin this is the one grid of the paper's setting (the same points, in the same order).
    """
    grids, segments = [], []
    for center in site_positions(instance):
        apps = instance.app_positions - center
        radius = float(np.max(np.hypot(apps[:, 0], apps[:, 1]))) + params.ring_step_m
        if params.kind == "polar":
            grids.append(_polar_points(params, radius) + center)
        else:
            grids.append(_square_points(params, radius) + center)
        segments.append(_segment_points(params, apps) + center)
    points = np.vstack([*grids, *segments])
    if params.corridor_m is not None and len(points):
        apps = instance.app_positions
        gaps = np.min(
            [distance_to_segments(points - c, apps - c) for c in site_positions(instance)], axis=0
        )
        points = points[gaps <= params.corridor_m + 1e-9]
    return points
