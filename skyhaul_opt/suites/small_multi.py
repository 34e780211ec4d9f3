"""The ``small-multi`` suite: multi-GS instances the exact multi-sink MILP is meant to solve.

24 instances: 2, 3 and 4 applications x 2 or 3 GS sites x 4 draws. One GS is fixed at the
origin; the others are candidates at a uniform 600-1200 m and bearing (at least 60 deg from
each other as seen from the origin). Every application belongs to a uniformly chosen site and
sits at a uniform 150-550 m and bearing from it (at least 30 m from the other applications
and from every site), with a uniform whole-Mbps demand in 100-600. Every GS and relay has 3
radios (as in the paper's simulation); on every other draw the first candidate's uplink is
600 Mbps (otherwise unlimited).

A draw is kept only when it is known to be feasible and small enough for the exact MILP:
``two-step-assign`` finds a configuration that the verifier accepts at ``lambda = 1`` with at
most ``MAX_RELAYS`` (6) relays; otherwise the next draw of the same stream is taken. Every
instance has its own random stream, ``numpy.random.default_rng((seed, 16, apps, sites,
draw))``, so the suite does not change when another instance's filter draws more.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from skyhaul_opt.suites.draws import method_serves, scattered_applications

APP_COUNTS = (2, 3, 4)
SITE_COUNTS = (2, 3)
DRAWS = 4
SITE_DISTANCE_M = (600.0, 1200.0)
SITE_SEPARATION_DEG = 60.0
APP_DISTANCE_M = (150.0, 550.0)
DEMAND_MBPS = (100, 600)
MIN_GAP_M = 30.0
UPLINK_MBPS = 600.0
RADIOS = 3
MAX_RELAYS = 6
MAX_ATTEMPTS = 500


def _sites(rng: np.random.Generator, count: int, uplink: bool) -> list[dict[str, Any]]:
    sites: list[dict[str, Any]] = [
        {"id": "GS", "x": 0.0, "y": 0.0, "radios": RADIOS, "fixed": True}
    ]
    bearings: list[float] = []
    while len(sites) < count:
        r = float(rng.uniform(*SITE_DISTANCE_M))
        theta = float(rng.uniform(0.0, 360.0))
        if any(abs((theta - b + 180.0) % 360.0 - 180.0) < SITE_SEPARATION_DEG for b in bearings):
            continue
        bearings.append(theta)
        site: dict[str, Any] = {
            "id": f"GS{len(sites) + 1}",
            "x": round(r * math.cos(math.radians(theta)), 3),
            "y": round(r * math.sin(math.radians(theta)), 3),
            "radios": RADIOS,
        }
        if uplink and len(sites) == 1:
            site["uplink_mbps"] = UPLINK_MBPS
        sites.append(site)
    return sites


def _applications(
    rng: np.random.Generator, count: int, sites: list[dict[str, Any]]
) -> list[dict[str, Any]]:
    centres = [(s["x"], s["y"]) for s in sites]
    return scattered_applications(
        rng, count, APP_DISTANCE_M, DEMAND_MBPS, MIN_GAP_M, centres=centres, avoid=centres
    )


def known_feasible(document: dict[str, Any], max_relays: int = MAX_RELAYS) -> bool:
    """Whether two-step-assign finds a verified configuration at ``lambda = 1``, small enough.

    Parameters
    ----------
    document
        The instance document.
    max_relays
        The most relays the configuration may use.
    """
    return method_serves(document, "two-step-assign", max_relays)


def small_multi_document(seed: int, apps: int, sites: int, draw: int) -> dict[str, Any]:
    """One instance of the suite (deterministic in its arguments)."""
    rng = np.random.default_rng((seed, 16, apps, sites, draw))
    name = f"small-multi-a{apps}-g{sites}-{draw:02d}"
    uplink = draw % 2 == 1
    for attempt in range(MAX_ATTEMPTS):
        stations = _sites(rng, sites, uplink)
        document = {
            "name": name,
            "description": (
                f"skyhaul generate small-multi --seed {seed}: {apps} application(s) at 150-550 m"
                f" from one of {sites} GS sites (a fixed GS at the origin, candidates at"
                f" 600-1200 m{', the first with a 600 Mbps uplink' if uplink else ''}),"
                f" {RADIOS}-radio GSs and relays, demands 100-600 Mbps, kept as two-step-assign"
                f" needs at most {MAX_RELAYS} relays (draw {attempt + 1})"
            ),
            "radio_profile": "wap60g-paper",
            "ground_stations": stations,
            "relays": {"radios": RADIOS},
            "applications": _applications(rng, apps, stations),
        }
        if known_feasible(document):
            return document
    raise RuntimeError(f"{name}: no feasible draw in {MAX_ATTEMPTS} attempts")


def small_multi_documents(seed: int = 1) -> list[dict[str, Any]]:
    """All instances of the ``small-multi`` suite, in a fixed order."""
    return [
        small_multi_document(seed, apps, sites, draw)
        for apps in APP_COUNTS
        for sites in SITE_COUNTS
        for draw in range(DRAWS)
    ]
