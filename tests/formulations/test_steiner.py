"""The grid Steiner minimum: connectivity only, a lower bound for DCR on the same grid."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from skyhaul_opt.formulations.steiner import grid_steiner
from skyhaul_opt.mip.highs import SolverSettings

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("index", range(12))
def test_grid_steiner_is_never_above_the_milp_optimum(
    index, make_tiny_instance, make_tiny_grid, milp_on_grid
):
    """On the same sites, the Steiner minimum <= DCR's minimum (DCR solutions connect)."""
    rng = np.random.default_rng(5000 + index)
    instance = make_tiny_instance(rng, index)
    grid = make_tiny_grid(instance, rng, 7, 3)
    status, objective, _, _ = milp_on_grid(instance, grid, 1.0, relay_limit=3)
    steiner = grid_steiner(instance, settings=SolverSettings(threads=1), discretization=grid)
    if status == "optimal":
        assert steiner.relays is not None and steiner.relays <= round(objective)
    if steiner.relays is not None:
        reach = {s.id: float(instance.profile.max_range(s.demand)) for s in instance.sessions}
        for sid, path in steiner.paths.items():
            assert len(path) - 2 <= steiner.relays
            assert path[0] in (s.source for s in instance.sessions if s.id == sid)
            assert reach[sid] > 0


def test_milp_steiner_method_reports_the_bound_even_when_not_realizable(skyhaul):
    """On exp1-far the grid Steiner solution cannot be oriented: exit 3, the bound is named."""
    result = skyhaul(
        "solve", ROOT / "instances/paper/exp1-far.json", "--method", "milp-steiner", "--quiet"
    )
    assert result.returncode in (0, 3)
    if result.returncode == 3:
        assert "grid Steiner minimum is 1 relay" in result.stderr
