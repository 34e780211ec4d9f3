"""Benchmark: Steiner-MST's traffic satisfaction and relays against its maximum hop length.

The paper reports Steiner-MST at 75 / 45 / 22 % median traffic satisfaction (5 / 10 / 20
applications) without giving its hop length; ours defaults to the aligned range at the
threshold. This sweep runs ``--method steiner-mst --max-hop H`` on every 7th instance of each
size of the ``paradise`` suite (20 per size) and reports the median satisfaction and mean relays
per hop length, so that the default can be set against the paper's figure. Configurations the
verifier rejects (relays of two tree edges closer than the safety distance) are counted.

Run from the repository root (needs ``instances/paradise``, see ``skyhaul generate``)::

    python benchmarks/steiner_hop_sweep.py     # writes benchmarks/results/steiner_hop/
"""

from __future__ import annotations

import statistics
import sys
from pathlib import Path

from _common import provenance, write_csv

from skyhaul_opt import solve
from skyhaul_opt.errors import SkyhaulError
from skyhaul_opt.instance import read_instance
from skyhaul_opt.safe_output import atomic_write_text
from skyhaul_opt.suites import read_suite

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "steiner_hop"
HOPS = (None, 300.0, 200.0, 150.0, 100.0)
PAPER = {5: 75.0, 10: 45.0, 20: 22.0}


def main() -> int:
    """Sweep, print and write the report."""
    _, paths = read_suite(ROOT / "instances" / "paradise")
    rows = []
    for size in (5, 10, 20):
        chosen = [p for p in paths if p.stem.endswith(f"a{size:02d}")][::7]
        for hop in HOPS:
            for path in chosen:
                instance = read_instance(path)
                try:
                    result = solve(instance, "steiner-mst", None, max_hop_m=hop)
                except SkyhaulError:  # refused (a work limit)
                    result = None
                if result is None or result.report is None:
                    rows.append((size, hop, path.stem, None, None))
                    continue
                rows.append((size, hop, path.stem, result.relays, result.satisfaction))
            print(f"{size} apps, hop {hop}: done", flush=True)
    lines = [
        "# Steiner-MST against its maximum hop length (paradise, 20 instances per size)",
        "",
        "- command: `python benchmarks/steiner_hop_sweep.py`",
        f"- {provenance()}",
        "",
        "| apps | max hop | median satisfaction | mean relays | rejected | paper |",
        "|---|---|---|---|---|---|",
    ]
    for size in (5, 10, 20):
        for hop in HOPS:
            mine = [r for r in rows if r[0] == size and r[1] == hop]
            done = [r for r in mine if r[3] is not None]
            sat = statistics.median(100 * r[4] for r in done) if done else None
            relays = statistics.fmean(r[3] for r in done) if done else None
            label = "threshold range (default)" if hop is None else f"{hop:g} m"
            lines.append(
                f"| {size} | {label} | {'-' if sat is None else f'{sat:.1f} %'} |"
                f" {'-' if relays is None else f'{relays:.1f}'} | {len(mine) - len(done)} |"
                f" {PAPER[size]:g} % |"
            )
    lines.append("")
    text = "\n".join(lines)
    OUT.mkdir(parents=True, exist_ok=True)
    atomic_write_text(OUT / "report.md", text)
    write_csv(
        OUT / "results.csv", ["apps", "max_hop_m", "instance", "relays", "satisfaction"], rows
    )
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
