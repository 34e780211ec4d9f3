"""Capacity inputs out of their sane ranges: one-line errors from the readers, fit and sample."""

from __future__ import annotations

import copy
import json
import math

import pytest

from skyhaul_opt.capacity import RadioProfile, read_profile
from skyhaul_opt.capacity.fit import fit_profile
from skyhaul_opt.capacity.measurements import read_measurements, sample_measurements
from skyhaul_opt.capacity.profile import MAX_CAP_MBPS, MAX_COEFFICIENT, MAX_RANGE_M
from skyhaul_opt.errors import InputError

HEADER = "distance_m,angle_deg,throughput_mbps\n"
PAPER = {
    "name": "p",
    "description": "",
    "coefficients": {
        "a": -0.005681818181818182,
        "b": -0.057692307692307696,
        "c": -0.07867132867132867,
        "d": 0.0,
        "e": 0.0,
        "f": 1009.0909090909091,
    },
    "threshold_mbps": 100.0,
    "cap_mbps": 1000.0,
}


def profile_error(tmp_path, changes: dict, text: str | None = None) -> str:
    """Write the paper profile with ``changes`` (or ``text``), read it, return the one line."""
    document = copy.deepcopy(PAPER)
    for key, value in changes.items():
        if key in document["coefficients"]:
            document["coefficients"][key] = value
        else:
            document[key] = value
    path = tmp_path / "radio.json"
    path.write_text(text if text is not None else json.dumps(document))
    with pytest.raises(InputError) as caught:
        read_profile(path)
    message = str(caught.value)
    assert "\n" not in message and message.startswith("radio.json: ")
    return message


def test_the_paper_profile_is_within_every_range(tmp_path):
    """The reference profile reads back (the ranges do not refuse real radios)."""
    path = tmp_path / "radio.json"
    path.write_text(json.dumps(PAPER))
    assert read_profile(path).max_range(100.0) == pytest.approx(400.0, rel=1e-6)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"a": -2 * MAX_COEFFICIENT}, "coefficients.a: must lie in [-1e+06, 1e+06]"),
        ({"f": 1e300}, "coefficients.f: must lie in [-1e+06, 1e+06]"),
        ({"cap_mbps": 10 * MAX_CAP_MBPS}, f"cap_mbps: must be <= {MAX_CAP_MBPS:g}"),
        ({"threshold_mbps": 0.0}, "threshold_mbps: must be > 0"),
        ({"threshold_mbps": 1000.0}, "cap_mbps: must be above threshold_mbps (1000)"),
        # the aligned capacity never exceeds 1009: a threshold of 1500 leaves no link at all
        ({"threshold_mbps": 1500.0, "cap_mbps": 2000.0}, "no aligned distance reaches"),
        # exactly the threshold at D = 0 and less beyond: a range of 0 m is no range
        ({"f": 100.0}, "no aligned distance reaches the threshold"),
        # a tiny curvature gives links of millions of km
        ({"a": -1e-12}, f"more than {MAX_RANGE_M:g} m"),
    ],
)
def test_profiles_outside_the_sane_ranges_are_refused(tmp_path, changes, message):
    """Each field's range is checked with one line naming the field.

    The old code accepted all but the threshold and cap ones.
    """
    assert message in profile_error(tmp_path, changes)


def test_an_overflowing_coefficient_is_refused_as_not_finite(tmp_path):
    """1e400 reads as infinity and the typed layer refuses it, naming the field."""
    text = json.dumps(PAPER).replace("1009.0909090909091", "1e400")
    assert "coefficients.f: must be a finite number" in profile_error(tmp_path, {}, text)


def test_a_non_finite_fit_statistic_is_refused(tmp_path):
    """The fit record holds numbers and strings; NaN in it is refused (the old code took any)."""
    message = profile_error(tmp_path, {"fit": {"r2": math.nan}})
    assert message == "radio.json: fit: r2 must be a finite number, got NaN"


def test_a_profile_path_that_is_a_directory_is_named_as_one(tmp_path):
    """read_profile(DIR) -> 'is a directory, not a file'."""
    (tmp_path / "radio.json").mkdir()
    with pytest.raises(InputError, match=r"^radio.json: is a directory, not a file$"):
        read_profile(tmp_path / "radio.json")


def test_a_csv_with_a_byte_order_mark_is_read(tmp_path):
    """A spreadsheet's UTF-8 BOM before the header (the old code: 'missing column distance_m')."""
    path = tmp_path / "m.csv"
    path.write_bytes(b"\xef\xbb\xbf" + (HEADER + "40,0,500\n").encode())
    data = read_measurements(path)
    assert len(data) == 1 and data.distance[0] == 40.0


@pytest.mark.parametrize(
    ("row", "message"),
    [
        ("40,0,inf", "row 2.throughput_mbps: must be finite, got inf"),
        ("40,0,-1", "row 2.throughput_mbps: must be >= 0, got -1"),
        ("40,0,1e9", f"row 2.throughput_mbps: must be <= {MAX_CAP_MBPS:g}, got 1e9"),
        ("1e308,0,5", f"row 2.distance_m: must be <= {MAX_RANGE_M:g}, got 1e308"),
        ("40,-200,5", "row 2.angle_deg: must be >= -180, got -200"),
        ("40,nan,5", "row 2.angle_deg: must be finite, got nan"),
        (
            "40,0," + "9" * 400,
            "row 2.throughput_mbps: must be finite, got 999999999999999999999...",
        ),
    ],
)
def test_csv_values_outside_their_ranges_name_row_and_column(tmp_path, row, message):
    """Every value must be finite and in its column's range; the message names row and column."""
    path = tmp_path / "m.csv"
    path.write_text(HEADER + row + "\n")
    with pytest.raises(InputError) as caught:
        read_measurements(path)
    assert str(caught.value) == f"m.csv: {message}"


def test_a_csv_with_a_nul_byte_is_one_line(tmp_path):
    """The csv module's own errors (a NUL byte) become one line, not a traceback."""
    path = tmp_path / "m.csv"
    path.write_bytes(HEADER.encode() + b"40,0,\x005\n")
    with pytest.raises(InputError, match=r"^m.csv: "):
        read_measurements(path)


def test_a_measurement_path_that_is_a_directory_is_named_as_one(tmp_path):
    """read_measurements(DIR) -> 'is a directory, not a file'."""
    with pytest.raises(InputError, match=r"is a directory, not a file$"):
        read_measurements(tmp_path)


@pytest.mark.parametrize(
    ("threshold", "cap", "field"),
    [
        (0.0, 1000.0, "threshold"),
        (-5.0, 1000.0, "threshold"),
        (math.nan, 1000.0, "threshold"),
        (100.0, 100.0, "cap"),
        (100.0, 1e9, "cap"),
    ],
)
def test_fit_refuses_a_threshold_or_cap_out_of_range(profile, threshold, cap, field):
    """fit_profile checks its limits before fitting (--threshold 0 wrote a useless profile)."""
    data = sample_measurements(profile, seed=0)
    with pytest.raises(InputError, match=rf"^<argument>: {field}: must be"):
        fit_profile(data, threshold=threshold, cap=cap)


def test_fit_refuses_a_profile_no_link_could_use(profile):
    """A threshold above every fitted capacity: refused, instead of returning a dead profile."""
    data = sample_measurements(profile, seed=0)
    with pytest.raises(
        InputError, match="the fitted profile is unusable: coefficients: no aligned"
    ):
        fit_profile(data, threshold=1500.0, cap=2000.0, source="m.csv")


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"noise": math.nan}, "noise"),
        ({"noise": -0.1}, "noise"),
        ({"noise": 1.0}, "noise"),
        ({"seed": -1}, "seed"),
        ({"samples_per_cell": 0}, "samples_per_cell"),
        ({"samples_per_cell": 10**6}, "samples_per_cell"),
    ],
)
def test_sample_refuses_parameters_out_of_range(profile, changes, field):
    """NaN noise wrote NaN rows and a negative seed or count was a numpy traceback."""
    with pytest.raises(InputError, match=rf"^<argument>: {field}: must"):
        sample_measurements(profile, **changes)


def test_a_radio_profile_with_huge_coefficients_reports_them(profile):
    """RadioProfile.problems names the coefficient by its file path."""
    wild = RadioProfile("w", a=-1e7, b=0.0, c=0.0, d=0.0, e=0.0, f=500.0)
    assert wild.problems()[0][0] == "coefficients.a"
