"""Agents from Python (issue 4): scenario groups, the API, run directories, overrides."""

import numpy as np
import pandas as pd
import pytest
from floodcrowd.errors import ScenarioError
from floodcrowd.runs import run_to_dir
from floodcrowd.scenario import load_scenario
from floodcrowd.simulation import STATES, Simulation

ROOM = {
    "run": {"duration": 3.0, "output_rate": 10.0, "seed": 3},
    "domain": {"min": [-1.0, -1.0, 0.0], "max": [11.0, 11.0, 3.0], "closed": []},
    "navigation": {"outer": [[0, 0], [10, 0], [10, 10], [0, 10]]},
    "agents": [
        {
            "count": 30,
            "spawn": [[0.5, 0.5], [6, 0.5], [6, 9.5], [0.5, 9.5]],
            "goal": [9.0, 5.0],
            "arrival": "exit",
            "mass": {"distribution": "normal", "mean": 70, "sd": 10, "min": 45, "max": 110},
            "speed": {"distribution": "uniform", "min": 1.0, "max": 1.5},
        }
    ],
}


def test_groups_are_seeded_spaced_and_bounded():
    a = load_scenario(ROOM).expand_agents()
    b = load_scenario(ROOM).expand_agents()
    assert a == b
    c = load_scenario({**ROOM, "run": {**ROOM["run"], "seed": 4}}).expand_agents()
    assert [x["mass"] for x in a] != [x["mass"] for x in c]
    pos = np.array([x["position"] for x in a])
    d = np.linalg.norm(pos[:, None] - pos[None], axis=2) + np.eye(len(pos)) * 9
    assert d.min() >= 0.6 - 1e-12
    assert (pos[:, 0] >= 0.8 - 1e-9).all() and (pos[:, 0] <= 5.7 + 1e-9).all()
    m = np.array([x["mass"] for x in a])
    s = np.array([x["speed"] for x in a])
    assert (m >= 45).all() and (m <= 110).all() and (s >= 1.0).all() and (s <= 1.5).all()


@pytest.mark.parametrize(
    "change, field",
    [
        ({"count": 5000}, "agents[0].count"),
        ({"mass": {"distribution": "normal", "mean": 70}}, "agents[0].mass"),
        ({"spawn": [[0, 0], [5, 5], [5, 0], [0, 5]]}, "agents[0].spawn"),
        ({"goal": [9.0, 5.0], "goal_line": [[0, 0], [1, 1]]}, "agents[0]"),
    ],
)
def test_bad_groups_name_their_field(change, field):
    g = {**ROOM["agents"][0], **change}
    with pytest.raises(ScenarioError) as e:
        load_scenario({**ROOM, "agents": [g]}).expand_agents()
    assert field in str(e.value)


def test_goal_outside_the_walkable_area_is_a_clear_error():
    g = {**ROOM["agents"][0], "goal": [20.0, 5.0]}
    # refused at check since issue 14, naming the field and why
    with pytest.raises(ScenarioError) as e:
        Simulation.from_scenario({**ROOM, "agents": [g]})
    assert "agents[0].goal" in str(e.value) and "outside the domain" in str(e.value)


def test_overrides_change_values_and_reject_bad_paths():
    sc = load_scenario(ROOM, overrides=["agents[0].count=7", "run.duration=1.5"])
    assert sc.agents[0].count == 7 and sc.run.duration == 1.5
    with pytest.raises(ScenarioError, match="no element"):
        load_scenario(ROOM, overrides=["agents[3].count=7"])
    with pytest.raises(ScenarioError, match="key=value"):
        load_scenario(ROOM, overrides=["agents[0].count"])


def test_agent_arrays_states_and_events():
    sim = Simulation.from_scenario(ROOM)
    a = sim.agents
    assert len(a) == 30 and a.positions.shape == (30, 3) and a.velocities.shape == (30, 3)
    assert set(a.states) == {"walking"}
    sim.run(progress=False)
    # everyone walks toward the exit at about its free speed in an open room
    v = np.linalg.norm(a.velocities[:, :2], axis=1)
    moving = a.state_codes < 4
    assert (v[moving] > 0.3).all()
    assert (a.positions[:, 0] > np.array([x["position"][0] for x in sim.config["agents"]])).all()
    assert a.depth.max() == 0.0 and a.hazard.max() == 0.0
    ev = a.events()
    assert list(ev.columns) == ["time", "agent", "x", "y", "z", "from", "to", "cause", "depth", "flow_speed"]
    assert set(ev["to"]) <= set(STATES)


def test_run_directory_has_pedpy_style_trajectories(tmp_path):
    sc = load_scenario(ROOM, overrides=["run.duration=12"])
    sim = Simulation(sc)
    summary = run_to_dir(sim, tmp_path / "room", progress=False)
    traj = pd.read_parquet(tmp_path / "room" / "agents.parquet")
    assert {"id", "frame", "x", "y", "z", "vx", "vy", "state"} <= set(traj.columns)
    assert traj.groupby("frame")["id"].nunique().max() == 30
    ev = pd.read_parquet(tmp_path / "room" / "events.parquet")
    exited = ev[ev["to"] == "exited"]
    assert summary["agents"]["by_state"]["exited"] == len(exited) > 0
    # an exited agent has no rows after its exit frame
    last = traj.groupby("id")["time"].max()
    for _, e in exited.iterrows():
        assert last[e["agent"]] <= e["time"] + 1e-9


def test_load_run_reads_back_and_pedpy_computes_a_density(tmp_path):
    import floodcrowd
    import pedpy
    import shapely

    sc = load_scenario(ROOM, overrides=["run.duration=4", "run.output_rate=10"])
    run_to_dir(Simulation(sc), tmp_path / "room", progress=False)
    run = floodcrowd.load_run(tmp_path / "room")
    assert run.complete and run.frame_rate == 10.0
    traj = run.to_pedpy()
    area = pedpy.MeasurementArea(shapely.box(0.5, 0.5, 6.0, 9.5))
    dens = pedpy.compute_classic_density(traj_data=traj, measurement_area=area)
    # at t = 0 every one of the 30 agents stands in the spawn box (5.5 m × 9 m)
    assert dens["density"].iloc[0] == pytest.approx(30 / (5.5 * 9.0))
    # then they walk out of it toward the exit: the density falls
    assert dens["density"].iloc[-1] < dens["density"].iloc[0]


def test_safe_zone_takes_people_up_to_its_capacity():
    zone = {"name": "hill", "polygon": [[8.0, 3.0], [10.0, 3.0], [10.0, 7.0], [8.0, 7.0]], "capacity": 5}
    g = {**ROOM["agents"][0], "goal": [9.5, 5.0], "arrival": "safe", "count": 12}
    sim = Simulation.from_scenario({**ROOM, "agents": [g], "safe_zones": [zone], "run": {**ROOM["run"], "duration": 25.0}})
    sim.run(progress=False)
    ev = sim.agents.events()
    into = ev[ev["cause"].str.contains("safe zone 0")]
    assert len(into) == 5 and (into["to"] == "safe").all()
    # the others went on to the goal, which lies in the full zone
    assert (sim.agents.states == "safe").sum() >= 5
