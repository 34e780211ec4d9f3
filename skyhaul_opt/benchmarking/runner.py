"""Run one task per instance, in a process pool, with a progress bar and resumable results."""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from skyhaul_opt.benchmarking.results_file import ResultsFile


@dataclass(frozen=True)
class TaskResult:
    """What one task produced: deterministic result rows and (not reproducible) timings."""

    rows: list[dict]
    times: list[dict]


def run_tasks(
    paths: Sequence[Path],
    work: Callable[[Path], TaskResult],
    results: ResultsFile,
    times: ResultsFile,
    jobs: int = 1,
    progress: bool = True,
    only: Callable[[Path], bool] | None = None,
) -> tuple[list[dict[str, str]], list[dict[str, str]]]:
    """Run ``work`` on every instance not already in ``results``; return both files' rows.

    Parameters
    ----------
    paths
        Instance files; a task's key is the file name.
    work
        The task, a picklable module-level function (it runs in worker processes).
    results, times
        Where the rows and timings go, appended as each task finishes.
    jobs
        Worker processes (1: run in this process).
    progress
        Show a progress bar with the ETA on stderr (never when every task is already done).
    only
        Run only the missing tasks it accepts (``skyhaul bench --only``); the others stay
        missing, for a later run to add.

    Returns
    -------
    tuple of list of dict
        The result rows and the timing rows, in suite order (a file already complete and in
        order is not rewritten).
    """
    order = [p.name for p in paths]
    done = results.completed()
    timed = times.completed()
    todo = [p for p in paths if p.name not in done]
    skipped = 0
    if only is not None:
        skipped = sum(1 for p in todo if not only(p))
        todo = [p for p in todo if only(p)]
    bar = tqdm(
        total=len(paths) - skipped,
        initial=len(paths) - skipped - len(todo),
        disable=not progress or not todo,  # no bar when there is nothing to run
        file=sys.stderr,
        unit="inst",
        dynamic_ncols=True,
    )

    def record(path: Path, outcome: TaskResult) -> None:
        if path.name not in timed:
            times.append(path.name, outcome.times)
        results.append(path.name, outcome.rows)
        bar.set_postfix_str(path.name, refresh=False)
        bar.update(1)

    try:
        if jobs <= 1:
            for path in todo:
                record(path, work(path))
        else:
            _run_pool(todo, work, record, jobs)
    finally:
        bar.close()
    return results.finalize(order), times.finalize(order)


def _run_pool(todo, work, record, jobs: int) -> None:
    """Record every task that finishes; after a failure, start no new task, then re-raise."""
    failure: BaseException | None = None
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = {pool.submit(work, path): path for path in todo}
        for future in as_completed(futures):
            if future.cancelled():
                continue
            error = future.exception()
            if error is None:
                record(futures[future], future.result())
            elif failure is None:
                failure = error
                for other in futures:
                    other.cancel()  # tasks not started yet; running ones still finish
    if failure is not None:
        raise failure
