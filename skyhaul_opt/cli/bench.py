"""``skyhaul bench gap|sim``: run a benchmark over a suite, resumably, and write its report."""

from __future__ import annotations

import argparse
import hashlib
import shlex
import sys
from pathlib import Path

from skyhaul_opt.benchmarking.run_folder import RunFolder
from skyhaul_opt.cli.arguments import SECONDS, integer
from skyhaul_opt.errors import InputError
from skyhaul_opt.suites import read_suite

MAX_JOBS = 256  # worker processes; far above any machine's useful count, far below a fork bomb


def folder(text: str) -> str:
    """An argparse type for a folder path: not empty, no NUL byte (else one line, exit 2)."""
    if not text or "\0" in text:
        raise argparse.ArgumentTypeError(f"must be a folder path, got {text!r}")
    return text


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``bench`` subcommand."""
    parser = commands.add_parser(
        "bench",
        help="run the gap or sim benchmark over a suite",
        description="Run every method on every instance of a suite folder (see skyhaul"
        " generate), append the results to CSV as each instance finishes, then write the"
        " Markdown report and plots. gap: heuristics vs the exact MILP and the bounds; sim: the"
        " paper's simulation figure. A run RESUMES from the results already in the output"
        " folder (by default the committed benchmarks/results/<suite>/): only missing instances"
        " run, and when none is missing nothing is computed and the reports are left as they"
        " are. To run afresh, give --out NEW_FOLDER, or --fresh (the old results stay until the"
        " new run completes, then are replaced).",
    )
    parser.add_argument("kind", choices=("gap", "sim"), help="which benchmark")
    parser.add_argument("suite", help="suite folder (or a name under instances/)")
    parser.add_argument(
        "--out",
        type=folder,
        default=None,
        help="results folder (default benchmarks/results/<suite>/); a run resumes from the"
        " results there",
    )
    parser.add_argument(
        "--fresh",
        action="store_true",
        help="re-run every instance: write into OUT/<kind>.fresh/ and replace the results and"
        " reports in OUT only when the run completes (an interrupted fresh run is resumed by"
        " the same command without --fresh)",
    )
    parser.add_argument(
        "--jobs",
        type=integer(1, MAX_JOBS),
        default=1,
        help=f"worker processes, 1-{MAX_JOBS} (default 1)",
    )
    parser.add_argument(
        "--time-limit",
        type=SECONDS,
        default=60.0,
        help="gap: seconds per MILP solve, > 0 and at most a week (default 60)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument(
        "--quiet", action="store_true", help="no progress bar and no resume notice on stderr"
    )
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
    from skyhaul_opt.fileio import dumps_json, read_json
    from skyhaul_opt.safe_output import atomic_write_text

    if path.exists():
        before = read_json(path)
        if before != run:
            raise InputError(
                str(path),
                "parameters",
                "the results there were made for another suite, seed, set of instances or"
                " parameters: --fresh to replace them, or --out DIR for another folder",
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
    if args.fresh:
        words.append("--fresh")
    return shlex.join(words)


def _start_notice(folder: RunFolder, fresh: bool, done: int, total: int, kept: int) -> str | None:
    """The line that says, before any work, what this run resumes and how to start afresh.

    ``done`` counts the tasks already in the CSV this run writes, ``kept`` those in the results
    folder's own CSV (they differ for a fresh run). ``None`` when there is nothing to run (the
    closing line says so).
    """
    csv = folder.out / f"{folder.kind}.csv"
    if fresh:
        replaced = f"{csv} ({kept} of {total} tasks)" if csv.exists() else str(folder.out)
        return (
            f"fresh run: all {total} tasks, written to {folder.work}/; the results and reports"
            f" in {replaced} are replaced only when it completes"
        )
    if done == total:
        return None
    if folder.staged:
        return (
            f"resuming the unfinished --fresh run in {folder.work}/: {done} of {total} tasks"
            f" done, {total - done} to run; it replaces {csv} when it completes (--fresh"
            " discards it and starts over)"
        )
    if done == 0:
        return f"starting: no results yet in {csv}; {total} tasks to run"
    return (
        f"resuming from {csv}: {done} of {total} tasks already there, {total - done} to run"
        " (--fresh re-runs them all, --out DIR writes to another folder)"
    )


def _read(path: Path) -> bytes | None:
    return path.read_bytes() if path.is_file() else None


def run(args: argparse.Namespace) -> int:
    """Run the missing tasks, then write the report (unless nothing changed)."""
    from skyhaul_opt.benchmarking import gap, gap_report, sim, sim_report
    from skyhaul_opt.benchmarking.provenance import provenance
    from skyhaul_opt.benchmarking.results_file import ResultsFile
    from skyhaul_opt.benchmarking.run_folder import open_run_folder
    from skyhaul_opt.benchmarking.runner import run_tasks

    suite_folder = _suite_folder(args.suite)
    manifest, paths = read_suite(suite_folder)
    suite = manifest["suite"]
    out = Path(args.out) if args.out else Path("benchmarks") / "results" / suite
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
    folder = open_run_folder(out, args.kind, args.fresh)
    _check_same_run(folder.work / f"{args.kind}_run.json", run_record)
    results = ResultsFile(folder.work / f"{args.kind}.csv", fields)
    times = ResultsFile(folder.work / f"{args.kind}_times.csv", ("method", "seconds"))
    names = {p.name for p in paths}
    done = len(names & set(results.completed()))
    kept = done
    if folder.staged:
        kept = len(names & set(ResultsFile(out / f"{args.kind}.csv", fields).completed()))
    notice = _start_notice(folder, args.fresh, done, len(paths), kept)
    if notice and not args.quiet:
        print(notice, file=sys.stderr)
    before = (_read(results.path), _read(times.path))
    progress = not (args.no_progress or args.quiet)
    rows, timings = run_tasks(paths, work, results, times, args.jobs, progress)
    reports = [folder.work / f"{args.kind}_report.md", folder.work / f"{args.kind}.png"]
    unchanged = before == (_read(results.path), _read(times.path))
    if not folder.staged and unchanged and all(p.is_file() for p in reports):
        print(
            f"nothing to compute: {len(paths)} of {len(paths)} tasks already in {results.path};"
            " reports left unchanged; --fresh to re-run"
        )
        return 0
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
    writer(folder.work, rows, timings, context)
    folder.promote()
    print(f"{len(paths)} instances; results in {out / results.path.name}, report in {out}")
    return 0
