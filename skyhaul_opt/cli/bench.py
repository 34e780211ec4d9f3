"""``skyhaul bench gap|sim``: run a benchmark over a suite, resumably, and write its report.

``--report-only`` runs nothing: it re-renders the report and plot from the results already in
the output folder, keeping the command and provenance the run recorded in its report, and says
in the report that (and by which code) it was re-rendered.
"""

from __future__ import annotations

import argparse
import fnmatch
import hashlib
import shlex
import sys
from pathlib import Path

from skyhaul_opt.benchmarking.run_folder import RunFolder
from skyhaul_opt.cli.arguments import SECONDS, integer
from skyhaul_opt.cli.registry import COMMANDS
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
        help=COMMANDS["bench"],
        description="Run every method on every instance of a suite folder (see skyhaul"
        " generate), append the results to CSV as each instance finishes, then write the"
        " Markdown report and plots. gap: heuristics vs the exact MILP and the bounds; sim: the"
        " paper's simulation figure. A run RESUMES from the results already in the output"
        " folder (by default the committed benchmarks/results/<suite>/): only missing instances"
        " run, and when none is missing nothing is computed and the reports are left as they"
        " are. To run afresh, give --out NEW_FOLDER, or --fresh (the old results stay until the"
        " new run completes, then are replaced). --report-only re-renders the report and plots"
        " from the results already there, running nothing.",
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
    parser.add_argument(
        "--report-only",
        action="store_true",
        help="run nothing: re-render the report and plots from the results in OUT (the CSVs"
        " are not changed; the report keeps the run's recorded command and provenance)",
    )
    parser.add_argument(
        "--only",
        metavar="PATTERN",
        help="run only the missing instances whose file name matches this shell pattern (e.g."
        " '*-t01-*'); the report covers every finished instance and says how many of the suite"
        " it has; a later run without --only adds the rest",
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
    """A resumed run must have the suite and parameters of the results it adds to.

    Only the keys of ``run`` are compared: the record also holds what the last report was
    written with (:func:`_record_report`).
    """
    from skyhaul_opt.fileio import dumps_json, read_json
    from skyhaul_opt.safe_output import atomic_write_text

    if path.exists():
        before = read_json(path)
        if not isinstance(before, dict) or {k: before.get(k) for k in run} != run:
            raise InputError(
                str(path),
                "parameters",
                "the results there were made for another suite, seed, set of instances or"
                " parameters: --fresh to replace them, or --out DIR for another folder",
            )
        return
    atomic_write_text(path, dumps_json(run))


REPORTED = ("command", "provenance", "jobs")
"""What the run record keeps of the report's context, for ``--report-only`` to render again."""


def _record_report(path: Path, run: dict, context: dict) -> None:
    """Rewrite the run record with the command, provenance and jobs its report states."""
    from skyhaul_opt.fileio import dumps_json
    from skyhaul_opt.safe_output import atomic_write_text

    atomic_write_text(path, dumps_json({**run, **{k: context[k] for k in REPORTED}}))


def _command(args: argparse.Namespace) -> str:
    """The command that reproduces this run (recorded in the report)."""
    words = ["skyhaul", "bench", args.kind, args.suite, "--jobs", str(args.jobs)]
    if args.kind == "gap":
        words += ["--time-limit", f"{args.time_limit:g}"]
    if args.out:
        words += ["--out", args.out]
    if args.fresh:
        words.append("--fresh")
    if args.only:
        words += ["--only", args.only]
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


def _setup(args: argparse.Namespace):
    """The task, the result columns and the recorded parameters of ``args.kind``."""
    from skyhaul_opt.benchmarking import gap, sim

    if args.kind == "gap":
        parameters = gap.GapParameters(time_limit=args.time_limit)
        recorded = f"MILP time limit {parameters.time_limit!r} s, HiGHS threads 1"
        return gap.gap_work(parameters), gap.FIELDS, recorded
    return sim.sim_work(), sim.FIELDS, "methods " + ", ".join(sim.METHODS)


def _writer(kind: str):
    """The function that writes a ``kind`` run's report and plots."""
    from skyhaul_opt.benchmarking import gap_report, sim_report

    return gap_report.write_gap_outputs if kind == "gap" else sim_report.write_sim_outputs


def _ground_station(paths: list[Path]) -> str:
    """The suite's GS reading, read from its instances' ``ground_station``."""
    from skyhaul_opt.benchmarking.sim_readings import gs_reading
    from skyhaul_opt.instance import read_instance

    return gs_reading([read_instance(p) for p in paths])


def run(args: argparse.Namespace) -> int:
    """Run the missing tasks, then write the report (unless nothing changed)."""
    from skyhaul_opt.benchmarking.provenance import provenance
    from skyhaul_opt.benchmarking.results_file import ResultsFile
    from skyhaul_opt.benchmarking.run_folder import open_run_folder
    from skyhaul_opt.benchmarking.runner import run_tasks

    if args.only is not None and not args.only.strip():
        raise InputError("<argument>", "--only", "an empty pattern matches no instance")
    if args.only is not None and args.fresh:
        raise InputError(
            "<argument>", "--only", "not with --fresh (a fresh run replaces results only whole)"
        )
    if args.report_only and args.fresh:
        raise InputError("<argument>", "--report-only", "runs nothing, so not with --fresh")
    suite_folder = _suite_folder(args.suite)
    manifest, paths = read_suite(suite_folder)
    suite = manifest["suite"]
    out = Path(args.out) if args.out else Path("benchmarks") / "results" / suite
    work, fields, recorded = _setup(args)
    run_record = {
        "suite": suite,
        "seed": manifest.get("seed"),
        "instances_sha256": _fingerprint(paths),
        "parameters": recorded,
    }
    if args.report_only:
        return _report_only(args, manifest, paths, out, run_record, fields)
    folder = open_run_folder(out, args.kind, args.fresh)
    _check_same_run(folder.work / f"{args.kind}_run.json", run_record)
    results = ResultsFile(folder.work / f"{args.kind}.csv", fields)
    times = ResultsFile(folder.work / f"{args.kind}_times.csv", ("method", "seconds"))
    names = {p.name for p in paths}
    done = len(names & set(results.completed()))
    kept = done
    if folder.staged:
        try:
            kept = len(names & set(ResultsFile(out / f"{args.kind}.csv", fields).completed()))
        except InputError:
            kept = 0  # results in an older format: the fresh run replaces them all the same
    notice = _start_notice(folder, args.fresh, done, len(paths), kept)
    if notice and not args.quiet:
        print(notice, file=sys.stderr)
    before = (_read(results.path), _read(times.path))
    progress = not (args.no_progress or args.quiet)
    only = None if args.only is None else (lambda p: fnmatch.fnmatchcase(p.name, args.only))
    rows, timings = run_tasks(paths, work, results, times, args.jobs, progress, only)
    reports = [folder.work / f"{args.kind}_report.md", folder.work / f"{args.kind}.png"]
    unchanged = before == (_read(results.path), _read(times.path))
    if not folder.staged and unchanged and all(p.is_file() for p in reports):
        finished = len(names & set(results.completed()))
        print(
            f"nothing to compute: {finished} of {len(paths)} tasks already in {results.path};"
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
    if args.kind == "sim":
        context["ground_station"] = _ground_station(paths)
    _writer(args.kind)(folder.work, rows, timings, context)
    _record_report(folder.work / f"{args.kind}_run.json", run_record, context)
    folder.promote()
    print(f"{len(paths)} instances; results in {out / results.path.name}, report in {out}")
    return 0


def _recorded_results(
    out: Path, args: argparse.Namespace, fields: tuple[str, ...], run_record: dict
) -> tuple[list[dict[str, str]], list[dict[str, str]], dict[str, str]]:
    """The results in OUT and what their run recorded (errors: none, or another suite's)."""
    from skyhaul_opt.benchmarking.run_folder import read_results, recorded_context
    from skyhaul_opt.benchmarking.sim_figures import OPTIONAL_FIELDS

    csv = out / f"{args.kind}.csv"
    rows = read_results(csv, fields, OPTIONAL_FIELDS)
    if not rows:
        raise InputError(
            str(csv),
            "",
            "no results to render a report from"
            f" ({'no such file' if rows is None else 'no complete task'}); run"
            f" `skyhaul bench {args.kind}` without --report-only first",
        )
    recorded = recorded_context(out, args.kind)
    for key in ("suite", "instances_sha256"):
        if key in recorded and recorded[key] != str(run_record[key]):
            raise InputError(
                str(out / f"{args.kind}_run.json"),
                key,
                f"the results there were made for another suite or set of instances than"
                f" {args.suite!r}: give the suite they were made for",
            )
    times = read_results(out / f"{args.kind}_times.csv", ("method", "seconds")) or []
    return rows, times, recorded


def _report_only_command(args: argparse.Namespace) -> str:
    words = ["skyhaul", "bench", args.kind, args.suite]
    if args.out:
        words += ["--out", args.out]
    return shlex.join([*words, "--report-only"])


def _report_only(
    args: argparse.Namespace,
    manifest: dict,
    paths: list[Path],
    out: Path,
    run_record: dict,
    fields: tuple[str, ...],
) -> int:
    """Re-render OUT's report and plots from its results; change no results file."""
    from skyhaul_opt.benchmarking.provenance import provenance
    from skyhaul_opt.benchmarking.run_folder import RERENDERED, staging_folder

    rows, times, recorded = _recorded_results(out, args, fields, run_record)
    note = (
        f"report re-rendered from the results in this folder by `{_report_only_command(args)}`"
        f" ({provenance()}); the results were not changed"
    )
    context = {
        "suite": run_record["suite"],
        "command": recorded.get("command", "not recorded in the folder"),
        "provenance": recorded.get("provenance", "provenance not recorded"),
        "jobs": recorded.get("jobs", "?"),
        "suite_command": manifest.get("command", "?"),
        "parameters": recorded.get("parameters", run_record["parameters"]),
        "expected": len(paths),
    }
    if args.kind == "sim":
        context["rendered"] = note
        context["ground_station"] = _ground_station(paths)
    else:  # the gap report has no line of its own for it
        context["provenance"] += f"{RERENDERED}{note.removeprefix('report re-rendered')}]"
    staging = staging_folder(out, args.kind)
    if staging.is_dir() and not args.quiet:
        print(f"not in this report: the unfinished --fresh run in {staging}/", file=sys.stderr)
    _writer(args.kind)(out, rows, times, context)
    tasks = len({r["task"] for r in rows})
    print(
        f"report re-rendered from {out / f'{args.kind}.csv'} ({tasks} of {len(paths)} tasks):"
        f" {out / f'{args.kind}_report.md'}, {out / f'{args.kind}.png'}; results unchanged"
    )
    return 0
