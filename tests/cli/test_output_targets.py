"""Output targets through the real CLI entry point, in-process: what -o and --plot accept.

Device nodes and FIFOs are private ones under ``tmp_path``, never the machine's ``/dev``.
"""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

import pytest

from skyhaul_opt import safe_output
from skyhaul_opt.cli import main

ROOT = Path(__file__).resolve().parents[2]
EXP1 = ROOT / "instances" / "paper" / "exp1-near.json"
PNG = b"\x89PNG\r\n\x1a\n"


def run(capsys, *args: object) -> tuple[int, str, str]:
    """``skyhaul ARGS`` in-process: exit code, stdout, stderr."""
    try:
        code = main([str(a) for a in args])
    except SystemExit as exc:  # argparse errors
        code = int(exc.code or 0)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def one_line(err: str) -> str:
    """The single stderr line of a refused command (no traceback)."""
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


def entries(folder: Path) -> list[str]:
    """File names in ``folder`` (a failed command must leave them as they were)."""
    return sorted(os.listdir(folder))


@pytest.fixture(scope="module")
def solution(tmp_path_factory) -> Path:
    """A solution of exp1-near to plot."""
    path = tmp_path_factory.mktemp("solution") / "s.json"
    assert main(["solve", str(EXP1), "-o", str(path), "--quiet"]) == 0
    return path


@pytest.fixture(scope="module")
def measurements(tmp_path_factory) -> Path:
    """A synthetic measurement CSV."""
    path = tmp_path_factory.mktemp("measurements") / "m.csv"
    assert main(["capacity", "sample", "-o", str(path), "--seed", "3"]) == 0
    return path


# --- -o to each kind of target, as docs/formats.md "Output files" says -----------------------


def test_sample_to_a_device_node_is_refused_and_the_node_kept(tmp_path, null_device, capsys):
    """-o NODE: exit 2, one line; the node is still a character device (was replaced)."""
    node = null_device(tmp_path / "full")
    code, _, err = run(capsys, "capacity", "sample", "-o", node)
    assert code == 2
    assert one_line(err) == f"--output {node}: is a character device, not a regular file"
    assert stat.S_ISCHR(os.lstat(node).st_mode) and entries(tmp_path) == ["full"]


def test_sample_to_a_fifo_is_refused(tmp_path, capsys):
    """-o FIFO: exit 2, one line, no waiting for a reader."""
    os.mkfifo(tmp_path / "pipe")
    code, _, err = run(capsys, "capacity", "sample", "-o", tmp_path / "pipe")
    assert code == 2 and "named pipe (FIFO)" in one_line(err)


def test_sample_to_a_directory_is_one_line(tmp_path, capsys):
    """-o DIR: exit 2, 'is a directory' (was an IsADirectoryError traceback)."""
    code, _, err = run(capsys, "capacity", "sample", "-o", tmp_path)
    assert code == 2 and one_line(err) == f"--output {tmp_path}: is a directory, not a file"
    assert entries(tmp_path) == []


def test_sample_through_a_symlink_replaces_the_target(tmp_path, capsys):
    """-o LINK: the link stays; the file it points to gets the CSV and keeps its mode."""
    real = tmp_path / "real.csv"
    real.write_text("old\n")
    real.chmod(0o640)
    (tmp_path / "link.csv").symlink_to("real.csv")
    code, out, _ = run(capsys, "capacity", "sample", "-o", tmp_path / "link.csv")
    assert code == 0 and "written to" in out
    assert (tmp_path / "link.csv").is_symlink()
    assert real.read_text().startswith("distance_m,angle_deg,throughput_mbps\n")
    assert stat.S_IMODE(real.stat().st_mode) == 0o640
    assert entries(tmp_path) == ["link.csv", "real.csv"]


def test_sample_creates_files_with_the_umask_mode(tmp_path, capsys):
    """A new output gets 0o666 & ~umask (was always 0600)."""
    previous = os.umask(0o027)
    try:
        code, _, _ = run(capsys, "capacity", "sample", "-o", tmp_path / "m.csv")
    finally:
        os.umask(previous)
    assert code == 0 and stat.S_IMODE((tmp_path / "m.csv").stat().st_mode) == 0o640


def test_sample_into_a_folder_that_refuses_writing_is_one_line(tmp_path, capsys, monkeypatch):
    """A read-only folder as a user meets it: exit 2, one line, nothing written.

    The permission check is mocked (the suite runs as root, whom the folder does not stop);
    tests/test_safe_output.py also drops to nobody for the real thing.
    """
    real_access = os.access
    folder = tmp_path / "ro"
    folder.mkdir()

    def access(path, mode, *args, **kwargs):
        if Path(path) == folder and mode & os.W_OK:
            return False
        return real_access(path, mode, *args, **kwargs)

    monkeypatch.setattr(safe_output.os, "access", access)
    code, _, err = run(capsys, "capacity", "sample", "-o", folder / "m.csv")
    assert code == 2
    assert one_line(err) == (
        f"--output {folder / 'm.csv'}: cannot write in folder {folder}: permission denied"
    )
    assert entries(folder) == []


def test_sample_into_a_missing_folder_is_one_line(tmp_path, capsys):
    """-o missing/m.csv: exit 2, one line naming the folder."""
    code, _, err = run(capsys, "capacity", "sample", "-o", tmp_path / "missing" / "m.csv")
    assert code == 2 and "does not exist" in one_line(err)


def test_sample_to_stdout(capsys):
    """-o -: the CSV on stdout, the report on stderr."""
    code, out, err = run(capsys, "capacity", "sample", "-o", "-", "--samples-per-cell", "1")
    assert code == 0
    assert out.startswith("distance_m,angle_deg,throughput_mbps\n") and len(out.splitlines()) == 211
    assert "written to standard output" in err


# --- capacity options --------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("option", "value", "message"),
    [
        ("--noise", "nan", "argument --noise: must be a finite number"),
        ("--noise", "-0.1", "argument --noise: must be >= 0"),
        ("--noise", "1", "argument --noise: must be < 1"),
        ("--seed", "-1", "argument --seed: must be >= 0"),
        ("--seed", "1" * 30, "argument --seed: must be an integer"),
        ("--samples-per-cell", "0", "argument --samples-per-cell: must be >= 1"),
        ("--samples-per-cell", "-3", "argument --samples-per-cell: must be >= 1"),
        ("--samples-per-cell", "100000", "argument --samples-per-cell: must be <= 1000"),
    ],
)
def test_sample_options_out_of_range_are_one_line(tmp_path, capsys, option, value, message):
    """Exit 2 at parse time, nothing written (NaN noise wrote NaN rows; negatives crashed)."""
    code, _, err = run(capsys, "capacity", "sample", "-o", tmp_path / "m.csv", option, value)
    assert code == 2 and message in one_line(err) and entries(tmp_path) == []


def test_sample_from_a_profile_path_that_is_a_directory(tmp_path, capsys):
    """--profile DIR: 'is a directory', not 'unknown radio profile'."""
    (tmp_path / "radios").mkdir()
    code, _, err = run(
        capsys, "capacity", "sample", "-o", tmp_path / "m.csv", "--profile", tmp_path / "radios"
    )
    assert code == 2 and one_line(err) == "radios: is a directory, not a file"


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--threshold", "0"], "argument --threshold: must be > 0"),
        (["--threshold", "nan"], "argument --threshold: must be a finite number"),
        (["--cap", "1e9"], "argument --cap: must be <= 100000"),
        (["--cap", "50"], "--cap: must be above --threshold (100), got 50"),
        (["--threshold", "1500", "--cap", "2000"], "the fitted profile is unusable"),
        (["--name", "  "], "argument --name: must not be empty or blank"),
    ],
)
def test_fit_refuses_bad_limits_before_writing(tmp_path, capsys, measurements, extra, message):
    """--threshold 0 wrote a profile every instance refuses; now exit 2 and nothing written."""
    code, _, err = run(capsys, "capacity", "fit", measurements, "-o", tmp_path / "p.json", *extra)
    assert code == 2 and message in one_line(err) and entries(tmp_path) == []


@pytest.mark.parametrize(
    ("plot", "message"),
    [
        ("surface", "has no file extension"),
        ("surface.xyz", "unknown image format 'xyz'"),
        ("surface.pgf", "needs a LaTeX installation"),
        ("-", "standard output is not supported here"),
    ],
)
def test_fit_with_a_bad_plot_name_writes_no_profile(tmp_path, capsys, measurements, plot, message):
    """--plot without a usable extension: exit 2 before the fit, no profile left behind.

    The old code wrote the profile, then died in matplotlib.
    """
    target = plot if plot == "-" else tmp_path / plot
    code, _, err = run(
        capsys, "capacity", "fit", measurements, "-o", tmp_path / "p.json", "--plot", target
    )
    assert code == 2 and message in one_line(err) and entries(tmp_path) == []


def test_fit_with_a_plot_into_a_directory_writes_no_profile(tmp_path, capsys, measurements):
    """--plot DIR.png (a folder): exit 2 up front, no profile."""
    (tmp_path / "s.png").mkdir()
    code, _, err = run(
        capsys,
        "capacity",
        "fit",
        measurements,
        "-o",
        tmp_path / "p.json",
        "--plot",
        tmp_path / "s.png",
    )
    assert code == 2 and "is a directory" in one_line(err)
    assert entries(tmp_path) == ["s.png"]


def test_fit_to_stdout_with_a_plot(tmp_path, capsys, measurements):
    """-o -: the profile JSON on stdout, the report on stderr, the SVG written."""
    code, out, err = run(
        capsys, "capacity", "fit", measurements, "-o", "-", "--plot", tmp_path / "s.svg"
    )
    assert code == 0
    assert json.loads(out)["name"] == "fitted" and "R^2" in err
    assert (tmp_path / "s.svg").read_text().lstrip().startswith("<?xml")


def test_fit_writes_profile_and_plot_with_an_explicit_format(tmp_path, capsys, measurements):
    """Profile and plot both written; the temporary's suffix does not matter (PNG by name)."""
    code, _, _ = run(
        capsys,
        "capacity",
        "fit",
        measurements,
        "-o",
        tmp_path / "p.json",
        "--plot",
        tmp_path / "S.PNG",
    )
    assert code == 0 and (tmp_path / "S.PNG").read_bytes()[:8] == PNG
    assert json.loads((tmp_path / "p.json").read_text())["name"] == "p"
    assert entries(tmp_path) == ["S.PNG", "p.json"]


def test_fit_reads_a_csv_with_a_byte_order_mark(tmp_path, capsys, measurements):
    """A spreadsheet's BOM: fitted (was 'missing column distance_m')."""
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbf" + measurements.read_bytes())
    code, out, err = run(capsys, "capacity", "fit", bom, "-o", tmp_path / "p.json")
    assert code == 0, err
    assert "R^2" in out


# --- plot --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("map", "has no file extension"),
        ("map.xyz", "unknown image format 'xyz'"),
        ("map.pgf", "needs a LaTeX installation"),
    ],
)
def test_plot_with_an_unusable_extension_is_one_line(tmp_path, capsys, solution, name, message):
    """Exit 2 before anything is drawn (the temporary's suffix reached matplotlib: traceback)."""
    code, _, err = run(capsys, "plot", EXP1, solution, "-o", tmp_path / name)
    assert code == 2 and message in one_line(err) and entries(tmp_path) == []


def test_plot_to_a_device_node_is_refused(tmp_path, null_device, capsys, solution):
    """plot -o NODE.png: exit 2, the node kept."""
    node = null_device(tmp_path / "null.png")
    code, _, err = run(capsys, "plot", EXP1, solution, "-o", node)
    assert code == 2 and "character device" in one_line(err)
    assert stat.S_ISCHR(os.lstat(node).st_mode)


def test_plot_to_stdout_needs_a_format(tmp_path, capsys, solution):
    """-o - alone: one line; -o - --format png: a PNG on stdout."""
    code, _, err = run(capsys, "plot", EXP1, solution, "-o", "-")
    assert code == 2 and "--format" in one_line(err)


def test_plot_to_stdout_writes_png_bytes(capsysbinary, solution):
    """-o - --format png: the image's bytes are standard output, nothing else is."""
    code = main(["plot", str(EXP1), str(solution), "-o", "-", "--format", "png"])
    assert code == 0 and capsysbinary.readouterr().out[:8] == PNG


def test_plot_format_overrides_the_suffix(tmp_path, capsys, solution):
    """--format pdf with map.img: a PDF (the user named the format)."""
    code, out, _ = run(
        capsys, "plot", EXP1, solution, "-o", tmp_path / "map.img", "--format", "pdf"
    )
    assert code == 0 and (tmp_path / "map.img").read_bytes()[:5] == b"%PDF-"
    assert "map written to" in out
