"""Properties of the verifier's lambda on random direct-to-GS configurations (hypothesis).

Apps are 50-350 m from the GS, aimed at it, each with its own direct route; the GS has 2 or 3
equally spaced radios and a random yaw. Some drawn links fall below the threshold (far and
off boresight): then lambda is 0 and must stay 0.
"""

from __future__ import annotations

import math
from itertools import combinations

import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from skyhaul_opt.configuration.model import Configuration, NodePose
from skyhaul_opt.instance import instance_from_document
from skyhaul_opt.verifier import verify

SETTINGS = settings(
    max_examples=100,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
SAFETY_M = 10.0  # the instance's default safety distance

# (radius m, bearing rad, demand Mbps) of one application
app_specs = st.tuples(
    st.floats(50.0, 350.0),
    st.floats(0.0, 2 * math.pi, exclude_max=True),
    st.floats(50.0, 900.0),
)


def positions(specs):
    return [(r * math.cos(t), r * math.sin(t)) for r, t, _ in specs]


def well_spaced(specs) -> bool:
    return all(math.dist(p, q) >= SAFETY_M + 1e-6 for p, q in combinations(positions(specs), 2))


def build(specs, gs_radios: int, gs_yaw: float, scale: float = 1.0):
    """Instance and direct configuration for apps APP0.. with demands scaled by ``scale``."""
    points = positions(specs)
    apps = [
        {"id": f"APP{i}", "x": x, "y": y, "demand_mbps": demand * scale}
        for i, ((x, y), (_, _, demand)) in enumerate(zip(points, specs, strict=True))
    ]
    instance = instance_from_document(
        {
            "name": "property",
            "radio_profile": "wap60g-paper",
            "ground_station": {"radios": gs_radios},
            "relays": {"radios": 2, "offsets_deg": [0, 180]},
            "applications": apps,
        }
    )
    config = Configuration.with_paths(
        NodePose("GS", 0.0, 0.0, gs_yaw),
        [],
        [NodePose(f"APP{i}", x, y, math.atan2(-y, -x)) for i, (x, y) in enumerate(points)],
        {f"APP{i}": [f"APP{i}", "GS"] for i in range(len(points))},
    )
    return instance, config


@SETTINGS
@given(
    specs=st.lists(app_specs, min_size=1, max_size=4),
    gs_radios=st.sampled_from([2, 3]),
    gs_yaw=st.floats(0.0, 2 * math.pi, exclude_max=True),
    scale=st.floats(0.1, 10.0),
)
def test_scaling_demands_scales_lambda(specs, gs_radios, gs_yaw, scale):
    """Demands times s give lambda = min(1, lam_raw / s), lam_raw = 1 / max utilization.

    Utilization is linear in the demands (capacities depend only on geometry), so every
    radio's utilization scales by s and so does 1 / max utilization.
    """
    assume(well_spaced(specs))
    base = verify(*build(specs, gs_radios, gs_yaw), target=0.0)
    scaled = verify(*build(specs, gs_radios, gs_yaw, scale), target=0.0)
    if any(link.capacity <= 0 for link in base.links):
        # a link below the threshold breaks its session whatever the demand
        event("a link below the threshold")
        assert base.lam == 0.0
        assert scaled.lam == 0.0
        return
    lam_raw = 1.0 / max(r.utilization for r in base.radios)
    event("lambda < 1 before scaling" if lam_raw < 1 else "lambda = 1 before scaling")
    event("lambda < 1 after scaling" if lam_raw / scale < 1 else "lambda = 1 after scaling")
    assert base.lam == pytest.approx(min(1.0, lam_raw), rel=1e-9)
    assert scaled.lam == pytest.approx(min(1.0, lam_raw / scale), rel=1e-9)
    for before, after in zip(base.radios, scaled.radios, strict=True):
        assert after.label == before.label
        assert after.utilization == pytest.approx(before.utilization * scale, rel=1e-9)


@SETTINGS
@given(
    specs=st.lists(app_specs, min_size=1, max_size=4),
    extra=app_specs,
    gs_radios=st.sampled_from([2, 3]),
    gs_yaw=st.floats(0.0, 2 * math.pi, exclude_max=True),
)
def test_adding_a_session_never_raises_lambda(specs, extra, gs_radios, gs_yaw):
    """One more app with its own direct route only adds air-time: lambda cannot rise."""
    assume(well_spaced([*specs, extra]))
    before = verify(*build(specs, gs_radios, gs_yaw), target=0.0)
    after = verify(*build([*specs, extra], gs_radios, gs_yaw), target=0.0)
    assert after.lam <= before.lam + 1e-12
    # the old sessions' air-time is unchanged; per radio, utilization can only grow
    old = {r.label: r.utilization for r in before.radios}
    for radio in after.radios:
        if radio.label in old:
            assert radio.utilization >= old[radio.label] * (1 - 1e-12)
