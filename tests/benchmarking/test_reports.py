"""The gap and sim reports on hand-written CSV rows, their output files, and the plots.

The sim rows cover every status (ok, target not met, no solution, error) and GS capacity
bounds below 1, above 1, unknown and absent (results made before the bound column).
"""

from __future__ import annotations

import matplotlib
import pytest

from skyhaul_opt.benchmarking import gap, sim
from skyhaul_opt.benchmarking.gap_report import gap_markdown, write_gap_outputs
from skyhaul_opt.benchmarking.plots import (
    plot_relay_gaps,
    plot_relays_cdf,
    plot_satisfaction_cdf,
)
from skyhaul_opt.benchmarking.sim_report import sim_markdown, write_sim_outputs
from skyhaul_opt.benchmarking.summary import fmt, mean, median, number, values

CONTEXT = {
    "suite": "tiny",
    "command": "skyhaul bench x tiny",
    "provenance": "commit abc1234, 2026-01-01, 2 cores, CPython 3.11.7",
    "jobs": 2,
    "suite_command": "skyhaul generate tiny --out tiny --seed 1",
    "parameters": "MILP time limit 20 s, HiGHS threads 1",
}


@pytest.fixture(autouse=True)
def agg_backend():
    """Draw off screen, and close every figure a test opens."""
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    yield
    plt.close("all")


def text(value) -> str:
    """A value as the results CSV writes it."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, float) else str(value)


# per instance: MILP (relays, status, bound), then per method (status, relays, lambda, sat)
GAP_INSTANCES = {
    "i1": ((2, "optimal", 2.0), {"two-step": 2, "air-part": 2, "maxcap": 3, "lns": 2}, 1, 2),
    "i2": ((2, "optimal", 2.0), {"two-step": 3, "air-part": 2, "maxcap": None, "lns": 2}, 1, 2),
    "i3": ((4, "time_limit", 3.0), {"two-step": 6, "air-part": 4, "maxcap": 5, "lns": 4}, 2, 3),
}
STEINER = {"i1": (1, 0.7, 0.5), "i2": (1, 0.8, 0.6), "i3": (2, 0.9, 0.9)}


def gap_rows(chain: int = 2) -> list[dict[str, str]]:
    rows = []
    for instance, ((milp, status, bound), heuristics, steiner, grid) in GAP_INSTANCES.items():
        proven = status == "optimal"
        common = {
            "task": f"{instance}.json",
            "task_rows": 7,
            "instance": instance,
            "apps": 2,
            "relay_radios": 3,
            "milp_status": status,
            "milp_relays": milp,
            "milp_bound": bound,
            "chain_bound": chain,
            "steiner_mst_relays": steiner,
            "grid_steiner": grid,
            "grid_steiner_status": "optimal",
        }
        for method, relays in [*heuristics.items(), ("milp", milp)]:
            ok = relays is not None
            gap_relays = relays - milp if ok else None
            rows.append(
                {
                    **common,
                    "method": method,
                    "status": "ok" if ok else "infeasible",
                    "relays": relays,
                    "lambda": 1.0 if ok else None,
                    "satisfaction": 1.0 if ok else None,
                    "gap_relays": gap_relays,
                    "gap_pct": 100.0 * gap_relays / milp if ok else None,
                    "optimal_relays": (gap_relays == 0) if ok and proven else None,
                }
            )
        relays, lam, satisfaction = STEINER[instance]
        for method, values_ in (
            ("steiner-mst", (relays, lam, satisfaction)),
            ("min-drone", (0, 1.0, 1.0)),
        ):
            rows.append(
                {
                    **common,
                    "method": method,
                    "status": "ok",
                    "relays": values_[0],
                    "lambda": values_[1],
                    "satisfaction": values_[2],
                    "gap_relays": None,
                    "gap_pct": None,
                    "optimal_relays": None,
                }
            )
    return [{k: text(v) for k, v in row.items()} for row in rows]


GAP_TIMES = [
    {"task": f"{i}.json", "task_rows": "7", "method": m, "seconds": repr(s)}
    for i in GAP_INSTANCES
    for m, s in (
        ("two-step", 0.25),
        ("air-part", 0.5),
        ("maxcap", 0.125),
        ("lns", 1.0),
        ("milp", 3.0),
    )
]


def line_starting(markdown: str, prefix: str) -> str:
    found = [line for line in markdown.splitlines() if line.startswith(prefix)]
    assert len(found) == 1, (prefix, found)
    return found[0]


def test_gap_rows_have_the_gap_fields():
    """The synthetic rows carry exactly the columns the gap CSV has."""
    assert set(gap_rows()[0]) == {"task", "task_rows", *gap.FIELDS}


def test_gap_report_headline_numbers():
    """Mean/median/max gap, mean gap %, solved and optimal counts per min-relay method."""
    markdown = gap_markdown(gap_rows(), GAP_TIMES, CONTEXT)
    assert "**the MILP proved optimality on 2 of 3 instances**" in markdown
    # two-step gaps 0, 1, 2 (pct 0, 50, 50); optimal on i1 only of the two proven
    assert line_starting(markdown, "| two-step |") == (
        "| two-step | 3/3 | 1 | 1 | 2 | 33.3 | 1/2 | 3 | 0.250 |"
    )
    assert line_starting(markdown, "| air-part |") == (
        "| air-part | 3/3 | 0 | 0 | 0 | 0 | 2/2 | 2 | 0.500 |"
    )
    # maxcap failed on i2: gaps 1, 1 (pct 50, 25)
    assert line_starting(markdown, "| maxcap |") == (
        "| maxcap | 2/3 | 1 | 1 | 1 | 37.5 | 0/2 | 4 | 0.125 |"
    )
    assert line_starting(markdown, "| lns |") == ("| lns | 3/3 | 0 | 0 | 0 | 0 | 2/2 | 2 | 1 |")
    assert "MILP: median 2 relays, median 3 s per instance" in markdown
    assert line_starting(markdown, "| steiner-mst |") == "| steiner-mst | 1 | 0.800 | 60 % |"
    assert line_starting(markdown, "| min-drone |") == "| min-drone | 0 | 1 | 100 % |"


def test_gap_report_lists_unproven_instances_and_checks_bounds():
    """The unproven table has best, bound and their gap; the bound checks read True."""
    markdown = gap_markdown(gap_rows(), GAP_TIMES, CONTEXT)
    assert (
        line_starting(markdown, "| i3 | time_limit |") == "| i3 | time_limit | 4 | 3 | 1 relays |"
    )
    assert "- chain bound <= every verified configuration at lambda = 1: True" in markdown
    assert "- grid Steiner optimum <= MILP optimum: True" in markdown
    assert "below on 2, above on 0 of 2 instances" in markdown
    assert line_starting(markdown, "| i1 | 2 |") == (
        "| i1 | 2 | 3 | 2 | 2 | 3 | 2 | 2 | optimal | 2 | 2 | 1 | 2 |"
    )
    assert line_starting(markdown, "| i2 | 2 |") == (
        "| i2 | 2 | 3 | 3 | 2 | - | 2 | 2 | optimal | 2 | 2 | 1 | 2 |"
    )
    for header in ("| method | solved |", "| instance | apps | radios |"):
        head = line_starting(markdown, header)
        rule = markdown.splitlines()[markdown.splitlines().index(head) + 1]
        assert rule.count("---") == head.count("|") - 1
    assert "- command: `skyhaul bench x tiny`" in markdown
    assert f"- {CONTEXT['provenance']}; 2 job(s)" in markdown


def test_gap_report_flags_a_chain_bound_above_a_configuration():
    """A chain bound above a verified relay count makes that check read False."""
    markdown = gap_markdown(gap_rows(chain=3), GAP_TIMES, CONTEXT)
    assert "- chain bound <= every verified configuration at lambda = 1: False" in markdown


def test_gap_report_when_every_instance_is_proven_and_pct_is_infinite():
    """No unproven instance gives the 'None' line; an infinite gap % is left out of the mean."""
    rows = [r for r in gap_rows() if r["instance"] != "i3"]
    zero = [
        {**r, "instance": "i0", "task": "i0.json", "milp_relays": "0", "milp_bound": "0.0"}
        for r in rows
        if r["instance"] == "i1"
    ]
    for r in zero:
        if r["method"] == "two-step":
            r.update(relays="1", gap_relays="1", gap_pct="inf", optimal_relays="false")
        elif r["method"] in ("air-part", "maxcap", "milp"):
            r.update(relays="0", gap_relays="0", gap_pct="0.0", optimal_relays="true")
    markdown = gap_markdown(rows + zero, [], CONTEXT)
    assert "None: every instance is solved to proven optimality on its grid." in markdown
    assert "**the MILP proved optimality on 3 of 3 instances**" in markdown
    # two-step gaps 0, 1, 1 -> mean 0.67; pct 0, 50 (inf dropped) -> 25.0
    assert line_starting(markdown, "| two-step |").startswith(
        "| two-step | 3/3 | 0.67 | 1 | 1 | 25"
    )


# sim: per instance (apps, relays per method, steiner satisfaction); two-step None = failed
SIM_INSTANCES = {
    "s1": (5, {"steiner-mst": 4, "maxcap": 10, "air-part": 6, "two-step": 3}, 0.5),
    "s2": (5, {"steiner-mst": 5, "maxcap": 12, "air-part": 6, "two-step": 3}, 0.75),
    "s3": (5, {"steiner-mst": 6, "maxcap": 14, "air-part": 7, "two-step": 7}, 0.9),
    "t1": (10, {"steiner-mst": 8, "maxcap": 20, "air-part": 12, "two-step": None}, 0.45),
}


def sim_rows() -> list[dict[str, str]]:
    rows = []
    for instance, (apps, relays, steiner) in SIM_INSTANCES.items():
        for method in sim.METHODS:
            count = relays[method]
            satisfaction = steiner if method == "steiner-mst" else 1.0
            rows.append(
                {
                    "task": f"{instance}.json",
                    "task_rows": 4,
                    "instance": instance,
                    "apps": apps,
                    "method": method,
                    "status": "ok" if count is not None else "infeasible",
                    "relays": count,
                    "lambda": satisfaction if count is not None else None,
                    "satisfaction": satisfaction if count is not None else None,
                    "bound": "inf",
                }
            )
    return [{k: text(v) for k, v in row.items()} for row in rows]


SIM_TIMES = [
    {"task": f"{instance}.json", "task_rows": "4", "method": method, "seconds": repr(seconds)}
    for instance, seconds in (("s1", 0.1), ("s2", 0.2), ("s3", 0.3), ("t1", 0.4))
    for method in sim.METHODS
]


def test_sim_rows_have_the_sim_fields():
    """The synthetic rows carry exactly the columns the sim CSV has."""
    assert set(sim_rows()[0]) == {"task", "task_rows", *sim.FIELDS}


def section(markdown: str, heading: str) -> list[str]:
    """The lines of the section ``## heading`` (up to the next heading)."""
    lines = markdown.splitlines()
    begin = lines.index(f"## {heading}") + 1
    rest = lines[begin:]
    return rest[: next((k for k, line in enumerate(rest) if line.startswith("## ")), len(rest))]


def section_line(markdown: str, heading: str, prefix: str) -> str:
    """The one line of section ``heading`` that starts with ``prefix``."""
    return line_starting("\n".join(section(markdown, heading)), prefix)


OUTCOMES = "Outcomes per method and size"
RELAYS = "Relays and satisfaction per method and size"
REACH = "Is lambda = 1 reachable?"
PAPER = "Side by side with the paper"


def test_sim_report_per_method_tables():
    """Outcome counts; mean/median relays at lambda 1, median verified relays, satisfaction, s."""
    markdown = sim_markdown(sim_rows(), SIM_TIMES, {**CONTEXT, "expected": 6})
    assert "- suite: 4 instances (6 in the suite)" in markdown
    assert section_line(markdown, OUTCOMES, "| steiner-mst | 5 |") == (
        "| steiner-mst | 5 | 3 | 3 | 0 | - | 0 |"
    )
    assert section_line(markdown, OUTCOMES, "| two-step | 10 |") == (
        "| two-step | 10 | 1 | 0 | 0 | - | 1 (infeasible 1) |"
    )
    assert section_line(markdown, RELAYS, "| steiner-mst | 5 |") == (
        "| steiner-mst | 5 | 5 | 5 | 5 | 75 % | 50 % | 0.200 |"
    )
    assert section_line(markdown, RELAYS, "| maxcap | 5 |") == (
        "| maxcap | 5 | 12 | 12 | 12 | 100 % | 100 % | 0.200 |"
    )
    assert section_line(markdown, RELAYS, "| two-step | 5 |") == (
        "| two-step | 5 | 4.3 | 3 | 3 | 100 % | 100 % | 0.200 |"
    )
    assert section_line(markdown, RELAYS, "| two-step | 10 |") == (
        "| two-step | 10 | - | - | - | - | - | 0.400 |"
    )
    for heading in (OUTCOMES, RELAYS, REACH, PAPER):
        head = next(line for line in section(markdown, heading) if line.startswith("| "))
        rule = section(markdown, heading)[section(markdown, heading).index(head) + 1]
        assert rule.count("---") == head.count("|") - 1, heading


def test_sim_report_side_by_side_with_the_paper():
    """Steiner-MST median satisfaction, the MaxCap ratio, the paired reductions, each with n."""
    markdown = sim_markdown(sim_rows(), SIM_TIMES, CONTEXT)
    steiner = "| Steiner-MST median traffic satisfaction |"
    assert section_line(markdown, PAPER, f"{steiner} 5 |") == f"{steiner} 5 | 75 % | 75 % | 3 |"
    assert section_line(markdown, PAPER, f"{steiner} 10 |") == f"{steiner} 10 | 45 % | 45 % | 1 |"
    ratio = "| MaxCap relays / Steiner-MST relays (ratio of means) |"
    assert section_line(markdown, PAPER, f"{ratio} 5 |") == f"{ratio} 5 | - | 2.40x | 3 |"
    assert section_line(markdown, PAPER, f"{ratio} 10 |") == f"{ratio} 10 | - | 2.50x | 1 |"
    air = (
        "| Air-Part: fewer relays than MaxCap (of means; median per instance), both at lambda = 1 |"
    )
    # 1 - (19/3)/12 = 47.2 %; per instance 40, 50, 50 %
    assert section_line(markdown, PAPER, f"{air} 5 |") == f"{air} 5 | 30-50 % | 47.2 %; 50 % | 3 |"
    sky = (
        "| SkyHaul: fewer relays than Air-Part (of means; median per instance), both at"
        " lambda = 1 |"
    )
    # 1 - (13/3)/(19/3) = 31.6 %; per instance 50, 50, 0 %
    assert section_line(markdown, PAPER, f"{sky} 5 |") == f"{sky} 5 | 15-40 % | 31.6 %; 50 % | 3 |"
    assert section_line(markdown, PAPER, f"{sky} 10 |") == f"{sky} 10 | 15-40 % | -; - | 0 |"
    full = "| SkyHaul at 100 % satisfaction |"
    assert section_line(markdown, PAPER, f"{full} 5 |") == f"{full} 5 | all | 3/3 instances | 3 |"
    assert markdown.endswith("![CDFs](sim.png)\n")


def test_sim_report_counts_failed_two_step_runs_against_full_satisfaction():
    """An instance where two-step found nothing counts as not at 100 % (0/1, not 0/0)."""
    markdown = sim_markdown(sim_rows(), SIM_TIMES, CONTEXT)
    full = "| SkyHaul at 100 % satisfaction |"
    assert section_line(markdown, PAPER, f"{full} 10 |") == f"{full} 10 | all | 0/1 instances | 1 |"


# finite GS: per instance the GS capacity bound ("" = unknown), then per chain method
# (status, relays, lambda); satisfaction is lambda + 0.05 (at most 1), Steiner-MST ok everywhere
NOT_MET = "target not met"
FINITE = {
    # every chain method reaches lambda 1
    "f1": ("1.5", {"maxcap": ("ok", 10, 1.0), "air-part": ("ok", 8, 1.0),
                   "two-step": ("ok", 6, 1.0)}),
    # bound < 1: proven unreachable
    "f2": ("0.8", {"maxcap": (NOT_MET, 12, 0.6), "air-part": (NOT_MET, 9, 0.7),
                   "two-step": (NOT_MET, 7, 0.7)}),
    # Air-Part reaches 1, the others do not: reached
    "f3": ("1.2", {"maxcap": (NOT_MET, 14, 0.9), "air-part": ("ok", 10, 1.0),
                   "two-step": (NOT_MET, 8, 0.95)}),
    # bound unknown, none reaches 1: not found
    "f4": ("", {"maxcap": ("no solution", None, None), "air-part": (NOT_MET, 11, 0.5),
                "two-step": (NOT_MET, 9, 0.5)}),
    # bound >= 1, none reaches 1: not found
    "f5": ("1.1", {"maxcap": ("error (ValueError)", None, None), "air-part": (NOT_MET, 8, 0.8),
                   "two-step": (NOT_MET, 6, 0.85)}),
}  # fmt: skip


def finite_rows(bound_column: bool = True) -> list[dict[str, str]]:
    """Rows of the FINITE instances (5 applications), as the CSV holds them."""
    rows = []
    for instance, (bound, chain) in FINITE.items():
        runs = {"steiner-mst": ("ok", 4, 0.3), **chain}
        for method in sim.METHODS:
            status, relays, lam = runs[method]
            row = {
                "task": f"{instance}.json",
                "task_rows": 4,
                "instance": instance,
                "apps": 5,
                "method": method,
                "status": status,
                "relays": relays,
                "lambda": lam,
                "satisfaction": None if lam is None else min(1.0, lam + 0.05),
                "bound": bound,
            }
            if not bound_column:
                del row["bound"]
            rows.append({k: text(v) for k, v in row.items()})
    return rows


def test_outcomes_count_ok_target_not_met_with_their_lambdas_and_no_result():
    """Per method: ok, target not met with the median and minimum best lambda, no result."""
    from skyhaul_opt.benchmarking.sim_figures import method_outcomes

    maxcap = method_outcomes(finite_rows(), "maxcap", 5)
    assert (maxcap.instances, maxcap.ok, maxcap.not_met, maxcap.no_results) == (5, 1, 2, 2)
    assert maxcap.no_result == {"error (ValueError)": 1, "no solution": 1}
    assert maxcap.median_not_met == pytest.approx(0.75) and maxcap.min_not_met == 0.6
    two_step = method_outcomes(finite_rows(), "two-step", 5)
    assert (two_step.ok, two_step.not_met, two_step.no_results) == (1, 4, 0)
    assert two_step.median_not_met == pytest.approx(0.775) and two_step.min_not_met == 0.5
    markdown = sim_markdown(finite_rows(), [], CONTEXT)
    assert section_line(markdown, OUTCOMES, "| maxcap | 5 |") == (
        "| maxcap | 5 | 5 | 1 | 2 | 0.750 / 0.600 | 2 (error (ValueError) 1, no solution 1) |"
    )
    assert section_line(markdown, OUTCOMES, "| air-part | 5 |") == (
        "| air-part | 5 | 5 | 2 | 3 | 0.700 / 0.500 | 0 |"
    )


def test_relays_at_lambda_one_and_over_every_verified_row_are_told_apart():
    """Relays at lambda 1 over the ok rows; median relays and satisfaction over all verified."""
    markdown = sim_markdown(finite_rows(), [], CONTEXT)
    # maxcap: ok f1 (10); verified f1, f2, f3 (10, 12, 14; satisfaction 100, 65, 95 %)
    assert section_line(markdown, RELAYS, "| maxcap | 5 |") == (
        "| maxcap | 5 | 10 | 10 | 12 | 95 % | 65 % | - |"
    )
    # air-part: ok f1, f3 (8, 10); verified 8, 9, 10, 11, 8 -> 9
    assert section_line(markdown, RELAYS, "| air-part | 5 |").startswith(
        "| air-part | 5 | 9 | 9 | 9 |"
    )


def test_reachability_counts_proven_unreachable_and_not_found():
    """Bound < 1 is proven unreachable; no chain method at 1 otherwise (or unknown) not found."""
    from skyhaul_opt.benchmarking.sim_figures import reachability

    r = reachability(finite_rows(), 5)
    assert (r.instances, r.bound_known, r.proven_unreachable) == (5, 4, 1)
    assert (r.reached, r.not_found, r.above_bound) == (2, 2, 0)
    markdown = sim_markdown(finite_rows(), [], CONTEXT)
    assert section_line(markdown, REACH, "| 5 |") == "| 5 | 5 | 4 | 1 | 2 | 2 | 0 |"
    assert "recorded for 4 of 5 instances; below 1 it proves lambda = 1 unreachable" in markdown
    full = "| SkyHaul at 100 % satisfaction |"
    assert section_line(markdown, PAPER, f"{full} 5 |") == (
        f"{full} 5 | all | 1/5 instances (lambda = 1 proven unreachable on 1) | 5 |"
    )


def test_a_verified_lambda_above_the_bound_is_flagged():
    """A verified configuration above its instance's rigorous bound is counted (a bug sign)."""
    from skyhaul_opt.benchmarking.sim_figures import reachability

    rows = finite_rows()
    for r in rows:
        if r["instance"] == "f2" and r["method"] == "two-step":
            r["lambda"] = "0.9"  # bound 0.8
    assert reachability(rows, 5).above_bound == 1


def test_results_without_a_bound_column_have_unknown_bounds():
    """Old CSVs have no bound: nothing is proven unreachable, and the report says so."""
    from skyhaul_opt.benchmarking.sim_figures import reachability

    rows = finite_rows(bound_column=False)
    r = reachability(rows, 5)
    assert (r.bound_known, r.proven_unreachable, r.reached, r.not_found) == (0, 0, 2, 3)
    markdown = sim_markdown(rows, [], CONTEXT)
    assert "- GS capacity bound: not recorded in these results" in markdown


def test_pairings_at_lambda_one_and_at_equal_lambda_state_their_n():
    """Both at lambda 1; or both verified at equal lambdas (unequal ones counted, not compared)."""
    from skyhaul_opt.benchmarking.sim_figures import paired_relays

    rows = finite_rows()
    air = paired_relays(rows, "air-part", "maxcap", 5)
    assert air.pairs == ((8.0, 10.0),) and air.median_reduction == pytest.approx(20.0)
    equal = paired_relays(rows, "air-part", "maxcap", 5, at_one=False)
    assert (equal.n, equal.unequal) == (1, 2)  # f2 and f3 at unequal lambdas
    sky = paired_relays(rows, "two-step", "air-part", 5)
    assert sky.n == 1 and sky.of_means == pytest.approx(25.0)
    equal = paired_relays(rows, "two-step", "air-part", 5, at_one=False)
    # f1 (6 vs 8), f2 (7 vs 9 at 0.7), f4 (9 vs 11 at 0.5); f3 and f5 unequal
    assert (equal.n, equal.unequal) == (3, 2)
    assert equal.median_reduction == pytest.approx(100 * (1 - 7 / 9))
    markdown = sim_markdown(rows, [], CONTEXT)
    sky_equal = (
        "| SkyHaul: fewer relays than Air-Part (median per instance), both verified at equal"
        " lambda |"
    )
    assert section_line(markdown, PAPER, f"{sky_equal} 5 |") == (
        f"{sky_equal} 5 | 15-40 % | 22.2 %; 2 more at unequal lambdas | 3 |"
    )
    air_one = (
        "| Air-Part: fewer relays than MaxCap (of means; median per instance), both at lambda = 1 |"
    )
    assert section_line(markdown, PAPER, f"{air_one} 5 |") == (
        f"{air_one} 5 | 30-50 % | 20.0 %; 20.0 % | 1 |"  # 100 * (1 - 8 / 10) < 20
    )
    assert "- SkyHaul at 100 % satisfaction: every instance with a two-step row" in markdown


def test_the_gs_reading_comes_from_the_context_else_from_the_suite_name():
    """The context's GS reading is shown; without it the suite name's, or 'unknown'."""
    given = sim_markdown(finite_rows(), [], {**CONTEXT, "ground_station": "enough: 3 radios"})
    assert "- GS reading: enough: 3 radios" in given
    named = sim_markdown(finite_rows(), [], {**CONTEXT, "suite": "paradise-enough1"})
    assert "- GS reading: enough+1 (from the suite name): M + 1 evenly spaced GS radios" in named
    unlimited = sim_markdown(finite_rows(), [], {**CONTEXT, "suite": "paradise"})
    assert "- GS reading: unlimited (from the suite name)" in unlimited
    assert "- GS reading: unknown (not recorded, and `tiny`" in sim_markdown([], [], CONTEXT)


def test_a_re_rendered_report_says_so_under_the_original_provenance():
    """context['rendered'] is its own line right after the run's provenance line."""
    markdown = sim_markdown(finite_rows(), [], {**CONTEXT, "rendered": "report re-rendered X"})
    lines = markdown.splitlines()
    at = lines.index(f"- {CONTEXT['provenance']}; 2 job(s)")
    assert lines[at + 1] == "- report re-rendered X"
    assert "re-rendered" not in sim_markdown(finite_rows(), [], CONTEXT)


def test_the_claims_name_the_instances_they_are_taken_over():
    """paper_claims: every claim at every size, each with its n and what n counts."""
    from skyhaul_opt.benchmarking.sim_claims import paper_claims

    figures = paper_claims(sim_rows())
    assert len(figures) == 7 * 2  # 7 claims (2 pairings per reduction), 2 sizes
    assert all(f.over for f in figures)
    ratio = [f for f in figures if f.claim.startswith("MaxCap relays")]
    assert [(f.size, f.ours, f.n) for f in ratio] == [(5, "2.40x", 3), (10, "2.50x", 1)]


def test_write_gap_outputs_writes_the_report_and_the_plot(tmp_path):
    """gap_report.md is the Markdown of gap_markdown; gap.png is a PNG; no temporary files."""
    write_gap_outputs(tmp_path, gap_rows(), GAP_TIMES, CONTEXT)
    assert (tmp_path / "gap_report.md").read_text() == gap_markdown(gap_rows(), GAP_TIMES, CONTEXT)
    assert (tmp_path / "gap.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["gap.png", "gap_report.md"]


def test_write_sim_outputs_writes_the_report_and_the_plot(tmp_path):
    """sim_report.md is the Markdown of sim_markdown; sim.png is a PNG; no temporary files."""
    write_sim_outputs(tmp_path, sim_rows(), SIM_TIMES, CONTEXT)
    assert (tmp_path / "sim_report.md").read_text() == sim_markdown(sim_rows(), SIM_TIMES, CONTEXT)
    assert (tmp_path / "sim.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sim.png", "sim_report.md"]


def test_the_cdf_plots_make_their_own_axes_and_draw_one_line_per_method_and_size():
    """ax=None gives a new Axes; one step line per (method, size) with data; x in % for sat."""
    from matplotlib.axes import Axes

    relays = plot_relays_cdf(sim_rows())
    assert isinstance(relays, Axes)
    labels = [line.get_label() for line in relays.get_lines()]
    assert len(labels) == 7 and "two-step, 10 apps" not in labels
    satisfaction = plot_satisfaction_cdf(sim_rows())
    assert isinstance(satisfaction, Axes) and satisfaction is not relays
    steiner = next(
        line for line in satisfaction.get_lines() if line.get_label() == "steiner-mst, 5 apps"
    )
    assert list(steiner.get_xdata()) == [50.0, 75.0, 90.0]
    assert list(steiner.get_ydata()) == pytest.approx([1 / 3, 2 / 3, 1.0])
    assert satisfaction.get_xlim() == (0, 102)


def test_the_plots_draw_on_a_given_axes():
    """With ax given, each function draws there and returns it."""
    import matplotlib.pyplot as plt

    _, (a, b, c) = plt.subplots(1, 3)
    assert plot_relays_cdf(sim_rows(), ax=a) is a
    assert plot_satisfaction_cdf(sim_rows(), ax=b) is b
    assert plot_relay_gaps(gap_rows(), ax=c) is c


def test_the_gap_plot_counts_instances_per_gap():
    """plot_relay_gaps(ax=None): per method, bars of how many instances are 0, 1, 2 above."""
    from matplotlib.axes import Axes

    ok = [r for r in gap_rows() if r["status"] == "ok"]
    ax = plot_relay_gaps(ok)
    assert isinstance(ax, Axes)
    heights = [p.get_height() for p in ax.patches]
    # two-step gaps 0, 1, 2; air-part 0, 0, 0; maxcap 1, 1; lns 0, 0, 0
    assert heights == [1, 1, 1, 3, 0, 0, 0, 2, 0, 3, 0, 0]


@pytest.mark.filterwarnings("ignore:No artists with labels found")
def test_the_plots_accept_no_rows():
    """Empty results still give Axes (nothing drawn)."""
    assert plot_relays_cdf([]).get_lines() == []
    assert plot_satisfaction_cdf([]).get_lines() == []
    assert len(plot_relay_gaps([]).patches) == 0


def test_summary_helpers():
    """CSV cells to numbers, medians and means of nothing are None, fmt drops .0."""
    assert number("") is None and number(None) is None and number("2.5") == 2.5
    assert values([{"a": "1"}, {"a": ""}, {"a": "3.5"}], "a") == [1.0, 3.5]
    assert median([]) is None and mean([]) is None and median([3, 1, 2]) == 2
    assert fmt(None) == "-" and fmt(2.0) == "2" and fmt(2.345) == "2.35" and fmt(1 / 3, 1) == "0.3"
