"""Benchmark: build, handoff and solve time of the DCR MILP, Pyomo build vs matrix build.

For instances of growing size (synthetic, deterministic), both build paths construct the same
model from the same link tables; each is handed to HiGHS and solved with a time limit. Build
and handoff are measured as the median of several repetitions; the solve once per path. The
report gives model sizes, seconds, the ratios between the paths, the share of build + handoff
in the total, and the largest instance solved to proven optimality within the limit.

Run from the repository root::

    python benchmarks/milp_build_speed.py            # writes benchmarks/results/milp_build/

Options: ``--time-limit S`` (default 60), ``--repeats N`` (default 3), ``--quick`` (the two
smallest instances only).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from _common import median_seconds, provenance, write_csv

from skyhaul_opt.formulations.dcr_pyomo import build_pyomo_model
from skyhaul_opt.formulations.grid import GridParameters, discretize
from skyhaul_opt.formulations.matrix_model import build_matrix_model
from skyhaul_opt.formulations.pyomo_backend import solve_pyomo
from skyhaul_opt.formulations.tables import build_tables
from skyhaul_opt.formulations.variant import Variant
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.mip.highs import SolverSettings, solve_matrix_model, to_highs_lp
from skyhaul_opt.safe_output import atomic_write_text

OUT = Path(__file__).resolve().parent / "results" / "milp_build"

# (name, application (r, theta_deg, demand) list, relay radios)
SUITE = [
    ("1app-250m", [(250, 40, 450)], 2),
    ("2app-360m", [(360, 90, 450), (360, 78, 450)], 2),
    ("2app-450m", [(450, 30, 300), (420, 150, 300)], 3),
    ("3app-450m", [(450, 10, 250), (400, 130, 300), (430, 250, 250)], 3),
    ("3app-600m", [(600, 20, 250), (550, 140, 250), (580, 260, 250)], 3),
    ("4app-600m", [(600, 0, 200), (550, 90, 250), (580, 180, 200), (520, 270, 250)], 3),
]


def make_instance(name, apps, relay_radios):
    """A benchmark instance: GS with 3 radios, relays with 2 or 3."""
    return instance_from_document(
        {
            "name": name,
            "radio_profile": "wap60g-paper",
            "ground_station": {"radios": 3},
            "relays": {"radios": relay_radios},
            "applications": [
                {"id": f"A{i}", "r": r, "theta_deg": t, "demand_mbps": d}
                for i, (r, t, d) in enumerate(apps)
            ],
        },
        source=f"{name}.json",
    )


def run_instance(name, apps, radios, time_limit, repeats):
    """Both build paths on one instance; a dict of measurements."""
    instance = make_instance(name, apps, radios)
    grid = discretize(instance, GridParameters())
    tables = build_tables(instance, grid, 1.0)
    variant = Variant(1.0)
    settings = SolverSettings(time_limit=time_limit, threads=2)
    row = {"instance": name, "apps": len(apps), **tables.sizes()}

    matrix_build, matrix = median_seconds(lambda: build_matrix_model(tables, variant), repeats)
    matrix_handoff, _ = median_seconds(lambda: to_highs_lp(matrix), repeats)
    outcome = solve_matrix_model(matrix, settings)
    row.update(
        variables=matrix.shape[1],
        constraints=matrix.shape[0],
        nonzeros=int(matrix.matrix.nnz),
        matrix_build_s=matrix_build,
        matrix_handoff_s=outcome.handoff_seconds,
        matrix_solve_s=outcome.solve_seconds,
        matrix_status=outcome.status,
        matrix_objective=outcome.objective,
    )
    del matrix_handoff
    pyomo_build, built = median_seconds(lambda: build_pyomo_model(tables, variant), repeats)
    outcome = solve_pyomo(built, "highs", settings)
    row.update(
        pyomo_build_s=pyomo_build,
        pyomo_handoff_s=outcome.handoff_seconds,
        pyomo_solve_s=outcome.solve_seconds,
        pyomo_status=outcome.status,
        pyomo_objective=outcome.objective,
    )
    for path in ("matrix", "pyomo"):
        overhead = row[f"{path}_build_s"] + row[f"{path}_handoff_s"]
        row[f"{path}_overhead_share"] = overhead / (overhead + row[f"{path}_solve_s"])
    row["build_ratio_pyomo_over_matrix"] = row["pyomo_build_s"] / row["matrix_build_s"]
    row["handoff_ratio_pyomo_over_matrix"] = row["pyomo_handoff_s"] / max(
        row["matrix_handoff_s"], 1e-9
    )
    return row


def report(rows, args) -> str:
    """The Markdown report."""
    lines = [
        "# DCR MILP: build, handoff and solve time, Pyomo build vs matrix build",
        "",
        f"- command: `python benchmarks/milp_build_speed.py --time-limit {args.time_limit:g}"
        f" --repeats {args.repeats}{' --quick' if args.quick else ''}`",
        f"- {provenance()}, HiGHS threads 2",
        "- model: minimum relays at lambda = 1 on the default grid (polar 50 m / 15 deg, segment"
        " points every 50 m, 150 m corridor, 6 yaws per period), no seeds",
        "- build and handoff: median of the repetitions; solve: one run per path",
        "",
        "| instance | sites | yaw pairs | arcs | vars | rows | build matrix s | build pyomo s |"
        " ratio | handoff matrix s | handoff pyomo s | solve matrix s | solve pyomo s |"
        " status | relays | overhead share matrix | overhead share pyomo |",
        "|---|" + "---|" * 16,
    ]
    for r in rows:
        lines.append(
            f"| {r['instance']} | {r['sites']} | {r['yaw_pairs']} | {r['arcs']} |"
            f" {r['variables']} | {r['constraints']} | {r['matrix_build_s']:.3f} |"
            f" {r['pyomo_build_s']:.3f} | {r['build_ratio_pyomo_over_matrix']:.0f}x |"
            f" {r['matrix_handoff_s']:.3f} | {r['pyomo_handoff_s']:.3f} |"
            f" {r['matrix_solve_s']:.2f} | {r['pyomo_solve_s']:.2f} | {r['matrix_status']} |"
            f" {r['matrix_objective']} | {r['matrix_overhead_share']:.1%} |"
            f" {r['pyomo_overhead_share']:.1%} |"
        )
    solved = [r for r in rows if r["matrix_status"] == "optimal"]
    lines.append("")
    if solved:
        largest = max(solved, key=lambda r: r["variables"])
        lines.append(
            f"Largest instance solved to proven optimality within {args.time_limit:g} s:"
            f" **{largest['instance']}** ({largest['variables']} variables), build + handoff"
            f" {largest['matrix_overhead_share']:.1%} of the total on the matrix path,"
            f" {largest['pyomo_overhead_share']:.1%} on the Pyomo path."
        )
    else:
        lines.append(f"No instance was solved to proven optimality within {args.time_limit:g} s.")
    lines.append("")
    return "\n".join(lines)


def main() -> int:
    """Run the suite, print and write the report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    suite = SUITE[:2] if args.quick else SUITE
    rows = []
    for name, apps, radios in suite:
        row = run_instance(name, apps, radios, args.time_limit, args.repeats)
        rows.append(row)
        print(
            f"{name}: {row['variables']} vars, build matrix {row['matrix_build_s']:.3f} s /"
            f" pyomo {row['pyomo_build_s']:.3f} s, handoff {row['matrix_handoff_s']:.3f} /"
            f" {row['pyomo_handoff_s']:.3f} s, solve {row['matrix_solve_s']:.1f} /"
            f" {row['pyomo_solve_s']:.1f} s, {row['matrix_status']} {row['matrix_objective']}",
            flush=True,
        )
    OUT.mkdir(parents=True, exist_ok=True)
    text = report(rows, args)
    atomic_write_text(OUT / "report.md", text)
    write_csv(OUT / "results.csv", list(rows[0]), [list(r.values()) for r in rows])
    print()
    print(text)
    return 0


if __name__ == "__main__":
    np.seterr(all="ignore")
    sys.exit(main())
