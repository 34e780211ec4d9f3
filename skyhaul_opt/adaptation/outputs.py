"""A replay's files: the timeline, the events, every configuration and plan, the picture.

``timeline.csv`` has one row per method and time (``method``, ``time_s``, ``aggregate_mbps``,
``<session>_mbps`` for each session, ``lambda``, ``relays_aloft``, ``configuration``,
``event``); ``events.json`` each trigger, the response, its migration's makespan, minimum
separation and layers; ``configurations/METHOD-K.json`` (solution files) and
``plans/METHOD-K.json`` the configurations adopted and the migrations to them;
``timeline.png`` the aggregate throughput over time of every method, with the events marked.

Every target is checked before anything is written, and each file is written atomically.
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Sequence
from pathlib import Path

from matplotlib.figure import Figure

from skyhaul_opt.adaptation.replay import Replay
from skyhaul_opt.configuration.files import solution_document
from skyhaul_opt.errors import InputError
from skyhaul_opt.fileio import dumps_json
from skyhaul_opt.migration.plan_file import plan_document
from skyhaul_opt.missions.export import Export
from skyhaul_opt.missions.write import check_export_targets, write_export
from skyhaul_opt.plotting.save import render_figure
from skyhaul_opt.safe_output import atomic_write_text, atomic_write_with, check_output_target

ACTED = ("re-plan", "chain repair", "yaw repair", "relief")


def timeline_text(replays: Sequence[Replay]) -> str:
    """``timeline.csv``: one row per method and time."""
    sessions = list(replays[0].samples[0].throughput) if replays[0].samples else []
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    header = ["method", "time_s", "aggregate_mbps", *(f"{s}_mbps" for s in sessions)]
    writer.writerow([*header, "lambda", "relays_aloft", "configuration", "event"])
    for run in replays:
        for sample in run.samples:
            writer.writerow(
                [run.method, _time(sample.t_s), f"{sample.aggregate:.3f}"]
                + [f"{sample.throughput[s]:.3f}" for s in sessions]
                + [f"{sample.lam:.6f}", sample.relays_aloft, sample.configuration, sample.event]
            )
    return buffer.getvalue()


def _time(t_s: float) -> str:
    """A time to the microsecond, without trailing zeros (``:g`` would merge close times)."""
    return f"{t_s:.6f}".rstrip("0").rstrip(".")


def events_document(replays: Sequence[Replay]) -> dict:
    """``events.json``: every trigger and response, per method."""
    return {
        "scenario": replays[0].scenario,
        "methods": {
            run.method: [
                {
                    "time_s": e.t_s,
                    "trigger": e.trigger,
                    "action": e.action,
                    "note": e.note,
                    "configuration": e.configuration,
                    "relays_before": e.relays_before,
                    "relays_after": e.relays_after,
                    "makespan_s": e.makespan_s,
                    "min_separation_m": e.min_separation_m,
                    "layers": list(e.layers),
                }
                for e in run.events
            ]
            for run in replays
        },
    }


def timeline_figure(replays: Sequence[Replay]) -> Figure:
    """Aggregate throughput over time for each method, re-plans and repairs marked."""
    figure = Figure(figsize=(8, 3.6))
    ax = figure.subplots()
    for run in replays:
        times = [s.t_s for s in run.samples]
        (line,) = ax.step(times, [s.aggregate for s in run.samples], where="post", label=run.method)
        for event in run.events:
            if event.action in ACTED:
                ax.axvline(event.t_s, color=line.get_color(), linestyle=":", linewidth=1)
                ax.annotate(
                    event.action,
                    (event.t_s, 0),
                    xytext=(3, 3),
                    textcoords="offset points",
                    fontsize=7,
                    color=line.get_color(),
                    rotation=90,
                )
    ax.set_xlabel("time (s)")
    ax.set_ylabel("aggregate throughput (Mbps)")
    ax.set_title(f"{replays[0].scenario}: replay of the adaptation loop")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left")
    figure.tight_layout()
    return figure


def _files(replays: Sequence[Replay]) -> dict[str, str]:
    files = {
        "timeline.csv": timeline_text(replays),
        "events.json": dumps_json(events_document(replays)),
    }
    for run in replays:
        for k, solution in enumerate(run.solutions):
            document = solution_document(solution)
            files[f"configurations/{run.method}-{k}.json"] = dumps_json(document)
        for k, plan in run.plans:
            files[f"plans/{run.method}-{k}.json"] = dumps_json(plan_document(plan))
    return files


def _check_target(out: Path, name: str) -> None:
    """Refuse ``out/name`` when it, or a folder on the way, cannot be written as planned."""
    path = out / name
    for folder in [path.parent, *path.parent.parents]:
        if folder.exists() and not folder.is_dir():
            raise InputError("<argument>", "out", f"{folder} exists and is not a folder")
        if folder == out.parent:
            break
    if path.parent.is_dir():
        check_output_target(path, "out")


FIXED = ("timeline.csv", "events.json", "timeline.png")


def check_replay_folder(directory: str | os.PathLike[str]) -> Path:
    """Refuse, before any work, an output folder the replay could not write into."""
    out = Path(directory)
    for name in FIXED:
        _check_target(out, name)
    return out


def write_replay(
    replays: Sequence[Replay],
    directory: str | os.PathLike[str],
    exports: dict[str, Export] | None = None,
) -> list[Path]:
    """Write every file of the replays (and their missions) into ``directory``.

    Every target is checked before anything is written or created, so a refusal leaves the
    folder as it was; then each file is written atomically.

    Parameters
    ----------
    replays
        One replay per method, of the same scenario.
    directory
        The output folder (created if missing).
    exports
        Mission files by folder name (``missions/NAME/``), from
        :func:`skyhaul_opt.adaptation.mission_export.replay_exports`.

    Returns
    -------
    list of pathlib.Path
        The files written.

    Raises
    ------
    InputError
        When a target cannot be written (nothing is then written).
    """
    out = Path(directory)
    files = _files(replays)
    exports = exports or {}
    for name in [*files, "timeline.png"]:
        _check_target(out, name)
    for name, export in exports.items():
        _check_target(out, f"missions/{name}/missions.json")
        check_export_targets(export, out / "missions" / name)
    for folder in sorted({(out / name).parent for name in files} | {out}):
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(
                "<argument>", "out", f"cannot create {folder}: {exc.strerror}"
            ) from None
    written = []
    for name, text in files.items():
        atomic_write_text(out / name, text, option="out")
        written.append(out / name)
    figure = timeline_figure(replays)
    atomic_write_with(
        out / "timeline.png",
        lambda temporary: render_figure(figure, temporary, "png"),
        option="out",
    )
    written.append(out / "timeline.png")
    for name, export in exports.items():
        written += write_export(export, out / "missions" / name)
    return written
