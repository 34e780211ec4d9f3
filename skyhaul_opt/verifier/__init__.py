"""The independent verifier: every configuration a solver returns passes through it."""

from skyhaul_opt.verifier.report import (
    LinkReport,
    RadioReport,
    SessionReport,
    VerificationReport,
)
from skyhaul_opt.verifier.tolerances import DEFAULT_TOLERANCES, Tolerances
from skyhaul_opt.verifier.verify import verify

__all__ = [
    "DEFAULT_TOLERANCES",
    "LinkReport",
    "RadioReport",
    "SessionReport",
    "Tolerances",
    "VerificationReport",
    "verify",
]
