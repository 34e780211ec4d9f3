"""Zig-zag relay chains: every relay turns the path by the radios' separation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skyhaul_opt.geometry import serving_radio
from skyhaul_opt.heuristics.zigzag import (
    best_separation,
    chain_points,
    chain_yaw,
    half_turn,
    hop_length,
    hops_for_length,
)
from skyhaul_opt.instance import RadioLayout


def _segments(points, start, end):
    nodes = np.vstack([start, points, end])
    return np.diff(nodes, axis=0)


@pytest.mark.parametrize("radios", [2, 3, 4, 5])
@pytest.mark.parametrize("hops", [2, 3, 4, 5, 6])
def test_chains_reach_the_end_with_equal_hops_and_exact_turns(radios, hops):
    """Equal segment lengths, the last relay connects to the end, every turn is 2 delta."""
    layout = RadioLayout.equally_spaced(radios)
    delta = half_turn(layout)
    start, end = np.zeros(2), np.array([420.0, -130.0])
    points = chain_points(start, end, hops, delta, side=-1)
    segments = _segments(points, start, end)
    lengths = np.hypot(*segments.T)
    assert np.allclose(lengths, hop_length(math.hypot(*end), hops, delta))
    headings = np.arctan2(segments[:, 1], segments[:, 0])
    turns = np.abs(np.angle(np.exp(1j * np.diff(headings))))
    assert np.allclose(turns, 2 * delta, atol=1e-9)


def test_three_radios_turn_by_60_degrees_and_two_go_straight():
    """delta is 30 deg for 120 deg radios, 0 with opposite radios, 18 deg for five."""
    assert math.degrees(half_turn(RadioLayout.equally_spaced(3))) == pytest.approx(30)
    assert half_turn(RadioLayout.equally_spaced(2)) == 0
    assert half_turn(RadioLayout.equally_spaced(4)) == pytest.approx(0)
    assert math.degrees(half_turn(RadioLayout.equally_spaced(5))) == pytest.approx(18)
    with pytest.raises(ValueError, match="at least two radios"):
        best_separation(RadioLayout.equally_spaced(1))


def test_relays_of_a_zig_zag_chain_have_both_links_on_boresight():
    """chain_yaw puts the in- and out-links of every relay on radio boresights."""
    layout = RadioLayout.equally_spaced(3)
    delta = half_turn(layout)
    start, end = np.zeros(2), np.array([0.0, 700.0])
    points = chain_points(start, end, 4, delta)
    nodes = np.vstack([start, points, end])
    for k in range(1, len(nodes) - 1):
        b_in = math.atan2(*(nodes[k - 1] - nodes[k])[::-1])
        b_out = math.atan2(*(nodes[k + 1] - nodes[k])[::-1])
        yaw = chain_yaw(layout, b_in, b_out)
        _, alpha = serving_radio(np.array([b_in, b_out]), yaw, layout.offsets_array)
        assert np.allclose(alpha, 0.0, atol=1e-9)


def test_hops_for_length_is_the_fewest_hops_that_fit():
    """The count is minimal: one hop fewer would exceed the longest hop."""
    for delta in (0.0, math.radians(30)):
        for distance in (150.0, 399.0, 401.0, 900.0, 1234.5):
            for longest in (120.0, 313.7, 400.0):
                n = hops_for_length(distance, longest, delta)
                assert hop_length(distance, n, delta) <= longest * (1 + 1e-12)
                if n > 1:
                    assert hop_length(distance, n - 1, delta) > longest
