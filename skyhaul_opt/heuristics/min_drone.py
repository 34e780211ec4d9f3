"""MinDrone: no relays; only the ground station's yaw is chosen (the paper's field baseline).

Every application UAV links directly to the GS UAV and aims its radio at it; the GS yaw
maximizes ``lambda`` over its radios' time sharing. This is Solve_Orient at the GS with the
applications as neighbours (off-boresight 0 at their ends), so the yaw search is exact over
the breakpoints with a 1-D refinement in between.

References
----------
R. K. Sheshadri et al., "SkyHaul", section "Implementation and Evaluation": "a MinDrone
baseline that only adjusts the yaw of the GS UAV to best maintain connectivity and share its
multiple radios with the application UAVs, without using a relay UAV".
"""

from __future__ import annotations

import math

import numpy as np

from skyhaul_opt.configuration.model import (
    Configuration,
    NodePose,
    SolverOutput,
    default_ground_station,
)
from skyhaul_opt.geometry import TWO_PI
from skyhaul_opt.heuristics.solve_orient import solve_orient
from skyhaul_opt.instance.model import GS_ID, Instance


def direct_paths(instance: Instance) -> dict[str, tuple[str, ...]]:
    """One-hop paths: every session straight between its application and the GS."""
    return {s.id: (s.source, s.sink) for s in instance.sessions}


def facing_ground_station(instance: Instance) -> list[NodePose]:
    """Application poses with every radio aimed at the GS."""
    return [
        NodePose(a.id, a.x, a.y, math.atan2(-a.y, -a.x) % TWO_PI) for a in instance.applications
    ]


def solve_min_drone(instance: Instance) -> SolverOutput:
    """Best GS yaw without relays.

    Parameters
    ----------
    instance
        The instance.

    Returns
    -------
    SolverOutput
        The configuration (no relays, direct routes); ``statistics["gs_lambda"]`` is the
        Solve_Orient objective at the GS (``min_m lambda_m``, not capped at 1).
    """
    loads = np.array([instance.app_load(a.id) for a in instance.applications])
    # applications far out of range overflow the capacity polynomial to -inf: no link, as meant
    with np.errstate(over="ignore", invalid="ignore"):
        orientation = solve_orient(
            (0.0, 0.0),
            instance.ground_station,
            instance.app_positions,
            np.zeros(len(instance.applications)),
            loads,
            instance.profile,
        )
    configuration = Configuration.with_paths(
        default_ground_station(orientation.yaw),
        [],
        facing_ground_station(instance),
        direct_paths(instance),
    )
    statistics = {"gs_lambda": orientation.lam if math.isfinite(orientation.lam) else None}
    assert configuration.ground_station.id == GS_ID
    return SolverOutput(configuration, parameters={}, statistics=statistics)
