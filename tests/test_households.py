"""Households (issue 16): people spawned next to one another who set off
together, go for one target and walk at the pace of the slowest."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from floodcrowd import Simulation, load_scenario
from floodcrowd.errors import ScenarioError

ROOM = {
    "run": {"duration": 10.0, "output_rate": 10.0, "seed": 5},
    "domain": {"min": [-1.0, -1.0, 0.0], "max": [41.0, 21.0, 3.0], "closed": []},
    "navigation": {"outer": [[0, 0], [40, 0], [40, 20], [0, 20]]},
    "agents": [
        {"count": 20, "spawn": [[0.5, 0.5], [6, 0.5], [6, 19.5], [0.5, 19.5]], "goal": [39.0, 10.0], "arrival": "exit"},
    ],
}


def with_group(**kw) -> dict:
    d = copy.deepcopy(ROOM)
    d["agents"][0].update(kw)
    return d


def houses(agents: list[dict]) -> dict[int, list[int]]:
    out: dict[int, list[int]] = {}
    for k, a in enumerate(agents):
        if a["household"] is not None:
            out.setdefault(a["household"], []).append(k)
    return out


def test_households_are_neighbours_and_leave_at_their_latest_delay():
    pre = {"distribution": "lognormal", "median": 60.0, "sigma": 0.6, "max": 600.0}
    spawn = [[0.5, 0.5], [39.5, 0.5], [39.5, 19.5], [0.5, 19.5]]
    alone = load_scenario(with_group(count=300, spawn=spawn, warning_time=30.0, premovement=pre)).expand_agents()
    size = {"distribution": "uniform", "min": 0.5, "max": 4.49}
    together = load_scenario(with_group(count=300, spawn=spawn, warning_time=30.0, premovement=pre, household_size=size)).expand_agents()
    # the same people, the same own delays: the household draws come after them
    assert [a["position"] for a in together] == [a["position"] for a in alone]
    assert all(a["household"] is None for a in alone)
    h = houses(together)
    assert sum(len(m) for m in h.values()) == 300, "everyone is in a household"
    sizes = np.array([len(m) for m in h.values()])
    assert sizes.min() >= 1 and sizes.max() <= 4 and 2.0 < sizes.mean() < 3.0, sizes
    pos = np.array([a["position"] for a in together])
    spread, apart = [], []
    for m in h.values():
        # a household sets off when its last member is ready
        dep = {together[k]["departure"] for k in m}
        assert dep == {max(alone[k]["departure"] for k in m)}
        if len(m) > 1:
            spread.append(np.linalg.norm(pos[m] - pos[m].mean(0), axis=1).max())
    # members stand next to one another: within a few metres, where people are ~2 m apart on average here
    rng = np.random.default_rng(0)
    for _ in range(200):
        i, j = rng.choice(300, 2, replace=False)
        apart.append(np.linalg.norm(pos[i] - pos[j]))
    assert np.median(spread) < 0.15 * np.median(apart), (np.median(spread), np.median(apart))


def test_a_household_walks_at_the_pace_of_its_slowest():
    spots = [[2.0, 9.0], [2.0, 10.0], [2.0, 11.0], [3.0, 9.5], [3.0, 10.5], [1.0, 10.0]]
    speed = {"distribution": "uniform", "min": 0.6, "max": 1.6}
    base = {"positions": spots, "count": None, "spawn": None, "speed": speed}

    def run(**kw):
        sim = Simulation.from_scenario(with_group(**base, **kw))
        x0 = sim.agents.positions[:, 0].copy()
        sim.run(until=10.0, progress=False)
        v = np.array([a["speed"] for a in sim.config["agents"]])
        return sim.agents.positions[:, 0] - x0, v

    went_alone, v = run()
    went_house, v2 = run(household_size=6)
    assert (v == v2).all() and v.max() - v.min() > 0.5, v
    # on their own each goes at about its own pace (the slow ones pushed along a little)
    assert np.ptp(went_alone) > 4.0 and went_alone.max() > 0.85 * 10.0 * v.max(), (went_alone, v)
    # a household goes at the slowest member's pace, all together
    assert np.ptp(went_house) < 1.0, went_house
    assert 0.8 * 10.0 * v.min() < went_house.mean() < 1.1 * 10.0 * v.min(), (went_house, v.min())


def test_a_member_ahead_waits_for_the_one_behind():
    # two of a household 8 m apart on the same line to the exit: the one ahead
    # (more than household_gap = 3 m further along) stands until the other is near
    d = with_group(positions=[[2.0, 10.0], [10.0, 10.0]], count=None, spawn=None, speed=1.2, household_size=2)
    sim = Simulation.from_scenario(d)
    x0 = sim.agents.positions[:, 0].copy()
    sim.run(until=3.0, progress=False)
    x = sim.agents.positions[:, 0]
    assert x[1] - x0[1] < 0.3 and x[0] - x0[0] > 2.5, x - x0
    sim.run(until=10.0, progress=False)
    x = sim.agents.positions[:, 0]
    assert x[1] - x0[1] > 4.0 and 2.0 < x[1] - x[0] < 4.0, (x, x0)
    # on their own the one ahead walks off at once
    d["agents"][0]["household_size"] = 1
    sim = Simulation.from_scenario(d)
    sim.run(until=3.0, progress=False)
    assert sim.agents.positions[1, 0] - x0[1] > 2.5


ZONES = {
    "run": {"duration": 2.0, "output_rate": 10.0, "seed": 1},
    "domain": {"min": [-21.0, -6.0, 0.0], "max": [21.0, 6.0, 3.0], "closed": []},
    "navigation": {"outer": [[-20, -5], [20, -5], [20, 5], [-20, 5]]},
    "safe_zones": [
        {"polygon": [[-20, -5], [-17, -5], [-17, 5], [-20, 5]], "capacity": 10, "name": "west"},
        {"polygon": [[17, -5], [20, -5], [20, 5], [17, 5]], "capacity": 10, "name": "east"},
    ],
    "agents": [{"positions": [[-3.0, 0.0], [3.5, 0.0]], "seek_safety": True, "known_zones": [0, 1]}],
}


def targets(**kw) -> tuple[list, list]:
    d = copy.deepcopy(ZONES)
    d["agents"][0].update(kw.pop("group", {}))
    for k, v in kw.items():
        d["safe_zones"][int(k[-1])]["capacity"] = v
    sim = Simulation.from_scenario(d)
    sim.run(until=2.0, progress=False)
    return sim.agents.positions[:, 0].tolist(), [a["household"] for a in sim.config["agents"]]


def test_a_household_goes_for_one_zone_with_room_for_all():
    # on their own each heads for the nearer zone: one west, one east
    x, hh = targets()
    assert x[0] < -3.0 and x[1] > 3.5 and hh == [None, None]
    # a household: both where its first member goes (west, the nearer to it)
    x, hh = targets(group={"household_size": 2})
    assert x[0] < -3.0 and x[1] < 3.5 and hh[0] == hh[1] is not None
    # room for one only in the west: the household goes east together
    x, _ = targets(group={"household_size": 2}, capacity0=1)
    assert x[0] > -3.0 and x[1] > 3.5


def test_bad_household_sizes_are_named():
    with pytest.raises(ScenarioError, match="household_size"):
        load_scenario(with_group(household_size={"distribution": "normal", "mean": 2.0, "sd": 3.0})).expand_agents()
    with pytest.raises(ScenarioError, match="household_size"):
        load_scenario(with_group(household_size={"distribution": "lognormal", "median": 2.0}))
