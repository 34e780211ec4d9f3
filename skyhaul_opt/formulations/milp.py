"""``--method milp``: DCR solved exactly on a discretization, decoded and checked.

Pipeline: discretize (sites and yaws, seeds added exactly) -> link tables -> model (matrix
build for HiGHS by default, or the Pyomo model for any Pyomo solver) -> warm start from the
best seed -> solve -> decode -> verify. If the verifier disagrees with the model the run fails
loudly with :class:`~.decode.FormulationError`: that would be a formulation bug.

Build, handoff and solve times are measured separately and recorded in the statistics.
Before the grid is generated, and again before the tables are built, the run's size is
estimated and refused beyond the work limits (:mod:`skyhaul_opt.workload`), so that a fine
grid fails with one line instead of a ``MemoryError``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from skyhaul_opt.configuration.model import Configuration, SolverOutput
from skyhaul_opt.errors import InputError, NoSolutionError, ProvenInfeasibleError
from skyhaul_opt.formulations.decode import FormulationError, decode, warm_start
from skyhaul_opt.formulations.grid import Discretization, GridParameters, discretize
from skyhaul_opt.formulations.matrix_model import build_matrix_model
from skyhaul_opt.formulations.tables import build_tables
from skyhaul_opt.formulations.variant import Variant
from skyhaul_opt.instance.model import Instance
from skyhaul_opt.mip.highs import SolverSettings, solve_matrix_model
from skyhaul_opt.verifier import verify
from skyhaul_opt.workload import DEFAULT_LIMITS, WorkLimits, check_grid, check_tables

BUILD_PATHS = ("matrix", "pyomo")


@dataclass(frozen=True)
class MilpOptions:
    """Options of ``--method milp``.

    Parameters
    ----------
    grid
        Discretization parameters.
    budget
        Maximize ``lambda`` with at most this many relays (instead of minimizing relays).
    splittable
        Splittable routing (flows) instead of one path per session.
    build
        ``"matrix"`` (numpy/scipy arrays straight into highspy) or ``"pyomo"``.
    solver
        ``"highs"`` or any solver Pyomo knows (forces the Pyomo build).
    settings
        Time limit, gap, threads, log.
    seeds
        Configurations added to the grid exactly; the best one warm-starts the solver.
    write_model
        Write the model (``.mps`` or ``.lp``) and its variable map here.
    relay_limit
        Consider only solutions with at most this many relays.
    lower_bounds
        Minimum-relay variant: compute the chain bound and the grid Steiner optimum on this
        very discretization (both proven lower bounds for the MILP, see
        :mod:`skyhaul_opt.bounds`) and add the larger as the row ``sum relays >= floor``, so
        that HiGHS proves optimality as soon as an incumbent meets it. On a multi-GS instance
        the chain bound alone (to each application's nearest site; the grid Steiner program
        has one GS).
    gs_cost
        Multi-GS instances: what using a candidate GS costs, in relays (added to the
        objective; counted against a budget).
    report
        Called with progress lines (the model's size).
    limits
        Work limits on the grid and the tables, checked before they are built.
    """

    grid: GridParameters = field(default_factory=GridParameters)
    budget: int | None = None
    splittable: bool = False
    build: str = "matrix"
    solver: str = "highs"
    settings: SolverSettings = field(default_factory=SolverSettings)
    seeds: tuple[Configuration, ...] = ()
    write_model: str | None = None
    relay_limit: int | None = None
    lower_bounds: bool = False
    gs_cost: float = 0.0
    report: Callable[[str], None] | None = field(default=None, compare=False)
    limits: WorkLimits = field(default=DEFAULT_LIMITS, compare=False)

    def __post_init__(self) -> None:
        if self.build not in BUILD_PATHS:
            raise InputError("<argument>", "build", f"must be matrix or pyomo, got {self.build}")
        if self.budget is not None and self.budget < 0:
            raise InputError("<argument>", "budget", f"must be >= 0, got {self.budget}")
        if self.relay_limit is not None and (
            isinstance(self.relay_limit, bool)
            or not isinstance(self.relay_limit, int)
            or self.relay_limit < 0
        ):
            raise InputError(
                "<argument>", "relay_limit", f"must be an integer >= 0, got {self.relay_limit}"
            )
        if self.write_model and Path(self.write_model).suffix.lower() not in (".mps", ".lp"):
            raise InputError("<argument>", "write_model", "the file must end in .mps or .lp")

    def record(self) -> dict:
        """The options as recorded in the solution file."""
        s = self.settings
        return {
            "grid": self.grid.record(),
            "budget": self.budget,
            "splittable": self.splittable,
            "build": self.effective_build,
            "solver": self.solver,
            "time_limit": s.time_limit,
            "mip_gap": s.mip_gap,
            "threads": s.threads,
            "seeds": len(self.seeds),
            "relay_limit": self.relay_limit,
            "lower_bounds": self.lower_bounds,
        }

    @property
    def effective_build(self) -> str:
        """Solvers other than HiGHS need the Pyomo model."""
        return "pyomo" if self.solver != "highs" else self.build


def check_build(instance: Instance, build: str) -> None:
    """Refuse a multi-GS instance for the Pyomo build, which has one GS.

    Raises
    ------
    InputError
        On ``ground_stations``, naming the matrix build that solves it.
    """
    if instance.multi_gs and build == "pyomo":
        raise InputError(
            instance.source,
            "ground_stations",
            "the Pyomo build of the MILP has one GS; solve multi-GS instances with the matrix"
            " build (--build matrix, the default, with HiGHS)",
        )


def seed_cost(instance: Instance, seed: Configuration, gs_cost: float) -> float:
    """A configuration's objective in the minimum-relay MILP (and what a budget counts).

    Its relays plus ``gs_cost`` per candidate GS it uses.
    """
    candidates = sum(1 for g in seed.ground_stations if not instance.site_index[g.id].fixed)
    return seed.relay_count + gs_cost * candidates


def _usable_seeds(instance, seeds, variant):
    """Seeds the verifier accepts for this variant, with their lambda, best first.

    A split seed (the paper's equal split over several GSs) is no seed of the non-splittable
    variant: its relay count need not be reachable without splitting.
    """
    target = 0.0 if variant.target is None else variant.target
    found = []
    for seed in seeds:
        if seed.splittable and not variant.splittable:
            continue
        report = verify(instance, seed, target=target, fairness=False)
        if not report.feasible:
            continue
        cost = seed_cost(instance, seed, variant.gs_cost)
        if variant.budget is not None and cost > variant.budget + 1e-9:
            continue
        found.append((seed, report.lam, cost))
    if variant.target is None:
        found.sort(key=lambda item: -item[1])
    else:
        found.sort(key=lambda item: item[2])
    return [(seed, lam) for seed, lam, _ in found], [cost for _, _, cost in found]


def _relay_floor(instance: Instance, options: MilpOptions, grid) -> dict:
    """The proven lower bounds on this grid, and the floor they give (empty when not asked)."""
    if not options.lower_bounds:
        return {}
    from skyhaul_opt.bounds import chain_lower_bound
    from skyhaul_opt.formulations.steiner import grid_steiner

    chain = chain_lower_bound(instance)
    if instance.multi_gs:
        return {"chain_bound": chain, "relay_floor": chain or None}
    steiner = grid_steiner(instance, options.grid, options.settings, discretization=grid)
    proven = steiner.relays if steiner.status == "optimal" else None
    # an unproven Steiner run still has a valid dual bound
    steiner_bound = proven if proven is not None else steiner.bound
    candidates = [v for v in (chain, steiner_bound) if v is not None and math.isfinite(v)]
    return {
        "chain_bound": chain,
        "grid_steiner_status": steiner.status,
        "grid_steiner_relays": steiner.relays,
        "grid_steiner_bound": steiner.bound,
        "grid_steiner_seconds": steiner.seconds,
        "relay_floor": math.ceil(max(candidates) - 1e-6) if candidates else None,
    }


def solve_milp(
    instance: Instance,
    target_lambda: float = 1.0,
    options: MilpOptions | None = None,
    discretization: Discretization | None = None,
    session_nodes: list[np.ndarray | None] | None = None,
) -> SolverOutput:
    """Solve DCR exactly on a discretization.

    Parameters
    ----------
    instance
        The instance.
    target_lambda
        ``lambda`` the configuration must reach (minimum-relay objective); ignored with a
        budget.
    options
        Grid, variant, solver and seeds.
    discretization
        The candidate sites and yaws to solve on (e.g. a restricted grid of a large
        neighbourhood search); the seeds' relays must be among its sites for a warm start.
        ``None``: generated from ``options.grid`` with the seeds added exactly.
    session_nodes
        Per session, the nodes its routes may use (see :func:`~.tables.build_tables`);
        ``None``: every session may use every node.

    Returns
    -------
    SolverOutput
        The decoded configuration, and statistics: status, objective, bound, gap, times,
        model size, grid.

    Raises
    ------
    NoSolutionError
        When the model is infeasible on this grid, or no incumbent was found in time.
    FormulationError
        When the verifier disagrees with the model.
    """
    options = options or MilpOptions()
    say = options.report or (lambda _: None)
    check_build(instance, options.effective_build)
    gs_cost = options.gs_cost if instance.multi_gs else 0.0
    variant = (
        Variant(None, budget=options.budget, splittable=options.splittable, gs_cost=gs_cost)
        if options.budget is not None
        else Variant(target_lambda, splittable=options.splittable, gs_cost=gs_cost)
    )
    seeds, costs = _usable_seeds(instance, options.seeds, variant)
    limits = [
        v for v in (options.relay_limit, instance.max_relays, variant.budget) if v is not None
    ]
    if seeds and variant.target is not None:  # the optimum costs no more, so has no more relays
        limits.append(math.floor(costs[0] + 1e-9))
    relay_limit = min(limits) if limits else None

    begin = time.perf_counter()
    if discretization is None:
        check_grid(instance, "milp", options.grid, options.limits)
        grid = discretize(instance, options.grid, [s for s, _ in seeds])
    else:
        grid = discretization
    site_yaws = max((len(y) for y in grid.site_yaws), default=0)
    gs_yaws = max(len(grid.yaws_of_gs(g)) for g in range(len(instance.sites)))
    check_tables(instance, "milp", grid.sites, site_yaws, gs_yaws, options.limits)
    tables = build_tables(
        instance, grid, variant.target, relay_limit, session_nodes, variant.splittable
    )
    tables_seconds = time.perf_counter() - begin
    sizes = tables.sizes()
    floor = _relay_floor(instance, options, grid) if variant.target is not None else {}

    build = options.effective_build
    begin = time.perf_counter()
    relay_floor = floor.get("relay_floor")
    matrix = build_matrix_model(tables, variant, relay_limit, relay_floor)
    built = None
    if build == "pyomo":
        from skyhaul_opt.formulations.dcr_pyomo import build_pyomo_model

        built = build_pyomo_model(tables, variant, relay_limit, relay_floor)
    build_seconds = time.perf_counter() - begin
    sizes.update(
        variables=matrix.shape[1],
        constraints=matrix.shape[0],
        nonzeros=int(matrix.matrix.nnz),
        binaries=int(matrix.integer.sum()),
    )
    say(
        "model: {sites} sites, {links} links, {yaw_pairs} yaw pairs, {arcs} arcs, "
        "{variables} variables ({binaries} binary), {constraints} constraints".format(**sizes)
    )

    start = None
    if seeds:
        start = warm_start(tables, matrix, variant, seeds[0][0], seeds[0][1])

    if build == "pyomo":
        assert built is not None  # built above for the pyomo build
        from skyhaul_opt.formulations.pyomo_backend import solve_pyomo

        if options.write_model:
            from skyhaul_opt.safe_output import atomic_write_with

            # Pyomo picks the format from the name, so the temporary file keeps the suffix
            atomic_write_with(
                options.write_model,
                lambda temporary: built.model.write(
                    str(temporary), io_options={"symbolic_solver_labels": True}
                ),
                option="write_model",
                suffix=Path(options.write_model).suffix,
            )
        outcome = solve_pyomo(built, options.solver, options.settings, start)
    else:
        names = None
        if options.write_model:
            from skyhaul_opt.formulations.export import column_names, row_names

            names = (column_names(tables, matrix), row_names(matrix))
        outcome = solve_matrix_model(matrix, options.settings, start, names, options.write_model)
    if options.write_model:
        from skyhaul_opt.formulations.export import write_mapping

        write_mapping(options.write_model, tables, matrix)

    statistics = {
        "status": outcome.status,
        "proven_optimal": outcome.status == "optimal",
        "objective": outcome.objective,
        "bound": outcome.bound,
        "gap": outcome.gap,
        "tables_seconds": tables_seconds,
        "build_seconds": build_seconds,
        "handoff_seconds": outcome.handoff_seconds,
        "milp_seconds": outcome.solve_seconds,
        "nodes": outcome.nodes,
        "warm_start": None if start is None else outcome.warm_start_accepted,
        "seeds_usable": len(seeds),
        "relay_limit": relay_limit,
        "model": sizes,
        "reductions": tables.reductions,
        "grid": grid.record(),
        **floor,
    }
    if outcome.values is None:
        what = (
            "infeasible on this grid"
            if outcome.status == "infeasible"
            else (f"no incumbent found ({outcome.status})")
        )
        bound = "" if outcome.bound is None else f"; bound {outcome.bound:g}"
        error = ProvenInfeasibleError if outcome.status == "infeasible" else NoSolutionError
        raise error(f"{instance.source}: milp: {what}{bound}")

    configuration, model_lambda = decode(tables, matrix, variant, outcome.values)
    _check(instance, configuration, variant, outcome.objective, model_lambda)
    if variant.target is None:
        statistics["model_lambda"] = model_lambda
    parameters = options.record()
    if instance.multi_gs:
        parameters["gs_cost"] = gs_cost
        statistics["ground_stations_used"] = [g.id for g in configuration.ground_stations]
    return SolverOutput(configuration, parameters=parameters, statistics=statistics)


def _check(instance, configuration, variant, objective, model_lambda) -> None:
    """Fail loudly when the verifier disagrees with the model."""
    target = 0.0 if variant.target is None else variant.target
    report = verify(instance, configuration, target=target, fairness=False)
    problems = list(report.reasons)
    if variant.target is not None and configuration.relay_count > round(objective):
        problems.append(f"{configuration.relay_count} relays decoded, the model has {objective}")
    if model_lambda is not None and report.lam < model_lambda - 1e-6:
        problems.append(f"verified lambda {report.lam:.6f} < model lambda {model_lambda:.6f}")
    if problems:
        raise FormulationError(
            f"{instance.source}: milp: the verifier disagrees with the model: "
            + "; ".join(problems)
        )
