"""Explicit tolerances of the verifier (in the spirit of python-mip's solution checker)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Tolerances:
    """How much numerical slack the verifier grants.

    Parameters
    ----------
    lambda_abs
        A configuration meets its target when ``lambda >= target - lambda_abs``.
    utilization_abs
        A radio is overloaded when ``utilization * target > 1 + utilization_abs``.
    fraction_abs
        The path fractions of a split session must sum to 1 within this.
    position_m
        Application UAVs must sit within this distance (m) of their instance positions, and
        the GS within it of the origin. 1e-5 m: ten times the 1e-6 m position perturbations
        that reported configurations must withstand (docs/design-notes.md, "Decisions at the
        edges"), so that a GS moved by 1e-6 m is still at the origin rather than on the edge
        of this tolerance.
    saturation_abs
        In progressive filling, a radio is saturated when its slack is below this.
    """

    lambda_abs: float = 1e-6
    utilization_abs: float = 1e-6
    fraction_abs: float = 1e-9
    position_m: float = 1e-5
    saturation_abs: float = 1e-9


DEFAULT_TOLERANCES = Tolerances()
