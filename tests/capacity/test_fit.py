"""The capacity fit recovers a known model from noisy, heteroscedastic measurements."""

from __future__ import annotations

import numpy as np
import pytest

from skyhaul_opt.capacity import read_profile, write_profile
from skyhaul_opt.capacity.fit import fit_profile
from skyhaul_opt.capacity.measurements import Measurements, sample_measurements
from skyhaul_opt.errors import InputError


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fit_predicts_within_2_percent_with_5_percent_noise(profile, seed):
    """From a campaign with 5 % noise, the fitted capacity is within 2 % wherever a link exists.

    The grid covers 40-380 m and -80..80 deg with the other end aligned.
    """
    data = sample_measurements(profile, seed=seed, noise=0.05)
    fitted = fit_profile(data).profile
    dist, angle = np.meshgrid(np.linspace(40, 380, 35), np.linspace(-80, 80, 33))
    truth = profile.capacity(dist, np.radians(angle), 0.0)
    exists = truth > 0
    predicted = fitted.raw(dist, angle, 0.0)
    assert np.max(np.abs(predicted[exists] - truth[exists]) / truth[exists]) < 0.02


def test_noise_proportional_to_throughput_is_detected(profile):
    """Multiplicative noise gives a variance power near 2; additive noise near 0."""
    data = sample_measurements(profile, seed=4, noise=0.05)
    assert fit_profile(data).variance_power == pytest.approx(2.0, abs=0.3)
    rng = np.random.default_rng(4)
    truth = profile.capacity(data.distance, np.radians(data.angle_deg), 0.0)
    additive = np.where(truth > 0, truth + rng.normal(0, 15, truth.shape), 0.0)
    flat = Measurements(data.distance, data.angle_deg, np.clip(additive, 0, 999.0))
    assert fit_profile(flat).variance_power < 0.5


def test_weighting_beats_ordinary_least_squares_at_low_throughput(profile):
    """Near the threshold (where noise is small in absolute terms) WLS is closer than OLS."""
    data = sample_measurements(profile, seed=5, noise=0.05)
    weighted = fit_profile(data).profile
    keep = (data.throughput > 0) & (data.throughput < 1000)
    u = np.abs(data.angle_deg[keep])
    d = data.distance[keep]
    x = np.column_stack([d**2, u**2, u * d, d, u, np.ones_like(d)])
    ols = np.linalg.lstsq(x, data.throughput[keep], rcond=None)[0]
    dist, angle = np.meshgrid(np.linspace(300, 390, 10), np.linspace(-10, 10, 5))
    truth = profile.capacity(dist, np.radians(angle), 0.0)
    design = np.stack([dist**2, angle**2, abs(angle) * dist, dist, abs(angle), np.ones_like(dist)])
    ols_error = np.abs(np.tensordot(ols, design, 1) - truth)[truth > 0].mean()
    wls_error = np.abs(weighted.raw(dist, angle, 0.0) - truth)[truth > 0].mean()
    assert wls_error < ols_error


def test_fit_statistics_and_profile_file_round_trip(profile, tmp_path):
    """R^2, residual spread and row counts are reported; the profile file reads back equal."""
    result = fit_profile(sample_measurements(profile, seed=1), name="mine")
    assert 0.98 < result.r2_weighted <= 1 and 0.95 < result.r2 <= 1
    assert result.relative_residual_std == pytest.approx(0.05, abs=0.01)
    assert result.rows_used + result.rows_without_link + result.rows_censored == 4200
    write_profile(result.profile, tmp_path / "mine.json", fit=result.statistics())
    assert read_profile(tmp_path / "mine.json") == result.profile


def test_too_little_data_is_an_input_error():
    """A handful of samples, or samples at one distance, cannot determine six coefficients."""
    few = Measurements(np.array([50.0, 60.0]), np.array([0.0, 5.0]), np.array([900.0, 880.0]))
    with pytest.raises(InputError, match="connected samples"):
        fit_profile(few)
    one_distance = Measurements(np.full(30, 100.0), np.linspace(-30, 30, 30), np.full(30, 700.0))
    with pytest.raises(InputError, match="do not determine"):
        fit_profile(one_distance)
