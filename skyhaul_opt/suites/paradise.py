"""The ``paradise`` suite: the paper's large-scale simulation on synthetic evacuation zones.

The paper draws its topologies from the evacuation-zone map of Paradise, CA: 14 zones, a GS
at each zone's centre, 10 topologies per zone with 5, 10 and 20 application UAVs, demands
uniform in 100 Mbps-1 Gbps, 3-radio relays and a GS with "enough radio capacity" (section
"Large Scale Simulations"). The map is not available here, so the zones are a **synthetic
stand-in of the same scale**: 14 Voronoi cells over a 6 x 8 km box (about the town's extent),
made compact by three Lloyd iterations from uniform generator points. Cells are computed on a
10 m raster of the box; the GS sits at its cell's centroid, and applications are uniform in
the cell (rejection sampling on the raster's cells, jittered inside each cell), at least 50 m
from the GS and 30 m from each other.

Every (zone, topology, size) instance is an independent draw from
``numpy.random.default_rng((seed, zone, topology, size))`` with zone and topology counted from
1; the zones come from ``default_rng((seed, 0))``.

The GS's radios follow a rule (:func:`parse_gs_radios`): ``unlimited`` (the ``paradise``
suite), ``enough`` (``ceil(total demand / cap)`` evenly spaced radios, the cap being the radio
profile's), ``enough+K`` (K more) or a fixed ``N``. The rule only sets ``ground_station`` (and
the name and description): the draws are the same for every rule.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from skyhaul_opt.capacity import load_bundled_profile
from skyhaul_opt.errors import InputError
from skyhaul_opt.instance.schema import MAX_RADIOS
from skyhaul_opt.validation import show_text

BOX_M = (6000.0, 8000.0)  # east-west, north-south extent
ZONES = 14
TOPOLOGIES = 10
SIZES = (5, 10, 20)
RASTER_M = 10.0
LLOYD_ITERATIONS = 3
DEMAND_MBPS = (100, 1000)
MIN_RADIUS_M = 50.0
MIN_GAP_M = 30.0
PROFILE = "wap60g-paper"


@dataclass(frozen=True)
class GsRadios:
    """A rule for the GS's radio count: ``unlimited``, ``enough``, ``enough+K`` or ``N``.

    Parameters
    ----------
    kind
        ``"unlimited"``, ``"enough"`` or ``"fixed"``.
    count
        K for ``enough`` (0 for plain ``enough``), N for ``fixed``; 0 for ``unlimited``.
    """

    kind: Literal["unlimited", "enough", "fixed"]
    count: int = 0

    @property
    def text(self) -> str:
        """The rule as written on the command line (``enough+1``)."""
        if self.kind == "enough":
            return f"enough+{self.count}" if self.count else "enough"
        return str(self.count) if self.kind == "fixed" else "unlimited"

    @property
    def suite(self) -> str:
        """The name of the suite this rule makes (``paradise-enough1``, ``paradise-gs4``)."""
        if self.kind == "enough":
            return f"paradise-enough{self.count or ''}"
        return f"paradise-gs{self.count}" if self.kind == "fixed" else "paradise"

    @property
    def arguments(self) -> str:
        """The ``skyhaul generate`` arguments that choose this rule's suite."""
        if self.text in SUITE_RULES:
            return self.suite
        return f"paradise --gs-radios {self.text}"

    def radios(self, total_mbps: float, cap_mbps: float) -> int | str:
        """The GS's ``radios`` for an instance whose demands sum to ``total_mbps``."""
        if self.kind == "unlimited":
            return "unlimited"
        if self.kind == "fixed":
            return self.count
        return max(1, math.ceil(total_mbps / cap_mbps)) + self.count


UNLIMITED = GsRadios("unlimited")
SUITE_RULES = ("unlimited", "enough", "enough+1", "enough+2")
"""The rules registered as suites of their own: ``paradise``, ``paradise-enough``, ..."""

_RULE = re.compile(r"(unlimited)|enough(?:\+([0-9]+))?|([0-9]+)")


def parse_gs_radios(text: str) -> GsRadios:
    """Parse a GS radio rule: ``unlimited``, ``enough``, ``enough+K`` or ``N``.

    Parameters
    ----------
    text
        The rule; K is an integer in 1..63 and N in 1..64 (the instance format's radio limit).

    Returns
    -------
    GsRadios
        The rule.

    Raises
    ------
    ValueError
        With a one-line message saying what is wrong with ``text``.
    """
    match = _RULE.fullmatch(text)
    if match is None:
        raise ValueError(
            f"must be unlimited, enough, enough+K or N (K, N positive integers),"
            f" got {show_text(text)!r}"
        )
    if match[1]:
        return UNLIMITED
    if match[3] is not None:
        return GsRadios("fixed", _bounded(match[3], "N", MAX_RADIOS, text))
    if match[2] is None:
        return GsRadios("enough")
    return GsRadios("enough", _bounded(match[2], "K in enough+K", MAX_RADIOS - 1, text))


def _bounded(digits: str, what: str, most: int, text: str) -> int:
    """``int(digits)`` if it lies in 1..most, else a ValueError quoting ``text``."""
    # no int() of a huge string (it is slow); more than 3 digits is out of range anyway
    value = int(digits) if len(digits) <= 3 else most + 1
    if not 1 <= value <= most:
        raise ValueError(f"{what} must lie in 1..{most}, got {show_text(text)!r}")
    return value


@dataclass(frozen=True)
class Zones:
    """The synthetic zones: generator points, centroids and the raster's cell labels."""

    generators: np.ndarray  # (ZONES, 2)
    centroids: np.ndarray  # (ZONES, 2)
    cells: np.ndarray  # (N, 2) raster cell centres
    label: np.ndarray  # (N,) zone of each raster cell

    def area_km2(self, zone: int) -> float:
        """Area of a zone (km^2)."""
        return float(np.count_nonzero(self.label == zone)) * RASTER_M**2 / 1e6


def _raster() -> np.ndarray:
    xs = np.arange(RASTER_M / 2, BOX_M[0], RASTER_M)
    ys = np.arange(RASTER_M / 2, BOX_M[1], RASTER_M)
    gx, gy = np.meshgrid(xs, ys)
    return np.column_stack([gx.ravel(), gy.ravel()])


def _nearest(points: np.ndarray, generators: np.ndarray) -> np.ndarray:
    from scipy.spatial import cKDTree

    return cKDTree(generators).query(points)[1]


def make_zones(seed: int = 1) -> Zones:
    """The 14 zones of the suite (deterministic in ``seed``)."""
    rng = np.random.default_rng((seed, 0))
    generators = rng.uniform((0.0, 0.0), BOX_M, size=(ZONES, 2))
    cells = _raster()
    for _ in range(LLOYD_ITERATIONS):
        label = _nearest(cells, generators)
        # a generator that owns no raster cell (possible only for pathological seeds) stays
        generators = np.array(
            [
                cells[label == z].mean(axis=0) if (label == z).any() else generators[z]
                for z in range(ZONES)
            ]
        )
    label = _nearest(cells, generators)
    if len(np.unique(label)) < ZONES:
        raise ValueError(f"seed {seed}: a zone owns no raster cell; use another seed")
    centroids = np.array([cells[label == z].mean(axis=0) for z in range(ZONES)])
    return Zones(generators, centroids, cells, label)


def _applications(rng: np.random.Generator, zones: Zones, zone: int, count: int) -> list[dict]:
    inside = zones.cells[zones.label == zone]
    gs = zones.centroids[zone]
    apps: list[dict[str, Any]] = []
    while len(apps) < count:
        cell = inside[int(rng.integers(len(inside)))]
        x, y = cell + rng.uniform(-RASTER_M / 2, RASTER_M / 2, size=2) - gs
        if math.hypot(x, y) < MIN_RADIUS_M:
            continue
        if any(math.hypot(x - a["x"], y - a["y"]) < MIN_GAP_M for a in apps):
            continue
        apps.append(
            {
                "id": f"A{len(apps) + 1}",
                "x": round(float(x), 3),
                "y": round(float(y), 3),
                "demand_mbps": int(rng.integers(DEMAND_MBPS[0], DEMAND_MBPS[1] + 1)),
            }
        )
    return apps


def profile_cap_mbps() -> float:
    """The cap (Mbps) of one radio of the suite's profile, :data:`PROFILE`."""
    return load_bundled_profile(PROFILE).cap


def _gs_text(rule: GsRadios, radios: int | str, total_mbps: int, cap_mbps: float) -> str:
    """How the description states the GS's radios."""
    if rule.kind == "unlimited":
        return "unlimited GS"
    if rule.kind == "fixed":
        return f"GS radios {rule.text}: {radios} evenly spaced"
    extra = f" + {rule.count}" if rule.count else ""
    return (
        f"GS radios {rule.text}: ceil({total_mbps} / {cap_mbps:g} Mbps){extra}"
        f" = {radios} evenly spaced"
    )


def paradise_document(
    seed: int,
    zones: Zones,
    zone: int,
    topology: int,
    size: int,
    gs_radios: GsRadios = UNLIMITED,
    cap_mbps: float | None = None,
) -> dict:
    """One instance: ``size`` applications in ``zone`` around the GS at its centroid.

    Parameters
    ----------
    seed, zones, zone, topology, size
        The suite's seed and zones, and which instance (zone and topology from 0).
    gs_radios
        The GS radio rule; it changes only ``ground_station``, the name and the description.
    cap_mbps
        The profile's cap for the ``enough`` rules (default: read from :data:`PROFILE`).

    Returns
    -------
    dict
        The instance document.

    Raises
    ------
    InputError
        When the rule gives the GS more radios than the instance format allows.
    """
    rng = np.random.default_rng((seed, zone + 1, topology + 1, size))
    cx, cy = zones.centroids[zone]
    name = f"{gs_radios.suite}-z{zone + 1:02d}-t{topology + 1:02d}-a{size:02d}"
    applications = _applications(rng, zones, zone, size)
    total = sum(a["demand_mbps"] for a in applications)
    cap = profile_cap_mbps() if cap_mbps is None else cap_mbps
    radios = gs_radios.radios(total, cap)
    if isinstance(radios, int) and radios > MAX_RADIOS:
        problem = f"{gs_radios.text} gives {radios} GS radios for {name}, more than {MAX_RADIOS}"
        raise InputError("<argument>", "gs_radios", problem)
    return {
        "name": name,
        "description": (
            f"skyhaul generate {gs_radios.arguments} --seed {seed}: synthetic zone {zone + 1}"
            f" of 14 ({zones.area_km2(zone):.2f} km^2, GS at its centroid {cx:.0f} m E,"
            f" {cy:.0f} m N of the box's SW corner), topology {topology + 1}, {size}"
            f" applications; 3-radio relays, {_gs_text(gs_radios, radios, total, cap)},"
            " demands 100-1000 Mbps"
        ),
        "radio_profile": PROFILE,
        "ground_station": {"radios": radios},
        "relays": {"radios": 3},
        "applications": applications,
    }


def paradise_documents(seed: int = 1, gs_radios: GsRadios = UNLIMITED) -> list[dict[str, Any]]:
    """All 420 instances of a paradise suite, in a fixed order.

    Parameters
    ----------
    seed
        The suite's seed: it fixes the zones and every draw.
    gs_radios
        The GS radio rule (default ``unlimited``: the ``paradise`` suite).

    Returns
    -------
    list[dict]
        The instance documents, by size, then zone, then topology.
    """
    zones = make_zones(seed)
    cap = profile_cap_mbps()
    return [
        paradise_document(seed, zones, zone, topology, size, gs_radios, cap)
        for size in SIZES
        for zone in range(ZONES)
        for topology in range(TOPOLOGIES)
    ]
