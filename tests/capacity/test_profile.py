"""The capacity model: the two-ended surface, threshold, cap, max_range, best capacity."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skyhaul_opt.capacity.profile import RadioProfile

A, B, C, F = -1 / 176, -3 / 52, -45 / 572, 11100 / 11


def by_hand(dist: float, u_deg: float, v_deg: float) -> float:
    """The DESIGN §2 formula typed out for the bundled profile, before threshold and cap."""
    g = B * u_deg**2 + C * abs(u_deg) * dist + B * v_deg**2 + C * abs(v_deg) * dist
    return F + A * dist**2 + g


def test_capacity_matches_the_formula_with_angular_terms_per_end(profile):
    """Both ends' angular terms are applied, each once, in degrees; the sign is irrelevant."""
    for dist, u, v in [(150, 6, 0), (120, -10, 15), (60, 30, -30), (250, 5, 5)]:
        expected = min(by_hand(dist, u, v), 1000.0)
        got = profile.capacity(dist, math.radians(u), math.radians(v))
        assert got == pytest.approx(expected, rel=1e-12)
        assert profile.capacity(dist, math.radians(v), math.radians(u)) == pytest.approx(got)


def test_capacity_is_vectorized_and_broadcasts(profile):
    """Arrays of distances and angles broadcast like numpy ufuncs."""
    dist = np.array([[50.0], [150.0], [300.0]])
    alpha = np.radians(np.array([0.0, 10.0, 20.0, 40.0]))
    out = profile.capacity(dist, alpha, 0.0)
    assert out.shape == (3, 4)
    assert out[1, 1] == pytest.approx(by_hand(150, 10, 0))


def test_threshold_zeroes_weak_links_and_cap_clips_strong_ones(profile):
    """Below 100 Mbps a link does not exist; above 1000 Mbps it is clipped."""
    assert profile.aligned(10.0) == 1000.0  # raw 1008.5 > cap
    assert by_hand(10, 0, 0) > 1000
    assert profile.aligned(401.0) == 0.0
    assert profile.capacity(200, math.radians(60), math.radians(60)) == 0.0


def test_one_end_aligned_capacity_falls_with_distance_and_angle(profile):
    """DESIGN §2 fact 1: monotone decrease in distance and in |alpha| (where the link exists)."""
    dist = np.linspace(40, 399, 200)
    for angle in (0.0, 10.0, 20.0):
        values = profile.capacity(dist, math.radians(angle), 0.0)
        positive = values[values > 0]
        assert np.all(np.diff(positive) <= 1e-9)
    angles = np.radians(np.linspace(0, 80, 200))
    for d in (40.0, 80.0, 200.0):
        values = profile.capacity(d, angles, 0.0)
        positive = values[values > 0]
        assert np.all(np.diff(positive) <= 1e-9)


def test_aligned_link_reaches_the_threshold_at_400_m(profile):
    """DESIGN §2 fact 2: 100 Mbps at 400 m on boresight."""
    assert profile.max_range(100.0) == pytest.approx(400.0, abs=1e-9)
    assert profile.aligned(399.9) >= 100.0
    assert profile.aligned(400.1) == 0.0


def test_angular_coverage_at_80_m_and_280_m(profile):
    """DESIGN §2 fact 3: +-80 deg at 80 m, only +-20 deg at 280 m (paper: beyond 240 m)."""
    for sign in (1, -1):
        assert profile.capacity(80, math.radians(sign * 79.9), 0) >= 100
        assert profile.capacity(80, math.radians(sign * 80.1), 0) == 0
        assert profile.capacity(280, math.radians(sign * 19.9), 0) >= 100
        assert profile.capacity(280, math.radians(sign * 20.1), 0) == 0
    assert profile.capacity(240, math.radians(25), 0) > 0  # wider below 240 m


def test_two_apps_12_degrees_apart_at_150_m(profile):
    """DESIGN §2 fact 4: Cap(150 m, 6 deg, 0) is about 808 Mbps (the paper saw ~800)."""
    assert profile.capacity(150, math.radians(6), 0) == pytest.approx(808.4, abs=0.1)


def test_max_range_inverts_the_aligned_capacity(profile):
    """aligned(max_range(T)) == T, vectorized; nan above the cap."""
    demands = np.linspace(100, 1000, 37)
    reach = profile.max_range(demands)
    assert np.allclose(profile.aligned(reach), demands, rtol=1e-9)
    assert np.all(np.diff(reach) < 0)
    assert profile.max_range(50.0) == pytest.approx(400.0)  # below threshold: threshold range
    assert math.isnan(profile.max_range(1000.5))


def test_best_capacity_is_the_cap_for_the_bundled_profile(profile):
    """No link offers more than 1000 Mbps; shorter-than-40 m links reach the cap."""
    assert profile.best_capacity() == 1000.0


def test_best_capacity_finds_an_interior_angular_optimum():
    """With a positive |alpha| coefficient the best link is off boresight; compare to a grid."""
    odd = RadioProfile("odd", a=-0.004, b=-0.05, c=0.0, d=0.5, e=3.0, f=500.0, cap=5000.0)
    dist, u = np.meshgrid(np.linspace(0, 400, 801), np.linspace(0, 180, 721))
    grid_best = odd.raw(dist, u, u).max()
    assert odd.best_capacity() == pytest.approx(grid_best, rel=1e-4)
    assert odd.best_capacity() >= grid_best - 1e-9


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"a": 0.001}, "coefficients"),
        ({"a": 0.0, "d": 0.0}, "coefficients"),
        ({"cap": 50.0}, "cap_mbps"),
        ({"f": 50.0}, "coefficients"),
        ({"b": math.nan}, "coefficients.b"),
    ],
)
def test_unusable_profiles_are_reported(changes, field):
    """A profile that cannot describe a radio names the offending field."""
    base = {"name": "x", "a": A, "b": B, "c": C, "d": 0.0, "e": 0.0, "f": F}
    base.update(changes)
    problems = RadioProfile(**base).problems()
    assert problems and problems[0][0] == field
