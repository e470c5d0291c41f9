"""Buildings that fail (issue 33 item 2): a safe zone indoors fails, and its
people with it, when the shallow-water flood at the building's walls exceeds
the building type's depth × speed criterion; a building of a stronger type in
the same flood stands."""

from __future__ import annotations

import json

import pytest
from floodcrowd import load_scenario
from floodcrowd.runs import run_to_dir
from floodcrowd.simulation import Simulation

STREET = """
[run]
duration = 12.0
output_rate = 1.0
seed = 1

[domain]
min = [0.0, 0.0, 0.0]
max = [80.0, 12.0, 6.0]

[water]
model = "swe"

[[water.blocks]]
min = [0.0, 0.0, 0.0]
max = [16.0, 12.0, 1.6]

[swe]
cell = 0.5

[[buildings]]
polygon = [[24.0, 0.0], [30.0, 0.0], [30.0, 4.0], [24.0, 4.0]]
z_max = 4.0

[[buildings]]
polygon = [[24.0, 8.0], [30.0, 8.0], [30.0, 12.0], [24.0, 12.0]]
z_max = 4.0

# the doorsteps people stand on, in the street between the two buildings,
# each zone indoors in its own building
[[safe_zones]]
name = "light"
polygon = [[24.5, 4.2], [29.5, 4.2], [29.5, 5.5], [24.5, 5.5]]
capacity = 10
building = { footprint = [[24.0, 0.0], [30.0, 0.0], [30.0, 4.0], [24.0, 4.0]], LIGHT }

[[safe_zones]]
name = "masonry"
polygon = [[24.5, 6.5], [29.5, 6.5], [29.5, 7.8], [24.5, 7.8]]
capacity = 10
building = { footprint = [[24.0, 8.0], [30.0, 8.0], [30.0, 12.0], [24.0, 12.0]], type = "masonry" }

[[agents]]
positions = [[25.0, 4.8], [27.0, 4.8], [29.0, 4.8]]

[[agents]]
positions = [[25.0, 7.2], [27.0, 7.2], [29.0, 7.2], [28.0, 7.2]]
"""


@pytest.mark.parametrize(
    "light",
    # the type's criterion (h·v >= 1 m²/s at any speed), or a masonry type
    # with the scenario's own values in its place
    ['type = "light"', 'type = "masonry", collapse_dv = 1.0, collapse_speed = 0.0'],
)
def test_a_building_past_its_criterion_fails_with_its_people_and_a_stronger_one_stands(tmp_path, light):
    p = tmp_path / "street.toml"
    p.write_text(STREET.replace("LIGHT", light))
    run = tmp_path / "run"
    summary = run_to_dir(Simulation(load_scenario(p), threads=1), run, progress=False)
    assert summary == json.loads((run / "summary.json").read_text())
    b = {x["name"]: x for x in summary["buildings"]}
    # the dam-break front (1.6 m, Ritter: h·v up to 8/27 h0 c0 = 1.9 m²/s) passes
    # the light building's 1 m²/s (ARR 2019 H5), far from masonry's 7 m²/s
    assert b["light"]["failed_at_s"] is not None and "failed" in b["light"]["cause"], b
    assert b["masonry"]["failed_at_s"] is None, b
    agents = summary["agents"]
    assert agents["casualty"] == 3 and agents["safe"] == 4, agents
    import pandas as pd

    ev = pd.read_parquet(run / "events.parquet")
    lost = ev[ev["to"] == "casualty"]
    assert len(lost) == 3 and lost["cause"].str.contains("h·v").all()
    # the failure came when the water at the walls was past the criterion
    assert (lost["depth"] * lost["flow_speed"] >= 1.0).all()
    assert (lost["time"] == b["light"]["failed_at_s"]).all()
