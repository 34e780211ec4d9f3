"""What :func:`skyhaul_opt.solve` returns: a verified configuration, its report and its status.

A :class:`Result` holds the configuration the verifier accepted (or, below the target, the best
one it accepted at the level reached), the verifier's report, a :class:`Status`, the method's
parameters and typed statistics. ``summary()`` is what ``skyhaul solve`` prints,
``to_solution()`` the record a solution file holds, ``plot()`` the map of the configuration.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from skyhaul_opt.configuration.model import Configuration, Solution
from skyhaul_opt.errors import NoSolutionError, SkyhaulError
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.params import Params
from skyhaul_opt.statistics import Statistics
from skyhaul_opt.verifier import VerificationReport
from skyhaul_opt.verifier.render import sessions_table

if TYPE_CHECKING:
    from matplotlib.axes import Axes


class Status(enum.Enum):
    """How a run ended.

    Attributes
    ----------
    OPTIMAL
        Proven optimal: the MILP's optimum on its grid (the grid is named in the summary).
    FEASIBLE
        The configuration meets the target; nothing is proven about its relays.
    TIME_LIMIT
        The MILP stopped at its time limit with a configuration that meets the target and an
        open gap (``result.statistics.gap``).
    TARGET_NOT_MET
        The best verified configuration is below the target (it is in the result, built for
        the level reached).
    INFEASIBLE
        Proven: no configuration serves a session (the instance), or none on the MILP's grid
        meets the target.
    NO_SOLUTION
        No configuration the verifier accepts.
    """

    OPTIMAL = "optimal"
    FEASIBLE = "feasible"
    TIME_LIMIT = "time limit"
    TARGET_NOT_MET = "target not met"
    INFEASIBLE = "infeasible"
    NO_SOLUTION = "no solution"

    @property
    def meets_target(self) -> bool:
        """Whether a run with this status returns a configuration that meets the target."""
        return self in (Status.OPTIMAL, Status.FEASIBLE, Status.TIME_LIMIT)


@dataclass(frozen=True)
class Result:
    """The outcome of :func:`skyhaul_opt.solve`.

    Attributes
    ----------
    instance
        The instance solved.
    method
        The method's name.
    params
        The method's parameters (its :class:`~skyhaul_opt.params.Params` class).
    status
        How the run ended.
    target_lambda
        The target the run was asked for.
    statistics
        Typed statistics of the method's family (:mod:`skyhaul_opt.statistics`).
    report
        The verifier's report on the configuration (``None`` without one).
    message
        One line: why the run ended without meeting the target (empty when it met it).

    Examples
    --------
    >>> import skyhaul_opt as sk
    >>> res = sk.solve(sk.read_instance("instances/paper/exp1-far.json"), "two-step")
    >>> res.status, res.feasible, res.relays, res.statistics.radial_relays
    (<Status.FEASIBLE: 'feasible'>, True, 6, 6)
    >>> print(res.summary().splitlines()[2])
    relays    6
    >>> low = sk.solve(res.instance, "min-drone", target_lambda=1.0)
    >>> low.status, low.configuration
    (<Status.NO_SOLUTION: 'no solution'>, None)
    """

    instance: Instance
    method: str
    params: Params
    status: Status
    target_lambda: float
    statistics: Statistics
    report: VerificationReport | None = None
    message: str = ""
    solution: Solution | None = field(default=None, repr=False)
    error: SkyhaulError | None = field(default=None, repr=False, compare=False)

    @property
    def configuration(self) -> Configuration | None:
        """The verified configuration (below the target: the best one), or ``None``."""
        return None if self.solution is None else self.solution.configuration

    @property
    def feasible(self) -> bool:
        """Whether the configuration meets the target (status optimal, feasible, time limit)."""
        return self.status.meets_target

    @property
    def relays(self) -> int | None:
        """Relays of the configuration (``None`` without one)."""
        return None if self.report is None else self.report.relay_count

    @property
    def lam(self) -> float | None:
        """``lambda``, the least satisfaction of any session (``None`` without a configuration)."""
        return None if self.report is None else self.report.lam

    @property
    def satisfaction(self) -> float | None:
        """Traffic satisfaction: max-min fair throughput over demand, summed (the paper's)."""
        return None if self.report is None else self.report.traffic_satisfaction

    def to_solution(self) -> Solution:
        """The solution record (what ``skyhaul solve -o`` writes).

        Raises
        ------
        NoSolutionError
            When the run has no configuration.
        """
        if self.solution is None:
            raise NoSolutionError(self.message or f"{self.method}: no configuration")
        return self.solution

    def raise_for_status(self) -> None:
        """Raise the run's error (one line; its exit code) unless the run met the target."""
        if self.error is not None:
            raise self.error

    def summary(self) -> str:
        """What ``skyhaul solve`` prints: the method, status, relays, ``lambda``, sessions."""
        instance = self.instance
        lines = [
            f"instance  {instance.name} ({len(instance.applications)} applications, "
            f"{len(instance.sessions)} sessions)",
            f"method    {self.method}",
        ]
        if self.solution is None or self.report is None:
            return "\n".join([*lines, f"result    {self.status.value}: {self.message}"])
        statistics = self.solution.statistics
        if "status" in statistics:
            lines += milp_lines(statistics)
        lines.append(f"relays    {self.report.relay_count}")
        requested = statistics.get("requested_target_lambda")
        if statistics.get("target_met") is False and requested is not None:
            target = f"target {requested:g} not met; built for {self.solution.target_lambda:.4g}"
        else:
            target = f"target {self.solution.target_lambda:g}"
        lines.append(f"lambda    {self.report.lam:.4f} ({target})")
        if self.report.traffic_satisfaction is not None:
            lines.append(
                f"traffic   {self.report.traffic_satisfaction:.1%} of demand (max-min fair)"
            )
        lines.append(f"time      {statistics['solve_seconds']:.3f} s")
        lines += ["", sessions_table(self.report)]
        return "\n".join(lines)

    def plot(self, ax: Axes | None = None) -> Axes:
        """Draw the configuration on a map, links coloured by air-time.

        Parameters
        ----------
        ax
            Axes to draw on; a new figure when ``None``.

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn on.

        Raises
        ------
        NoSolutionError
            When the run has no configuration.
        """
        from skyhaul_opt.plotting.network import plot_network

        solution = self.to_solution()
        return plot_network(self.instance, solution.configuration, self.report, ax=ax)

    def _repr_pretty_(self, printer: Any, cycle: bool) -> None:  # IPython
        printer.text(
            f"Result({self.method}: {self.status.value}, relays {self.relays}, lambda"
            f" {'-' if self.lam is None else f'{self.lam:.4f}'})"
        )


def _grid_line(grid: dict) -> str:
    """The MILP's discretization in a few words: the grid that "optimal" refers to."""
    if grid.get("kind") == "square":
        points = f"square {grid['square_step_m']:g} m"
    else:
        points = f"polar rings {grid['ring_step_m']:g} m x {grid['angle_step_deg']:g} deg"
    extras = []
    if grid.get("segment_step_m"):
        extras.append(f"segment points every {grid['segment_step_m']:g} m")
    corridor = grid.get("corridor_m")
    extras.append(f"corridor {corridor:g} m" if corridor else "no corridor")
    extras.append(f"{grid['yaw_count']} yaws per period")
    return f"grid      {points}, " + ", ".join(extras) + ", plus the seeds' sites and yaws"


def milp_lines(statistics: dict) -> list[str]:
    """The summary lines of a MILP run: its status on its grid, bound and time split."""
    status = statistics.get("status")
    if status == "optimal":
        line = "optimal on its grid (proven)"
    elif status == "time_limit":
        gap = statistics.get("gap")
        line = "time limit, not proven optimal on its grid" + (
            f", gap {gap:.1%}" if gap is not None else ""
        )
    else:
        line = str(status)
    lines = [f"status    {line}"]
    if statistics.get("grid"):
        lines.append(_grid_line(statistics["grid"]))
    if statistics.get("bound") is not None:
        lines.append(f"bound     {statistics['bound']:g}")
    parts = [
        f"{name} {statistics[key]:.2f} s"
        for name, key in (
            ("tables", "tables_seconds"),
            ("build", "build_seconds"),
            ("handoff", "handoff_seconds"),
            ("solve", "milp_seconds"),
        )
        if statistics.get(key) is not None
    ]
    if parts:
        lines.append("split     " + ", ".join(parts))
    return lines
