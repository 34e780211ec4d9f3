"""The ``small`` suite: instances the exact MILP is meant to solve to proven optimality.

48 instances: 1, 2, 3 and 4 applications x relays with 2 radios (back to back, as in the
paper's field payload) or 3 radios (as in its simulation) x 6 draws. With 1 or 2 applications
the GS has as many radios as the relays, so that sessions may share a GS radio; with 3 or 4 it
has unlimited radios, as in the paper's simulation (two or three GS radios of at most 1 Gbps
cannot carry three or four sessions of up to 1 Gbps in most draws). Each application sits at a
uniform distance in 200-900 m and a uniform bearing
(at least 30 m from the others), with a uniform demand in 100-1000 Mbps (whole Mbps).

A draw is kept only when it is known to be feasible and small enough for the exact MILP: the
MaxCap baseline finds a configuration that the verifier accepts at ``lambda = 1`` with at most
``MAX_RELAYS`` (6) relays; otherwise the next draw of the same stream is taken. (Without the
cap, draws with long chains of 2-radio relays need up to 120 relays, and the MILP on the
default grid proves optimality on fewer than half of them within a minute.) The cap favours
shorter distances and lighter demands, more so for more applications; each instance's
description records how many draws it took. Every instance has its own random stream,
``numpy.random.default_rng((seed, apps, radios, draw))``, so the suite does not change when
another instance's filter draws more.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from skyhaul_opt.suites.draws import method_serves, scattered_applications

APP_COUNTS = (1, 2, 3, 4)
RELAY_RADIOS = (2, 3)
DRAWS = 6
DISTANCE_M = (200.0, 900.0)
DEMAND_MBPS = (100, 1000)
MIN_GAP_M = 30.0
MAX_RELAYS = 6
MAX_ATTEMPTS = 2000


def _radios(count: int) -> dict[str, Any]:
    return {"radios": count}


def _applications(rng: np.random.Generator, count: int) -> list[dict[str, Any]]:
    return scattered_applications(rng, count, DISTANCE_M, DEMAND_MBPS, MIN_GAP_M)


def known_feasible(document: dict[str, Any], max_relays: int = MAX_RELAYS) -> bool:
    """Whether MaxCap finds a configuration the verifier accepts at ``lambda = 1``, small enough.

    Parameters
    ----------
    document
        The instance document.
    max_relays
        The most relays the MaxCap configuration may use.
    """
    return method_serves(document, "maxcap", max_relays)


def small_document(seed: int, apps: int, radios: int, draw: int) -> dict[str, Any]:
    """One instance of the suite (deterministic in its arguments)."""
    rng = np.random.default_rng((seed, apps, radios, draw))
    name = f"small-a{apps}-r{radios}-{draw:02d}"
    gs = radios if apps <= 2 else "unlimited"
    for attempt in range(MAX_ATTEMPTS):
        document = {
            "name": name,
            "description": (
                f"skyhaul generate small --seed {seed}: {apps} application(s) at 200-900 m,"
                f" {radios}-radio relays, {gs} GS radios, demands 100-1000 Mbps, kept as"
                " MaxCap needs at"
                f" most {MAX_RELAYS} relays (draw {attempt + 1})"
            ),
            "radio_profile": "wap60g-paper",
            "ground_station": _radios(radios) if apps <= 2 else {"radios": "unlimited"},
            "relays": _radios(radios),
            "applications": _applications(rng, apps),
        }
        if known_feasible(document):
            return document
    raise RuntimeError(f"{name}: no feasible draw in {MAX_ATTEMPTS} attempts")


def small_documents(seed: int = 1) -> list[dict[str, Any]]:
    """All instances of the ``small`` suite, in a fixed order."""
    return [
        small_document(seed, apps, radios, draw)
        for apps in APP_COUNTS
        for radios in RELAY_RADIOS
        for draw in range(DRAWS)
    ]
