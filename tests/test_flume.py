"""The flume (issue 13): one person standing in a steady uniform flow senses the
imposed depth and speed, and loses footing above Xia 2014's onset only. Coarse
cells (0.6 m deep, d = 0.12 m: 5 layers); the full grid is
``floodcrowd validate flume`` (docs/agents.md)."""

import pytest
from floodcrowd.flume import run_cell, xia_onset


@pytest.mark.parametrize("speed", [0.6, 1.6])
def test_a_person_in_a_steady_flow_senses_it_and_falls_only_above_the_xia_onset(speed):
    depth = 0.6
    c = run_cell(depth, speed, duration=2.0, spin_up=1.0)
    onset = xia_onset(depth)  # 1.12 m/s for the 1.71 m, 68.7 kg adult
    print(c)
    assert abs(c.sensed_depth - depth) <= 0.10 * depth
    assert abs(c.sensed_speed - speed) <= 0.10 * speed
    assert c.lost == (speed > onset)
