"""The exact MILP with a time limit: its status, bound and gap, and the grid it is exact on.

Run from the repository root::

    python examples/milp_with_a_time_limit.py

The MILP is seeded with MinDrone's and two-step's configurations (``auto_seed``), so it is
never worse than two-step on its grid; ``OPTIMAL`` means proven optimal on that grid only.
"""

from __future__ import annotations

import skyhaul_opt as sk


def main() -> None:
    """Solve exp1-near exactly on a polar grid, within 20 s."""
    inst = sk.read_instance("instances/paper/exp1-near.json")
    params = sk.MilpParams(grid=sk.GridParameters(ring_step_m=50.0, yaw_count=6), time_limit=20)
    res = sk.solve(inst, "milp", params=params)
    stats = res.statistics
    print(f"status {res.status.value}: {res.relays} relays, lambda {res.lam:.4f}")
    print(f"bound {stats.bound}, gap {stats.gap}, solved in {stats.milp_seconds:.2f} s")
    print(f"grid {stats.grid['kind']}, {stats.grid['sites']} sites, {stats.grid['yaw_count']} yaws")
    two_step = sk.solve(inst, "two-step")
    print(f"two-step: {two_step.relays} relays (the MILP's seed)")


if __name__ == "__main__":
    main()
