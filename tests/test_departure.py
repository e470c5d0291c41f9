"""Warnings and pre-movement (issue 16): a group's warning time plus each
agent's seeded pre-movement delay is when it sets off."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from floodcrowd import Simulation, load_scenario
from floodcrowd.errors import ScenarioError

ROOM = {
    "run": {"duration": 3.0, "output_rate": 10.0, "seed": 3},
    "domain": {"min": [-1.0, -1.0, 0.0], "max": [31.0, 11.0, 3.0], "closed": []},
    "navigation": {"outer": [[0, 0], [30, 0], [30, 10], [0, 10]]},
    "agents": [
        {"count": 20, "spawn": [[0.5, 0.5], [6, 0.5], [6, 9.5], [0.5, 9.5]], "goal": [29.0, 5.0], "arrival": "exit"},
    ],
}


def with_group(**kw) -> dict:
    d = copy.deepcopy(ROOM)
    d["agents"][0].update(kw)
    return d


def test_departures_are_the_warning_plus_a_seeded_lognormal_delay():
    pre = {"distribution": "lognormal", "median": 60.0, "sigma": 0.6, "max": 600.0}
    d = with_group(count=400, spawn=[[0.2, 0.2], [29.8, 0.2], [29.8, 9.8], [0.2, 9.8]], min_distance=0.3, warning_time=120.0, premovement=pre)
    dep = np.array([a["departure"] for a in load_scenario(d).expand_agents()])
    delay = dep - 120.0
    assert delay.min() > 0 and delay.max() <= 600.0
    # ln(delay) ~ N(ln 60, 0.6): its median and spread (400 draws: about ±0.05 and ±0.04)
    assert abs(np.median(np.log(delay)) - np.log(60.0)) < 0.1
    assert abs(np.std(np.log(delay)) - 0.6) < 0.08
    # seeded, and the bodies are those of the group without a delay
    again = load_scenario(d).expand_agents()
    assert [a["departure"] for a in again] == dep.tolist()
    plain = load_scenario(with_group(count=400, spawn=d["agents"][0]["spawn"], min_distance=0.3)).expand_agents()
    assert [a["mass"] for a in plain] == [a["mass"] for a in again]


def test_nobody_moves_before_the_warning_and_everybody_after():
    sim = Simulation.from_scenario(with_group(warning_time=1.5, premovement={"distribution": "uniform", "min": 0.0, "max": 0.5}))
    x0 = sim.agents.positions[:, 0].copy()
    dep = np.array([a["departure"] for a in sim.config["agents"]])
    sim.run(until=1.4, progress=False)
    # waiting people mill about (casual and social forces) but do not walk off
    waited = sim.agents.positions[:, 0] - x0
    assert abs(waited.mean()) < 0.05 and np.abs(waited).max() < 0.3, waited
    sim.run(until=3.0, progress=False)
    gone = sim.agents.positions[:, 0] - x0
    assert (gone > 0.3).all(), gone
    # those who set off first have come farthest
    assert np.corrcoef(dep, gone)[0, 1] < -0.5


def test_bad_delays_are_named():
    with pytest.raises(ScenarioError, match="premovement"):
        load_scenario(with_group(premovement={"distribution": "lognormal", "median": 30.0}))
    with pytest.raises(ScenarioError, match="premovement"):
        load_scenario(with_group(premovement={"distribution": "normal", "mean": 0.0, "sd": 5.0})).expand_agents()
    with pytest.raises(ScenarioError, match="warning_time"):
        load_scenario(with_group(warning_time=-1.0))
