"""The solvers that ``skyhaul solve --method`` can run.

Each method maps an :class:`~skyhaul_opt.instance.Instance` (and method options) to a
:class:`~skyhaul_opt.configuration.SolverOutput`. Its *objective* decides which target the
verifier checks by default: ``min-relays`` methods must reach ``--target-lambda`` (default
1); ``max-lambda`` methods (a fixed relay budget) only need a valid, connected configuration
(target 0) unless a target is given.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

from skyhaul_opt.configuration.model import SolverOutput
from skyhaul_opt.heuristics.min_drone import solve_min_drone

Objective = Literal["min-relays", "max-lambda"]


@dataclass(frozen=True)
class Method:
    """A registered solver.

    Parameters
    ----------
    name
        The ``--method`` name.
    summary
        One line for ``--help``.
    objective
        ``"min-relays"`` or ``"max-lambda"``.
    run
        ``run(instance, **options) -> SolverOutput``.
    """

    name: str
    summary: str
    objective: Objective
    run: Callable[..., SolverOutput]

    @property
    def default_target(self) -> float:
        """The target lambda the verifier checks when none is given."""
        return 1.0 if self.objective == "min-relays" else 0.0


METHODS: dict[str, Method] = {
    m.name: m
    for m in (
        Method(
            "min-drone",
            "no relays; the GS yaw that maximizes lambda (the paper's field baseline)",
            "max-lambda",
            solve_min_drone,
        ),
    )
}

DEFAULT_METHOD = "min-drone"


def get_method(name: str) -> Method:
    """The registered method called ``name``.

    Raises
    ------
    KeyError
        When no method has that name.
    """
    return METHODS[name]
