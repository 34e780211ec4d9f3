"""A large-neighbourhood move: re-solve one window of a configuration with the DCR MILP.

Around a point, the ``k`` relays nearest to it span a window (a disc: their centroid, out to
the farthest of them plus one lattice step). Everything outside it stays where the incumbent
has it (:mod:`.window_grid`); inside, a fine lattice offers new sites. The restricted
minimum-relay MILP (the existing formulation, :func:`~.milp.solve_milp` on that grid), seeded
and warm-started with the incumbent, runs with a short time limit; its configuration, which the
verifier checks inside :func:`~.milp.solve_milp`, is kept when it has fewer relays.

Windows are tried around each relay in turn, nearest the GS first (first hops share the GS
radios, where re-placing pays most), skipping windows whose relay set was already tried; the
first improvement is returned, so a caller repeats the move until it returns nothing.

This is the MILP neighbourhood of large-neighbourhood search: Shaw (1998), "Using constraint
programming and local search methods to solve vehicle routing problems"; Pisinger and Ropke
(2010), "Large neighborhood search", Handbook of Metaheuristics.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from skyhaul_opt.configuration.model import Configuration
from skyhaul_opt.errors import InputError, NoSolutionError
from skyhaul_opt.formulations.decode import FormulationError
from skyhaul_opt.formulations.milp import MilpOptions, solve_milp
from skyhaul_opt.formulations.window_grid import Window, fixed_routes, window_discretization
from skyhaul_opt.heuristics.clock import RunClock
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.mip.highs import SolverSettings
from skyhaul_opt.workload import DEFAULT_LIMITS, WorkLimits

# Windows narrower than this (m) are widened: a few lattice steps must fit in them.
MIN_RADIUS_M = 40.0
# No window starts with less time left than this (s): building and checking its model takes
# time HiGHS's limit does not cover.
MIN_WINDOW_S = 1.0


@dataclass(frozen=True)
class WindowSettings:
    """Parameters of the MILP window move.

    Parameters
    ----------
    relays
        Relays per window (the ``k`` nearest to its centre relay), >= 1.
    lattice_points
        Lattice steps per window radius (the spacing is ``radius / lattice_points``).
    yaw_count
        Uniform yaws per symmetry period at the window's sites.
    seconds
        Time limit of each window's MILP (and never past the caller's clock).
    """

    relays: int = 4
    lattice_points: int = 3
    yaw_count: int = 4
    seconds: float = 4.0

    def __post_init__(self) -> None:
        for name in ("relays", "lattice_points", "yaw_count"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
        if not self.seconds > 0:
            raise ValueError(f"seconds must be > 0, got {self.seconds}")


def relay_windows(configuration: Configuration, settings: WindowSettings) -> list[Window]:
    """The windows around each relay, nearest the GS first, one per distinct relay set.

    Parameters
    ----------
    configuration
        The incumbent.
    settings
        How many relays a window spans, and its lattice.

    Returns
    -------
    list of Window
        Centred on the centroid of each relay's ``settings.relays`` nearest relays, out to
        the farthest of them times ``1 + 1 / lattice_points`` (at least
        :data:`MIN_RADIUS_M`).
    """
    points = np.array([[r.x, r.y] for r in configuration.relays], dtype=float).reshape(-1, 2)
    order = np.argsort(np.hypot(points[:, 0], points[:, 1]), kind="stable")
    seen, found = set(), []
    for index in order:
        gaps = np.hypot(*(points - points[index]).T)
        members = np.argsort(gaps, kind="stable")[: settings.relays]
        key = frozenset(members.tolist())
        if key in seen:
            continue
        seen.add(key)
        centre = points[members].mean(axis=0)
        reach = float(np.hypot(*(points[members] - centre).T).max())
        radius = max(reach * (1 + 1 / settings.lattice_points), MIN_RADIUS_M)
        found.append(Window((float(centre[0]), float(centre[1])), radius))
    return found


def solve_window(
    instance: Instance,
    incumbent: Configuration,
    window: Window,
    target: float,
    settings: WindowSettings,
    seconds: float,
    limits: WorkLimits = DEFAULT_LIMITS,
) -> Configuration | None:
    """The restricted MILP's configuration on one window, if it has fewer relays.

    Parameters
    ----------
    instance
        The instance.
    incumbent
        A configuration the verifier accepts at ``target``; it seeds the MILP.
    window
        Where new relays may go.
    target
        The satisfaction every session keeps.
    settings
        The window's lattice and yaws.
    seconds
        The MILP's time limit.
    limits
        Work limits on the window's tables (a window beyond them is skipped).

    Returns
    -------
    Configuration or None
        A verified configuration with fewer relays than ``incumbent``, or ``None``.
    """
    grid = window_discretization(
        instance,
        incumbent,
        window,
        step_m=window.radius / settings.lattice_points,
        yaw_count=settings.yaw_count,
    )
    options = MilpOptions(
        settings=SolverSettings(time_limit=seconds, threads=1), seeds=(incumbent,), limits=limits
    )
    try:
        output = solve_milp(
            instance,
            target,
            options,
            discretization=grid,
            session_nodes=fixed_routes(instance, incumbent, window, grid),
        )
    except (NoSolutionError, InputError):
        # no incumbent in time, or a window too large for the work limits: nothing found here
        return None
    if output.configuration.relay_count < incumbent.relay_count:
        return output.configuration
    return None


@dataclass
class MilpWindows:
    """The MILP window move as a large move of the search, with its record.

    Calling it returns the first window's configuration that removes a relay (see the
    module), or ``None``. A window whose model the verifier contradicts
    (:class:`~.decode.FormulationError`, a formulation bug) is skipped and counted, so that an
    anytime run keeps its incumbent; the count is in the run's statistics.

    Parameters
    ----------
    settings
        The window parameters.
    limits
        Work limits on each window's tables.
    """

    settings: WindowSettings = field(default_factory=WindowSettings)
    limits: WorkLimits = field(default=DEFAULT_LIMITS)
    tried: int = 0
    seconds: float = 0.0
    disagreements: int = 0

    def __call__(
        self, instance: Instance, incumbent: Configuration, target: float, clock: RunClock
    ) -> Configuration | None:
        """The first improving window's configuration, or ``None`` (none, or time is up)."""
        for window in relay_windows(incumbent, self.settings):
            seconds = self.settings.seconds
            if clock.deadline is not None:
                assert clock.time_limit is not None  # a deadline comes from a time limit
                seconds = min(seconds, clock.time_limit - clock.elapsed())
            if clock.expired() or seconds < MIN_WINDOW_S:
                return None
            begin = time.perf_counter()
            self.tried += 1
            try:
                found = solve_window(
                    instance, incumbent, window, target, self.settings, seconds, self.limits
                )
            except FormulationError:
                self.disagreements += 1
                found = None
            finally:
                self.seconds += time.perf_counter() - begin
            if found is not None:
                return found
        return None

    def statistics(self) -> dict:
        """Windows tried, seconds spent in them, and verifier disagreements (should be 0)."""
        return {
            "windows_tried": self.tried,
            "window_seconds": self.seconds,
            "window_disagreements": self.disagreements,
        }


def milp_window_move(
    instance: Instance,
    incumbent: Configuration,
    target: float,
    clock: RunClock,
    settings: WindowSettings | None = None,
) -> Configuration | None:
    """The first window whose restricted MILP removes a relay (see the module).

    Parameters
    ----------
    instance
        The instance.
    incumbent
        A configuration the verifier accepts at ``target``.
    target
        The satisfaction every session keeps.
    clock
        The search's time limit: no window starts after it or with less than
        :data:`MIN_WINDOW_S` left, and HiGHS's limit never passes it.
    settings
        The window parameters (default :class:`WindowSettings`).

    Returns
    -------
    Configuration or None
        A verified configuration with fewer relays, or ``None`` when no window gives one.
    """
    return MilpWindows(settings or WindowSettings())(instance, incumbent, target, clock)
