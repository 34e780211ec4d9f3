"""Benchmark: the paper's equal split over several GSs against one GS per application.

On every instance of the committed ``small-multi`` suite and on the first topology of every
zone of ``paradise-multi`` with 5 applications (14 instances), in one run: ``two-step`` with the
paper's rule (add the candidate GS of highest marginal utility until the demands are met),
``two-step`` with ``gs_stop="utility"`` (add while the utility rises, so that every set of GSs
is tried with the equal split), and ``two-step-assign`` (each application to one GS). Every
configuration is verified by ``sk.solve``. The report gives each method's relays per instance,
how many sets with more than one GS the equal split was tried on and verified on, and why the
others failed (grouped by the first reason the verifier gives).

Run from the repository root::

    python benchmarks/equal_split.py      # writes benchmarks/results/small-multi/equal_split.md
"""

from __future__ import annotations

import re
import statistics
import sys
import time
from collections import Counter
from pathlib import Path

from _common import provenance

import skyhaul_opt as sk
from skyhaul_opt.safe_output import atomic_write_text

ROOT = Path(__file__).resolve().parents[1]
SUITES = {  # report section -> (folder, file pattern, how it was generated)
    "small-multi": (
        ROOT / "instances" / "small-multi",
        "small-multi-*.json",
        "skyhaul generate small-multi --out instances/small-multi --seed 1",
    ),
    "paradise-multi, 5 applications, topology 1 of each zone": (
        ROOT / "instances" / "paradise-multi",
        "paradise-multi-z*-t01-a05.json",
        "skyhaul generate paradise-multi --out instances/paradise-multi --seed 1",
    ),
}
OUT = ROOT / "benchmarks" / "results" / "small-multi"
RUNS = {  # label -> (method, parameters)
    "two-step (paper's rule)": ("two-step", {}),
    "two-step, gs_stop=utility": ("two-step", {"gs_stop": "utility"}),
    "two-step-assign": ("two-step-assign", {}),
}


def failure_kind(reason: str) -> str:
    """The first verifier reason of a failed equal split, grouped."""
    found = re.match(r"merged configuration: link (\S+)-(\S+): below", reason)
    if found:
        ends = {found.group(1), found.group(2)}
        app = any(end.startswith("A") and end[1:].isdigit() for end in ends)
        return "a link at an application's one radio below the threshold" if app else reason
    if "uplink" in reason:
        return "an uplink overloaded"
    if "no GS yaw" in reason:
        return "no GS yaw gives chains for the split demands"
    return reason


def suite_section(title: str, folder: Path, pattern: str, command: str) -> list[str]:
    """Run the three methods on every instance of one suite; the report's section."""
    files = sorted(folder.glob(pattern))
    rows = []
    tried_splits = verified_splits = 0
    kinds: Counter[str] = Counter()
    seconds: dict[str, list[float]] = {label: [] for label in RUNS}
    missed: Counter[str] = Counter()
    for path in files:
        instance = sk.read_instance(path)
        row = {"instance": path.stem}
        for label, (method, parameters) in RUNS.items():
            begin = time.perf_counter()
            result = sk.solve(instance, method, **parameters)
            seconds[label].append(time.perf_counter() - begin)
            # sk.solve verified it (below the target: at the lambda it reaches)
            row[f"{label} relays"] = None
            if result.configuration is None:
                row[label] = "no solution"
                missed[label] += 1
                continue
            gss = [g.id for g in result.configuration.ground_stations]
            row[label] = f"{result.configuration.relay_count} ({', '.join(gss)})"
            if not result.feasible:
                row[label] += f", lambda {result.report.lam:.2f}: target not met"
                missed[label] += 1
            else:
                row[f"{label} relays"] = result.configuration.relay_count
            if parameters.get("gs_stop") == "utility":
                for iteration in result.solution.statistics["iterations"]:
                    for trial in iteration["tried"]:
                        if len(trial["sites"]) > 1:
                            tried_splits += 1
                            verified_splits += trial["met"]
                            if not trial["met"]:
                                kinds[failure_kind(trial.get("failure", ""))] += 1
        rows.append(row)
        print(f"{path.stem}: " + "; ".join(row[label] for label in RUNS), file=sys.stderr)
    labels = list(RUNS)
    # relay counts of the instances every method serves at lambda = 1
    both = [row for row in rows if all(row[f"{label} relays"] is not None for label in labels)]
    paper, utility, assign = ([row[f"{label} relays"] for row in both] for label in labels)
    more = sum(p > a for p, a in zip(paper, assign, strict=True))
    lines = [
        f"## {title}",
        "",
        f"{len(files)} instances (`{pattern}` of `{folder.relative_to(ROOT).as_posix()}`,"
        f" `{command}`), lambda = 1, every configuration verified.",
        "",
        f"| method | total relays ({len(both)} instances all serve) | median relays |"
        " instances using more than one GS | target not met or no solution | median s |",
        "|---|---|---|---|---|---|",
    ]
    for label, relays in zip(labels, (paper, utility, assign), strict=True):
        several = sum(", " in row[label].split(")")[0] for row in rows if "(" in row[label])
        lines.append(
            f"| {label} | {sum(relays)} | {statistics.median(relays) if relays else '-'} |"
            f" {several} |"
            f" {missed[label]} | {statistics.median(seconds[label]):.2f} |"
        )
    lines += [
        "",
        f"On the {len(both)} instances that every method serves at lambda = 1, the paper's"
        f" rule needs more relays than two-step-assign on {more} ({sum(paper)} against"
        f" {sum(assign)} in total). With `gs_stop=utility` the"
        f" equal split was tried on {tried_splits} sets of two or more GSs and verified on"
        f" {verified_splits}.",
        "",
        "Why the equal splits failed (the verifier's first reason, grouped):",
        "",
        *(f"- {kind}: {count}" for kind, count in kinds.most_common()),
        "",
        "| instance | " + " | ".join(labels) + " |",
        "|---|" + "---|" * len(labels),
        *("| " + " | ".join([row["instance"], *(row[x] for x in labels)]) + " |" for row in rows),
        "",
    ]
    return lines


def main() -> int:
    """Run every suite; print and write the report."""
    lines = [
        "# The paper's equal split over several GSs",
        "",
        "- command: `python benchmarks/equal_split.py`",
        f"- {provenance()}",
        "- methods: " + ", ".join(f"`{label}`" for label in RUNS) + "; each instance's three"
        " runs one after the other in this one run",
        "",
        "An application UAV has one radio; an equal split sends a share of each of its"
        " sessions toward every GS in use, and the radial step starts each share's chain on"
        " the straight line to its GS, so the first hops toward GSs in different directions"
        " cannot share that radio's beam. The joint contraction could merge them into one"
        " shared first relay, but it starts only from a verified configuration.",
        "",
    ]
    for title, (folder, pattern, command) in SUITES.items():
        lines += suite_section(title, folder, pattern, command)
    text = "\n".join(lines)
    print(text)
    OUT.mkdir(parents=True, exist_ok=True)
    atomic_write_text(OUT / "equal_split.md", text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
