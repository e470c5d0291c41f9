"""People in a river (issue 4), physical model, coarse water (d = 0.15 m, a 6 m
reach): in shallow, slow water they cross; in deep, fast water each one is
knocked over or swept, at a flow at or above the Xia et al. 2014 threshold of
its own body at the depth where it happened."""

import pytest

from floodcrowd.studies import river_crossing


@pytest.fixture(scope="module")
def runs():
    calm = river_crossing(0.3, 0.5, agents=2, spacing=0.15, duration=11.0, length=6.0, name="calm")
    fast = river_crossing(0.5, 5.0, agents=2, spacing=0.15, duration=4.0, length=6.0, name="fast")
    return calm, fast


def test_calm_river_is_crossed_without_losing_footing(runs):
    calm, _ = runs
    assert calm.unstable == 0, calm.rows
    assert calm.crossed == len(calm.rows), calm.rows
    # they did wade: the hazard they met is that of water about 0.3 m deep at 0.5 m/s (HR = d (u + 0.5) + DF)
    assert all(0.1 < r["max_hazard"] < 1.5 for r in calm.rows), calm.rows


def test_fast_river_sweeps_everyone_at_or_above_their_xia_threshold(runs):
    _, fast = runs
    assert fast.crossed == 0 and fast.unstable == len(fast.rows), fast.rows
    for r in fast.rows:
        assert r["final_state"] in ("unstable", "swept", "exited", "wading", "walking")
        # the criterion fired against this body's own thresholds at that depth
        assert r["speed_m_s"] >= min(r["xia_sliding_m_s"], r["xia_toppling_m_s"]) - 1e-9, r
