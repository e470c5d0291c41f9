"""Decisions in the flood (issue 6): target choice by sight, sharing, capacity,
hazard fields from a run; the detectors on real SPH flows (issue 13)."""

import floodcrowd
import numpy as np
import pytest
from floodcrowd.scenario import scenario_path
from floodcrowd.studies import study


def test_sharing_what_neighbours_know_gets_more_people_to_safety():
    on, off = study("short_term_decisions")
    assert on["fraction_safe"] > off["fraction_safe"], (on["fraction_safe"], off["fraction_safe"])
    for r in (on, off):
        # the invariants of every scenario: no overlap beyond 10% of R, nobody inside a building,
        # no safe zone over capacity
        assert r["worst_overlap_R"] <= 0.10 and r["positions_inside_buildings"] == 0 and not r["over_capacity"]


def test_capacity_holds_and_targets_are_reachable():
    # two zones: a small one close by and a big one far away (a third sealed inside a
    # building is refused at check since issue 14: nobody could ever reach it)
    sc = {
        "run": {"duration": 45.0, "output_rate": 5.0, "seed": 2},
        "domain": {"min": [0.0, 0.0, 0.0], "max": [40.0, 20.0, 4.0], "closed": []},
        "buildings": [{"polygon": [[18.0, 6.0], [24.0, 6.0], [24.0, 14.0], [18.0, 14.0]], "z_max": 5.0}],
        "safe_zones": [
            {"name": "near", "polygon": [[10.0, 8.0], [13.0, 8.0], [13.0, 12.0], [10.0, 12.0]], "capacity": 4},
            {"name": "far", "polygon": [[34.0, 6.0], [39.0, 6.0], [39.0, 14.0], [34.0, 14.0]], "capacity": 50},
        ],
        "agents": [{"count": 12, "spawn": [[1.0, 2.0], [8.0, 2.0], [8.0, 18.0], [1.0, 18.0]], "seek_safety": True, "known_zones": [0, 1]}],
    }
    import copy

    sealed = copy.deepcopy(sc)
    sealed["safe_zones"].append({"name": "sealed", "polygon": [[19.0, 7.0], [23.0, 7.0], [23.0, 13.0], [19.0, 13.0]], "capacity": 50})
    with pytest.raises(floodcrowd.ScenarioError, match=r"safe_zones\[2\].polygon.*inside buildings\[0\]"):
        floodcrowd.load_scenario(sealed)
    sim = floodcrowd.Simulation.from_scenario(sc)
    seen_targets = set()
    for t in np.arange(1.0, 45.01, 1.0):
        sim.run(until=float(t), progress=False)
        occ = sim.safe_zone_occupants()
        assert occ[0] <= 4 and occ[1] <= 50
        seen_targets |= set(sim.agents.behaviour["target"].tolist())
    assert seen_targets <= {-1, 0, 1}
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


def _drain_basin(duration, spin=0.4):
    """A small version of scenarios/whirlpool.toml: a 2.5 m basin, spinning water, a drain."""
    return {
        "run": {"duration": duration, "seed": 0},
        "domain": {"min": [0.0, 0.0, -0.8], "max": [6.0, 6.0, 1.0]},
        "terrain": {"kind": "basin", "cell": 0.1, "center": [3.0, 3.0], "radius": 2.5, "depth": 0.6, "flat_radius": 0.4},
        "water": {
            "spacing": 0.1,
            "blocks": [{"min": [0.5, 0.5, -0.6], "max": [5.5, 5.5, -0.1], "spin": spin, "spin_center": [3.0, 3.0]}],
            "sinks": [{"min": [2.75, 2.75, -0.8], "max": [3.25, 3.25, -0.45]}],
        },
        "hazard": {"cell": 0.5, "interval": 0.25},
    }


def test_a_spinning_basin_with_a_drain_is_flagged_as_a_whirlpool_round_the_drain_only():
    sc = _drain_basin(1.5)
    sim = floodcrowd.Simulation.from_scenario(sc)
    # the basin terrain: the centre 0.6 m below the rim; the block turns as a solid body about the axis
    x, v = sim.water.positions.astype(float), sim.water.velocities.astype(float)
    r = x[:, :2] - 3.0
    assert np.allclose(v[:, :2], 0.4 * np.stack([-r[:, 1], r[:, 0]], axis=1), atol=1e-5) and np.all(v[:, 2] == 0)
    assert x[:, 2].min() > -0.6 and np.hypot(r[:, 0], r[:, 1]).max() < 2.5
    flagged = []
    for t in np.arange(0.5, 1.51, 0.25):
        sim.run(until=float(t), progress=False)
        hz = sim.hazard_fields()
        jj, ii = np.nonzero(hz["whirlpool"])
        c = hz["origin"][0] + (ii + 0.5) * hz["cell"], hz["origin"][1] + (jj + 0.5) * hz["cell"]
        flagged.extend(np.hypot(c[0] - 3.0, c[1] - 3.0).tolist())
        jj, ii = np.nonzero(hz["drop"])
        d = np.hypot(hz["origin"][0] + (ii + 0.5) * hz["cell"] - 3.0, hz["origin"][1] + (jj + 0.5) * hz["cell"] - 3.0)
        assert np.all(d > 2.0), "no level drop within DetectionR of the drain"
    print(f"spinning basin: {len(flagged)} whirlpool cells over 5 refreshes, at {min(flagged):.2f}-{max(flagged):.2f} m from the drain")
    assert len(flagged) >= 5, flagged
    assert max(flagged) <= 2.0, "every whirlpool cell within DetectionR (2 m) of the drain"


def _whirlpool_cells(sim, until, every=0.25):
    """Whirlpool cells flagged over the refreshes of a run to ``until`` [s], and the largest swirl met."""
    n, swirl = 0, 0.0
    for t in np.arange(every, until + 1e-9, every):
        sim.run(until=float(t), progress=False)
        hz = sim.hazard_fields()
        if hz is not None:
            n += int(hz["whirlpool"].sum())
            swirl = max([swirl] + [abs(float(x)) for x in hz["swirl"]])
    return n, swirl


def test_the_same_drain_without_spin_is_no_whirlpool():
    sim = floodcrowd.Simulation.from_scenario(_drain_basin(1.5, spin=0.0))
    n, swirl = _whirlpool_cells(sim, 1.5)
    print(f"drain without spin: {n} whirlpool cells, largest swirl {swirl:.3f} m/s")
    assert n == 0


@pytest.mark.parametrize(
    "name,over,until",
    [
        ("river", ["water.spacing=0.2"], 3.0),  # a straight channel
        ("dam_break", ["water.spacing=0.025"], 0.5),  # the dam break (a/10)
        ("level_drop", ["water.spacing=0.15", "agents[0].count=1"], 6.0),  # the level-drop channel
    ],
)
def test_flows_without_a_vortex_raise_no_whirlpool_anywhere(name, over, until):
    sc = floodcrowd.load_scenario(scenario_path(name), overrides=over + ["hazard.interval=0.25"])
    sim = floodcrowd.Simulation(sc)
    n, swirl = _whirlpool_cells(sim, until)
    print(f"{name}: {n} whirlpool cells over the run to {until} s, largest swirl {swirl:.3f} m/s")
    assert n == 0


def test_the_whirlpool_strategy_gets_more_people_out_of_the_whirlpool_area():
    # scenario 3 at the coarsest water that still turns and drains (d = 0.15 m; about 15 s a run)
    coarse = ["water.spacing=0.15", "terrain.cell=0.15"] + [f"water.emitters[{k}].height=0.15" for k in range(4)]
    on, off = study("whirlpool", overrides=coarse)
    assert on["reacted_to_whirlpool"] > 0 and off["reacted_to_whirlpool"] == 0
    assert on["left_region"] > off["left_region"] or (
        on["left_region"] == off["left_region"] and on["mean_time_to_leave_region_s"] < off["mean_time_to_leave_region_s"]
    ), (on, off)
    for r in (on, off):
        assert r["worst_overlap_R"] <= 0.10 and r["positions_inside_buildings"] == 0 and not r["over_capacity"]


def test_the_level_drop_strategy_keeps_people_out_of_the_water_beyond_the_fall():
    # scenario 4 at d = 0.15 m (2.7 layers; about 25 s for both runs): the same
    # verdict as the shipped d = 0.06 m (0/8 against 7/8 beyond the fall)
    on, off = study("level_drop", overrides=["water.spacing=0.15"])
    assert on["reacted_to_drop"] > 0 and off["reacted_to_drop"] == 0, (on, off)
    assert on["beyond_x"] == 0 and off["beyond_x"] >= off["agents"] // 2, (on, off)
    for r in (on, off):
        assert r["worst_overlap_R"] <= 0.10 and r["positions_inside_buildings"] == 0, r
