"""``skyhaul bench gap|sim``: run a benchmark over a suite, resumably, and write its report."""

from __future__ import annotations

import argparse
import hashlib
import shlex
from pathlib import Path

from skyhaul_opt.errors import InputError
from skyhaul_opt.suites import read_suite


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``bench`` subcommand."""
    parser = commands.add_parser(
        "bench",
        help="run the gap or sim benchmark over a suite",
        description="Run every method on every instance of a suite folder (see skyhaul"
        " generate), append the results to CSV as each instance finishes (a rerun resumes),"
        " then write the Markdown report and plots. gap: heuristics vs the exact MILP and the"
        " bounds; sim: the paper's simulation figure.",
    )
    parser.add_argument("kind", choices=("gap", "sim"), help="which benchmark")
    parser.add_argument("suite", help="suite folder (or a name under instances/)")
    parser.add_argument(
        "--out", help="results folder (default benchmarks/results/<suite>/)", default=None
    )
    parser.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    parser.add_argument(
        "--time-limit",
        type=float,
        default=60.0,
        help="gap: seconds per MILP solve (default 60)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(run=run)


def _suite_folder(text: str) -> Path:
    folder = Path(text)
    if not folder.is_dir() and not Path(text).is_absolute() and (Path("instances") / text).is_dir():
        folder = Path("instances") / text
    if not folder.is_dir():
        raise InputError("<argument>", "SUITE", f"no suite folder {text!r}")
    return folder


def _fingerprint(paths: list[Path]) -> str:
    """SHA-256 over the instance files' names and bytes, in suite order."""
    digest = hashlib.sha256()
    for path in paths:
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def _check_same_run(path: Path, run: dict) -> None:
    """A resumed run must have the suite and parameters of the results it adds to."""
    from skyhaul_opt.fileio import atomic_write_text, dumps_json, read_json

    if path.exists():
        before = read_json(path)
        if before != run:
            raise InputError(
                str(path),
                "parameters",
                "the results there were made for another suite, seed, set of instances or"
                " parameters: use another --out or remove them",
            )
        return
    atomic_write_text(path, dumps_json(run))


def _command(args: argparse.Namespace) -> str:
    """The command that reproduces this run (recorded in the report)."""
    words = ["skyhaul", "bench", args.kind, args.suite, "--jobs", str(args.jobs)]
    if args.kind == "gap":
        words += ["--time-limit", f"{args.time_limit:g}"]
    if args.out:
        words += ["--out", args.out]
    return shlex.join(words)


def run(args: argparse.Namespace) -> int:
    """Run the tasks, then write the report."""
    from skyhaul_opt.benchmarking import gap, gap_report, sim, sim_report
    from skyhaul_opt.benchmarking.provenance import provenance
    from skyhaul_opt.benchmarking.results_file import ResultsFile
    from skyhaul_opt.benchmarking.runner import run_tasks

    if args.jobs < 1:
        raise InputError("<argument>", "--jobs", f"must be >= 1, got {args.jobs}")
    if not args.time_limit > 0:
        raise InputError("<argument>", "--time-limit", f"must be > 0, got {args.time_limit}")
    folder = _suite_folder(args.suite)
    manifest, paths = read_suite(folder)
    suite = manifest["suite"]
    out = Path(args.out) if args.out else Path("benchmarks") / "results" / suite
    if out.exists() and not out.is_dir():
        raise InputError("<argument>", "--out", f"{out} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    if args.kind == "gap":
        parameters = gap.GapParameters(time_limit=args.time_limit)
        work, fields = gap.gap_work(parameters), gap.FIELDS
        recorded = f"MILP time limit {parameters.time_limit!r} s, HiGHS threads 1"
    else:
        work, fields = sim.sim_work(), sim.FIELDS
        recorded = "methods " + ", ".join(sim.METHODS)
    run_record = {
        "suite": suite,
        "seed": manifest.get("seed"),
        "instances_sha256": _fingerprint(paths),
        "parameters": recorded,
    }
    _check_same_run(out / f"{args.kind}_run.json", run_record)
    results = ResultsFile(out / f"{args.kind}.csv", fields)
    times = ResultsFile(out / f"{args.kind}_times.csv", ("method", "seconds"))
    rows, timings = run_tasks(paths, work, results, times, args.jobs, not args.no_progress)
    context = {
        "suite": suite,
        "command": _command(args),
        "provenance": provenance(),
        "jobs": args.jobs,
        "suite_command": manifest.get("command", "?"),
        "parameters": recorded,
        "expected": len(paths),
    }
    writer = gap_report.write_gap_outputs if args.kind == "gap" else sim_report.write_sim_outputs
    writer(out, rows, timings, context)
    print(f"{len(paths)} instances; results in {results.path}, report in {out}")
    return 0
