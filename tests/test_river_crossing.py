"""People in a river (issue 4), physical model, coarse water (d = 0.15 m, a 6 m
reach): in shallow, slow water they cross, meeting the hazard rating that
FD2320 gives the river as set up; in deep, fast water each one is knocked over
or swept, in the river (not on the bank)."""

import pytest
from floodcrowd._floodcrowd import hazard_rating
from floodcrowd.studies import river_crossing


@pytest.fixture(scope="module")
def runs():
    # one person in the calm river: its rating is compared with the river's own,
    # and a second walker's wake (the water it drags along, real motion of the
    # water but not the river's) read 0.6-0.7 m/s beside it in the 0.5 m/s river
    # (16 s: the 45° banks are climbed at the stair shares since issue 30, about 0.35 of the
    # free speed; at 11 s the crosser was still on the far bank)
    calm = river_crossing(0.3, 0.5, agents=1, spacing=0.15, duration=16.0, length=6.0, name="calm")
    fast = river_crossing(0.5, 5.0, agents=2, spacing=0.15, duration=4.0, length=6.0, name="fast")
    return calm, fast


def test_calm_river_is_crossed_without_losing_footing(runs):
    calm, _ = runs
    assert calm.unstable == 0, calm.rows
    assert calm.crossed == len(calm.rows), calm.rows
    # the highest hazard each met is FD2320's for the river as set up, 0.3 m at
    # 0.5 m/s on pasture (the scenario's land use): HR = 0.3 (0.5 + 0.5) + 0 = 0.30
    want = hazard_rating(0.3, 0.5, "pasture")
    assert all(abs(r["max_hazard"] - want) <= 0.10 * want for r in calm.rows), (want, calm.rows)


def test_fast_river_knocks_everyone_over_in_the_river(runs):
    _, fast = runs
    assert fast.crossed == 0 and fast.unstable == len(fast.rows), fast.rows
    for r in fast.rows:
        # knocked over in a 5 m/s river nobody walks out: those the water took out
        # of the reach are carried away, not evacuated
        assert r["final_state"] in ("unstable", "swept", "carried_away", "wading", "walking"), r
        # where it happened: on ground the river covers (the channel's bed and
        # lower banks, below its 0.5 m surface), not on the dry bank they started on
        x, y, z = r["lost_footing_at"]
        assert z < 0.5 - 0.05 and 3.5 < y < 8.5, r
