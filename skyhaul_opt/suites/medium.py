"""The ``medium`` suite: loaded instances where the MILP proves little and gaps need bounds.

32 instances: 3, 4, 5, 6 and 8 applications x a GS with 2, 3 or 4 radios (at least half as
many as applications: two 1 Gbps radios cannot carry six to eight sessions of 100-1000 Mbps in
all but extreme draws) or unlimited radios x relays with 2 or 3 radios, one draw each. Each
application sits at a uniform distance in 300-1500 m and a uniform bearing (at least 30 m from
the others), with a uniform demand in 100-1000 Mbps (whole Mbps): more and farther
applications than ``small``, sharing few GS radios, as in the issue that asked for it (honest
gaps where users need them).

A draw is kept only when two-step (the paper's method) reaches ``lambda = 1`` on it, so that
every method can be compared at full satisfaction and the gap benchmark has an upper bound on
every instance: the GS capacity bound must allow it (a cheap test) and the radial step must find
a configuration at ``lambda = 1`` (two-step's contraction keeps the target). Otherwise the next
draw of the same stream is taken, and the instance's description records how many draws it
took. This favours lighter loads on few GS radios.
Every instance has its own random stream, ``numpy.random.default_rng((seed, apps, gs, radios))``
with ``gs = 0`` for an unlimited GS.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from skyhaul_opt.errors import SkyhaulError
from skyhaul_opt.suites.draws import scattered_applications

APP_COUNTS = (3, 4, 5, 6, 8)
GS_RADIOS: tuple[int | str, ...] = (2, 3, 4, "unlimited")
RELAY_RADIOS = (2, 3)
DISTANCE_M = (300.0, 1500.0)
DEMAND_MBPS = (100, 1000)
MIN_GAP_M = 30.0
MAX_ATTEMPTS = 5000


def gs_choices(apps: int) -> tuple[int | str, ...]:
    """The GS radio counts of the suite at ``apps`` applications (at least ``apps / 2``)."""
    return tuple(g for g in GS_RADIOS if g == "unlimited" or 2 * int(g) >= apps)


def _applications(rng: np.random.Generator, count: int) -> list[dict[str, Any]]:
    return scattered_applications(rng, count, DISTANCE_M, DEMAND_MBPS, MIN_GAP_M)


def two_step_reaches_full(document: dict[str, Any]) -> bool:
    """Whether two-step reaches ``lambda = 1``: its radial step finds a configuration there."""
    from skyhaul_opt.bounds import gs_capacity_bound
    from skyhaul_opt.heuristics.clock import RunClock
    from skyhaul_opt.heuristics.radial import radial_step
    from skyhaul_opt.instance import instance_from_document

    instance = instance_from_document(document)
    if gs_capacity_bound(instance).proves_unreachable(1.0):
        return False
    try:
        return radial_step(instance, 1.0, 1.0, RunClock(), first=True) is not None
    except SkyhaulError:
        return False


def medium_document(seed: int, apps: int, gs: int | str, radios: int) -> dict[str, Any]:
    """One instance of the suite (deterministic in its arguments)."""
    rng = np.random.default_rng((seed, apps, 0 if gs == "unlimited" else int(gs), radios))
    gs_name = "u" if gs == "unlimited" else str(gs)
    name = f"medium-a{apps}-g{gs_name}-r{radios}"
    for attempt in range(MAX_ATTEMPTS):
        document = {
            "name": name,
            "description": (
                f"skyhaul generate medium --seed {seed}: {apps} applications at 300-1500 m,"
                f" {gs} GS radios, {radios}-radio relays, demands 100-1000 Mbps, kept as"
                f" two-step reaches lambda 1 (draw {attempt + 1})"
            ),
            "radio_profile": "wap60g-paper",
            "ground_station": {"radios": gs},
            "relays": {"radios": radios},
            "applications": _applications(rng, apps),
        }
        if two_step_reaches_full(document):
            return document
    raise RuntimeError(f"{name}: no draw two-step serves at lambda 1 in {MAX_ATTEMPTS} attempts")


def medium_documents(seed: int = 1) -> list[dict[str, Any]]:
    """All instances of the ``medium`` suite, in a fixed order."""
    return [
        medium_document(seed, apps, gs, radios)
        for apps in APP_COUNTS
        for gs in gs_choices(apps)
        for radios in RELAY_RADIOS
    ]
