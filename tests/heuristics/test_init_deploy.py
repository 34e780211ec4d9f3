"""Init_Deploy: the fast multiplier search solves the same convex program as cvxpy + Clarabel."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

from skyhaul_opt.cli import main
from skyhaul_opt.formulations.init_deploy_cvx import relax_cvx
from skyhaul_opt.heuristics.init_deploy import FirstHops, relax, relaxed_hops


def random_sector(rng, profile):
    """1-7 sessions at 200-900 m, 80-400 Mbps, first hops -40..40 deg off boresight."""
    k = int(rng.integers(1, 8))
    load = rng.uniform(80, 400, k)
    alpha = np.radians(rng.uniform(-40, 40, k))
    r = rng.uniform(200, 900, k)
    return FirstHops(r, load, alpha, np.minimum(profile.max_range(load), r), profile)


def test_fast_relaxation_matches_cvxpy_on_random_sectors(profile):
    """Same optimum within 1 % (Clarabel leaves ~0.2 % violations), the fast one feasible.

    It is never worse than a cvxpy solution that is itself feasible.
    """
    rng = np.random.default_rng(42)
    compared = 0
    for _ in range(160):
        hops = random_sector(rng, profile)
        fast = relax(hops, 10.0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            reference = relax_cvx(hops, 10.0)
        assert (fast is None) == (reference is None)
        if fast is None:
            continue
        assert hops.share(fast).sum() <= 1 + 1e-9
        ours, theirs = relaxed_hops(hops, fast), relaxed_hops(hops, reference)
        assert ours == pytest.approx(theirs, rel=1e-2)
        if hops.share(reference).sum() <= 1 + 1e-9:
            assert ours <= theirs * (1 + 1e-6)
        compared += 1
    assert compared >= 60


def test_a_lone_session_takes_its_longest_hop(profile):
    """With one session the sharing constraint only limits the first hop's own capacity."""
    hops = FirstHops(
        np.array([700.0]),
        np.array([450.0]),
        np.array([0.1]),
        np.array([float(profile.max_range(450.0))]),
        profile,
    )
    h = relax(hops, 10.0)
    assert hops.share(h).sum() == pytest.approx(1.0, abs=1e-9) or h[0] == hops.longest[0]


def test_an_overloaded_sector_is_infeasible(profile):
    """Three 600 Mbps sessions cannot share one radio, however short their first hops."""
    hops = FirstHops(np.full(3, 500.0), np.full(3, 600.0), np.zeros(3), np.full(3, 100.0), profile)
    assert relax(hops, 10.0) is None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert relax_cvx(hops, 10.0) is None


def test_the_binding_constraint_is_tight(profile):
    """When the longest hops overload the radio, the optimum uses all of its time."""
    hops = FirstHops(
        np.array([600.0, 650.0]),
        np.array([400.0, 350.0]),
        np.radians([5.0, -10.0]),
        np.array([300.0, 320.0]),
        profile,
    )
    assert hops.share(hops.longest).sum() > 1
    h = relax(hops, 10.0)
    assert hops.share(h).sum() == pytest.approx(1.0, abs=1e-7)


def test_a_capacity_that_first_grows_with_distance_leaks_no_warning(tmp_path, capsys):
    """A capacity that first grows with distance leaks no RuntimeWarning to the user.

    With a positive linear term the capacity peaks away from the UAV; the search starts just
    past the peak. Before, ``log(-C')`` of the rising part reached the user as numpy warnings
    (found by the fuzz harness: the fitted sample profile with ``d = 0.5``).
    """
    root = Path(__file__).resolve().parents[2]
    fitted = tmp_path / "fitted.json"
    csv = root / "instances" / "radios" / "wap60g-sample-measurements.csv"
    assert main(["capacity", "fit", str(csv), "-o", str(fitted)]) == 0
    profile = json.loads(fitted.read_text())
    profile["coefficients"]["d"] = 0.5
    fitted.write_text(json.dumps(profile))
    instance = json.loads((root / "instances" / "paper" / "exp1-near.json").read_text())
    instance["radio_profile"] = {"file": fitted.name}
    (tmp_path / "i.json").write_text(json.dumps(instance))
    capsys.readouterr()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for method in ("two-step", "air-part", "maxcap"):
            assert main(["solve", str(tmp_path / "i.json"), "--method", method, "--quiet"]) == 0
    assert capsys.readouterr().err == ""
