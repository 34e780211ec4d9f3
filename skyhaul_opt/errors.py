"""Exceptions that carry a one-line, user-facing message.

The command line turns every :class:`SkyhaulError` into one line on stderr and a non-zero exit
code, never a traceback. Anything else that escapes is a bug and keeps its traceback.
"""

from __future__ import annotations

from typing import Any


class SkyhaulError(Exception):
    """Base class of every error the toolkit reports to a user."""

    exit_code = 2


def os_error_reason(exc: OSError) -> str:
    """What went wrong with a file, in the operating system's words (``Permission denied``)."""
    return exc.strerror or str(exc) or type(exc).__name__


class InputError(SkyhaulError):
    """A file or an argument is malformed.

    Parameters
    ----------
    source
        The file name (or ``"<argument>"``) the problem is in.
    path
        The field path inside the file, e.g. ``"applications[2].demand_mbps"``; empty when the
        problem concerns the whole file.
    problem
        What is wrong, e.g. ``"must be > 0, got -5"``.
    """

    exit_code = 2

    def __init__(self, source: str, path: str, problem: str) -> None:
        self.source = source
        self.path = path
        self.problem = problem
        where = f"{source}: {path}" if path else source
        super().__init__(f"{where}: {problem}")

    def __reduce__(self):
        # picklable with its three arguments, so that errors cross a process pool intact
        return (type(self), (self.source, self.path, self.problem))


class InfeasibleInstanceError(SkyhaulError):
    """An instance has a session that no configuration can serve."""

    exit_code = 3


class NoSolutionError(SkyhaulError):
    """A solver finished without a configuration that the verifier accepts."""

    exit_code = 3


class ProvenInfeasibleError(NoSolutionError):
    """A solver proved that no configuration it can build meets the target (MILP: on its grid).

    Exit code 3 like :class:`NoSolutionError`.
    """


class TargetNotMetError(NoSolutionError):
    """A solver reached a lower ``lambda`` than the target: its best configuration comes along.

    Exit code 3 like :class:`NoSolutionError` (the target is not met), but the caller gets the
    best configuration found: ``output`` (a
    :class:`~skyhaul_opt.configuration.model.SolverOutput`) from the solver, and, once
    :func:`skyhaul_opt.solve` has verified it, ``solution`` and ``report``.

    Parameters
    ----------
    message
        The one-line message: the target, the best ``lambda`` reached and the bound on it.
    output
        The solver's best configuration, with its parameters and statistics.
    """

    def __init__(self, message: str, output=None) -> None:
        super().__init__(message)
        self.output = output
        # set by skyhaul_opt.solve: a Solution and a VerificationReport (higher layers)
        self.solution: Any = None
        self.report: Any = None

    def __reduce__(self):
        # picklable across a process pool: the verified parts travel with it
        return (_rebuild_target_not_met, (str(self), self.output, self.solution, self.report))


def _rebuild_target_not_met(message, output, solution, report) -> TargetNotMetError:
    error = TargetNotMetError(message, output)
    error.solution, error.report = solution, report
    return error
