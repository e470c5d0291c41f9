"""People who move like people (issue 30): the RiMEA tests written from the
guideline (RiMEA 3.0.0), the fundamental diagram against Weidmann (1993),
door flows against the bottleneck experiments, counterflow, exits chosen by
congestion, stairs and periodic crowds. The scenes are the smaller ones of
``floodcrowd.rimea`` (``quick=True``); ``floodcrowd validate rimea`` runs the
full ones."""

import numpy as np
import pytest
from floodcrowd import rimea
from floodcrowd.errors import ScenarioError
from floodcrowd.scenario import load_scenario
from floodcrowd.simulation import Simulation


@pytest.mark.parametrize("key", ["1", "2", "3", "5", "6", "10"])
def test_rimea_single_walkers_and_small_groups(key):
    r = getattr(rimea, f"test_{key}")(quick=True)
    assert r.passed, r.verdict


def test_fundamental_diagram_falls_with_density_near_weidmann():
    pts = [rimea.fd_point(rho, measure=15.0) for rho in (0.5, 1.5, 2.5, 3.5)]
    rho = np.array([p["density"] for p in pts])
    v = np.array([p["speed"] for p in pts])
    # the speed falls with the density as the data do (the old model walked 1.34 m/s at 2.1 P/m²,
    # faster than at 1 P/m²: RMS 0.50 m/s against Weidmann)
    assert np.all(np.diff(v) < 0), v
    rmse = float(np.sqrt(np.mean((v - rimea.weidmann(rho)) ** 2)))
    # docs/crowd.md: 0.138 m/s over 0.5-4 P/m² in the full measurement (lanes walk near free at 1-1.5 P/m²,
    # 0.25 m bodies jam near 4); these four points over 15 s: 0.152 m/s (2026-12-25)
    assert rmse <= 0.20, (rho, v, rmse)
    # bodies stay apart in the periodic corridor too
    assert max(p["overlap"] for p in pts) <= 0.05 + 1e-6


def test_a_periodic_corridor_holds_its_people_and_its_density():
    n, L, W = 40, 10.0, 4.0
    sc = rimea.scene(
        rimea.box(0, 0, L, W),
        [{"positions": rimea.amorphous(n, L, W, seed=0), "direction": [1.0, 0.0]}],
        periodic=["x"],
        duration=30.0,
    )
    fr = rimea.run(sc, rate=2.0, stop_when_out=False)
    # nobody leaves, everyone walks on: the people keep within the box, and they went round it
    assert (fr.state[-1] == 0).all()
    assert (fr.pos[..., 0] >= 0).all() and (fr.pos[..., 0] < L).all()
    assert fr.vel[-1][:, 0].mean() > 1.0  # 1 P/m²: close to the free speed (Weidmann 1.06)


def test_door_flow_is_in_the_experimental_band_and_nobody_overlaps():
    r = rimea.door_flow(1.0, 150)
    assert r["all_out"]
    assert 1.2 <= r["specific_flow"] <= 1.9, r
    assert r["overlap"] <= 0.05 + 1e-6


def test_counterflow_gets_everyone_through_in_lanes():
    r = rimea.test_counterflow(quick=True)
    assert r.values["counterflow_arrived_share"] == 1.0, r.verdict
    assert r.values["lane_order"] > 0.5, r.verdict


def test_exits_are_chosen_by_congestion():
    r = rimea.test_11(quick=True)
    # the near exit's queue sends people to the far exit (the old model sent 80 of 80 to the near one)
    assert r.passed, r.verdict
    assert r.values["far_exit"] >= 0.25 * r.values["agents"]


@pytest.mark.parametrize("key", ["12", "13"])
def test_bottlenecks_and_stairs_congest_where_the_guideline_expects(key):
    r = getattr(rimea, f"test_{key}")(quick=True)
    assert r.passed, r.verdict


def test_the_paper_forces_stay_selectable():
    sc = rimea.scene(rimea.box(0, 0, 12, 2), [{"positions": [[0.5, 1.0]], "goal": [11.5, 1.0], "arrival": "exit"}], overrides=["agent_model.model=paper"])
    sim = Simulation(sc)
    sim.run(until=12.0, progress=False)
    assert sim.agents.states[0] == "exited"


def _crowd(**extra):
    data = {
        "meta": {"name": "t"},
        "run": {"duration": 5.0},
        "domain": {"min": [0, 0, 0], "max": [10, 4, 3], "closed": []},
        "agents": [{"positions": [[1.0, 1.0]], "goal": [9.0, 1.0]}],
    }
    for k, v in extra.items():
        data[k] = v if not isinstance(v, dict) or k not in data else {**data[k], **v}
    return data


def test_bad_crowd_input_names_the_field():
    with pytest.raises(ScenarioError) as e:
        load_scenario(_crowd(domain={"periodic": ["x"]}, water={"spacing": 0.1, "blocks": [{"min": [0, 0, 0], "max": [2, 2, 0.5]}]}))
    assert "domain.periodic" in str(e.value)
    with pytest.raises(ScenarioError) as e:
        load_scenario(_crowd(stairs=[{"polygon": [[0, 0], [2, 0], [2, 2]], "up": [1, 0], "speed_up": 1.5}]))
    assert "speed_up" in str(e.value) and "1.5" in str(e.value)
    with pytest.raises(ScenarioError) as e:
        load_scenario(_crowd(agents=[{"positions": [[1.0, 1.0]], "goal": [9.0, 1.0], "exits": [[9.0, 1.0], [9.0, 3.0]]}]))
    assert "exits" in str(e.value)
    with pytest.raises(ScenarioError) as e:
        load_scenario(_crowd(agents=[{"positions": [[1.0, 1.0]], "exits": [[9.0, 1.0], [19.0, 3.0]]}]))
    assert "exits[1]" in str(e.value)
