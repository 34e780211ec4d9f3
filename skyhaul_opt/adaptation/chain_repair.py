"""Chain repair: rebuild the affected applications' own chains, the rest of the fleet in place.

When an application flies away, what breaks is usually its own chain: the relays behind its
last shared node (the *junction*, :func:`~skyhaul_opt.heuristics.lns.moves.exclusive_tail`)
carry only its traffic. This repair replaces them by a chain sized for the application's new
position (:func:`~skyhaul_opt.heuristics.lns.sized_chain.fewest_hops`: the fewest hops, the
first as long as the junction's radio allows, the others as long as the session's own radios
allow, zig-zag where the relay radios need it), re-yaws the junction with Solve_Orient, and
keeps the rest of the network as it is. The paper's loop goes from a yaw-only repair straight
to a full re-plan; this step sits between the two (``ControllerParams.chain_repair``) because
a full re-plan moves the whole fleet (a minute or more of migration for every session whose
path changes), where a repaired chain moves a few relays.

Trials, per application with a session under ``Th_a`` (in the order of its sessions' ids),
taken lazily in this order:

- the chain is rebuilt from the junction, then from the shared node before it
  (``MAX_STARTS`` starts in all), since the junction's radio may be too loaded for the longer
  first hop;
- the first hop is tried at the longest the application's own radios allow and at its current
  length, then at three quarters and half of the shorter (a shared radio's capacity falls
  with range); for each, the chain with the same hops all of one length where that fits (more
  headroom at both ends), then the one with the shortest first hop; both bend sides for
  zig-zag chains;
- a chain rebuilt from the GS is tried with the GS's yaw as it is, then re-chosen by
  Solve_Orient (its relay neighbours re-yawed after it).

Each trial is verified at the instance of the moment and ranked by: sessions with a valid path;
the worst satisfaction over the sessions not waiting for their repair; the fewest *other*
sessions disturbed (whose path has a UAV that turns or moves: they carry nothing during the
change); the fewest relays; the most headroom on the new chain's radios. The search stops at
the first trial that reaches ``accept`` and disturbs no other session, and after
``MAX_TRIALS`` trials per application. The repair is returned only when the whole
configuration is feasible and reaches ``accept``, with a safety-checked migration in which
every relay the repair keeps stays matched to itself (:func:`~skyhaul_opt.migration.moves.
plan_moves` with ``keep``): only the replaced chain's relays fly.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np

from skyhaul_opt.configuration.model import Configuration, NodePose, PathShare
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
from skyhaul_opt.migration.moves import plan_moves
from skyhaul_opt.migration.plan import MigrationPlan, UnsafePlanError, schedule_moves
from skyhaul_opt.verifier import VerificationReport, verify

FIRST_HOP_SHARES = (1.0, 0.75, 0.5)  # of the shorter of the two first-hop lengths tried
MAX_STARTS = 2  # the junction and the shared node before it
MAX_TRIALS = 24  # per application: the bound on verifier runs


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
            even = SizedChain((1.0,) * sized.hops)  # the same hops, all of one length
            if distance / reach(even.lengths, delta) <= min(first, other):
                chains.append(even)
            chains.append(sized)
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


def configuration_of(working: Working) -> Configuration:
    """``working`` as a configuration whose relays keep their ids (kept relays stay named)."""
    relays = tuple(
        NodePose(r, float(working.position[r][0]), float(working.position[r][1]), working.yaw[r])
        for r in working.relays
    )
    instance = working.instance
    apps = tuple(NodePose(a.id, a.x, a.y, working.yaw[a.id]) for a in instance.applications)
    routes = {sid: (PathShare(tuple(path), 1.0),) for sid, path in working.routes.items()}
    return Configuration(NodePose(GS_ID, 0.0, 0.0, working.yaw[GS_ID]), relays, apps, routes)


def changed_nodes(before: Configuration, after: Configuration) -> set[str]:
    """UAVs of ``after`` that are new, or moved or turned since ``before``."""
    old = before.nodes
    return {
        node.id
        for node in after.nodes.values()
        if node.id not in old
        or (old[node.id].x, old[node.id].y, old[node.id].yaw) != (node.x, node.y, node.yaw)
    }


def _score(
    report: VerificationReport,
    waiting: set[str],
    chain: set[str],
    disturbed: int,
    relays: int,
) -> tuple[int, float, int, int, float]:
    """The trial order (largest first); see the module docstring."""
    others = [s for s in report.sessions if s.id not in waiting]
    valid = sum(s.valid for s in report.sessions)
    worst = min((s.satisfaction for s in others), default=1.0)
    peak = max((r.utilization for r in report.radios if r.node in chain), default=0.0)
    return (valid, worst if all(s.valid for s in others) else -1.0, -disturbed, -relays, -peak)


def _best_trial(
    working: Working,
    start: Configuration,
    app: str,
    waiting: set[str],
    target: float,
    accept: float,
) -> Working | None:
    """The best trial for one application (see the module docstring), ``None`` if none."""
    instance = working.instance
    mine = {s.id for s in instance.sessions if s.app == app}
    best, best_key = None, None
    for count, trial in enumerate(tail_trials(working, app, target)):
        if count >= MAX_TRIALS:
            break
        repaired = configuration_of(trial)
        moved = changed_nodes(start, repaired) - {app}
        disturbed = sum(
            1
            for sid in repaired.routes
            if sid not in mine and sid not in waiting and moved & set(repaired.path(sid))
        )
        chain = {n for sid in mine for n in repaired.path(sid)}
        report = verify(instance, repaired, target=0.0)
        key = _score(report, waiting, chain, disturbed, len(repaired.relays))
        if best_key is None or key > best_key:
            best, best_key = trial, key
        if key[1] >= accept - 1e-12 and disturbed == 0:
            break  # good enough: every later trial has as many relays or more
    if best_key is None or best_key[1] < 0:
        return None
    return best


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
    start = configuration_of(working)
    app_of = {s.id: s.app for s in instance.sessions}
    apps = list(dict.fromkeys(app_of[s] for s in sorted(sessions)))
    for k, app in enumerate(apps):
        waiting = {s.id for s in instance.sessions if s.app in apps[k + 1 :]}
        best = _best_trial(working, start, app, waiting, target, accept)
        if best is None:
            return None
        working = best
    repaired = configuration_of(working)
    report = verify(instance, repaired, target=0.0)
    if not report.feasible or report.lam < accept - 1e-12:
        return None
    old = {(r.id, r.x, r.y) for r in configuration.relays}
    keep = frozenset(r.id for r in repaired.relays if (r.id, r.x, r.y) in old)
    try:
        moves = plan_moves(instance, configuration, repaired, keep=keep)
        plan = schedule_moves(instance, moves)
    except (UnsafePlanError, InputError):
        return None
    return repaired, report, plan
