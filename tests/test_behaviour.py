"""Decisions in the flood (issue 6): target choice by sight, sharing, capacity,
hazard fields from a run."""

import numpy as np

import floodcrowd
from floodcrowd.studies import study


def test_sharing_what_neighbours_know_gets_more_people_to_safety():
    on, off = study("short_term_decisions")
    assert on["fraction_safe"] > off["fraction_safe"], (on["fraction_safe"], off["fraction_safe"])
    for r in (on, off):
        # the invariants of every scenario: no overlap beyond 10% of R, nobody inside a building,
        # no safe zone over capacity
        assert r["worst_overlap_R"] <= 0.10 and r["positions_inside_buildings"] == 0 and not r["over_capacity"]


def test_capacity_holds_and_targets_are_reachable():
    # two zones: a small one close by and a big one far away; one more zone sealed inside a building
    sc = {
        "run": {"duration": 45.0, "output_rate": 5.0, "seed": 2},
        "domain": {"min": [0.0, 0.0, 0.0], "max": [40.0, 20.0, 4.0], "closed": []},
        "buildings": [{"polygon": [[18.0, 6.0], [24.0, 6.0], [24.0, 14.0], [18.0, 14.0]], "z_max": 5.0}],
        "safe_zones": [
            {"name": "near", "polygon": [[10.0, 8.0], [13.0, 8.0], [13.0, 12.0], [10.0, 12.0]], "capacity": 4},
            {"name": "far", "polygon": [[34.0, 6.0], [39.0, 6.0], [39.0, 14.0], [34.0, 14.0]], "capacity": 50},
            {"name": "sealed", "polygon": [[19.0, 7.0], [23.0, 7.0], [23.0, 13.0], [19.0, 13.0]], "capacity": 50},
        ],
        "agents": [{"count": 12, "spawn": [[1.0, 2.0], [8.0, 2.0], [8.0, 18.0], [1.0, 18.0]], "seek_safety": True, "known_zones": [0, 1, 2]}],
    }
    sim = floodcrowd.Simulation.from_scenario(sc)
    seen_targets = set()
    for t in np.arange(1.0, 45.01, 1.0):
        sim.run(until=float(t), progress=False)
        occ = sim.safe_zone_occupants()
        assert occ[0] <= 4 and occ[1] <= 50 and occ[2] == 0
        seen_targets |= set(sim.agents.behaviour["target"].tolist())
    assert 2 not in seen_targets, "nobody picks the zone sealed inside a building"
    occ = sim.safe_zone_occupants()
    assert occ[0] == 4 and occ[1] == 8, occ  # the near zone filled to capacity, the rest went on


def test_a_water_run_exposes_hazard_fields():
    sc = {
        "run": {"duration": 0.3, "seed": 0},
        "domain": {"min": [0.0, 0.0, 0.0], "max": [3.0, 2.0, 1.0]},
        "water": {"spacing": 0.08, "blocks": [{"min": [0.0, 0.0, 0.0], "max": [1.5, 2.0, 0.4]}]},
        "hazard": {"cell": 0.5},
    }
    sim = floodcrowd.Simulation.from_scenario(sc)
    sim.run(progress=False)
    hz = sim.hazard_fields()
    assert hz["cell"] == 0.5 and hz["count"].shape == (4, 6) and hz["velocity"].shape == (4, 6, 3)
    wet = hz["count"] > 0
    assert wet[:, :3].all() and np.isfinite(hz["surface"][wet]).all()
    assert not hz["whirlpool"].any()
