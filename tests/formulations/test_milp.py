"""solve_milp end to end: decoded and verified, seeds, warm starts, limits, exports, variants."""

from __future__ import annotations

import json
import math
import re
import time

import highspy
import numpy as np
import pytest

from skyhaul_opt.configuration import Configuration, NodePose, PathShare
from skyhaul_opt.errors import InputError, NoSolutionError
from skyhaul_opt.formulations import GridParameters, MilpOptions, solve_milp
from skyhaul_opt.heuristics import solve_min_drone, solve_orient
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.mip.highs import SolverSettings
from skyhaul_opt.verifier import verify

COARSE = GridParameters(
    ring_step_m=100, angle_step_deg=30, segment_step_m=100, corridor_m=60, yaw_count=4
)
QUIET = SolverSettings(threads=1)


def test_exp1_near_needs_one_relay_at_full_satisfaction(paper_instances):
    """At lambda = 1 exp1-near needs one relay; the decoded configuration verifies."""
    instance = paper_instances["exp1-near"]
    begin = time.perf_counter()
    out = solve_milp(instance, 1.0, MilpOptions(grid=COARSE, settings=QUIET))
    wall = time.perf_counter() - begin
    report = verify(instance, out.configuration, target=1.0)
    assert report.feasible and report.lam >= 1 - 1e-6
    assert out.statistics["status"] == "optimal" and out.statistics["objective"] == 1
    assert out.configuration.relay_count == 1
    split = ("tables_seconds", "build_seconds", "handoff_seconds", "milp_seconds")
    assert sum(out.statistics[key] for key in split) <= wall  # the parts, each counted once
    assert out.parameters["grid"]["ring_step_m"] == 100


def test_a_seed_makes_the_milp_never_worse_and_warm_starts_it(paper_instances):
    """exp1-far with one relay: the coarse grid alone reaches less than the seeded relay."""
    instance = paper_instances["exp1-far"]
    unseeded = solve_milp(instance, options=MilpOptions(grid=COARSE, budget=1, settings=QUIET))
    seed = _single_relay_seed(instance)
    seed_lambda = verify(instance, seed, target=0.0).lam
    seeded = solve_milp(
        instance, options=MilpOptions(grid=COARSE, budget=1, settings=QUIET, seeds=(seed,))
    )
    lam = verify(instance, seeded.configuration, target=0.0).lam
    assert lam >= seed_lambda - 1e-6
    assert lam >= verify(instance, unseeded.configuration, target=0.0).lam - 1e-6
    assert seed_lambda > 0.78  # DESIGN §2: one relay reaches ~0.79 at 360 m
    assert seeded.statistics["warm_start"] is True
    assert seeded.statistics["grid"]["seeded_sites"] == 1


def test_min_drone_seed_gives_its_exact_gs_yaw(paper_instances):
    """With MinDrone as seed and no relays allowed, the MILP reaches MinDrone's lambda."""
    instance = paper_instances["exp1-near"]
    seed = solve_min_drone(instance).configuration
    out = solve_milp(
        instance, options=MilpOptions(grid=COARSE, budget=0, settings=QUIET, seeds=(seed,))
    )
    assert verify(instance, out.configuration, 0.0).lam == pytest.approx(
        verify(instance, seed, 0.0).lam, abs=1e-6
    )


def test_infeasible_on_the_grid_is_reported(paper_instances):
    """No relays allowed and apps beyond direct reach at lambda = 1: NoSolutionError."""
    instance = paper_instances["exp1-far"]
    with pytest.raises(NoSolutionError, match="infeasible on this grid"):
        solve_milp(instance, 1.0, MilpOptions(grid=COARSE, settings=QUIET, relay_limit=0))


def test_a_time_limit_returns_an_incumbent_with_a_bound_or_says_none_was_found():
    """A larger instance with a 0.3 s limit never hangs: incumbent plus bound, or a message."""
    rng = np.random.default_rng(8)
    apps = [
        {
            "id": f"A{i}",
            "r": float(rng.uniform(300, 700)),
            "theta_deg": float(rng.uniform(0, 360)),
            "demand_mbps": 300.0,
        }
        for i in range(4)
    ]
    instance = instance_from_document(
        {
            "name": "big",
            "radio_profile": "wap60g-paper",
            "ground_station": {"radios": 3},
            "relays": {"radios": 3},
            "applications": apps,
        }
    )
    options = MilpOptions(settings=SolverSettings(time_limit=0.3, threads=1))
    try:
        out = solve_milp(instance, 1.0, options)
    except NoSolutionError as exc:
        assert "no incumbent found (time_limit)" in str(exc) or "infeasible" in str(exc)
        return
    stats = out.statistics
    assert stats["status"] in ("time_limit", "optimal")
    if stats["status"] == "time_limit":
        assert stats["proven_optimal"] is False and stats["bound"] is not None
        assert verify(instance, out.configuration, 1.0).feasible


def test_written_mps_resolves_to_the_same_objective(paper_instances, tmp_path):
    """The MPS file re-solves in highspy to the same objective; the map names the sites."""
    instance = paper_instances["exp3-after"]
    path = tmp_path / "model.mps"
    out = solve_milp(instance, 1.0, MilpOptions(grid=COARSE, settings=QUIET, write_model=str(path)))
    solver = highspy.Highs()
    solver.setOptionValue("output_flag", False)
    solver.readModel(str(path))
    solver.run()
    assert solver.getInfo().objective_function_value == pytest.approx(
        out.statistics["objective"], abs=1e-6
    )
    mapping = json.loads((tmp_path / "model.mps.map.json").read_text())
    assert mapping["nodes"]["GS"]["kind"] == "gs"
    assert any(v["kind"] == "site" for v in mapping["nodes"].values())
    assert "x[k,i,j]" in mapping["variables"]


def test_lp_export_through_pyomo(paper_instances, tmp_path):
    """--build pyomo writes an LP file with Pyomo's symbolic names."""
    instance = paper_instances["exp3-after"]
    path = tmp_path / "model.lp"
    solve_milp(
        instance,
        1.0,
        MilpOptions(grid=COARSE, settings=QUIET, build="pyomo", write_model=str(path)),
    )
    text = path.read_text()
    assert "time_sharing" in text and "capacity" in text


def test_splittable_routing_gives_verified_flows(paper_instances):
    """Splittable: fractions sum to one, the verifier accepts the flows, never worse."""
    instance = paper_instances["exp1-far"]
    options = dict(grid=COARSE, budget=1, settings=QUIET)
    whole = solve_milp(instance, options=MilpOptions(**options))
    split = solve_milp(instance, options=MilpOptions(splittable=True, **options))
    for shares in split.configuration.routes.values():
        assert sum(s.fraction for s in shares) == pytest.approx(1.0)
    report = verify(instance, split.configuration, target=0.0)
    assert report.feasible, report.reasons
    assert report.lam >= verify(instance, whole.configuration, 0.0).lam - 1e-6


def test_other_solvers_are_refused_clearly_when_missing(paper_instances):
    """--solver for a solver that is not installed is an InputError naming it."""
    with pytest.raises(InputError, match='solver "no-such-solver"'):
        solve_milp(
            paper_instances["exp1-near"],
            1.0,
            MilpOptions(grid=COARSE, solver="no-such-solver", settings=QUIET),
        )


def test_changing_the_thread_count_between_solves_works(paper_instances):
    """HiGHS's scheduler is reset when the thread count changes (DESIGN §8)."""
    instance = paper_instances["exp1-near"]
    for threads in (1, 2, 1):
        out = solve_milp(
            instance, 1.0, MilpOptions(grid=COARSE, settings=SolverSettings(threads=threads))
        )
        assert out.statistics["status"] == "optimal"


def _single_relay_seed(instance) -> Configuration:
    """The best single relay for exp1-far found by a small search (apps and GS aimed at it)."""
    best = None
    for x in np.arange(-20, 61, 4.0):
        for y in np.arange(140, 221, 4.0):
            o = solve_orient(
                (x, y),
                instance.relay_radios,
                np.vstack([[0.0, 0.0], instance.app_positions]),
                np.zeros(3),
                [900.0, 450.0, 450.0],
                instance.profile,
            )
            if best is None or o.lam > best[0]:
                best = (o.lam, x, y, o.yaw)
    _, x, y, yaw = best
    apps = [NodePose(a.id, a.x, a.y, math.atan2(y - a.y, x - a.x)) for a in instance.applications]
    return Configuration(
        NodePose("GS", 0, 0, math.atan2(y, x)),
        (NodePose("R1", x, y, yaw),),
        tuple(apps),
        {a.id: (PathShare((a.id, "R1", "GS"), 1.0),) for a in instance.applications},
    )


def test_a_warm_started_run_stopped_by_the_time_limit_keeps_its_incumbent(paper_instances):
    """With a seed and a 0.5 s limit the run stops with the incumbent, its bound and gap."""
    instance = paper_instances["exp1-far"]
    seed = _single_relay_seed(instance)
    options = MilpOptions(seeds=(seed,), settings=SolverSettings(time_limit=0.5, threads=1))
    out = solve_milp(instance, 0.75, options)
    stats = out.statistics
    assert stats["objective"] <= 1  # never worse than the seed
    assert stats["bound"] is not None
    if stats["status"] == "time_limit":
        assert stats["proven_optimal"] is False
    assert verify(instance, out.configuration, 0.75).feasible


@pytest.mark.parametrize("build", ["matrix", "pyomo"])
def test_highs_really_receives_the_warm_start(paper_instances, capfd, build):
    """HiGHS's own log says the MIP start is feasible, on both build paths.

    HiGHS up to 1.16.0 writes "MIP start solution is feasible"; 1.16.1 "Assessing feasibility
    of MIP solution ...: feasible".
    """
    instance = paper_instances["exp1-far"]
    seed = _single_relay_seed(instance)
    settings = SolverSettings(threads=1, log=True)
    out = solve_milp(
        instance, 0.75, MilpOptions(grid=COARSE, seeds=(seed,), settings=settings, build=build)
    )
    log = capfd.readouterr().out
    assert "MIP start solution is feasible" in log or re.search(
        r"Assessing feasibility of MIP solution .*: feasible", log
    ), log
    assert out.statistics["objective"] == 1


@pytest.mark.parametrize("build", ["matrix", "pyomo"])
@pytest.mark.parametrize("name", ["exp1-near", "exp3-before", "exp2"])
def test_the_lower_bound_floor_keeps_the_optimum(name, build, paper_instances):
    """lower_bounds adds proven bounds only: same optimum, floor <= optimum, bounds recorded."""
    instance = paper_instances[name]
    plain = solve_milp(instance, 1.0, MilpOptions(grid=COARSE, settings=QUIET, build=build))
    floored = solve_milp(
        instance, 1.0, MilpOptions(grid=COARSE, settings=QUIET, build=build, lower_bounds=True)
    )
    stats = floored.statistics
    assert plain.statistics["status"] == stats["status"] == "optimal"
    assert floored.configuration.relay_count == plain.configuration.relay_count
    assert stats["chain_bound"] <= stats["relay_floor"] <= floored.configuration.relay_count
    assert stats["grid_steiner_status"] == "optimal"
    assert stats["grid_steiner_relays"] <= floored.configuration.relay_count
    assert verify(instance, floored.configuration, target=1.0).feasible


def test_a_floor_is_a_constraint_of_the_model(paper_instances):
    """The floor row is really in the model: a floor above the optimum makes it worse."""
    from skyhaul_opt.formulations.grid import discretize
    from skyhaul_opt.formulations.matrix_model import build_matrix_model
    from skyhaul_opt.formulations.tables import build_tables
    from skyhaul_opt.formulations.variant import Variant
    from skyhaul_opt.mip.highs import solve_matrix_model

    instance = paper_instances["exp1-near"]
    tables = build_tables(instance, discretize(instance, COARSE), 1.0, None)
    variant = Variant(1.0)
    free = solve_matrix_model(build_matrix_model(tables, variant), QUIET)
    floored = solve_matrix_model(build_matrix_model(tables, variant, relay_floor=2), QUIET)
    assert round(free.objective) == 1
    assert floored.status == "optimal" and round(floored.objective) == 2
