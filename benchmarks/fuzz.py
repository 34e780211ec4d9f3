"""Fuzz benchmark: N mutated cases through the CLI, a report of outcomes by class.

The cases, the runner and the contract are those of the test suite's fuzz harness,
``tests/cli/fuzz_harness.py`` (loaded by path: the benchmark depends on the tests' harness,
never the other way round). Case ``i`` of seed ``S`` is drawn from its own generator, so a run
is reproducible case by case, and resumable: outcomes are appended to a journal and a re-run
with the same seed and harness skips the cases already there.

Cases run in worker processes (at most ``--workers``, default 2), each case in-process in the
worker under the harness's time and memory budgets; a worker that does not answer within the
budget plus a grace period (stuck in C code) is killed and the case counted as a hang, and a
worker that dies counts as a crash. After the run, the first case of each distinct failure is
reduced to its fewest mutations.

Run from the repository root::

    python benchmarks/fuzz.py --cases 10000 --seed 0 --out benchmarks/results/fuzz/

writes ``fuzz_report.md`` (outcomes by class and by document kind, each distinct failure with
a reproducer, provenance) and ``fuzz_failures.csv`` (every failing case, with its replay
command) to ``--out``; the journal goes to ``--journal`` (default ``OUT/fuzz_journal.jsonl``).
Reproduce one case::

    python benchmarks/fuzz.py --replay '<case token>' --keep /tmp/case
"""

from __future__ import annotations

import argparse
import collections
import hashlib
import importlib.util
import json
import multiprocessing
import multiprocessing.connection
import random
import shlex
import sys
import time
from pathlib import Path
from typing import Any

from _common import provenance, write_csv

from skyhaul_opt.safe_output import atomic_write_text

ROOT = Path(__file__).resolve().parents[1]
HARNESS = ROOT / "tests" / "cli" / "fuzz_harness.py"
OUT = Path(__file__).resolve().parent / "results" / "fuzz"
GRACE_S = 15.0
RECYCLE_AFTER = 400  # cases per worker process, to bound what a long run accumulates
MAX_REDUCED = 60  # distinct failures reduced after the run


def load_harness():
    """The fuzz harness module, imported by path."""
    name = "skyhaul_fuzz_harness"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, HARNESS)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]


fuzz = load_harness()


def harness_digest() -> str:
    """First 12 hex digits of the harness's SHA-256 (cases depend on it)."""
    return hashlib.sha256(HARNESS.read_bytes()).hexdigest()[:12]


def case_of(seed: int, index: int):
    """Case ``index`` of the run with ``seed``."""
    return fuzz.random_case(random.Random(f"skyhaul-fuzz:{seed}:{index}"))


def record(index: int, case, outcome) -> dict[str, Any]:
    """The journal entry of one case."""
    return {
        "index": index,
        "kind": case.kind,
        "seed": case.seed,
        "command": case.command,
        "token": case.token(),
        "label": outcome.label,
        "failure": outcome.failure,
        "detail": outcome.detail,
        "exit_code": outcome.exit_code,
        "seconds": round(outcome.seconds, 3),
        "exception": outcome.exception,
        "frame": outcome.frame,
        "signature": fuzz.signature(case, outcome) if outcome.failure else "",
        "stderr": outcome.stderr[-400:],
    }


def worker(connection, seconds: float, memory_bytes: int) -> None:
    """Run the jobs the parent sends until it sends None."""
    fuzz.seed_bank()
    while True:
        job = connection.recv()
        if job is None:
            return
        action, index, token = job
        case = fuzz.Case.from_token(token)
        outcome = fuzz.run_case(case, seconds=seconds, memory_bytes=memory_bytes)
        if action == "reduce" and outcome.failure:
            case, outcome = fuzz.reduce(case, outcome, seconds=seconds, memory_bytes=memory_bytes)
        connection.send(record(index, case, outcome))


class Pool:
    """At most ``size`` worker processes; a job's answer or its timeout, one at a time."""

    def __init__(self, size: int, seconds: float, memory_bytes: int) -> None:
        self.size, self.seconds, self.memory_bytes = size, seconds, memory_bytes
        self.context = multiprocessing.get_context("fork")
        self.idle: list[list[Any]] = []
        self.busy: dict[Any, tuple[list[Any], tuple[str, int, str], float, float]] = {}
        for _ in range(size):
            self.idle.append(self._start())

    def _start(self) -> list[Any]:
        parent, child = self.context.Pipe()
        process = self.context.Process(
            target=worker, args=(child, self.seconds, self.memory_bytes), daemon=True
        )
        process.start()
        child.close()
        return [process, parent, 0]

    def free(self) -> bool:
        """Whether a job can be submitted now."""
        return bool(self.idle)

    def submit(self, job: tuple[str, int, str], allowed_s: float) -> None:
        """Send ``job`` to an idle worker; its answer is due within ``allowed_s``."""
        slot = self.idle.pop()
        slot[1].send(job)
        slot[2] += 1
        self.busy[slot[1]] = (slot, job, time.monotonic() + allowed_s, time.monotonic())

    def collect(self) -> list[tuple[tuple[str, int, str], dict[str, Any] | None, str]]:
        """Wait for answers; each is (job, journal entry, or None with why the worker died)."""
        if not self.busy:
            return []
        deadline = min(due for _, _, due, _ in self.busy.values())
        ready = multiprocessing.connection.wait(
            list(self.busy), timeout=max(0.0, deadline - time.monotonic())
        )
        results = []
        for connection in list(self.busy):
            slot, job, due, began = self.busy[connection]
            answer, problem = None, ""
            if connection in ready:
                try:
                    answer = connection.recv()
                except (EOFError, OSError):
                    slot[0].join(5)
                    problem = f"crash: worker died (exit code {slot[0].exitcode})"
            elif time.monotonic() >= due:
                problem = f"hang: no answer after {time.monotonic() - began:.0f} s (worker killed)"
            else:
                continue
            del self.busy[connection]
            if problem:
                self._kill(slot)
                self.idle.append(self._start())
            elif slot[2] >= RECYCLE_AFTER:
                self._stop(slot)
                self.idle.append(self._start())
            else:
                self.idle.append(slot)
            results.append((job, answer, problem))
        return results

    def _kill(self, slot: list[Any]) -> None:
        slot[0].kill()
        slot[0].join(5)
        slot[1].close()

    def _stop(self, slot: list[Any]) -> None:
        slot[1].send(None)
        slot[0].join(10)
        if slot[0].is_alive():
            slot[0].kill()
        slot[1].close()

    def close(self) -> None:
        """Stop every worker."""
        for slot, *_ in self.busy.values():
            self._kill(slot)
        for slot in self.idle:
            self._stop(slot)


def dead_worker_entry(index: int, token: str, problem: str) -> dict[str, Any]:
    """The journal entry of a case whose worker was killed or died."""
    case = fuzz.Case.from_token(token)
    failure, detail = problem.split(": ", 1)
    command = case.seed if case.kind == "option" else f"{case.kind}: {case.command}"
    return {
        "index": index,
        "kind": case.kind,
        "seed": case.seed,
        "command": case.command,
        "token": token,
        "label": failure,
        "failure": failure,
        "detail": detail,
        "exit_code": None,
        "seconds": None,
        "exception": "",
        "frame": "",
        "signature": f"{failure}: {command}",
        "stderr": "",
    }


def read_journal(path: Path, header: dict[str, Any]) -> dict[int, dict[str, Any]]:
    """The entries of a journal written with the same header (seed, harness, budgets)."""
    if not path.exists():
        return {}
    lines = path.read_text().splitlines()
    if not lines or json.loads(lines[0]) != header:
        raise SystemExit(
            f"{path} was written by another seed, harness or budget; use --fresh or --journal"
        )
    entries = {}
    for line in lines[1:]:
        try:
            entry = json.loads(line)
        except json.JSONDecodeError:
            continue  # a line torn by an interrupted run: that case runs again
        entries[entry["index"]] = entry
    return entries


def progress(done: int, total: int, began: float, counts: collections.Counter) -> None:
    """One progress line on stderr."""
    rate = done / max(time.monotonic() - began, 1e-9)
    eta = (total - done) / rate if rate else float("inf")
    failures = {k: v for k, v in counts.items() if not k.startswith("exit ")}
    print(
        f"[fuzz] {done}/{total} cases, {rate:.1f}/s, ETA {eta / 60:.1f} min;"
        f" failures {sum(failures.values())} {dict(sorted(failures.items()))}",
        file=sys.stderr,
        flush=True,
    )


def run(args: argparse.Namespace) -> dict[int, dict[str, Any]]:
    """Run the cases not yet in the journal; return every entry."""
    header = {
        "seed": args.seed,
        "harness": harness_digest(),
        "timeout_s": args.timeout,
        "memory_mib": args.memory_mib,
    }
    journal = args.journal or args.out / "fuzz_journal.jsonl"
    journal.parent.mkdir(parents=True, exist_ok=True)
    if args.fresh and journal.exists():
        journal.unlink()
    entries = read_journal(journal, header)
    if not journal.exists():
        journal.write_text(json.dumps(header) + "\n")
    todo = [i for i in range(args.cases) if i not in entries]
    print(
        f"[fuzz] {len(entries)} cases in {journal}, {len(todo)} to run ({args.workers} workers)",
        file=sys.stderr,
    )
    counts = collections.Counter(e["label"] for i, e in entries.items() if i < args.cases)
    pool = Pool(args.workers, args.timeout, args.memory_mib << 20)
    began, last, done = time.monotonic(), 0.0, 0
    pending = list(reversed(todo))
    try:
        with journal.open("a") as stream:
            while pending or pool.busy:
                while pending and pool.free():
                    index = pending.pop()
                    token = case_of(args.seed, index).token()
                    pool.submit(("run", index, token), args.timeout + GRACE_S)
                for (_, index, token), entry, problem in pool.collect():
                    entry = entry or dead_worker_entry(index, token, problem)
                    entries[index] = entry
                    counts[entry["label"]] += 1
                    stream.write(json.dumps(entry) + "\n")
                    stream.flush()
                    done += 1
                if time.monotonic() - last > 15 or not (pending or pool.busy):
                    progress(done, len(todo), began, counts)
                    last = time.monotonic()
        reduce_failures(args, entries, pool)
    finally:
        pool.close()
    return entries


def reduce_failures(args: argparse.Namespace, entries: dict[int, dict[str, Any]], pool) -> None:
    """Reduce the first case of each distinct failure; stored as entry['reduced']."""
    first: dict[str, dict[str, Any]] = {}
    for index in sorted(entries):
        entry = entries[index]
        if entry["failure"] and index < args.cases and entry["signature"] not in first:
            first[entry["signature"]] = entry
    jobs = [e for e in first.values() if e["failure"] not in ("hang", "crash")][:MAX_REDUCED]
    jobs += [e for e in first.values() if e["failure"] in ("hang", "crash")]  # not re-run
    pending = [e for e in jobs if e["failure"] not in ("hang", "crash")]
    if pending:
        print(f"[fuzz] reducing {len(pending)} distinct failures", file=sys.stderr)
    while pending or pool.busy:
        while pending and pool.free():
            entry = pending.pop()
            pool.submit(("reduce", entry["index"], entry["token"]), 4 * (args.timeout + GRACE_S))
        for (_, index, _), answer, _ in pool.collect():
            if answer is not None:
                entries[index]["reduced"] = answer


def write_outputs(args: argparse.Namespace, entries: dict[int, dict[str, Any]], argv) -> None:
    """fuzz_report.md and fuzz_failures.csv in args.out."""
    selected = [entries[i] for i in sorted(entries) if i < args.cases]
    labels = collections.Counter(e["label"] for e in selected)
    order = [c for c in (*fuzz.FAILURE_CLASSES, "crash") if c in labels]
    order += sorted(k for k in labels if k.startswith("exit "))
    kinds = collections.defaultdict(collections.Counter)
    for e in selected:
        kinds[e["kind"]][e["label"]] += 1
    failures = [e for e in selected if e["failure"]]
    by_signature: dict[str, list[dict[str, Any]]] = collections.defaultdict(list)
    for e in failures:
        by_signature[e["signature"]].append(e)
    command = "python benchmarks/fuzz.py " + shlex.join(argv)
    total = len(selected)
    lines = [
        "# Fuzz report",
        "",
        f"`{command}`",
        "",
        f"{provenance()}; harness `tests/cli/fuzz_harness.py` {harness_digest()}; budget"
        f" {args.timeout:g} s and {args.memory_mib} MiB per case; {args.workers} worker"
        f" process(es).",
        "",
        "Each case is a seed document of the repository with one to three mutations (or one bad"
        " option value), run through `skyhaul_opt.cli.main` in-process. The contract (issue 10,"
        " item 9): exit 0, 1, 2 or 3 (4 for a plan failing its safety check) within the budget,"
        " one line on stderr for exit 2, no traceback, no warning, nothing written on failure,"
        " and exit 2 for input that is certainly bad (invalid JSON, a non-finite number in an"
        " instance, profile or plan, an option value outside its range).",
        "",
        f"**{len(failures)} of {total} cases broke the contract, in {len(by_signature)} distinct"
        " ways.**",
        "",
        "## Outcomes by class",
        "",
        "| outcome | cases | share |",
        "|---|---:|---:|",
    ]
    lines += [f"| {k} | {labels[k]} | {labels[k] / total:.1%} |" for k in order]
    lines += ["", "## By document kind", ""]
    lines.append("| kind | cases | " + " | ".join(order) + " |")
    lines.append("|---|---:|" + "---:|" * len(order))
    for kind in fuzz.KINDS:
        row = kinds.get(kind, collections.Counter())
        cells = " | ".join(str(row.get(k, 0)) for k in order)
        lines.append(f"| {kind} | {sum(row.values())} | {cells} |")
    lines += ["", "## Distinct failures", ""]
    if not by_signature:
        lines += ["None.", ""]
    rank = {c: i for i, c in enumerate((*fuzz.FAILURE_CLASSES, "crash"))}
    ordered = sorted(by_signature.items(), key=lambda kv: (rank[kv[1][0]["failure"]], kv[0]))
    for number, (name, group) in enumerate(ordered, 1):
        entry = group[0]
        shown = entry.get("reduced", entry)
        case = fuzz.Case.from_token(shown["token"])
        prepared = fuzz.seed_bank().prepare(case)
        lines += [
            f"### {number}. {name}",
            "",
            f"{len(group)} case(s), first #{entry['index']}: {shown['detail']}",
            "",
            "```",
            f"skyhaul {shlex.join(prepared.argv)}",
            f"python benchmarks/fuzz.py --replay '{shown['token']}' --keep /tmp/case",
        ]
        if shown["stderr"].strip():
            lines.append("stderr: " + shown["stderr"].strip().splitlines()[-1][:300])
        lines += [*fuzz.document_diff(prepared.original, prepared.mutated, 16), "```", ""]
    timed = sorted((e for e in selected if e["seconds"] is not None), key=lambda e: -e["seconds"])
    lines += ["## Slowest cases", "", "| case | kind | command | seconds | outcome |"]
    lines.append("|---:|---|---|---:|---|")
    for e in timed[:8]:
        what = e["seed"] if e["kind"] == "option" else e["command"]
        lines.append(f"| {e['index']} | {e['kind']} | {what} | {e['seconds']:.2f} | {e['label']} |")
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out / "fuzz_report.md", "\n".join(lines) + "\n")
    header = ["index", "kind", "seed", "command", "class", "signature", "detail", "exit_code"]
    header += ["seconds", "argv", "token", "replay"]
    rows = []
    for e in failures:
        case = fuzz.Case.from_token(e["token"])
        argv_text = "skyhaul " + shlex.join(fuzz.seed_bank().prepare(case).argv)
        replay = f"python benchmarks/fuzz.py --replay '{e['token']}' --keep /tmp/case"
        what = [e["index"], e["kind"], e["seed"], e["command"], e["failure"], e["signature"]]
        rows.append(
            [*what, e["detail"], e["exit_code"], e["seconds"], argv_text, e["token"], replay]
        )
    write_csv(args.out / "fuzz_failures.csv", header, rows)
    print(f"[fuzz] wrote {args.out / 'fuzz_report.md'} and fuzz_failures.csv", file=sys.stderr)


def replay(token: str, keep: Path | None, seconds: float, memory_mib: int) -> int:
    """Run one case and print its reproducer; with ``keep``, leave its files there."""
    case = fuzz.Case.from_token(token)
    if keep is None:
        outcome = fuzz.run_case(case, seconds=seconds, memory_bytes=memory_mib << 20)
    else:
        prepared = fuzz.seed_bank().prepare(case)
        keep.mkdir(parents=True, exist_ok=True)
        if any(keep.iterdir()):
            raise SystemExit(f"{keep} is not empty")
        fuzz.write_case_files(prepared, keep)
        outcome, _, _ = fuzz.run_argv(
            prepared.argv, keep, seconds=seconds, memory_bytes=memory_mib << 20
        )
        if not outcome.failure and prepared.expect_exit_2 and outcome.exit_code != 2:
            outcome.failure = "wrong exit code"
            outcome.detail = f"exit {outcome.exit_code}, expected 2: {prepared.expect_exit_2}"
        print(f"files in {keep} (the run's outputs included)")
    print(fuzz.describe(case, outcome, diff_lines=60))
    return 1 if outcome.failure else 0


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=OUT)
    parser.add_argument("--journal", type=Path, help="default: OUT/fuzz_journal.jsonl")
    parser.add_argument("--fresh", action="store_true", help="discard the journal first")
    parser.add_argument("--workers", type=int, default=2, choices=(1, 2))
    parser.add_argument("--timeout", type=float, default=20.0, help="seconds per case")
    parser.add_argument("--memory-mib", type=int, default=4096, help="address space per case")
    parser.add_argument("--replay", metavar="TOKEN", help="run one case and print it")
    parser.add_argument("--keep", type=Path, help="with --replay: write the case's files here")
    args = parser.parse_args(argv)
    if args.replay:
        return replay(args.replay, args.keep, args.timeout, args.memory_mib)
    entries = run(args)
    write_outputs(args, entries, argv)
    return 0


if __name__ == "__main__":
    sys.exit(main())
