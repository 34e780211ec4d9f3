"""Hand-computed cases for the verifier (DESIGN §1, §2 and §6).

Every expected number is computed here, from the capacity formula typed out with the
``wap60g-paper`` coefficients, never by asking the package's profile.
"""

from __future__ import annotations

import math

import pytest

from skyhaul_opt.configuration.model import Configuration, NodePose, PathShare
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.verifier import verify

# wap60g-paper, DESIGN §2 (stored as the fractions the design's decimals round); d = e = 0.
COEF_A = -1 / 176
COEF_B = -3 / 52
COEF_C = -45 / 572
COEF_F = 11100 / 11
THRESHOLD = 100.0
CAP_MAX = 1000.0
REL = 1e-9


def cap_formula(dist: float, alpha_u_deg: float, alpha_v_deg: float) -> float:
    """Cap(D, au, av) = f + a D^2 + g(au) + g(av), g = b alpha^2 + c |alpha| D (degrees)."""

    def g(alpha: float) -> float:
        return COEF_B * alpha**2 + COEF_C * abs(alpha) * dist

    raw = COEF_F + COEF_A * dist**2 + g(alpha_u_deg) + g(alpha_v_deg)
    return 0.0 if raw < THRESHOLD else min(raw, CAP_MAX)


BACK_TO_BACK = {"radios": 2, "offsets_deg": [0, 180]}


def app(app_id: str, x: float, y: float, demand: float, direction: str = "upstream") -> dict:
    return {"id": app_id, "x": x, "y": y, "demand_mbps": demand, "direction": direction}


def make_instance(apps: list[dict], gs: dict | None = None, relays: dict | None = None):
    return instance_from_document(
        {
            "name": "verifier-test",
            "radio_profile": "wap60g-paper",
            "ground_station": gs if gs is not None else dict(BACK_TO_BACK),
            "relays": relays if relays is not None else dict(BACK_TO_BACK),
            "applications": apps,
        },
        source="test",
    )


def aimed(node_id: str, x: float, y: float, tx: float = 0.0, ty: float = 0.0) -> NodePose:
    """A UAV at (x, y) whose radio 0 points at (tx, ty) (default: the GS)."""
    return NodePose(node_id, x, y, math.atan2(ty - y, tx - x))


def gs(yaw: float = 0.0) -> NodePose:
    return NodePose("GS", 0.0, 0.0, yaw)


def polar(r: float, theta_deg: float) -> tuple[float, float]:
    t = math.radians(theta_deg)
    return r * math.cos(t), r * math.sin(t)


def one_link(links, u, v):
    found = [lk for lk in links if {lk.u, lk.v} == {u, v}]
    assert len(found) == 1, f"expected one link {u}-{v}, got {found}"
    return found[0]


def radio_map(report) -> dict[str, object]:
    return {r.label: r for r in report.radios}


def test_profile_is_the_one_the_formula_types():
    """The bundled profile carries exactly the coefficients this file's formula types out."""
    profile = make_instance([app("APP1", 100.0, 0.0, 100.0)]).profile
    assert (profile.a, profile.b, profile.c) == pytest.approx((COEF_A, COEF_B, COEF_C), rel=REL)
    assert (profile.d, profile.e) == (0.0, 0.0)
    assert profile.f == pytest.approx(COEF_F, rel=REL)
    assert (profile.threshold, profile.cap) == (THRESHOLD, CAP_MAX)


# --- 1. one application straight to the GS ------------------------------------------------


def _direct_300():
    instance = make_instance([app("APP1", 300.0, 0.0, 600.0)])
    config = Configuration.with_paths(
        gs(0.0), [], [aimed("APP1", 300.0, 0.0)], {"APP1": ["APP1", "GS"]}
    )
    return instance, config


def test_direct_aligned_link_numbers():
    """One app 300 m east of the GS, both ends aligned: every per-link/radio number by hand.

    C = f + a D^2 = 11100/11 - 300^2/176 = (177600 - 90000)/176 = 87600/176 = 497.7273 Mbps;
    load = 600; air-time = 600/497.7273 = 1.20548 on the app radio and on GS radio 0;
    lambda = C/T = 497.7273/600 = 0.829545 < 1; throughput = lambda * 600 = C.
    """
    instance, config = _direct_300()
    report = verify(instance, config, target=0.8)
    expected_cap = 87600 / 176  # = 497.7272...
    assert expected_cap == pytest.approx(cap_formula(300.0, 0.0, 0.0), rel=REL)
    (link,) = report.links
    assert link.distance == pytest.approx(300.0, rel=REL)
    assert link.alpha_u == pytest.approx(0.0, abs=1e-12)
    assert link.alpha_v == pytest.approx(0.0, abs=1e-12)
    assert (link.radio_u, link.radio_v) == (0, 0)
    assert link.capacity == pytest.approx(expected_cap, rel=REL)
    assert link.load == pytest.approx(600.0, rel=REL)
    assert link.airtime == pytest.approx(600 / expected_cap, rel=REL)  # 1.20548
    radios = radio_map(report)
    assert set(radios) == {"APP1#0", "GS#0"}
    for radio in radios.values():
        assert radio.utilization == pytest.approx(600 / expected_cap, rel=REL)
        assert not radio.overloaded  # 1.20548 * 0.8 = 0.964 <= 1
    assert report.lam == pytest.approx(expected_cap / 600, rel=REL)  # 0.829545
    assert report.lam < 1
    (session,) = report.sessions
    assert session.valid
    assert session.throughput == pytest.approx(expected_cap, rel=1e-7)  # 0.829545 * 600
    assert session.satisfaction == pytest.approx(expected_cap / 600, rel=1e-7)
    assert report.traffic_satisfaction == pytest.approx(expected_cap / 600, rel=1e-7)


def test_direct_feasible_at_its_lambda_infeasible_at_one():
    """At lambda = 497.7273/600 = 0.8295 it meets target 0.8 (and exactly lambda), not 1.

    At target 1 both radios (utilization 1.2055 > 1) are overloaded and lambda is below 1.
    """
    instance, config = _direct_300()
    lam = (87600 / 176) / 600  # 0.829545...
    assert verify(instance, config, target=0.8).feasible
    at_lambda = verify(instance, config, target=lam)
    assert at_lambda.feasible, at_lambda.reasons
    assert at_lambda.reasons == []

    report = verify(instance, config, target=1.0)
    assert not report.feasible
    assert report.lam == pytest.approx(lam, rel=REL)
    below = [r for r in report.reasons if "below the target" in r]
    assert len(below) == 1
    assert "0.829545" in below[0]
    overloaded = sorted(r for r in report.reasons if "overloaded" in r)
    assert len(overloaded) == 2
    assert "APP1#0" in overloaded[0]
    assert "GS#0" in overloaded[1]
    assert all("1.2055" in r for r in overloaded)  # 600 / 497.7273 = 1.20548
    assert all(radio.overloaded for radio in report.radios)


def test_direct_light_demand_lambda_capped_at_one():
    """At 300 m a 300 Mbps demand uses 300/497.73 = 0.603 of each radio: lambda is 1, not 1.66."""
    instance = make_instance([app("APP1", 300.0, 0.0, 300.0)])
    config = Configuration.with_paths(
        gs(), [], [aimed("APP1", 300.0, 0.0)], {"APP1": ["APP1", "GS"]}
    )
    report = verify(instance, config)
    cap = cap_formula(300.0, 0.0, 0.0)  # 497.7273
    assert report.feasible, report.reasons
    assert report.lam == 1.0
    assert max(r.utilization for r in report.radios) == pytest.approx(300 / cap, rel=REL)
    assert report.sessions[0].throughput == pytest.approx(300.0, rel=1e-7)


# --- 2. two applications sharing one GS radio ---------------------------------------------


def test_two_apps_share_one_gs_radio():
    """Two apps at 150 m, +-6 deg off GS radio 0: lambda = 1 / (T1/C + T2/C), fair split.

    Each link: app end aligned, GS end 6 deg off:
    C = 11100/11 - 150^2/176 - 3/52*36 - 45/572*6*150
      = 1009.0909 - 127.8409 - 2.0769 - 70.8042 = 808.3689 Mbps.
    GS radio 0 utilization = 450/C + 450/C = 900/808.3689 = 1.11335 -> lambda = 0.898188;
    max-min fair: both sessions sit on the one bottleneck, each gets lambda * 450 = 404.18.
    """
    p1, p2 = polar(150.0, 6.0), polar(150.0, -6.0)
    instance = make_instance([app("APP1", *p1, 450.0), app("APP2", *p2, 450.0)])
    config = Configuration.with_paths(
        gs(0.0),
        [],
        [aimed("APP1", *p1), aimed("APP2", *p2)],
        {"APP1": ["APP1", "GS"], "APP2": ["APP2", "GS"]},
    )
    report = verify(instance, config, target=0.85)
    cap = COEF_F - 150**2 / 176 - 3 / 52 * 36 - 45 / 572 * 6 * 150  # 808.3689
    assert cap == pytest.approx(cap_formula(150.0, 0.0, 6.0), rel=REL)
    assert cap == pytest.approx(808.3689, abs=1e-4)
    for app_id, sign in (("APP1", 1), ("APP2", -1)):
        link = one_link(report.links, app_id, "GS")
        assert link.distance == pytest.approx(150.0, rel=REL)
        assert link.alpha_u == pytest.approx(0.0, abs=1e-12)  # the app aims at the GS
        assert link.alpha_v == pytest.approx(sign * math.radians(6.0), rel=1e-9)
        assert link.radio_v == 0
        assert link.capacity == pytest.approx(cap, rel=REL)
        assert link.load == pytest.approx(450.0, rel=REL)
    radios = radio_map(report)
    assert set(radios) == {"APP1#0", "APP2#0", "GS#0"}
    assert len(radios["GS#0"].links) == 2
    assert radios["GS#0"].utilization == pytest.approx(900 / cap, rel=REL)  # 1.11335
    assert radios["APP1#0"].utilization == pytest.approx(450 / cap, rel=REL)  # 0.55667
    lam = 1 / (450 / cap + 450 / cap)  # 0.898188
    assert report.lam == pytest.approx(lam, rel=REL)
    assert report.feasible, report.reasons
    throughputs = report.throughputs()
    assert throughputs["APP1"] == pytest.approx(cap / 2, rel=1e-7)  # 404.18
    assert throughputs["APP2"] == pytest.approx(cap / 2, rel=1e-7)
    assert not verify(instance, config, target=0.9).feasible  # 0.8982 < 0.9


def test_independent_bottlenecks_max_min_fair():
    """Sessions on different GS radios get different max-min fair levels.

    APP1 at 300 m east alone on GS radio 0: C1 = 87600/176 = 497.727, demand 600 -> its level
    is C1/600 = 0.829545 (this is lambda). APP2, APP3 at 150 m, 180 +- 6 deg on GS radio 1:
    C2 = 808.3689, 450 each -> their level is C2/900 = 0.898188 > lambda: they rise past it.
    """
    p2, p3 = polar(150.0, 186.0), polar(150.0, 174.0)
    instance = make_instance(
        [app("APP1", 300.0, 0.0, 600.0), app("APP2", *p2, 450.0), app("APP3", *p3, 450.0)]
    )
    config = Configuration.with_paths(
        gs(0.0),
        [],
        [aimed("APP1", 300.0, 0.0), aimed("APP2", *p2), aimed("APP3", *p3)],
        {a: [a, "GS"] for a in ("APP1", "APP2", "APP3")},
    )
    report = verify(instance, config, target=0.8)
    c1 = 87600 / 176  # 497.727
    c2 = COEF_F - 150**2 / 176 - 3 / 52 * 36 - 45 / 572 * 6 * 150  # 808.3689
    radios = radio_map(report)
    assert radios["GS#0"].utilization == pytest.approx(600 / c1, rel=REL)
    assert radios["GS#1"].utilization == pytest.approx(900 / c2, rel=REL)
    assert report.lam == pytest.approx(c1 / 600, rel=REL)
    throughputs = report.throughputs()
    assert throughputs["APP1"] == pytest.approx(c1, rel=1e-7)  # 0.829545 * 600
    assert throughputs["APP2"] == pytest.approx(c2 / 2, rel=1e-7)  # 0.898188 * 450
    assert throughputs["APP3"] == pytest.approx(c2 / 2, rel=1e-7)
    assert report.traffic_satisfaction == pytest.approx((c1 + c2) / 1500, rel=1e-7)


# --- 3. a two-relay chain -------------------------------------------------------------------


def _chain(demand: float = 900.0, max_fleet: int | None = None):
    relays = dict(BACK_TO_BACK)
    if max_fleet is not None:
        relays["max_fleet"] = max_fleet
    instance = make_instance([app("APP1", 600.0, 0.0, demand)], relays=relays)
    config = Configuration.with_paths(
        gs(0.0),
        # yaw 0: radio 0 (boresight east) faces the app side, radio 1 (west) the GS side
        [NodePose("R1", 400.0, 0.0, 0.0), NodePose("R2", 200.0, 0.0, 0.0)],
        [aimed("APP1", 600.0, 0.0)],
        {"APP1": ["APP1", "R1", "R2", "GS"]},
    )
    return instance, config


def test_two_relay_chain_back_to_back():
    """APP1 (600 m) -> R1 (400 m) -> R2 (200 m) -> GS on the x axis, all links aligned.

    Each link is 200 m aligned: C = 11100/11 - 200^2/176 = (177600 - 40000)/176 = 781.8182.
    Each back-to-back relay serves one link per radio, so every radio carries one link:
    utilization = 900/781.8182 = 1.151163, lambda = 781.8182/900 = 0.868687.
    """
    instance, config = _chain()
    report = verify(instance, config, target=0.85)
    cap = 137600 / 176  # 781.8182
    assert cap == pytest.approx(cap_formula(200.0, 0.0, 0.0), rel=REL)
    assert len(report.links) == 3
    for u, v in (("APP1", "R1"), ("R1", "R2"), ("R2", "GS")):
        link = one_link(report.links, u, v)
        assert link.distance == pytest.approx(200.0, rel=REL)
        assert link.alpha_u == pytest.approx(0.0, abs=1e-12)
        assert link.alpha_v == pytest.approx(0.0, abs=1e-12)
        assert link.capacity == pytest.approx(cap, rel=REL)
        assert link.load == pytest.approx(900.0, rel=REL)
    radios = radio_map(report)
    assert set(radios) == {"APP1#0", "R1#0", "R1#1", "R2#0", "R2#1", "GS#0"}
    expected_links = {
        "APP1#0": {frozenset(("APP1", "R1"))},
        "R1#0": {frozenset(("APP1", "R1"))},  # east radio faces the app
        "R1#1": {frozenset(("R1", "R2"))},  # west radio faces R2
        "R2#0": {frozenset(("R1", "R2"))},
        "R2#1": {frozenset(("R2", "GS"))},
        "GS#0": {frozenset(("R2", "GS"))},
    }
    for label, links in expected_links.items():
        assert {frozenset(e) for e in radios[label].links} == links, label
        assert radios[label].utilization == pytest.approx(900 / cap, rel=REL)  # 1.151163
    assert report.lam == pytest.approx(cap / 900, rel=REL)  # 0.868687
    assert report.feasible, report.reasons
    assert report.relay_count == 2
    assert report.sessions[0].throughput == pytest.approx(cap, rel=1e-7)
    assert report.warnings == []


def test_more_relays_than_the_fleet():
    """The chain deploys 2 relays; with max_fleet 1 that alone makes it infeasible."""
    instance, config = _chain(demand=500.0, max_fleet=1)
    report = verify(instance, config)
    # 500/781.8 = 0.64 per radio, so lambda = 1 and the fleet is the only problem
    assert report.lam == 1.0
    assert not report.feasible
    assert report.reasons == ["2 relays deployed, the fleet has 1"]
    assert verify(*_chain(demand=500.0, max_fleet=2)).feasible


# --- 4. and other broken routes -------------------------------------------------------------


def test_route_through_undeployed_node():
    """A route through R9, which is not in the configuration: infeasible, R9 'not deployed'."""
    instance, _ = _direct_300()
    config = Configuration.with_paths(
        gs(), [], [aimed("APP1", 300.0, 0.0)], {"APP1": ["APP1", "R9", "GS"]}
    )
    report = verify(instance, config, target=0.5)
    assert not report.feasible
    named = [r for r in report.reasons if "R9" in r]
    assert len(named) == 1
    assert "not deployed" in named[0]
    assert report.lam == 0.0
    assert report.links == []
    assert not report.sessions[0].valid
    assert report.sessions[0].throughput == 0.0


def _relay_instance_and_poses():
    """APP1 at (300, 0), APP2 at (150, 100); relays R1 (200, 0) and R2 (100, 0)."""
    instance = make_instance([app("APP1", 300.0, 0.0, 200.0), app("APP2", 150.0, 100.0, 100.0)])
    relays = [NodePose("R1", 200.0, 0.0, 0.0), NodePose("R2", 100.0, 0.0, 0.0)]
    apps = [aimed("APP1", 300.0, 0.0, 200.0, 0.0), aimed("APP2", 150.0, 100.0)]
    return instance, relays, apps


def test_route_not_ending_at_gs():
    """A route APP1 -> R1 that stops at a relay is rejected: it 'does not end at GS'."""
    instance, relays, apps = _relay_instance_and_poses()
    config = Configuration.with_paths(
        gs(), relays[:1], apps, {"APP1": ["APP1", "R1"], "APP2": ["APP2", "GS"]}
    )
    report = verify(instance, config, target=0.0)
    assert not report.feasible
    assert any("APP1" in r and "does not end at GS" in r for r in report.reasons)
    assert report.lam == 0.0
    assert not report.sessions[0].valid
    assert report.sessions[1].valid  # APP2's own route is fine


def test_route_not_starting_at_its_app():
    """An upstream session routed GS -> APP1 neither starts at APP1 nor ends at GS."""
    instance, _, apps = _relay_instance_and_poses()
    config = Configuration.with_paths(
        gs(), [], apps, {"APP1": ["GS", "APP1"], "APP2": ["APP2", "GS"]}
    )
    report = verify(instance, config, target=0.0)
    assert not report.feasible
    assert any("does not start at APP1" in r for r in report.reasons)
    assert any("does not end at GS" in r for r in report.reasons)


def test_route_revisiting_a_node():
    """APP1 -> R1 -> R2 -> R1 -> GS is not a simple path: 'visits R1 more than once'."""
    instance, relays, apps = _relay_instance_and_poses()
    config = Configuration.with_paths(
        gs(), relays, apps, {"APP1": ["APP1", "R1", "R2", "R1", "GS"], "APP2": ["APP2", "GS"]}
    )
    report = verify(instance, config, target=0.0)
    assert not report.feasible
    assert any("visits R1 more than once" in r for r in report.reasons)
    assert not any("visits R2" in r for r in report.reasons)


def test_route_through_an_application():
    """APP1 -> APP2 -> GS uses APP2 as a relay, which an application UAV is not."""
    instance, _, apps = _relay_instance_and_poses()
    config = Configuration.with_paths(
        gs(), [], apps, {"APP1": ["APP1", "APP2", "GS"], "APP2": ["APP2", "GS"]}
    )
    report = verify(instance, config, target=0.0)
    assert not report.feasible
    assert any("passes through APP2, which is not a relay" in r for r in report.reasons)


def test_session_without_route():
    """A session missing from the routes: 'has no route', lambda 0, no throughput."""
    instance, _, apps = _relay_instance_and_poses()
    config = Configuration.with_paths(gs(), [], apps, {"APP2": ["APP2", "GS"]})
    report = verify(instance, config, target=0.0)
    assert not report.feasible
    assert "session APP1 has no route" in report.reasons
    assert report.lam == 0.0
    sessions = {s.id: s for s in report.sessions}
    assert not sessions["APP1"].valid
    assert sessions["APP1"].throughput == 0.0
    assert sessions["APP2"].valid


def test_route_for_unknown_session():
    """A route keyed by an id that is no session of the instance is reported."""
    instance, _ = _direct_300()
    config = Configuration.with_paths(
        gs(), [], [aimed("APP1", 300.0, 0.0)], {"APP1": ["APP1", "GS"], "APP7": ["APP7", "GS"]}
    )
    report = verify(instance, config, target=0.5)
    assert not report.feasible
    assert any("APP7" in r and "not a session" in r for r in report.reasons)


# --- capacity-driven rejections ----------------------------------------------------------------


def test_link_out_of_range():
    """A 450 m aligned link: f + a D^2 = 1009.09 - 450^2/176 = 1009.09 - 1150.57 < 100.

    The aligned range is sqrt((f - 100) / -a) = sqrt(909.0909 * 176) = sqrt(160000) = 400 m.
    """
    assert cap_formula(450.0, 0.0, 0.0) == 0.0  # raw -141.48
    assert math.sqrt((COEF_F - THRESHOLD) / -COEF_A) == pytest.approx(400.0, rel=REL)
    instance = make_instance([app("APP1", 450.0, 0.0, 100.0)])
    config = Configuration.with_paths(
        gs(), [], [aimed("APP1", 450.0, 0.0)], {"APP1": ["APP1", "GS"]}
    )
    report = verify(instance, config, target=0.0)
    assert not report.feasible
    (link,) = report.links
    assert link.capacity == 0.0
    assert math.isinf(link.airtime)
    ranged = [r for r in report.reasons if "out of range" in r]
    assert len(ranged) == 1
    assert "APP1-GS" in ranged[0]
    assert "450.0 m" in ranged[0]
    assert "400.0 m" in ranged[0]
    assert report.lam == 0.0
    assert not report.sessions[0].valid


def test_link_in_range_but_off_boresight():
    """At 280 m the GS radio 25 deg off boresight is below the 100 Mbps threshold.

    raw = 11100/11 - 280^2/176 - 3/52*25^2 - 45/572*25*280
        = 1009.0909 - 445.4545 - 36.0577 - 550.6993 = -23.12 < 100 -> capacity 0.
    (At 20 deg it would be 563.6364 - 23.0769 - 440.5594 = 100.0, the paper's +-20 deg.)
    """
    assert cap_formula(280.0, 0.0, 25.0) == 0.0
    assert cap_formula(280.0, 0.0, 20.0) == pytest.approx(100.0, rel=1e-9)
    p = polar(280.0, 25.0)
    instance = make_instance([app("APP1", *p, 100.0)])
    config = Configuration.with_paths(gs(0.0), [], [aimed("APP1", *p)], {"APP1": ["APP1", "GS"]})
    report = verify(instance, config, target=0.0)
    assert not report.feasible
    (link,) = report.links
    assert link.capacity == 0.0
    assert link.alpha_v == pytest.approx(math.radians(25.0), rel=1e-9)
    reason = [r for r in report.reasons if "threshold" in r]
    assert len(reason) == 1
    assert "below the 100 Mbps threshold" in reason[0]
    assert "280.0 m" in reason[0]
    assert "25.0 deg" in reason[0]
    assert not any("out of range" in r for r in report.reasons)
    # the same position with the GS turned to face it is fine: C = 563.64 Mbps aligned
    turned = Configuration.with_paths(
        gs(math.radians(25.0)), [], [aimed("APP1", *p)], {"APP1": ["APP1", "GS"]}
    )
    fine = verify(instance, turned)
    assert fine.feasible, fine.reasons
    assert fine.links[0].capacity == pytest.approx(cap_formula(280.0, 0.0, 0.0), rel=REL)


# --- special radios and directions ----------------------------------------------------------


def test_unlimited_gs_gives_each_link_its_own_aligned_radio():
    """An "unlimited" GS: APP1 (150 m, 90 deg) and APP2 (150 m, 78 deg) get a radio each.

    The GS yaw (1.0 rad) is irrelevant; both GS ends are at alpha 0, so each link has
    C = 11100/11 - 150^2/176 = (177600 - 22500)/176 = 881.25 Mbps. With 900 Mbps each, each
    dedicated GS radio has utilization 900/881.25 = 1.021277 (not 1800/C as if shared), and
    lambda = 881.25/900 = 0.979167.
    """
    p1, p2 = polar(150.0, 90.0), polar(150.0, 78.0)
    instance = make_instance(
        [app("APP1", *p1, 900.0), app("APP2", *p2, 900.0)], gs={"radios": "unlimited"}
    )
    config = Configuration.with_paths(
        gs(1.0),
        [],
        [aimed("APP1", *p1), aimed("APP2", *p2)],
        {"APP1": ["APP1", "GS"], "APP2": ["APP2", "GS"]},
    )
    report = verify(instance, config, target=0.95)
    cap = 155100 / 176  # 881.25
    assert cap == pytest.approx(cap_formula(150.0, 0.0, 0.0), rel=REL)
    for app_id in ("APP1", "APP2"):
        link = one_link(report.links, app_id, "GS")
        gs_alpha = link.alpha_v if link.v == "GS" else link.alpha_u
        gs_radio = link.radio_v if link.v == "GS" else link.radio_u
        assert gs_alpha == 0.0
        assert gs_radio is None
        assert link.capacity == pytest.approx(cap, rel=REL)
    radios = radio_map(report)
    assert set(radios) == {"APP1#0", "APP2#0", "GS#->APP1", "GS#->APP2"}
    for label in ("GS#->APP1", "GS#->APP2"):
        assert len(radios[label].links) == 1
        assert radios[label].utilization == pytest.approx(900 / cap, rel=REL)  # 1.021277
    assert report.lam == pytest.approx(cap / 900, rel=REL)  # 0.979167
    assert report.feasible, report.reasons
    assert report.throughputs()["APP1"] == pytest.approx(cap, rel=1e-7)


def test_downstream_session_shares_the_gs_radio():
    """Downstream GS -> APP2 and upstream APP1 -> GS load the same GS radio.

    Both apps 150 m out at +-6 deg: C = 808.3689 (see the shared-radio test); GS radio 0
    utilization = 450/C + 450/C = 1.11335, so lambda = 0.898188 as for two upstream apps.
    """
    p1, p2 = polar(150.0, 6.0), polar(150.0, -6.0)
    instance = make_instance(
        [app("APP1", *p1, 450.0), app("APP2", *p2, 450.0, direction="downstream")]
    )
    config = Configuration.with_paths(
        gs(0.0),
        [],
        [aimed("APP1", *p1), aimed("APP2", *p2)],
        {"APP1": ["APP1", "GS"], "APP2": ["GS", "APP2"]},
    )
    report = verify(instance, config, target=0.85)
    cap = COEF_F - 150**2 / 176 - 3 / 52 * 36 - 45 / 572 * 6 * 150  # 808.3689
    assert report.feasible, report.reasons
    down = one_link(report.links, "GS", "APP2")
    assert (down.u, down.v) == ("GS", "APP2")  # keyed in the direction the traffic flows
    assert down.alpha_u == pytest.approx(-math.radians(6.0), rel=1e-9)
    assert down.capacity == pytest.approx(cap, rel=REL)
    radios = radio_map(report)
    assert {frozenset(e) for e in radios["GS#0"].links} == {
        frozenset(("APP1", "GS")),
        frozenset(("GS", "APP2")),
    }
    assert radios["GS#0"].utilization == pytest.approx(900 / cap, rel=REL)
    assert report.lam == pytest.approx(cap / 900, rel=REL)
    throughputs = report.throughputs()
    assert throughputs["APP1"] == pytest.approx(cap / 2, rel=1e-7)
    assert throughputs["APP2"] == pytest.approx(cap / 2, rel=1e-7)


def test_both_directions_load_one_link_twice():
    """An app with direction "both" has sessions APP1:up and APP1:down on the same link.

    300 m aligned, 300 Mbps each way: load 600 on C = 497.7273, lambda = 0.829545.
    """
    instance = make_instance([app("APP1", 300.0, 0.0, 300.0, direction="both")])
    config = Configuration.with_paths(
        gs(),
        [],
        [aimed("APP1", 300.0, 0.0)],
        {"APP1:up": ["APP1", "GS"], "APP1:down": ["GS", "APP1"]},
    )
    report = verify(instance, config, target=0.8)
    cap = 87600 / 176
    assert report.feasible, report.reasons
    (link,) = report.links
    assert link.load == pytest.approx(600.0, rel=REL)
    assert set(link.sessions) == {"APP1:up", "APP1:down"}
    assert report.lam == pytest.approx(cap / 600, rel=REL)
    throughputs = report.throughputs()
    assert throughputs["APP1:up"] == pytest.approx(cap / 2, rel=1e-7)
    assert throughputs["APP1:down"] == pytest.approx(cap / 2, rel=1e-7)


# --- placement --------------------------------------------------------------------------------


def test_relays_closer_than_safety_distance():
    """R1 (100, 0) and R2 (100, 5) are 5 m apart, inside the 10 m safety distance."""
    instance = make_instance([app("APP1", 200.0, 0.0, 100.0)])
    config = Configuration.with_paths(
        gs(),
        [NodePose("R1", 100.0, 0.0, 0.0), NodePose("R2", 100.0, 5.0, 0.0)],
        [aimed("APP1", 200.0, 0.0, 100.0, 0.0)],
        {"APP1": ["APP1", "R1", "GS"]},
    )
    report = verify(instance, config)
    assert not report.feasible
    close = [r for r in report.reasons if "safety distance" in r]
    assert len(close) == 1
    assert "R1" in close[0]
    assert "R2" in close[0]
    assert "5.00 m" in close[0]


def test_unused_relay_is_a_warning_only():
    """A deployed relay no route uses yields a warning but the configuration stays feasible."""
    instance = make_instance([app("APP1", 200.0, 0.0, 100.0)])
    config = Configuration.with_paths(
        gs(),
        [NodePose("R1", 0.0, 150.0, 0.0)],
        [aimed("APP1", 200.0, 0.0)],
        {"APP1": ["APP1", "GS"]},
    )
    report = verify(instance, config)
    assert report.feasible, report.reasons
    assert report.lam == 1.0  # 100 / Cap(200) = 100/781.8 = 0.128
    assert len(report.warnings) == 1
    assert "R1" in report.warnings[0]
    assert "no route uses it" in report.warnings[0]


# --- splittable routing -----------------------------------------------------------------------


def _split_config(fractions: tuple[float, float]) -> tuple[object, Configuration]:
    instance = make_instance([app("APP1", 300.0, 0.0, 900.0)])
    routes = {
        "APP1": (
            PathShare(("APP1", "R1", "GS"), fractions[0]),
            PathShare(("APP1", "R2", "GS"), fractions[1]),
        )
    }
    config = Configuration(
        gs(0.0),
        (NodePose("R1", 150.0, 20.0, 0.0), NodePose("R2", 150.0, -20.0, 0.0)),
        (aimed("APP1", 300.0, 0.0),),
        routes,
    )
    return instance, config


def test_splittable_session_halves_the_load():
    """APP1 (300, 0) splits 0.5/0.5 over R1 (150, 20) and R2 (150, -20), demand 900.

    Every link is D = hypot(150, 20) = 151.3275 m long with both ends atan(20/150) = 7.5946
    deg off boresight (app yaw 180 deg; relays yaw 0, back-to-back; GS radio 0):
    C = 11100/11 - 22900/176 + 2 * (-3/52 * 7.5946^2 - 45/572 * 7.5946 * 151.3275)
      = 1009.0909 - 130.1136 + 2 * (-3.3276 - 90.4152) = 691.4916 Mbps.
    Each link carries 450. App radio and GS radio 0: 2 * 450/C = 1.30153; each relay radio
    450/C = 0.65077; lambda = C/900 = 0.768324.
    """
    instance, config = _split_config((0.5, 0.5))
    assert config.splittable
    report = verify(instance, config, target=0.75)
    dist = math.hypot(150.0, 20.0)
    alpha = math.degrees(math.atan2(20.0, 150.0))
    cap = cap_formula(dist, alpha, alpha)
    assert cap == pytest.approx(691.49, abs=0.01)
    assert len(report.links) == 4
    for lk in report.links:
        assert lk.load == pytest.approx(450.0, rel=REL)  # 0.5 * 900
        assert lk.distance == pytest.approx(dist, rel=REL)
        assert abs(lk.alpha_u) == pytest.approx(math.radians(alpha), rel=1e-9)
        assert abs(lk.alpha_v) == pytest.approx(math.radians(alpha), rel=1e-9)
        assert lk.capacity == pytest.approx(cap, rel=REL)
    radios = radio_map(report)
    assert radios["APP1#0"].utilization == pytest.approx(900 / cap, rel=REL)
    assert radios["GS#0"].utilization == pytest.approx(900 / cap, rel=REL)
    for label in ("R1#0", "R1#1", "R2#0", "R2#1"):
        assert radios[label].utilization == pytest.approx(450 / cap, rel=REL)
    assert report.lam == pytest.approx(cap / 900, rel=REL)  # 0.768324
    assert report.feasible, report.reasons
    assert report.sessions[0].throughput == pytest.approx(cap, rel=1e-7)


def test_split_fractions_must_sum_to_one():
    """Fractions 0.5 + 0.4 = 0.9 are rejected: the session is broken and lambda is 0."""
    instance, config = _split_config((0.5, 0.4))
    report = verify(instance, config, target=0.0)
    assert not report.feasible
    bad = [r for r in report.reasons if "sum to" in r]
    assert len(bad) == 1
    assert "APP1" in bad[0]
    assert "0.9" in bad[0]
    assert report.lam == 0.0
    assert not report.sessions[0].valid


def test_split_fraction_must_be_positive():
    """A path with fraction 0 (next to one with fraction 1) is rejected."""
    instance, config = _split_config((1.0, 0.0))
    report = verify(instance, config, target=0.0)
    assert not report.feasible
    assert any("fraction 0" in r for r in report.reasons)


def test_single_radio_relay_time_shares_both_links():
    """A one-radio relay serves both of its links, so its utilization is 2T/C.

    APP1 (200, 0) -> R1 (100, 100) -> GS; R1 yaw -90 deg puts the app at +45 deg and the GS
    at -45 deg off its only boresight; app and GS (yaw 45 deg) are aligned. Both links:
    D = 100*sqrt(2) = 141.4214, C = 11100/11 - 20000/176 - 3/52*45^2 - 45/572*45*141.4214
      = 1009.0909 - 113.6364 - 116.8269 - 500.6613 = 277.9663 Mbps.
    Demand 200: R1's radio carries 400 -> utilization 1.43902, lambda = C/400 = 0.694916;
    the app and GS radios carry 200/C = 0.71951.
    """
    instance = make_instance([app("APP1", 200.0, 0.0, 200.0)], relays={"radios": 1})
    config = Configuration.with_paths(
        gs(math.radians(45.0)),
        [NodePose("R1", 100.0, 100.0, math.radians(-90.0))],
        [aimed("APP1", 200.0, 0.0, 100.0, 100.0)],
        {"APP1": ["APP1", "R1", "GS"]},
    )
    report = verify(instance, config, target=0.6)
    dist = 100 * math.sqrt(2)
    cap = COEF_F - 20000 / 176 - 3 / 52 * 45**2 - 45 / 572 * 45 * dist  # 277.9663
    assert cap == pytest.approx(277.9663, abs=1e-4)
    for lk in report.links:
        assert lk.capacity == pytest.approx(cap, rel=1e-9)
    radios = radio_map(report)
    assert set(radios) == {"APP1#0", "R1#0", "GS#0"}
    assert len(radios["R1#0"].links) == 2
    assert radios["R1#0"].utilization == pytest.approx(400 / cap, rel=1e-9)  # 1.43902
    assert radios["APP1#0"].utilization == pytest.approx(200 / cap, rel=1e-9)
    assert radios["GS#0"].utilization == pytest.approx(200 / cap, rel=1e-9)
    assert report.lam == pytest.approx(cap / 400, rel=1e-9)  # 0.694916
    assert report.feasible, report.reasons


def test_application_moved_from_its_instance_position():
    """An application UAV the configuration places 1 m off its instance position is rejected."""
    instance, _ = _direct_300()
    config = Configuration.with_paths(
        gs(), [], [aimed("APP1", 301.0, 0.0)], {"APP1": ["APP1", "GS"]}
    )
    report = verify(instance, config, target=0.5)
    assert not report.feasible
    assert any("APP1" in r and "instance places it" in r for r in report.reasons)


def test_duplicate_ids_are_reported_alone():
    """A relay reusing an app id makes positions ambiguous: only the id reason is given."""
    instance = make_instance([app("APP1", 0.0, 150.0, 300.0)])
    config = Configuration.with_paths(
        gs(math.pi / 2),
        [NodePose("APP1", 5.0, 5.0, 0.0)],
        [aimed("APP1", 0.0, 150.0)],
        {"APP1": ["APP1", "GS"]},
    )
    report = verify(instance, config, target=0.0)
    assert not report.feasible and report.lam == 0.0
    assert report.reasons == ['id "APP1" is used by more than one UAV']


def test_a_broken_route_is_not_also_reported_as_low_lambda():
    """lambda is 0 for a broken route, but the reason is the route, not a capacity shortfall."""
    instance = make_instance([app("APP1", 0.0, 150.0, 300.0)])
    config = Configuration.with_paths(
        gs(math.pi / 2), [], [aimed("APP1", 0.0, 150.0)], {"APP1": ["APP1", "R9", "GS"]}
    )
    report = verify(instance, config, target=1.0)
    assert report.lam == 0.0
    assert report.reasons == ["session APP1: route APP1-R9-GS: uses R9, which is not deployed"]


def test_target_outside_the_unit_interval_is_refused():
    """verify() checks its target argument."""
    instance = make_instance([app("APP1", 0.0, 150.0, 300.0)])
    config = Configuration.with_paths(
        gs(math.pi / 2), [], [aimed("APP1", 0.0, 150.0)], {"APP1": ["APP1", "GS"]}
    )
    for target in (-0.1, 1.5):
        with pytest.raises(ValueError, match="target must lie in"):
            verify(instance, config, target=target)
