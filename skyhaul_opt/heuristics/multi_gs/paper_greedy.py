"""The paper's choice of GSs: add the one of highest marginal utility until the demands are met.

``two-step`` on a multi-GS instance. The sites in use start as the fixed ones. While the
demands are not met (the target is not reached) and candidates remain, every remaining
candidate is tried beside the sites in use (:func:`.equal_split.deploy_equal_split`: demands
split equally, the radial step per GS, joint contraction), and the one whose set has the
highest marginal utility ``min_k lambda_k / |D_cur|`` is added. Here ``lambda_k`` is session
``k``'s verified satisfaction (the configuration's common ``lambda``, at most 1) and ``D_cur``
the drones the set deploys: its relays plus one GS UAV per site in use. Ties go to fewer
drones, then to the candidate listed first. Without fixed sites, the first iteration picks the
best single candidate.

``stop="utility"`` (beyond the paper) goes on adding while the best set's utility is higher
than that of the sites in use, also after the demands are met. When the sites in use miss the
target with every candidate added, the set of highest utility that met it on the way is
returned (a fallback the paper does not describe).

References
----------
R. K. Sheshadri et al., "SkyHaul", section "Leveraging Multiple Ground Stations".
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from skyhaul_opt.configuration.model import SolverOutput
from skyhaul_opt.errors import InputError, NoSolutionError, TargetNotMetError
from skyhaul_opt.heuristics.clock import STOPPED, RunClock
from skyhaul_opt.heuristics.multi_gs.equal_split import (
    SplitSettings,
    SplitTrial,
    deploy_equal_split,
)
from skyhaul_opt.heuristics.params import GS_STOPS
from skyhaul_opt.instance.model import GroundStationSite, Instance
from skyhaul_opt.workload import DEFAULT_LIMITS, WorkLimits


def _rank(trial: SplitTrial) -> tuple:
    """Highest utility first, then fewer drones (the caller keeps the candidates' order)."""
    drones = trial.drones if trial.drones is not None else float("inf")
    return (-trial.utility, drones)


def solve_paper_greedy(
    instance: Instance,
    target_lambda: float = 1.0,
    yaw_step_deg: float = 1.0,
    refine: bool = True,
    stop: str = "demands",
    time_limit: float | None = None,
    progress: Callable[[str], None] | None = None,
    limits: WorkLimits = DEFAULT_LIMITS,
) -> SolverOutput:
    """Choose GS sites by the paper's marginal utility; deploy each set by the equal split.

    Parameters
    ----------
    instance
        A multi-GS instance.
    target_lambda
        The satisfaction every session must reach ("the demands are met").
    yaw_step_deg, refine
        The radial and angular steps' (as for two-step).
    stop
        ``"demands"`` (the paper: stop once a set meets the target) or ``"utility"`` (add
        while the utility rises).
    time_limit
        Seconds; at the limit no further set is tried.
    progress
        Called with a short line every few seconds.
    limits
        Work limits, checked for every site's radial step.

    Returns
    -------
    SolverOutput
        The configuration of the chosen set; ``statistics["iterations"]`` lists every set
        tried with its relays, drones, ``lambda``, utility and, if it failed, why.

    Raises
    ------
    TargetNotMetError
        When no set tried meets the target (every candidate in use, or the time limit
        reached), with the verified configuration of highest ``lambda`` found.
    NoSolutionError
        When no set tried gives a verified configuration at all.
    WorkLimitError
        When every set tried is beyond the work limits (a set that is beyond them while
        others are not is recorded as failed).
    """
    if stop not in GS_STOPS:
        raise InputError("<argument>", "gs_stop", f"must be one of {', '.join(GS_STOPS)}")
    clock = RunClock(time_limit, progress)
    settings = SplitSettings(target_lambda, yaw_step_deg, refine, limits)
    iterations: list[dict] = []
    tried: list[SplitTrial] = []

    def best_of(sets: Sequence[Sequence[GroundStationSite]]) -> SplitTrial:
        trials = []
        for sites in sets:
            trial = deploy_equal_split(instance, sites, settings, clock)
            trials.append(trial)
            if clock.due():
                clock.report(f"sites {', '.join(trial.sites)}: lambda {trial.lam:.3g}")
            if clock.expired():
                break
        tried.extend(trials)
        iterations.append({"tried": [t.record() for t in trials]})
        return min(trials, key=_rank)

    fixed = [s for s in instance.sites if s.fixed]
    candidates = [s for s in instance.sites if not s.fixed]
    current = best_of([fixed] if fixed else [[c] for c in candidates])
    if not fixed:
        iterations[-1]["added"] = current.sites[0]
    while not clock.expired():
        if current.met and stop == "demands":
            break
        remaining = [c for c in candidates if c.id not in current.sites]
        if not remaining:
            break
        used = [instance.site_index[i] for i in current.sites]
        trial = best_of([[*used, c] for c in remaining])
        if stop == "utility" and current.met and trial.utility <= current.utility:
            break
        current = trial
        iterations[-1]["added"] = trial.sites[-1]
    met = [t for t in tried if t.met]
    # the sites in use when they meet the target; else (every candidate tried) the best set
    # that met it on the way, a fallback the paper does not describe
    chosen = current if current.met else min(met, key=_rank, default=current)
    statistics = {
        "sites_used": list(chosen.sites),
        "gs_stop": stop,
        "drones": chosen.drones,
        "utility": chosen.utility,
        "iterations": iterations,
        "sets_tried": len(tried),
        "equal_splits_verified": sum(len(t.sites) > 1 and t.met for t in tried),
    }
    if clock.stopped:
        statistics["stopped"] = STOPPED
    parameters = {
        "yaw_step_deg": yaw_step_deg,
        "refine": refine,
        "gs_stop": stop,
        "time_limit": time_limit,
    }
    within = " within the time limit" if clock.stopped else ""
    if not met:
        kept = [t for t in tried if t.configuration is not None]
        message = (
            f"{instance.source}: two-step: no set of ground stations meets lambda"
            f" {target_lambda:g}{within} (last: {', '.join(current.sites)}: {current.failure})"
        )
        refused = [t.refused for t in tried if t.refused is not None]
        if refused and len(refused) == len(tried):
            raise refused[0]  # nothing could be tried within the work limits
        if not kept:
            raise NoSolutionError(message)
        best = max(kept, key=lambda t: (t.lam, t.utility))
        assert best.configuration is not None  # kept trials have one
        statistics.update(
            target_met=False,
            reached_target=best.lam,
            sites_used=list(best.sites),
            drones=best.drones,
            utility=best.utility,
        )
        raise TargetNotMetError(message, SolverOutput(best.configuration, parameters, statistics))
    assert chosen.configuration is not None  # a met trial has one
    return SolverOutput(chosen.configuration, parameters, statistics)
