"""Link measurements: the CSV format, reading and writing, and a synthetic sample.

A measurement CSV has a header and one row per throughput sample::

    distance_m,angle_deg,throughput_mbps
    40,-100,0
    40,-90,312.5

``angle_deg`` is the off-boresight angle of the rotated end (the other end aligned), as in
the paper's campaign; a throughput of 0 records no connectivity.
"""

from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from skyhaul_opt.capacity.profile import RadioProfile
from skyhaul_opt.errors import InputError
from skyhaul_opt.fileio import atomic_write_text

COLUMNS = ("distance_m", "angle_deg", "throughput_mbps")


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
    source = Path(path).name
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(source, "", "no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(source, "", f"cannot read: {exc}") from None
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
                raise InputError(source, where, f"not a number: {row[index]!r}") from None
            if not math.isfinite(value):
                raise InputError(source, where, f"must be finite, got {row[index]}")
            values.append(value)
        if values[0] < 0:
            raise InputError(source, f"row {number}.distance_m", f"must be >= 0, got {values[0]}")
        if values[2] < 0:
            problem = f"must be >= 0, got {values[2]}"
            raise InputError(source, f"row {number}.throughput_mbps", problem)
        rows.append(values)
    if not rows:
        raise InputError(source, "", "no measurement rows")
    data = np.array(rows, dtype=float)
    return Measurements(data[:, 0], data[:, 1], data[:, 2])


def write_measurements(measurements: Measurements, path: str | os.PathLike[str]) -> None:
    """Write a measurement CSV atomically."""
    lines = [",".join(COLUMNS)]
    for d, a, t in zip(
        measurements.distance, measurements.angle_deg, measurements.throughput, strict=True
    ):
        lines.append(f"{d:g},{a:g},{t:.2f}")
    atomic_write_text(path, "\n".join(lines) + "\n")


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
        Seed of the random generator; the output is a deterministic function of it.
    noise
        Relative standard deviation of a sample.
    samples_per_cell
        Samples per (distance, angle) cell.
    distances, angles_deg
        Override the measurement grid.

    Returns
    -------
    Measurements
        The samples, grid order.
    """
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
