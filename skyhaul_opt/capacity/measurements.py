"""Link measurements: the CSV format, reading and writing, and a synthetic sample.

A measurement CSV has a header and one row per throughput sample::

    distance_m,angle_deg,throughput_mbps
    40,-100,0
    40,-90,312.5

``angle_deg`` is the off-boresight angle of the rotated end (the other end aligned), as in
the paper's campaign; a throughput of 0 records no connectivity. The file is UTF-8 (a
byte-order mark, as spreadsheets write, is accepted) and at most 64 MiB; every value must be
finite and in its sane range (:data:`RANGES`).
"""

from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from skyhaul_opt.capacity.profile import MAX_CAP_MBPS, MAX_RANGE_M, RadioProfile
from skyhaul_opt.errors import InputError
from skyhaul_opt.fileio import decode_utf8, read_limited_bytes
from skyhaul_opt.safe_output import atomic_write_text
from skyhaul_opt.validation import show_text

COLUMNS = ("distance_m", "angle_deg", "throughput_mbps")
RANGES = {
    "distance_m": (0.0, MAX_RANGE_M),
    "angle_deg": (-180.0, 180.0),
    "throughput_mbps": (0.0, MAX_CAP_MBPS),
}
"""Inclusive range of each column."""
MAX_NOISE = 1.0
"""Relative noise of synthetic samples is below this (at 1 a sample's spread is its value)."""
MAX_SAMPLES_PER_CELL = 1000
"""Most synthetic samples per cell (231 cells: at most 231,000 rows, about 4 MB)."""


@dataclass(frozen=True)
class Measurements:
    """Throughput samples: arrays of equal length."""

    distance: np.ndarray
    angle_deg: np.ndarray
    throughput: np.ndarray

    def __len__(self) -> int:
        return len(self.distance)


def read_measurements(path: str | os.PathLike[str]) -> Measurements:
    """Read a measurement CSV.

    Raises
    ------
    InputError
        Naming the file, the row and column, and the problem.
    """
    source = Path(path).name or str(path)
    text = decode_utf8(read_limited_bytes(path), source)
    try:
        return _parse(text, source)
    except csv.Error as exc:  # a NUL byte, a field over the csv module's size limit, ...
        raise InputError(source, "", f"not a valid CSV file: {exc}") from None


def _parse(text: str, source: str) -> Measurements:
    reader = csv.reader(io.StringIO(text))
    header = next(reader, None)
    if header is None:
        raise InputError(source, "", "the file is empty, expected a header " + ",".join(COLUMNS))
    header = [h.strip() for h in header]
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        raise InputError(source, "header", f"missing column {missing[0]}")
    columns = [header.index(c) for c in COLUMNS]
    rows = []
    for number, row in enumerate(reader, start=2):
        if not any(cell.strip() for cell in row):
            continue
        values = []
        for name, index in zip(COLUMNS, columns, strict=True):
            where = f"row {number}.{name}"
            if index >= len(row):
                raise InputError(source, where, "missing value")
            try:
                value = float(row[index])
            except ValueError:
                raise InputError(
                    source, where, f"not a number: {show_text(row[index].strip())!r}"
                ) from None
            if not math.isfinite(value):
                raise InputError(
                    source, where, f"must be finite, got {show_text(row[index].strip())}"
                )
            low, high = RANGES[name]
            if value < low:
                raise InputError(
                    source, where, f"must be >= {low:g}, got {show_text(row[index].strip())}"
                )
            if value > high:
                raise InputError(
                    source, where, f"must be <= {high:g}, got {show_text(row[index].strip())}"
                )
            values.append(value)
        rows.append(values)
    if not rows:
        raise InputError(source, "", "no measurement rows")
    data = np.array(rows, dtype=float)
    return Measurements(data[:, 0], data[:, 1], data[:, 2])


def write_measurements(
    measurements: Measurements,
    path: str | os.PathLike[str],
    *,
    option: str = "",
    allow_stdout: bool = False,
) -> None:
    """Write a measurement CSV atomically.

    ``path``, ``option`` (the command-line option that named it, for messages) and
    ``allow_stdout`` (whether ``"-"`` means standard output) are those of
    :func:`skyhaul_opt.safe_output.atomic_write_text`.
    """
    lines = [",".join(COLUMNS)]
    for d, a, t in zip(
        measurements.distance, measurements.angle_deg, measurements.throughput, strict=True
    ):
        lines.append(f"{d:g},{a:g},{t:.2f}")
    atomic_write_text(path, "\n".join(lines) + "\n", option=option, allow_stdout=allow_stdout)


def sample_measurements(
    profile: RadioProfile,
    seed: int = 0,
    noise: float = 0.05,
    samples_per_cell: int = 20,
    distances: np.ndarray | None = None,
    angles_deg: np.ndarray | None = None,
) -> Measurements:
    """A synthetic campaign in the paper's pattern, with noise that grows with throughput.

    Distances run from 40 to 400 m in 40 m steps and the rotated end from -100 to +100 deg in
    10 deg steps (the paper's section "60GHz Link Measurement Study"); each cell gets
    ``samples_per_cell`` samples ``C * (1 + noise * N(0, 1))``, so the standard deviation is
    proportional to the throughput (heteroscedastic, as the paper observed), capped at the
    profile's cap. Cells where the model gives no link record 0.

    Parameters
    ----------
    profile
        The model the samples come from.
    seed
        Seed of the random generator (>= 0); the output is a deterministic function of it.
    noise
        Relative standard deviation of a sample, in ``[0, MAX_NOISE)``.
    samples_per_cell
        Samples per (distance, angle) cell, from 1 to :data:`MAX_SAMPLES_PER_CELL`.
    distances, angles_deg
        Override the measurement grid.

    Returns
    -------
    Measurements
        The samples, grid order.

    Raises
    ------
    InputError
        When ``seed``, ``noise`` or ``samples_per_cell`` is out of range (source
        ``"<argument>"``, the parameter as path).
    """
    if not (isinstance(seed, int) and seed >= 0):
        raise InputError("<argument>", "seed", f"must be an integer >= 0, got {seed!r}")
    if not (math.isfinite(noise) and 0.0 <= noise < MAX_NOISE):
        raise InputError("<argument>", "noise", f"must lie in [0, {MAX_NOISE:g}), got {noise}")
    if not 1 <= samples_per_cell <= MAX_SAMPLES_PER_CELL:
        problem = f"must lie in [1, {MAX_SAMPLES_PER_CELL}], got {samples_per_cell}"
        raise InputError("<argument>", "samples_per_cell", problem)
    rng = np.random.default_rng(seed)
    distances = np.arange(40.0, 401.0, 40.0) if distances is None else np.asarray(distances)
    angles_deg = np.arange(-100.0, 101.0, 10.0) if angles_deg is None else np.asarray(angles_deg)
    dist, angle = np.meshgrid(distances, angles_deg, indexing="ij")
    dist = np.repeat(dist.ravel(), samples_per_cell)
    angle = np.repeat(angle.ravel(), samples_per_cell)
    truth = profile.capacity(dist, np.radians(angle), 0.0)
    noisy = truth * (1.0 + noise * rng.standard_normal(truth.shape))
    throughput = np.where(truth > 0, np.clip(noisy, 0.0, profile.cap), 0.0)
    return Measurements(dist, angle, throughput)
