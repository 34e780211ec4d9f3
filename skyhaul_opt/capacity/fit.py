"""Fit a capacity profile to measurements by weighted least squares.

The paper fits ``C = a D^2 + b dphi^2 + c dphi D + d D + e dphi + f`` with "a weighted
least-square regression approach that accounts for heteroscedasticity of the throughput".
We do the same by feasible generalized least squares:

1. ordinary least squares on the connected samples (throughput > 0 and below the cap, which
   censors them) gives fitted values ``y_hat``; samples predicted within two standard
   deviations of the cap are then left out too, since the cap truncates their distribution;
2. the variance is modelled as ``Var = s^2 y_hat^p``: ``p`` is the slope of
   ``log(residual^2)`` against ``log(y_hat)`` (``p = 2`` for noise proportional to
   throughput, ``p = 0`` for constant noise);
3. weighted least squares with weights ``y_hat^-p``; steps 2-3 repeat until the coefficients
   settle.

``dphi`` enters as ``|angle|``: the model is symmetric in the sign of the angle.

References
----------
J. Wooldridge, *Introductory Econometrics*, section 8.4 (feasible GLS for heteroskedasticity).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from skyhaul_opt.capacity.measurements import Measurements
from skyhaul_opt.capacity.profile import MAX_CAP_MBPS, RadioProfile
from skyhaul_opt.errors import InputError

COEFFICIENTS = ("a", "b", "c", "d", "e", "f")
MIN_ROWS = 12


@dataclass(frozen=True)
class FitResult:
    """A fitted profile with the fit's statistics.

    Attributes
    ----------
    profile
        The fitted profile.
    r2_weighted, r2
        Coefficient of determination with and without the weights.
    residual_std
        Standard deviation of the residuals (Mbps).
    relative_residual_std
        Standard deviation of ``residual / fitted``.
    variance_power
        ``p`` of the variance model ``Var ~ y_hat^p``.
    rows_used
        Samples in the fit.
    rows_without_link
        Samples with zero throughput (no connectivity), left out.
    rows_censored
        Samples at the cap, or predicted so close to it that it truncates their
        distribution, left out.
    iterations
        Re-weighting rounds.
    """

    profile: RadioProfile
    r2_weighted: float
    r2: float
    residual_std: float
    relative_residual_std: float
    variance_power: float
    rows_used: int
    rows_without_link: int
    rows_censored: int
    iterations: int

    def statistics(self) -> dict[str, float | int | str]:
        """The statistics as a JSON-ready dict (recorded in the profile file)."""
        return {
            "method": "feasible GLS, variance ~ fitted^p",
            "r2_weighted": self.r2_weighted,
            "r2": self.r2,
            "residual_std_mbps": self.residual_std,
            "relative_residual_std": self.relative_residual_std,
            "variance_power": self.variance_power,
            "rows_used": self.rows_used,
            "rows_without_link": self.rows_without_link,
            "rows_censored": self.rows_censored,
            "iterations": self.iterations,
        }


def _check_limits(threshold: float, cap: float) -> None:
    if not (math.isfinite(threshold) and 0.0 < threshold < MAX_CAP_MBPS):
        problem = f"must be > 0 and < {MAX_CAP_MBPS:g}, got {threshold}"
        raise InputError("<argument>", "threshold", problem)
    if not (math.isfinite(cap) and threshold < cap <= MAX_CAP_MBPS):
        problem = f"must be above the threshold ({threshold:g}) and <= {MAX_CAP_MBPS:g}, got {cap}"
        raise InputError("<argument>", "cap", problem)


def design_matrix(distance: np.ndarray, angle_deg: np.ndarray) -> np.ndarray:
    """Columns ``D^2, u^2, u D, D, u, 1`` with ``u = |angle|`` (the order of ``a..f``)."""
    u = np.abs(angle_deg)
    return np.column_stack([distance**2, u**2, u * distance, distance, u, np.ones_like(distance)])


def _variance_slope(fitted: np.ndarray, residual: np.ndarray) -> float:
    """Slope of ``log(residual^2)`` against ``log(fitted)``: how the noise grows with the mean.

    When the fitted values hardly vary the regression is poorly conditioned; its slope is then
    clipped like any other (to ``[0, 4]``) and only sets the weights, so numpy's RankWarning
    says nothing the user can act on and is not shown.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", np.exceptions.RankWarning)
        with np.errstate(divide="ignore", invalid="ignore"):
            slope = np.polyfit(np.log(fitted), np.log(residual**2), 1)[0]
    return float(slope) if np.isfinite(slope) else 0.0


def fit_profile(
    data: Measurements,
    name: str = "fitted",
    threshold: float = 100.0,
    cap: float = 1000.0,
    max_iterations: int = 20,
    source: str = "<measurements>",
) -> FitResult:
    """Fit the capacity model to measurements.

    Parameters
    ----------
    data
        The samples.
    name
        Name of the fitted profile.
    threshold, cap
        Threshold and cap (Mbps) of the fitted profile; samples at the cap are censored and
        left out.
    max_iterations
        Upper bound on re-weighting rounds.
    source
        Name used in error messages.

    Returns
    -------
    FitResult
        The profile and the statistics of the fit.

    Raises
    ------
    InputError
        When ``threshold`` or ``cap`` is out of range (``0 < threshold < cap <=
        MAX_CAP_MBPS``; source ``"<argument>"``), with too few connected samples, when the
        samples cannot determine the six coefficients, or when the fitted profile would be
        unusable (:meth:`RadioProfile.problems`, e.g. no aligned distance reaches the
        threshold). Nothing is returned, so nothing can be written.
    """
    _check_limits(threshold, cap)
    keep = (data.throughput > 0) & (data.throughput < cap)
    used = int(keep.sum())
    if used < MIN_ROWS:
        raise InputError(source, "", f"only {used} connected samples, need at least {MIN_ROWS}")
    x = design_matrix(data.distance[keep], data.angle_deg[keep])
    y = data.throughput[keep]
    if np.linalg.matrix_rank(x) < x.shape[1]:
        problem = "the samples do not determine the model (need several distances and angles)"
        raise InputError(source, "", problem)

    beta = np.linalg.lstsq(x, y, rcond=None)[0]
    power = 0.0
    weights = np.ones_like(y)
    inside = np.ones_like(y, dtype=bool)
    iterations = 0
    for iterations in range(1, max_iterations + 1):  # noqa: B007 - used after the loop
        fitted = np.maximum(x @ beta, 1e-6 * np.max(y))
        residual = y - fitted
        usable = inside & (np.abs(residual) > 0)
        slope = _variance_slope(fitted[usable], residual[usable])
        power = float(np.clip(slope, 0.0, 4.0))
        weights = fitted**-power
        # Samples whose distribution the cap truncates are biased low: leave out those
        # predicted within two standard deviations of the cap.
        spread = np.sqrt(np.mean(weights[usable] * residual[usable] ** 2) * fitted**power)
        inside = fitted + 2.0 * spread < cap
        if inside.sum() < MIN_ROWS:
            inside[:] = True
        root = np.sqrt(weights * inside)
        new_beta = np.linalg.lstsq(x * root[:, None], y * root, rcond=None)[0]
        settled = np.allclose(new_beta, beta, rtol=1e-10, atol=1e-12)
        beta = new_beta
        if settled:
            break
    weights = weights[inside]
    x, y = x[inside], y[inside]
    used = int(inside.sum())

    fitted = x @ beta
    residual = y - fitted
    # samples that hardly vary give 0 / 0 here: reported below as a degenerate fit
    with np.errstate(divide="ignore", invalid="ignore"):
        mean_w = np.sum(weights * y) / np.sum(weights)
        r2_weighted = 1.0 - np.sum(weights * residual**2) / np.sum(weights * (y - mean_w) ** 2)
        r2 = 1.0 - np.sum(residual**2) / np.sum((y - y.mean()) ** 2)
    relative = residual / np.maximum(np.abs(fitted), 1e-9)
    a, b, c, d, e, f = (float(v) for v in beta)  # the six columns of the design matrix
    profile = RadioProfile(
        name,
        a,
        b,
        c,
        d,
        e,
        f,
        threshold=threshold,
        cap=cap,
        description=f"fitted by skyhaul capacity fit to {used} samples from {source}",
    )
    problems = profile.problems()
    if problems:
        key, problem = problems[0]
        raise InputError(source, "", f"the fitted profile is unusable: {key}: {problem}")
    if not all(math.isfinite(v) for v in (r2_weighted, r2, power)):
        problem = "the fit is degenerate (the connected samples hardly vary)"
        raise InputError(source, "", problem)
    return FitResult(
        profile=profile,
        r2_weighted=float(r2_weighted),
        r2=float(r2),
        residual_std=float(np.std(residual)),
        relative_residual_std=float(np.std(relative)),
        variance_power=power,
        rows_used=used,
        rows_without_link=int(np.sum(data.throughput <= 0)),
        rows_censored=int(np.sum(data.throughput > 0)) - used,
        iterations=iterations,
    )
