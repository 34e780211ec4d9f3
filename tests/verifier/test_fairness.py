"""Max-min fair satisfaction by progressive filling, on small hand-solved air-time matrices.

``A[r, k]`` is the air-time session ``k`` needs on radio ``r`` at full demand; the result
``s`` satisfies ``A s <= 1`` and is max-min fair.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from skyhaul_opt.verifier.fairness import max_min_fair

TOL = 1e-7


def test_one_session_bottlenecked_others_fill():
    """Radio 0 holds session 0 at 0.5; sessions 1 and 2 then fill radio 1 to 0.75 each.

    A = [[2, 0, 0], [0.5, 0.5, 0.5]]. Round 1: 2t <= 1 and 1.5t <= 1 -> t = 0.5, radio 0
    saturates, session 0 freezes at 0.5. Round 2: 0.5*0.5 + 0.5s + 0.5s <= 1 -> s = 0.75.
    """
    s = max_min_fair(np.array([[2.0, 0.0, 0.0], [0.5, 0.5, 0.5]]))
    np.testing.assert_allclose(s, [0.5, 0.75, 0.75], atol=TOL)


def test_shared_bottleneck_then_the_rest():
    """A = [[2, 0.5, 0], [0, 1, 1]]: sessions 0, 1 stop at 0.4, session 2 rises to 0.6.

    Round 1: radio 0 gives 2.5t <= 1 (t = 0.4), radio 1 gives 2t <= 1 (t = 0.5): t = 0.4,
    sessions 0 and 1 (both on radio 0) freeze. Round 2: 0.4 + s2 <= 1 -> s2 = 0.6.
    """
    s = max_min_fair(np.array([[2.0, 0.5, 0.0], [0.0, 1.0, 1.0]]))
    np.testing.assert_allclose(s, [0.4, 0.4, 0.6], atol=TOL)


def test_three_levels():
    """A = [[1, 1, 0], [0, 0.5, 1]]: [0.5, 0.5, 0.75].

    Round 1: 2t <= 1 -> t = 0.5 (radio 0); radio 1 at 1.5 * 0.5 = 0.75. Round 2: session 2
    alone: 0.5*0.5 + s2 <= 1 -> s2 = 0.75.
    """
    s = max_min_fair(np.array([[1.0, 1.0, 0.0], [0.0, 0.5, 1.0]]))
    np.testing.assert_allclose(s, [0.5, 0.5, 0.75], atol=TOL)


def test_capped_at_full_demand():
    """A = [[0.25, 0.25], [0, 2]]: session 1 stops at 0.5, session 0 reaches 1 (not 3).

    Round 1: radio 1 gives 2t <= 1 -> t = 0.5. Round 2: 0.25 s0 + 0.125 <= 1 would allow
    s0 = 3.5, but satisfaction is capped at 1.
    """
    s = max_min_fair(np.array([[0.25, 0.25], [0.0, 2.0]]))
    np.testing.assert_allclose(s, [1.0, 0.5], atol=TOL)


def test_everyone_satisfied_when_no_radio_binds():
    """A = [[0.3, 0.3], [0.2, 0.1]]: 0.6 and 0.3 of air-time at full demand, all get 1."""
    s = max_min_fair(np.array([[0.3, 0.3], [0.2, 0.1]]))
    np.testing.assert_allclose(s, [1.0, 1.0], atol=TOL)


def test_degenerate_shapes():
    """No sessions gives an empty result; no radios (or zero air-time) leaves everyone at 1."""
    assert max_min_fair(np.zeros((2, 0))).shape == (0,)
    np.testing.assert_allclose(max_min_fair(np.zeros((0, 3))), [1.0, 1.0, 1.0])
    np.testing.assert_allclose(max_min_fair(np.array([[0.0, 2.0]])), [1.0, 0.5], atol=TOL)


def test_first_level_is_lambda():
    """The lowest fair level equals min(1, 1 / max row sum) (the verifier's lambda).

    A = [[0.4, 0.4, 0.4], [1.0, 0.0, 0.5]]: row sums 1.2, 1.5 -> lambda = 1/1.5 = 0.6667.
    Sessions 0, 2 freeze at 2/3; radio 0 then has 1 - 0.4*(4/3) = 0.4667 left for session 1:
    0.4 s1 <= 1 - 0.5333 -> s1 = 1.1667, capped at 1.
    """
    a = np.array([[0.4, 0.4, 0.4], [1.0, 0.0, 0.5]])
    s = max_min_fair(a)
    np.testing.assert_allclose(s, [2 / 3, 1.0, 2 / 3], atol=TOL)
    assert s.min() == pytest.approx(min(1.0, 1.0 / a.sum(axis=1).max()), abs=TOL)


entries = st.one_of(st.just(0.0), st.floats(0.05, 5.0))


@st.composite
def matrices(draw):
    radios = draw(st.integers(1, 4))
    sessions = draw(st.integers(1, 5))
    rows = draw(
        st.lists(
            st.lists(entries, min_size=sessions, max_size=sessions),
            min_size=radios,
            max_size=radios,
        )
    )
    return np.array(rows, dtype=float)


@settings(
    max_examples=100,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(matrices())
def test_result_is_max_min_fair(a):
    """Feasible, and every session below 1 has a saturated bottleneck radio where it is best.

    This is the bottleneck characterization of max-min fairness (Bertsekas & Gallager 6.5.2).
    """
    s = max_min_fair(a)
    assert s.shape == (a.shape[1],)
    assert np.all(s >= -1e-12)
    assert np.all(s <= 1 + 1e-12)
    used = a @ s
    assert np.all(used <= 1 + 1e-9), used
    for k in range(a.shape[1]):
        if s[k] >= 1 - TOL:
            continue
        bottlenecks = [
            r
            for r in range(a.shape[0])
            if a[r, k] > 0
            and used[r] >= 1 - TOL
            and s[k] >= max(s[j] for j in range(a.shape[1]) if a[r, j] > 0) - TOL
        ]
        assert bottlenecks, f"session {k} at {s[k]} has no bottleneck radio; s = {s}"
