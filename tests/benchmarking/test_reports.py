"""The gap and sim reports on hand-written CSV rows, their output files, and the plots."""

from __future__ import annotations

import matplotlib
import pytest

from skyhaul_opt.benchmarking import gap, sim
from skyhaul_opt.benchmarking.gap_report import gap_markdown, write_gap_outputs
from skyhaul_opt.benchmarking.sim_report import sim_markdown, write_sim_outputs
from skyhaul_opt.benchmarking.summary import fmt, mean, median, number, values
from skyhaul_opt.plotting.benchmarks import (
    plot_relay_gaps,
    plot_relays_cdf,
    plot_satisfaction_cdf,
)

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
    "i1": ((2, "optimal", 2.0), {"two-step": 2, "air-part": 2, "maxcap": 3}, 1, 2),
    "i2": ((2, "optimal", 2.0), {"two-step": 3, "air-part": 2, "maxcap": None}, 1, 2),
    "i3": ((4, "time_limit", 3.0), {"two-step": 6, "air-part": 4, "maxcap": 5}, 2, 3),
}
STEINER = {"i1": (1, 0.7, 0.5), "i2": (1, 0.8, 0.6), "i3": (2, 0.9, 0.9)}


def gap_rows(chain: int = 2) -> list[dict[str, str]]:
    rows = []
    for instance, ((milp, status, bound), heuristics, steiner, grid) in GAP_INSTANCES.items():
        proven = status == "optimal"
        common = {
            "task": f"{instance}.json",
            "task_rows": 6,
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
    {"task": f"{i}.json", "task_rows": "6", "method": m, "seconds": repr(s)}
    for i in GAP_INSTANCES
    for m, s in (("two-step", 0.25), ("air-part", 0.5), ("maxcap", 0.125), ("milp", 3.0))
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
        "| i1 | 2 | 3 | 2 | 2 | 3 | 2 | optimal | 2 | 2 | 1 | 2 |"
    )
    assert line_starting(markdown, "| i2 | 2 |") == (
        "| i2 | 2 | 3 | 3 | 2 | - | 2 | optimal | 2 | 2 | 1 | 2 |"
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


def test_sim_report_per_method_table():
    """Found counts, mean/median relays, median and 10th percentile satisfaction, median s."""
    markdown = sim_markdown(sim_rows(), SIM_TIMES, {**CONTEXT, "expected": 6})
    assert "- suite: 4 instances (6 in the suite)" in markdown
    assert line_starting(markdown, "| steiner-mst | 5 |") == (
        "| steiner-mst | 5 | 3/3 | 5 | 5 | 75 % | 50 % | 0.200 |"
    )
    assert line_starting(markdown, "| maxcap | 5 |") == (
        "| maxcap | 5 | 3/3 | 12 | 12 | 100 % | 100 % | 0.200 |"
    )
    assert line_starting(markdown, "| two-step | 5 |") == (
        "| two-step | 5 | 3/3 | 4.3 | 3 | 100 % | 100 % | 0.200 |"
    )
    assert line_starting(markdown, "| two-step | 10 |") == (
        "| two-step | 10 | 0/1 | - | - | - % | - % | 0.400 |"
    )


def test_sim_report_side_by_side_with_the_paper():
    """Steiner-MST median satisfaction in %, the MaxCap ratio and the paired reductions."""
    markdown = sim_markdown(sim_rows(), SIM_TIMES, CONTEXT)
    steiner = "| Steiner-MST median traffic satisfaction |"
    assert line_starting(markdown, f"{steiner} 5 |") == f"{steiner} 5 | 75 % | 75 % |"
    assert line_starting(markdown, f"{steiner} 10 |") == f"{steiner} 10 | 45 % | 45 % |"
    ratio = "| MaxCap relays / Steiner-MST relays (means) |"
    assert line_starting(markdown, f"{ratio} 5 |") == f"{ratio} 5 | - | 2.40x |"
    assert line_starting(markdown, f"{ratio} 10 |") == f"{ratio} 10 | - | 2.50x |"
    air = "| Air-Part: fewer relays than MaxCap (of means; median per instance) |"
    # 1 - (19/3)/12 = 47.2 %; per instance 40, 50, 50 %
    assert line_starting(markdown, f"{air} 5 |") == f"{air} 5 | 30-50 % | 47.2 %; 50 % |"
    skyhaul = "| SkyHaul: fewer relays than Air-Part (of means; median per instance) |"
    # 1 - (13/3)/(19/3) = 31.6 %; per instance 50, 50, 0 %
    assert line_starting(markdown, f"{skyhaul} 5 |") == f"{skyhaul} 5 | 15-40 % | 31.6 %; 50 % |"
    assert line_starting(markdown, f"{skyhaul} 10 |") == f"{skyhaul} 10 | 15-40 % | - %; - % |"
    full = "| SkyHaul at 100 % satisfaction |"
    assert line_starting(markdown, f"{full} 5 |") == f"{full} 5 | all | 3/3 instances |"
    assert markdown.endswith("![CDFs](sim.png)\n")


def test_sim_report_counts_failed_two_step_runs_against_full_satisfaction():
    """An instance where two-step found nothing counts as not at 100 % (0/1, not 0/0)."""
    markdown = sim_markdown(sim_rows(), SIM_TIMES, CONTEXT)
    full = "| SkyHaul at 100 % satisfaction |"
    assert line_starting(markdown, f"{full} 10 |") == f"{full} 10 | all | 0/1 instances |"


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
    # two-step gaps 0, 1, 2; air-part 0, 0, 0; maxcap 1, 1
    assert heights == [1, 1, 1, 3, 0, 0, 0, 2, 0]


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
