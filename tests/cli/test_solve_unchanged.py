"""``skyhaul solve``'s output and solution files are those recorded before the API redesign.

The recorded files (``tests/data/solve_before/``) were written by the code before the public
API, the ``Result`` object and the methods' ``Params`` (issue 13) with::

    python tests/cli/test_solve_unchanged.py --capture

Each case runs ``skyhaul solve`` in-process on a paper instance; what is compared is the
printed summary and the solution file with run times taken out (the ``time`` and ``split``
lines, statistics ending in ``_seconds``) and the output path normalized, and the exit code.
So a case fails when the redesign changes a configuration, a statistic, a parameter record,
a summary line, an error message or an exit code.
"""

from __future__ import annotations

import contextlib
import io
import json
import sys
from pathlib import Path

import pytest

from skyhaul_opt.cli import main

ROOT = Path(__file__).resolve().parents[2]
RECORDED = ROOT / "tests" / "data" / "solve_before"
PAPER = ("exp1-far", "exp1-near", "exp2", "exp3-before", "exp3-after")
CASES: dict[str, tuple[str, ...]] = {
    **{
        f"{name}-{method}": (name, "--method", method)
        for name in PAPER
        for method in ("two-step", "air-part", "maxcap", "steiner-mst", "min-drone", "lns")
    },
    **{f"{n}-milp": (n, "--method", "milp") for n in ("exp1-near", "exp3-before", "exp3-after")},
    "exp1-near-two-step-budget": ("exp1-near", "--budget", "1"),
    "exp3-before-air-part-budget": ("exp3-before", "--method", "air-part", "--budget", "2"),
    "exp2-two-step-yaw-step": ("exp2", "--yaw-step", "5", "--no-refine"),
    "exp2-maxcap-target": ("exp2", "--method", "maxcap", "--target-lambda", "0.75"),
    "exp1-far-steiner-max-hop": ("exp1-far", "--method", "steiner-mst", "--max-hop", "100"),
    "exp1-far-two-step-target": ("exp1-far", "--target-lambda", "0.75"),
    "exp1-near-milp-square": (
        "exp1-near",
        "--method",
        "milp",
        "--grid",
        "square",
        "--square-step",
        "60",
        "--no-auto-seed",
        "--yaws",
        "4",
    ),
    "exp1-near-milp-budget": ("exp1-near", "--method", "milp", "--budget", "0"),
    "exp1-near-milp-steiner": ("exp1-near", "--method", "milp-steiner"),
    "foreign-option": ("exp1-far", "--method", "maxcap", "--budget", "3"),
    "foreign-grid": ("exp1-far", "--ring-step", "20"),
    "bad-value": ("exp1-far", "--yaw-step", "0"),
    "tight-limit": ("exp1-far", "--max-yaw-candidates", "1"),
    "unreachable": ("exp1-far", "--method", "min-drone", "--target-lambda", "1"),
}


def _normal_summary(text: str) -> str:
    """The summary from its first line on, without times and with the output path named."""
    lines = text.splitlines()
    start = next((k for k, line in enumerate(lines) if line.startswith("instance  ")), len(lines))
    kept = [
        line.replace(str(RECORDED), "OUT")
        for line in lines[start:]
        if not line.startswith(("time      ", "split     "))
    ]
    return "\n".join(kept)


def _normal_solution(path: Path) -> dict | None:
    if not path.is_file():
        return None
    document = json.loads(path.read_text())
    document["statistics"] = {
        k: v for k, v in document["statistics"].items() if not k.endswith("_seconds")
    }
    return document


def run_case(name: str, out: Path) -> dict:
    """Run one case into ``out``; its exit code, normalized summary, error and solution."""
    instance, *options = CASES[name]
    solution = out / f"{name}.json"
    stdout, stderr = io.StringIO(), io.StringIO()
    argv = ["solve", str(ROOT / "instances" / "paper" / f"{instance}.json"), *options]
    argv += ["-o", str(solution)]
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        try:
            code = main(argv)
        except SystemExit as exit_:  # argparse's usage errors
            code = exit_.code
    # progress lines come and go with the machine's speed: only the error line is compared
    error = stderr.getvalue().splitlines()[-1:] if code else []
    return {
        "exit": code,
        "summary": _normal_summary(stdout.getvalue().replace(str(out), "OUT")),
        "error": "".join(error).replace(str(out), "OUT"),
        "solution": _normal_solution(solution),
    }


@pytest.mark.parametrize("name", sorted(CASES))
def test_solve_output_is_the_recorded_one(name: str, tmp_path: Path) -> None:
    """The case's exit code, summary, error line and solution file equal the recording."""
    recorded = json.loads((RECORDED / f"{name}.json").read_text())
    assert run_case(name, tmp_path) == recorded


def _capture() -> None:
    import tempfile

    RECORDED.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as folder:
        for name in sorted(CASES):
            found = run_case(name, Path(folder))
            (RECORDED / f"{name}.json").write_text(json.dumps(found, indent=1) + "\n")
            print(name, found["exit"], file=sys.stderr)


if __name__ == "__main__":
    if sys.argv[1:] == ["--capture"]:
        _capture()
