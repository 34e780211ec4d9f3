"""``skyhaul bench sim``: the paper's Fig. "Simulation results for baselines and SkyHaul".

Per instance, Steiner-MST (which ignores demands: its traffic satisfaction is whatever the
verifier measures), MaxCap, Air-Part and SkyHaul's two-step (all three at ``lambda = 1``) run
through the verifier; the rows record relays, ``lambda`` and the traffic satisfaction (net
max-min fair throughput over net demand, the paper's metric). A method that cannot reach
``lambda = 1`` is recorded as ``"target not met"`` with its best verified configuration, and
every row carries the instance's GS capacity bound (:func:`skyhaul_opt.bounds.gs_capacity_bound`),
so that the report can tell "proven unreachable" from "not found".
"""

from __future__ import annotations

from functools import partial
from pathlib import Path

from skyhaul_opt.benchmarking.runner import TaskResult
from skyhaul_opt.benchmarking.tasks import run_method
from skyhaul_opt.bounds import gs_capacity_bound
from skyhaul_opt.instance import read_instance
from skyhaul_opt.instance.single_gs import require_single_gs

METHODS = ("steiner-mst", "maxcap", "air-part", "two-step")
FIELDS = ("instance", "apps", "method", "status", "relays", "lambda", "satisfaction", "bound")
TIME_FIELDS = ("method", "seconds")


def sim_task(path: Path) -> TaskResult:
    """The four methods of the paper's simulation on one instance."""
    instance = read_instance(path)
    require_single_gs(instance, "skyhaul bench sim")
    bound = gs_capacity_bound(instance).lam
    rows, times = [], []
    for method in METHODS:
        run = run_method(instance, method, None if method == "steiner-mst" else 1.0)
        rows.append(
            {
                "instance": instance.name,
                "apps": len(instance.applications),
                "method": method,
                "status": run.status,
                "relays": run.relays,
                "lambda": run.lam,
                "satisfaction": run.satisfaction,
                "bound": bound,
            }
        )
        times.append({"method": method, "seconds": run.seconds})
    return TaskResult(rows, times)


def sim_work():
    """The picklable task function of a sim run."""
    return partial(sim_task)
