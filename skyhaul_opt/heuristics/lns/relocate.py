"""Relocate a relay (continuous): the repair of a removal that its neighbours cannot absorb.

When a relay is removed, its sessions go straight from the neighbour before it to the one
after it; that link is often too long. :func:`relocate` moves a relay to the point of the
plane where the weakest of its links is strongest: Nelder-Mead on the relay's optimistic
``lambda`` (its own best yaw on a fine grid, its neighbours' radios assumed aligned, the
closed form of Solve_Orient), keeping the safety distance from every other UAV. Where a link
is out of even aligned range (``lambda`` is 0 all around), the score is the summed excess over
``max_range(target * load)``, which leads the relay back into range.
:func:`remove_and_relocate` removes a relay and relocates its relay neighbours, each once;
the search keeps the trial only when Solve_Orient's yaws pass the verifier.

The merge of two relays (the angular step's contraction) is the same repair with one
neighbour; this one moves both.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
from scipy.optimize import minimize

from skyhaul_opt.heuristics.lns.moves import settle
from skyhaul_opt.heuristics.solve_orient import orientation_lambda
from skyhaul_opt.heuristics.working import Working
from skyhaul_opt.instance.model import GS_ID

YAWS = 72  # yaws of the optimistic score per symmetry period
STEPS = 80  # Nelder-Mead iterations per relocation


def relocate(working: Working, relay: str, target: float) -> None:
    """Move ``relay`` (in place) to where its weakest link is strongest (see the module).

    Parameters
    ----------
    working
        The configuration being edited; only ``relay``'s position changes.
    relay
        A relay with at least one link.
    target
        The satisfaction its links must carry (for the out-of-range score).
    """
    around = working.neighbours(relay)
    if not around:
        return
    names = sorted(around)
    centres = np.array([working.position[n] for n in names])
    loads = np.array([around[n] for n in names])
    others = np.array([p for n, p in working.position.items() if n != relay], dtype=float).reshape(
        -1, 2
    )
    safety = working.instance.flight.safety_distance
    layout = working.instance.relay_radios
    profile = working.instance.profile
    yaws = np.linspace(0.0, layout.period, YAWS, endpoint=False)
    reach = np.asarray(profile.max_range(target * loads), dtype=float)

    def score(point: np.ndarray) -> float:
        closest = float(np.hypot(*(others - point).T).min()) if len(others) else np.inf
        if closest < safety:
            return 1e6 + (safety - closest)
        excess = float(np.maximum(np.hypot(*(centres - point).T) - reach, 0.0).sum())
        if excess > 0:
            return excess  # metres out of aligned range, summed: > 0 ranks below any lambda
        lam = orientation_lambda(yaws, point, layout, centres, np.zeros(len(names)), loads, profile)
        return -min(float(lam.max()), 2.0)

    start = np.asarray(working.position[relay], dtype=float)
    best = minimize(
        score, start, method="Nelder-Mead", options={"xatol": 0.5, "fatol": 1e-4, "maxiter": STEPS}
    )
    if best.fun < score(start):
        working.position[relay] = np.asarray(best.x, dtype=float)


def remove_and_relocate(working: Working, relay: str, target: float) -> Iterator[Working]:
    """The trial that drops ``relay`` and relocates each of its relay neighbours once.

    Each session through ``relay`` goes straight from its neighbour before it to the one
    after it; the relay neighbours then move (the one nearer the GS first), and every
    touched UAV is re-yawed with Solve_Orient (the GS too when it is a neighbour).
    """
    routes = {
        sid: [n for n in path if n != relay]
        for sid, path in working.routes.items()
        if relay in path
    }
    if not routes:
        return
    around = sorted(working.neighbours(relay))
    relays = sorted(
        (n for n in around if n in working.relays),
        key=lambda n: float(np.hypot(*working.position[n])),
    )
    if not relays:
        return
    trial = working.copy()
    trial.set_routes(routes)
    for neighbour in relays:
        relocate(trial, neighbour, target)
    touched = {*relays, *(n for r in relays for n in trial.neighbours(r) if n in trial.relays)}
    nodes = sorted(touched) + ([GS_ID] if GS_ID in around else [])
    yield settle(trial, [*nodes, *sorted(touched)])
