"""Measurement CSVs: the synthetic campaign, reading, writing and one-line errors."""

from __future__ import annotations

import numpy as np
import pytest

from skyhaul_opt.capacity.measurements import (
    read_measurements,
    sample_measurements,
    write_measurements,
)
from skyhaul_opt.errors import InputError


def test_sample_follows_the_papers_campaign_and_is_deterministic(profile):
    """40-400 m by 40 m, -100..100 deg by 10 deg, 20 samples per cell; same seed, same data."""
    first = sample_measurements(profile, seed=9)
    assert len(first) == 10 * 21 * 20
    assert sorted(set(first.distance)) == list(range(40, 401, 40))
    assert np.array_equal(first.throughput, sample_measurements(profile, seed=9).throughput)
    assert not np.array_equal(first.throughput, sample_measurements(profile, seed=8).throughput)


def test_sample_noise_grows_with_throughput(profile):
    """The per-cell standard deviation is about 5 % of the cell's mean (heteroscedastic)."""
    data = sample_measurements(profile, seed=2, samples_per_cell=200)
    spreads = []
    for d, a in [(160.0, 0.0), (240.0, 0.0), (360.0, 0.0)]:  # below the cap
        cell = data.throughput[(data.distance == d) & (data.angle_deg == a)]
        spreads.append((cell.mean(), cell.std()))
    assert spreads[0][1] > spreads[1][1] > spreads[2][1]
    for mean, std in spreads:
        assert std / mean == pytest.approx(0.05, abs=0.01)


def test_cells_without_a_link_record_zero(profile):
    """At 400 m and 40 deg the model has no link: every sample is 0."""
    data = sample_measurements(profile, seed=0)
    assert np.all(data.throughput[(data.distance == 400) & (np.abs(data.angle_deg) == 40)] == 0)


def test_csv_round_trip(profile, tmp_path):
    """write then read gives the same samples (throughput to 0.01 Mbps)."""
    data = sample_measurements(profile, seed=3)
    write_measurements(data, tmp_path / "m.csv")
    back = read_measurements(tmp_path / "m.csv")
    assert np.array_equal(back.distance, data.distance)
    assert np.allclose(back.throughput, data.throughput, atol=0.005)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "the file is empty"),
        ("distance_m,throughput_mbps\n1,2\n", "header: missing column angle_deg"),
        ("distance_m,angle_deg,throughput_mbps\n40,0,abc\n", "row 2.throughput_mbps: not a number"),
        (
            "distance_m,angle_deg,throughput_mbps\n40,0,nan\n",
            "row 2.throughput_mbps: must be finite",
        ),
        ("distance_m,angle_deg,throughput_mbps\n-1,0,5\n", "row 2.distance_m: must be >= 0"),
        ("distance_m,angle_deg,throughput_mbps\n40,0\n", "row 2.throughput_mbps: missing value"),
        ("distance_m,angle_deg,throughput_mbps\n", "no measurement rows"),
    ],
)
def test_bad_csv_gives_a_one_line_error(tmp_path, text, message):
    """Problems name the file, the row and column."""
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(InputError, match=message) as caught:
        read_measurements(path)
    assert str(caught.value).startswith("bad.csv: ")
