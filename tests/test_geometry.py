"""Geometry: bearings, serving radios, off-boresight angles, periods, exact degrees."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from skyhaul_opt.geometry import (
    bearing,
    degrees_exact,
    distance,
    on_degree_grid,
    sector_boundaries,
    serving_radio,
    symmetry_period,
    wrap_angle,
)

THREE = np.radians([0.0, 120.0, 240.0])


def test_bearing_and_distance_follow_the_east_north_convention():
    """Bearings are counter-clockwise from east; north is +90 deg."""
    assert bearing([0, 0], [0, 10]) == pytest.approx(math.pi / 2)
    assert bearing([0, 0], [-5, 0]) == pytest.approx(math.pi)
    assert distance([1, 1], [4, 5]) == pytest.approx(5.0)
    pts = np.array([[1.0, 0.0], [0.0, -2.0]])
    assert np.allclose(bearing([0, 0], pts), [0.0, -math.pi / 2])


def test_serving_radio_is_the_closest_boresight_with_a_signed_angle():
    """With 3 radios at 0/120/240 and yaw 10 deg, bearing 140 deg is radio 1 at +10 deg."""
    radio, alpha = serving_radio(math.radians(140), math.radians(10), THREE)
    assert int(radio) == 1
    assert math.degrees(float(alpha)) == pytest.approx(10.0)
    radio, alpha = serving_radio(math.radians(-20), math.radians(10), THREE)
    assert int(radio) == 0
    assert math.degrees(float(alpha)) == pytest.approx(-30.0)


@given(
    bearings=st.lists(st.floats(-10, 10), min_size=1, max_size=8),
    yaw=st.floats(-10, 10),
    count=st.integers(1, 6),
)
@settings(max_examples=200, deadline=None)
def test_equal_spacing_keeps_alpha_within_half_a_sector(bearings, yaw, count):
    """For M equally spaced radios |alpha| <= pi/M, and boresight + alpha is the bearing."""
    offsets = 2 * np.pi * np.arange(count) / count
    radio, alpha = serving_radio(np.array(bearings), yaw, offsets)
    assert np.all(np.abs(alpha) <= np.pi / count + 1e-12)
    recovered = wrap_angle(yaw + offsets[radio] + alpha - np.array(bearings))
    assert np.allclose(recovered, 0.0, atol=1e-9)


def test_explicit_back_to_back_offsets_and_ties_go_to_the_lowest_radio():
    """Offsets [0, 180]: a neighbour exactly abeam is served by radio 0."""
    offsets = np.radians([0.0, 180.0])
    radio, alpha = serving_radio(math.radians(90), 0.0, offsets)
    assert int(radio) == 0 and math.degrees(float(alpha)) == pytest.approx(90.0)
    radio, _ = serving_radio(math.radians(170), 0.0, offsets)
    assert int(radio) == 1


def test_irregular_offsets_pick_the_closest_radio():
    """Offsets [0, 90]: bearing 200 deg is closer to 90 (110 away) than to 0 (160 away)."""
    radio, alpha = serving_radio(math.radians(200), 0.0, np.radians([0.0, 90.0]))
    assert int(radio) == 1 and math.degrees(float(alpha)) == pytest.approx(110.0)


@pytest.mark.parametrize(
    ("offsets_deg", "period_deg"),
    [
        ([0], 360),
        ([0, 180], 180),
        ([0, 120, 240], 120),
        ([0, 90], 360),
        ([30, 150, 270], 120),
        ([0, 90, 180, 270], 90),
        ([0, 10, 180, 190], 180),
    ],
)
def test_symmetry_period(offsets_deg, period_deg):
    """The yaw period is the smallest rotation mapping the layout onto itself."""
    assert math.degrees(symmetry_period(np.radians(offsets_deg))) == pytest.approx(period_deg)


def test_sector_boundaries_are_midpoints_between_boresights():
    """3 equal radios change sectors at 60, 180 and 300 deg; one radio at 180 behind it."""
    assert np.allclose(np.degrees(sector_boundaries(THREE)), [60, 180, 300])
    assert np.allclose(np.degrees(sector_boundaries(np.radians([0.0]))), [180])
    assert np.allclose(np.degrees(sector_boundaries(np.radians([0.0, 90.0]))), [45, 225])


@given(st.floats(-1e4, 1e4, allow_nan=False))
@settings(max_examples=1000)
def test_degrees_exact_round_trips_angles_on_the_degree_grid(angle):
    """radians(degrees_exact(x)) == x for x on the degree grid, which moves x by ~1 ulp."""
    snapped = on_degree_grid(angle)
    assert snapped == pytest.approx(angle, rel=1e-15, abs=1e-300)
    assert math.radians(degrees_exact(snapped)) == snapped
    assert on_degree_grid(snapped) == snapped  # idempotent
    assert degrees_exact(snapped) == pytest.approx(math.degrees(angle), rel=1e-14, abs=1e-300)


# ------------------------------------------------------------------ the tie rule (issue 10.8)

EXACT_TIES = np.radians([120.0, 0.0])  # +60 and -60 deg off the boresight of radio 0 at yaw 60


@pytest.mark.parametrize("yaw_deg", [60.0, 780.0, -300.0, 420.0, 60.0 + 1e-9, 60.0 - 1e-9])
def test_boundary_ties_go_to_the_lowest_radio_whatever_the_turn(yaw_deg):
    """Neighbours exactly +-60 deg off radio 0 of three radios are served by radio 0.

    Yaws equal modulo 360 deg (60, 780, -300, 420) and yaws within the tie tolerance of them
    (1e-9 deg = 1.7e-11 rad) give the same radios: the operands are reduced modulo 2 pi
    first and differences within SECTOR_TIE_TOL_RAD are ties, won by the lower radio index.
    (A bare argmin gave radio 2 for the second neighbour at 780 deg and at 60 + 1e-9 deg.)
    """
    radio, alpha = serving_radio(EXACT_TIES, math.radians(yaw_deg), THREE)
    assert radio.tolist() == [0, 0]
    assert np.abs(alpha) == pytest.approx([math.pi / 3, math.pi / 3], abs=1e-9)


def test_a_clear_difference_beyond_the_tolerance_is_not_a_tie():
    """1e-6 deg past the boundary (1.7e-8 rad, above the 1e-9 rad tolerance) the nearer radio wins.

    The tolerance only absorbs rounding; it never overrides a real difference.
    """
    from skyhaul_opt.geometry import SECTOR_TIE_TOL_RAD

    assert math.radians(1e-6) > 10 * SECTOR_TIE_TOL_RAD
    radio, _ = serving_radio(EXACT_TIES, math.radians(60.0 + 1e-6), THREE)
    assert radio.tolist() == [0, 2]
    radio, _ = serving_radio(EXACT_TIES, math.radians(60.0 - 1e-6), THREE)
    assert radio.tolist() == [1, 0]


@settings(max_examples=200, deadline=None)
@given(
    st.floats(-math.pi, math.pi),
    st.floats(-1e4, 1e4),
    st.integers(-20, 20),
    st.integers(1, 5),
)
def test_yaws_a_whole_number_of_turns_apart_pick_the_same_radio(beta, yaw, turns, count):
    """yaw and yaw + 2 pi k give the same radio and (to rounding) the same angle."""
    offsets = np.radians(np.arange(count) * 360.0 / count)
    r1, a1 = serving_radio(beta, yaw, offsets)
    r2, a2 = serving_radio(beta, yaw + turns * 2 * math.pi, offsets)
    if abs(abs(float(a1)) - math.pi / count) > 1e-9:  # off a boundary: same radio
        assert int(r1) == int(r2)
    assert abs(float(a1)) == pytest.approx(abs(float(a2)), abs=1e-9)


def test_sector_clearance_is_the_distance_to_the_nearest_boundary():
    """Half the gap between the two nearest boresights: 0 on a boundary, pi/M on a boresight."""
    from skyhaul_opt.geometry import sector_clearance

    clear = sector_clearance(np.radians([120.0, 60.0, 100.0]), math.radians(60.0), THREE)
    assert clear == pytest.approx(np.radians([0.0, 60.0, 20.0]), abs=1e-12)
    assert float(sector_clearance(math.radians(170.0), 0.0, [0.0])) == pytest.approx(
        math.radians(10.0)
    )
