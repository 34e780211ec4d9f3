"""Chain repair: rebuild the affected applications' own chains, every other UAV staying put.

When an application flies away, what breaks is usually its own chain: the relays behind its
last shared node (the *junction*, :func:`~skyhaul_opt.heuristics.lns.moves.exclusive_tail`)
carry only its traffic. This repair replaces them by a chain sized for the application's new
position (:func:`~skyhaul_opt.heuristics.lns.sized_chain.fewest_hops`: the fewest hops, the
first as long as the junction's radio allows, the others as long as the session's own radios
allow, zig-zag where the relay radios need it), re-yaws the junction with Solve_Orient, and
keeps the rest of the network as it is. The paper's loop goes from a yaw-only repair straight
to a full re-plan; this step sits between the two (``ControllerParams.chain_repair``) because
a full re-plan moves the whole fleet (a minute or more of migration for every session) and
costs seconds of computation, where a repaired chain moves a few relays.

Trials, per affected application, in the order of its sessions' ids:

- the chain is rebuilt from the junction, or from any shared node before it (up to the GS),
  since the junction's radio may be too loaded for the longer first hop;
- the first hop is tried at the longest the application's own radios allow and at its
  current length, then at three quarters and half of the shorter (a shared radio's capacity
  falls with range), each with the fewest hops and the shortest first hop, and with the same
  hops all of one length where that fits (more headroom at both ends); both bend sides for
  zig-zag chains;
- a chain rebuilt from the GS is tried with the GS's yaw as it is and re-chosen by
  Solve_Orient (its relay neighbours re-yawed after it).

Each trial is verified at the instance of the moment; the one with the best worst satisfaction
over the sessions not still waiting for their repair, then the fewest relays, then the most
headroom on the rebuilt chain's radios, is kept. The
repair is returned only when the whole configuration is feasible and reaches the controller's
``repair_lambda``, with a safety-checked migration plan (:func:`~skyhaul_opt.plan_migration`:
the relays that stay keep their places, since the matching minimizes the total distance at the
bottleneck).
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np

from skyhaul_opt.configuration.model import Configuration
from skyhaul_opt.errors import InputError
from skyhaul_opt.heuristics.lns.moves import exclusive_tail, settle, with_tail
from skyhaul_opt.heuristics.lns.sized_chain import (
    SizedChain,
    fewest_hops,
    reach,
    sized_chain_points,
)
from skyhaul_opt.heuristics.working import Working
from skyhaul_opt.heuristics.zigzag import half_turn
from skyhaul_opt.instance.model import GS_ID, Instance
from skyhaul_opt.margins import safe_range
from skyhaul_opt.migration.plan import MigrationPlan, UnsafePlanError, plan_migration
from skyhaul_opt.verifier import VerificationReport, verify

FIRST_HOP_SHARES = (1.0, 0.75, 0.5)  # of the shorter of the two first-hop lengths tried
MAX_STARTS = 3  # the junction and at most two shared nodes before it


def tail_trials(working: Working, app: str, target: float) -> Iterator[Working]:
    """Configurations whose chain behind a shared node of ``app``'s path is rebuilt.

    Parameters
    ----------
    working
        The configuration, applications at their current positions.
    app
        The application whose chain is rebuilt.
    target
        The satisfaction the new hops are sized for.

    Yields
    ------
    Working
        Edited copies; none is verified.
    """
    instance = working.instance
    found = exclusive_tail(working, app)
    other = float(safe_range(instance.profile, target * instance.app_load(app)))
    if found is None or not math.isfinite(other):
        return
    chain, junction = found
    delta = half_turn(instance.relay_radios)
    safety = instance.flight.safety_distance
    old = set(chain[junction + 1 : -1])
    end = working.position[app]
    for index in range(junction, max(-1, junction - MAX_STARTS), -1):
        start = chain[index]
        begin = working.position[start]
        distance = float(np.hypot(*(end - begin)))
        current = float(np.hypot(*(working.position[chain[index + 1]] - begin)))
        shorter = min(current, other)
        firsts = sorted({other, *(share * shorter for share in FIRST_HOP_SHARES)}, reverse=True)
        tried = set()
        chains = []
        for first in firsts:
            sized = fewest_hops(distance, first, other, delta, 1.05 * safety)
            if sized is None:
                continue
            chains.append(sized)
            even = SizedChain((1.0,) * sized.hops)  # the same hops, all of one length
            if distance / reach(even.lengths, delta) <= min(first, other):
                chains.append(even)
        for sized in chains:
            if sized.lengths in tried:
                continue
            tried.add(sized.lengths)
            for side in (1, -1) if delta > 0 else (1,):
                points = sized_chain_points(begin, end, sized, delta, side)
                trial = with_tail(working, app, start, old, points)
                yield trial
                if start == GS_ID:  # the GS radio may have to turn: its chains follow
                    around = [n for n in sorted(trial.neighbours(GS_ID)) if n in trial.relays]
                    yield settle(trial.copy(), [GS_ID, *around])


def _score(
    report: VerificationReport, waiting: set[str], relays: int, chain: set[str]
) -> tuple[int, float, int, float]:
    """The trial order (largest first).

    More sessions with a valid path; then the worst satisfaction over the sessions not
    waiting for their repair (``-1`` while one of them has no valid path); then fewer relays;
    then headroom: the lowest peak air-time on the radios of the rebuilt chain (a chain at the
    edge of its range breaks again at the application's next metre).
    """
    others = [s for s in report.sessions if s.id not in waiting]
    valid = sum(s.valid for s in report.sessions)
    worst = min((s.satisfaction for s in others), default=1.0)
    peak = max((r.utilization for r in report.radios if r.node in chain), default=0.0)
    return (valid, worst if all(s.valid for s in others) else -1.0, -relays, -peak)


def chain_repair(
    instance: Instance,
    configuration: Configuration,
    sessions: list[str],
    target: float,
    accept: float,
) -> tuple[Configuration, VerificationReport, MigrationPlan] | None:
    """Rebuild the chains of the applications of ``sessions`` (see the module docstring).

    Parameters
    ----------
    instance
        The instance of the moment (applications where they are).
    configuration
        The active configuration at that instance.
    sessions
        The sessions to repair (those under ``Th_a``).
    target
        The satisfaction the new hops are sized for (the re-plan target).
    accept
        The lowest ``lambda`` the repaired configuration must reach.

    Returns
    -------
    tuple or None
        The repaired configuration, its verifier report and its safety-checked migration;
        ``None`` when no trial reaches ``accept`` or no safe migration exists.
    """
    working = Working(instance, configuration)
    app_of = {s.id: s.app for s in instance.sessions}
    apps = list(dict.fromkeys(app_of[s] for s in sorted(sessions)))
    for k, app in enumerate(apps):
        waiting = {s.id for s in instance.sessions if s.app in apps[k + 1 :]}
        mine = [s.id for s in instance.sessions if s.app == app]
        best, best_key = None, None
        for trial in tail_trials(working, app, target):
            repaired = trial.configuration()
            chain = {n for s in mine for n in repaired.path(s)}
            report = verify(instance, repaired, target=0.0)
            key = _score(report, waiting, len(repaired.relays), chain)
            if best_key is None or key > best_key:
                best, best_key = trial, key
        if best is None or best_key is None or best_key[1] < 0:
            return None
        working = best
    repaired = working.configuration()
    report = verify(instance, repaired, target=0.0)
    if not report.feasible or report.lam < accept - 1e-12:
        return None
    try:
        plan = plan_migration(instance, configuration, repaired)
    except (UnsafePlanError, InputError):
        return None
    return repaired, report, plan
