"""Which ground stations to use: start from the fixed ones, add the candidate that saves most.

``two-step-assign`` (beyond the paper). For a set of sites in use, each application goes to one
of them (:mod:`.assignment`), each site's own problem is solved by two-step
(:mod:`.site_problem`, :func:`~skyhaul_opt.heuristics.two_step.solve_two_step`), and the lifted
configurations are merged and verified on the whole instance. The score is the relay count
plus ``gs_cost`` relays per candidate site used. The search starts from the fixed sites (or,
without any, from the best single candidate) and adds, one at a time, the candidate whose set
scores lowest, while that lowers the score. Each site problem is solved once per set of
applications (memoized), so a run solves at most ``sites * candidates`` of them.

References
----------
R. K. Sheshadri et al., "SkyHaul", section "Leveraging Multiple Ground Stations" (the paper
adds GSs greedily by marginal utility and splits each demand equally among them; here each
application goes to one GS instead, see docs/multi-gs.md).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from skyhaul_opt.configuration.model import Configuration, SolverOutput
from skyhaul_opt.errors import NoSolutionError, TargetNotMetError
from skyhaul_opt.heuristics.clock import STOPPED, RunClock
from skyhaul_opt.heuristics.multi_gs.assignment import assign_applications
from skyhaul_opt.heuristics.multi_gs.site_problem import merge_lifted, site_instance
from skyhaul_opt.heuristics.two_step import solve_two_step
from skyhaul_opt.instance.model import GroundStationSite, Instance
from skyhaul_opt.verifier import verify
from skyhaul_opt.workload import DEFAULT_LIMITS, WorkLimits


@dataclass
class Trial:
    """One set of sites, evaluated: its merged configuration and score, or why it failed."""

    sites: tuple[str, ...]
    configuration: Configuration | None = None
    score: float = float("inf")
    assignment: dict[str, str] = field(default_factory=dict)
    failure: str = ""

    def record(self) -> dict:
        """The trial as the solution's statistics keep it."""
        relays = None if self.configuration is None else self.configuration.relay_count
        entry: dict = {"sites": list(self.sites), "relays": relays}
        if self.failure:
            entry["failure"] = self.failure
        return entry


class SiteSearch:
    """Evaluate sets of sites for one instance and target, solving each site problem once."""

    def __init__(
        self,
        instance: Instance,
        target: float,
        solve_site: Callable[[Instance], Configuration],
        gs_cost: float,
    ) -> None:
        self.instance = instance
        self.target = target
        self.solve_site = solve_site
        self.gs_cost = gs_cost
        self._solved: dict[tuple[str, frozenset[str]], Configuration | str] = {}

    @property
    def site_problems(self) -> int:
        """How many site problems have been solved."""
        return len(self._solved)

    def _site_solution(self, site: GroundStationSite, apps: list[str]) -> Configuration | str:
        key = (site.id, frozenset(apps))
        if key not in self._solved:
            try:
                self._solved[key] = self.solve_site(site_instance(self.instance, site, apps))
            except (TargetNotMetError, NoSolutionError) as error:
                self._solved[key] = f"{site.id}: {error}"
        return self._solved[key]

    def evaluate(self, sites: Sequence[GroundStationSite]) -> Trial:
        """Assign, solve each site, merge, verify: the trial of ``sites``."""
        trial = Trial(tuple(s.id for s in sites))
        assignment = assign_applications(self.instance, sites, self.target)
        if assignment is None:
            trial.failure = "no assignment fits the GS capacities"
            return trial
        trial.assignment = assignment
        parts: list[tuple[GroundStationSite, Configuration | None]] = []
        used_candidates = 0
        for site in sites:
            mine = [a.id for a in self.instance.applications if assignment[a.id] == site.id]
            if not mine:
                if site.fixed:
                    parts.append((site, None))
                continue
            solved = self._site_solution(site, mine)
            if isinstance(solved, str):
                trial.failure = solved
                return trial
            parts.append((site, solved))
            used_candidates += not site.fixed
        merged = merge_lifted(self.instance, parts)
        report = verify(self.instance, merged, self.target, fairness=False)
        if not report.feasible:
            trial.failure = f"merged configuration: {report.reasons[0]}"
            return trial
        trial.configuration = merged
        trial.score = merged.relay_count + self.gs_cost * used_candidates
        return trial


def solve_two_step_assign(
    instance: Instance,
    target_lambda: float = 1.0,
    yaw_step_deg: float = 1.0,
    refine: bool = True,
    gs_cost: float = 0.0,
    time_limit: float | None = None,
    progress: Callable[[str], None] | None = None,
    limits: WorkLimits = DEFAULT_LIMITS,
) -> SolverOutput:
    """Choose GS sites greedily; each application to one GS; two-step per GS.

    Parameters
    ----------
    instance
        The instance (single- or multi-GS; on a single-GS instance this is two-step).
    target_lambda
        The satisfaction every session must reach.
    yaw_step_deg, refine
        Two-step's, for every site problem.
    gs_cost
        What a candidate site costs, in relays (0: only relays count).
    time_limit
        Seconds; at the limit no further candidate is tried (a site problem under way runs
        with what was left of it).
    progress
        Called with a short line (the last set tried) every few seconds.
    limits
        Work limits, checked by two-step for every site problem.

    Returns
    -------
    SolverOutput
        The merged configuration; ``statistics["iterations"]`` lists every set tried and its
        relays.

    Raises
    ------
    NoSolutionError
        When no set of sites gives a configuration the verifier accepts.
    """
    clock = RunClock(time_limit, progress)

    def solve_site(site_problem: Instance) -> Configuration:
        return solve_two_step(
            site_problem,
            target_lambda,
            yaw_step_deg=yaw_step_deg,
            refine=refine,
            time_limit=clock.remaining(),
            limits=limits,
        ).configuration

    search = SiteSearch(instance, target_lambda, solve_site, gs_cost)
    fixed = [s for s in instance.sites if s.fixed]
    candidates = [s for s in instance.sites if not s.fixed]
    iterations: list[dict] = []

    def best_of(bases: list[list[GroundStationSite]]) -> Trial:
        trials = []
        for sites in bases:
            trial = search.evaluate(sites)
            if clock.due():
                clock.report(f"sites {', '.join(trial.sites)}: {trial.record()['relays']} relays")
            trials.append(trial)
            if clock.expired():
                break
        iterations.append({"tried": [t.record() for t in trials]})
        return min(trials, key=lambda t: t.score)

    current = best_of([fixed]) if fixed else best_of([[c] for c in candidates])
    used = [instance.site_index[i] for i in current.sites]
    while not clock.expired():
        remaining = [c for c in candidates if c.id not in current.sites]
        if not remaining:
            break
        trial = best_of([[*used, c] for c in remaining])
        if trial.score >= current.score:
            break
        current, used = trial, [instance.site_index[i] for i in trial.sites]
        iterations[-1]["added"] = trial.sites[-1]
    if current.configuration is None:
        within = " within the time limit" if clock.stopped else ""
        raise NoSolutionError(
            f"{instance.source}: two-step-assign: no set of ground stations gives a verified"
            f" configuration at lambda {target_lambda:g}{within} ({current.failure})"
        )
    statistics = {
        "sites_used": [g.id for g in current.configuration.ground_stations],
        "assignment": current.assignment,
        "iterations": iterations,
        "site_problems_solved": search.site_problems,
    }
    if clock.stopped:
        statistics["stopped"] = STOPPED
    parameters = {
        "yaw_step_deg": yaw_step_deg,
        "refine": refine,
        "gs_cost": gs_cost,
        "time_limit": time_limit,
    }
    return SolverOutput(current.configuration, parameters, statistics)
