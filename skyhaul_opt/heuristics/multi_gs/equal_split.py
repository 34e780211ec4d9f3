"""The paper's deployment for a set of GSs: demands split equally, radial per GS, joint contraction.

For ``n`` sites in use, every session sends ``1/n`` of its demand to each of them. Each site's
own instance (every application, demands divided by ``n``; :func:`.site_problem.site_instance`)
gets the radial step (:func:`~skyhaul_opt.heuristics.radial.radial_step`) in isolation; the
lifted chains are merged, each session's route being one path per site with fraction ``1/n``,
and each application's one radio aimed by Solve_Orient at its first hops. When the verifier
accepts the merge, the angular step contracts relays across sessions and sites jointly (every
pair of relays, :class:`.split_working.SplitWorking`), verifying each contraction. With one site
this is two-step on that site's instance.

An application has one radio, so the merge is infeasible when its first hops toward different
sites lie too far apart for one beam; the paper does not say how its equal split avoids that,
and nothing here repairs it: such a set of sites scores its verified ``lambda``.

References
----------
R. K. Sheshadri et al., "SkyHaul", section "Leveraging Multiple Ground Stations".
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field

from skyhaul_opt.configuration.model import Configuration, PathShare
from skyhaul_opt.errors import NoSolutionError, TargetNotMetError
from skyhaul_opt.heuristics.clock import RunClock
from skyhaul_opt.heuristics.contraction import angular_step
from skyhaul_opt.heuristics.multi_gs.site_problem import merge_lifted, site_instance
from skyhaul_opt.heuristics.multi_gs.split_working import SplitWorking
from skyhaul_opt.heuristics.radial import radial_step
from skyhaul_opt.heuristics.two_step import solve_two_step
from skyhaul_opt.heuristics.zigzag import half_turn
from skyhaul_opt.instance.model import GroundStationSite, Instance
from skyhaul_opt.verifier import verify
from skyhaul_opt.workload import DEFAULT_LIMITS, WorkLimitError, WorkLimits, check_chain_method

# a configuration short of the target is kept, verified just below the lambda it reaches
LOWER_LAMBDA_MARGIN = 1e-9


@dataclass(frozen=True)
class SplitSettings:
    """What every deployment of one run shares."""

    target: float
    yaw_step_deg: float = 1.0
    refine: bool = True
    limits: WorkLimits = DEFAULT_LIMITS


@dataclass
class SplitTrial:
    """One set of sites deployed: its configuration, satisfaction and drones, or why it fails.

    ``lam`` is the verified ``lambda`` of the configuration (at most 1): the target's when met,
    the highest reached on one site, or the merge's when the merge misses the target.
    ``drones`` is ``|D_cur|``: the relays plus one GS UAV per site in use.
    """

    sites: tuple[str, ...]
    configuration: Configuration | None = None
    lam: float = 0.0
    relays: int | None = None
    met: bool = False
    failure: str = ""
    details: dict = field(default_factory=dict)
    refused: WorkLimitError | None = None  # a site's radial step is beyond the work limits

    @property
    def drones(self) -> int | None:
        """Relays plus one GS UAV per site; ``None`` without a configuration."""
        return None if self.relays is None else self.relays + len(self.sites)

    @property
    def utility(self) -> float:
        """The paper's marginal utility ``min_k lambda_k / |D_cur|`` (0 without drones)."""
        return 0.0 if not self.drones else self.lam / self.drones

    def record(self) -> dict:
        """The trial as the solution's statistics keep it."""
        entry: dict = {
            "sites": list(self.sites),
            "relays": self.relays,
            "drones": self.drones,
            "lambda": self.lam,
            "utility": self.utility,
            "met": self.met,
            **self.details,
        }
        if self.failure:
            entry["failure"] = self.failure
        return entry


def _one_site(
    instance: Instance, site: GroundStationSite, settings: SplitSettings, clock: RunClock
) -> SplitTrial:
    """Two-step on the site's own instance with every application, lifted back."""
    trial = SplitTrial((site.id,))
    problem = site_instance(instance, site, [a.id for a in instance.applications])
    try:
        output = solve_two_step(
            problem,
            settings.target,
            yaw_step_deg=settings.yaw_step_deg,
            refine=settings.refine,
            time_limit=clock.remaining(),
            limits=settings.limits,
        )
        met = True
    except TargetNotMetError as error:
        output, met = error.output, False
    except NoSolutionError as error:
        trial.failure = str(error)
        return trial
    _score(instance, trial, merge_lifted(instance, [(site, output.configuration)]), settings.target)
    trial.details = {"contractions": output.statistics.get("contractions", 0)}
    if not met:  # the site's own radios fall short, whatever its uplink
        trial.failure = f"{site.id}: reached lambda {output.statistics['reached_target']:g}"
    return trial


def _score(
    instance: Instance, trial: SplitTrial, configuration: Configuration, target: float
) -> None:
    """Verify on the whole instance (uplinks too): met, or kept at the lower lambda it reaches."""
    report = verify(instance, configuration, target, fairness=False)
    trial.lam = min(1.0, report.lam)
    if report.feasible:
        trial.configuration, trial.relays, trial.met = (
            configuration,
            configuration.relay_count,
            True,
        )
        return
    trial.failure = report.reasons[0]
    below = trial.lam * (1.0 - LOWER_LAMBDA_MARGIN)
    if trial.lam > 0 and verify(instance, configuration, below, fairness=False).feasible:
        trial.configuration, trial.relays = configuration, configuration.relay_count


def split_instance(instance: Instance, site: GroundStationSite, share: float) -> Instance:
    """The site's instance with every application, each demand multiplied by ``share``."""
    problem = site_instance(instance, site, [a.id for a in instance.applications])
    apps = tuple(dataclasses.replace(a, demand=a.demand * share) for a in problem.applications)
    return dataclasses.replace(problem, applications=apps)


def _merged(
    instance: Instance, sites: Sequence[GroundStationSite], settings: SplitSettings, clock
) -> tuple[Configuration | None, dict, str]:
    """The radial step per site on the split demands, merged: configuration, details, failure."""
    share = 1.0 / len(sites)
    parts = []
    turn = half_turn(instance.relay_radios)
    for site in sites:
        problem = split_instance(instance, site, share)
        check_chain_method(
            problem, "two-step", settings.target, settings.yaw_step_deg, turn, settings.limits
        )
        radial = radial_step(problem, settings.target, settings.yaw_step_deg, clock)
        if radial is None:
            return None, {}, f"{site.id}: no GS yaw gives chains for 1/{len(sites)} of the demands"
        parts.append((site, radial.configuration))
    lifted = merge_lifted(instance, parts)  # one path per site and session, fraction 1 each
    routes = {
        sid: tuple(PathShare(p.path, share) for p in shares)
        for sid, shares in lifted.routes.items()
    }
    merged = dataclasses.replace(lifted, routes=routes)
    radial_relays = {site.id: c.relay_count for site, c in parts}
    working = SplitWorking(instance, merged)
    working.aim_applications()
    return working.configuration(), {"radial_relays": radial_relays}, ""


def deploy_equal_split(
    instance: Instance,
    sites: Sequence[GroundStationSite],
    settings: SplitSettings,
    clock: RunClock | None = None,
) -> SplitTrial:
    """Deploy for ``sites`` the paper's way: equal split, radial per GS, joint contraction.

    Parameters
    ----------
    instance
        The multi-GS instance.
    sites
        The sites in use (at least one).
    settings
        Target, yaw step, refinement and work limits.
    clock
        Time limit and progress lines, shared by the run.

    Returns
    -------
    SplitTrial
        The verified configuration (or why there is none) and its ``lambda`` and drones.

    A set whose site problem exceeds the work limits is not deployed: the trial says so
    (``refused``), and the caller decides.
    """
    clock = clock or RunClock()
    try:
        return _deploy(instance, sites, settings, clock)
    except WorkLimitError as error:  # this set only: the greedy tries the others
        trial = SplitTrial(tuple(s.id for s in sites), refused=error)
        trial.failure = f"beyond the work limits: {error.problem}"
        return trial


def _deploy(
    instance: Instance,
    sites: Sequence[GroundStationSite],
    settings: SplitSettings,
    clock: RunClock,
) -> SplitTrial:
    """:func:`deploy_equal_split`'s work (a site problem may raise ``WorkLimitError``)."""
    if len(sites) == 1:
        return _one_site(instance, sites[0], settings, clock)
    trial = SplitTrial(tuple(s.id for s in sites))
    merged, trial.details, trial.failure = _merged(instance, sites, settings, clock)
    if merged is None:
        return trial
    trial.details["merged_relays"] = merged.relay_count
    _score(instance, trial, merged, settings.target)
    if not trial.met:
        trial.failure = f"merged configuration: {trial.failure}"
        return trial
    working, stats = angular_step(
        SplitWorking(instance, merged),
        settings.target,
        {a.id: 0 for a in instance.applications},  # one group: every pair of relays
        1,
        settings.refine,
        clock,
    )
    _score(instance, trial, working.configuration(), settings.target)
    if not trial.met:  # every contraction was verified: this is a fault, not a result
        raise AssertionError(f"joint contraction left: {trial.failure}")
    trial.details["contractions"] = stats.contractions
    return trial
