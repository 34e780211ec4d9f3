"""``skyhaul bench gap``: every heuristic against the exact MILP and the bounds, per instance.

For each instance:

1. the heuristics and baselines (``two-step``, ``air-part``, ``maxcap`` and ``lns``, beyond the
   paper, at ``lambda = 1``;
   ``steiner-mst`` and ``min-drone``, which measure their ``lambda``) run through the verifier;
2. the MILP runs at ``lambda = 1`` on a grid **seeded with every heuristic's relay positions and
   yaws** (``MilpOptions.seeds``), so its optimum is never worse than a heuristic's and the gap
   is honest; its relay count is capped by the best seed, and the chain bound and the grid
   Steiner optimum on the same grid are added as a floor (``MilpOptions.lower_bounds``);
3. the bounds: the chain bound, the Steiner-MST relay count and the grid Steiner optimum
   (:mod:`skyhaul_opt.bounds` says which are lower bounds for what).

The gap of a heuristic is its relays minus the MILP's (absolute, and relative to the MILP's
when that is positive); it is exact only where the MILP proved optimality.

On a multi-GS instance (the ``small-multi`` suite) the methods are the multi-GS ones
(``two-step``, the paper's greedy with its equal split, and ``two-step-assign``) and the
multi-sink MILP (non-splittable), seeded with their unsplit configurations and floored by the
chain bound to each application's nearest site; there is no Steiner-MST or grid Steiner bound
(both have one GS). An equal split routes sessions over several GSs, which the non-splittable
MILP cannot: against it, a split configuration's gap may be negative.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial
from pathlib import Path

from skyhaul_opt.benchmarking.runner import TaskResult
from skyhaul_opt.benchmarking.tasks import MethodRun, run_method
from skyhaul_opt.bounds import chain_lower_bound
from skyhaul_opt.instance import read_instance
from skyhaul_opt.methods import METHODS

# every single-GS heuristic and baseline of the registry, in its order: those that minimize
# relays at lambda = 1 (two-step, air-part, maxcap, lns), then those that measure their lambda.
# The multi-GS methods are left out: on the single-GS suites two-step-assign is two-step.
MIN_RELAY_METHODS = tuple(
    m.name
    for m in METHODS.values()
    if not m.exact and not m.multi_gs_variant and not m.maximizes_lambda(m.params())
)
MEASURING_METHODS = tuple(
    m.name
    for m in METHODS.values()
    if not m.exact and not m.multi_gs_variant and m.maximizes_lambda(m.params())
)
# the multi-GS heuristics, which a multi-GS instance gets instead of the above
MULTI_GS_METHODS = tuple(m.name for m in METHODS.values() if not m.exact and m.multi_gs)
# what only a multi-GS run has (a single-GS run has two-step too)
MULTI_GS_VARIANTS = tuple(m.name for m in METHODS.values() if m.multi_gs_variant)


def methods_for(multi_gs: bool) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The relay-minimizing and the lambda-measuring methods a gap run compares."""
    return (MULTI_GS_METHODS, ()) if multi_gs else (MIN_RELAY_METHODS, MEASURING_METHODS)


FIELDS = (
    "instance",
    "apps",
    "relay_radios",
    "method",
    "status",
    "relays",
    "lambda",
    "satisfaction",
    "gap_relays",
    "gap_pct",
    "optimal_relays",
    "milp_status",
    "milp_relays",
    "milp_bound",
    "chain_bound",
    "steiner_mst_relays",
    "grid_steiner",
    "grid_steiner_status",
)
TIME_FIELDS = ("method", "seconds")


@dataclass(frozen=True)
class GapParameters:
    """Parameters of a gap run (recorded in the report)."""

    time_limit: float = 60.0
    threads: int = 1


def _gap(run: MethodRun, milp: MethodRun) -> tuple[int | None, float | None, bool | None]:
    if run.relays is None or milp.relays is None:
        return None, None, None
    gap = run.relays - milp.relays
    pct = 100.0 * gap / milp.relays if milp.relays > 0 else (0.0 if gap == 0 else math.inf)
    return gap, pct, gap == 0


def gap_task(path: Path, parameters: GapParameters) -> TaskResult:
    """All methods, the seeded MILP and the bounds on one instance."""
    instance = read_instance(path)
    relay_methods, measuring_methods = methods_for(instance.multi_gs)
    runs = [run_method(instance, m, 1.0) for m in relay_methods]
    runs += [run_method(instance, m) for m in measuring_methods]
    seeds = tuple(r.configuration for r in runs if r.configuration is not None)
    milp = run_method(
        instance,
        "milp",
        1.0,
        {
            "seeds": seeds,
            "auto_seed": False,  # seeded with every heuristic above instead
            "lower_bounds": True,
            "time_limit": parameters.time_limit,
            "threads": parameters.threads,
        },
    )
    stats = milp.statistics or {}
    floor = stats.get("relay_floor")
    bound = stats.get("bound")
    # relays are integers, so a fractional dual bound rounds up
    bounds = [math.ceil(v - 1e-6) for v in (bound, floor) if v is not None and math.isfinite(v)]
    proven = stats.get("status") == "optimal" or (
        milp.relays is not None and bool(bounds) and milp.relays <= max(bounds)
    )
    steiner_mst = next((r for r in runs if r.method == "steiner-mst"), None)
    common = {
        "instance": instance.name,
        "apps": len(instance.applications),
        "relay_radios": instance.relay_radios.count,
        "milp_status": ("optimal" if proven else stats.get("status", milp.status)),
        "milp_relays": milp.relays,
        "milp_bound": max(bounds) if bounds else None,
        "chain_bound": chain_lower_bound(instance),
        "steiner_mst_relays": None if steiner_mst is None else steiner_mst.relays,
        "grid_steiner": stats.get("grid_steiner_relays"),
        "grid_steiner_status": stats.get("grid_steiner_status"),
    }
    rows = []
    for run in [*runs, milp]:
        gap, pct, optimal = (
            _gap(run, milp) if run.method in (*relay_methods, "milp") else (None, None, None)
        )
        rows.append(
            {
                **common,
                "method": run.method,
                "status": run.status,
                "relays": run.relays,
                "lambda": run.lam,
                "satisfaction": run.satisfaction,
                "gap_relays": gap,
                "gap_pct": pct,
                "optimal_relays": optimal if proven else None,
            }
        )
    times = [{"method": r.method, "seconds": r.seconds} for r in [*runs, milp]]
    return TaskResult(rows, times)


def gap_work(parameters: GapParameters):
    """The picklable task function of a gap run."""
    return partial(gap_task, parameters=parameters)
