"""Malformed scenarios give one-paragraph errors that name the field; the CLI
exits with status 2 and prints no traceback."""

import subprocess
import sys
import textwrap

import pytest

import floodcrowd
from conftest import ROOT

BASE = """
[meta]
name = "t"
[run]
duration = 0.1
[domain]
min = [0.0, 0.0, 0.0]
max = [1.0, 1.0, 1.0]
[water]
spacing = 0.05
[[water.blocks]]
min = [0.0, 0.0, 0.0]
max = [0.3, 0.3, 0.3]
"""

CASES = [
    # (description, replace-from, replace-to or appended text, expected field fragment)
    ("missing field", "duration = 0.1\n", "", "run.duration"),
    ("wrong type", "spacing = 0.05", 'spacing = "fine"', "water.spacing"),
    ("negative spacing", "spacing = 0.05", "spacing = -0.05", "water.spacing"),
    ("NaN", "spacing = 0.05", "spacing = nan", "water.spacing"),
    ("unknown key with suggestion", "spacing = 0.05", "spacing = 0.05\nstifness = 100.0", "stiffness"),
    ("bad face", "max = [1.0, 1.0, 1.0]", 'max = [1.0, 1.0, 1.0]\nclosed = ["x-", "up"]', "domain.closed"),
    ("inverted domain", "max = [1.0, 1.0, 1.0]", "max = [1.0, -1.0, 1.0]", "domain"),
    ("emitter outside", None, "[[water.emitters]]\ncenter = [5.0, 0.5, 0.5]\ndirection = [1.0, 0.0, 0.0]\nwidth = 0.2\nheight = 0.2\nspeed = 1.0\n", "water.emitters[0].center"),
    ("emitter speed and rate", None, "[[water.emitters]]\ncenter = [0.5, 0.5, 0.5]\ndirection = [1.0, 0.0, 0.0]\nwidth = 0.2\nheight = 0.2\nspeed = 1.0\nrate = 2.0\n", "water.emitters"),
    ("self-intersecting building", None, "[[buildings]]\npolygon = [[0.0, 0.0], [0.5, 0.2], [0.5, 0.0], [0.0, 0.4]]\nz_max = 1.0\n", "buildings[0].polygon"),
    ("block outside domain", "max = [0.3, 0.3, 0.3]", "max = [0.3, 0.3, 0.3]\n[[water.blocks]]\nmin = [3.0, 3.0, 3.0]\nmax = [4.0, 4.0, 4.0]", "water.blocks[1]"),
    ("absurd resolution", "spacing = 0.05", "spacing = 0.0001", "water.spacing"),
    ("unreadable heightfield", None, '[terrain]\nkind = "heightfield"\nfile = "missing_dem.npy"\ncell = 1.0\n', "terrain.file"),
    ("support factor out of range", "spacing = 0.05", "spacing = 0.05\nsupport_factor = 9.0", "water.support_factor"),
    ("bad time step", "spacing = 0.05", "spacing = 0.05\ntime_step = -0.001", "water.time_step"),
    ("unknown eos", "spacing = 0.05", 'spacing = 0.05\neos = "vdw"', "water.eos"),
    ("not TOML", "[meta]", "[meta", "TOML"),
    ("safe zone outside the domain", None, "[[safe_zones]]\npolygon = [[0.5, 0.5], [3.0, 0.5], [3.0, 0.9]]\ncapacity = 10\n", "safe_zones[0].polygon"),
    ("agent inside a building", None, "[[buildings]]\npolygon = [[0.4, 0.4], [0.8, 0.4], [0.8, 0.8], [0.4, 0.8]]\nz_max = 1.0\n[[agents]]\npositions = [[0.1, 0.1], [0.6, 0.6]]\n", "agents[0].positions[1]"),
    ("agent group without a place", None, "[[agents]]\ncount = 3\n", "agents[0]"),
    ("bad distribution", None, "[[agents]]\npositions = [[0.1, 0.1]]\nmass = { distribution = \"normal\", mean = 70.0 }\n", "agents[0].mass"),
    ("unknown buoyancy model", None, "[agent_model]\nbuoyancy = \"magic\"\n", "agent_model.buoyancy"),
    ("zero capacity", None, "[[safe_zones]]\npolygon = [[0.5, 0.5], [0.9, 0.5], [0.9, 0.9]]\ncapacity = 0\n", "safe_zones[0].capacity"),
]


def _write(tmp_path, desc, a, b):
    text = BASE + b if a is None else BASE.replace(a, b, 1)
    p = tmp_path / (desc.replace(" ", "_") + ".toml")
    p.write_text(textwrap.dedent(text))
    return p


@pytest.mark.parametrize("desc,a,b,field", CASES, ids=[c[0] for c in CASES])
def test_malformed_scenario_names_the_field(tmp_path, desc, a, b, field):
    p = _write(tmp_path, desc, a, b)
    with pytest.raises(floodcrowd.ScenarioError) as ei:
        floodcrowd.load_scenario(p)
    msg = str(ei.value)
    assert field in msg, msg
    assert str(p) in msg, msg
    assert "\n" not in msg.strip(), "one paragraph"


def test_unknown_key_suggests_the_close_match(tmp_path):
    p = _write(tmp_path, "typo", "spacing = 0.05", "spacing = 0.05\nstifness = 100.0")
    with pytest.raises(floodcrowd.ScenarioError, match="did you mean 'stiffness'"):
        floodcrowd.load_scenario(p)


def test_error_names_the_line(tmp_path):
    p = _write(tmp_path, "neg", "spacing = 0.05", "spacing = -0.05")
    with pytest.raises(floodcrowd.ScenarioError) as ei:
        floodcrowd.load_scenario(p)
    line = next(i + 1 for i, l in enumerate(p.read_text().splitlines()) if l.startswith("spacing"))
    assert ei.value.line == line and f"line {line}" in str(ei.value)


@pytest.mark.parametrize("desc,a,b,field", CASES[:6], ids=[c[0] for c in CASES[:6]])
def test_cli_check_exits_2_without_traceback(tmp_path, desc, a, b, field):
    p = _write(tmp_path, desc, a, b)
    res = subprocess.run([sys.executable, "-m", "floodcrowd.cli", "check", str(p)], capture_output=True, text=True)
    assert res.returncode == 2
    assert "Traceback" not in res.stderr and field in res.stderr


def test_shipped_scenarios_are_valid(scenarios_dir):
    for p in scenarios_dir.glob("*.toml"):
        floodcrowd.load_scenario(p)
