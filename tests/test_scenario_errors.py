"""Malformed scenarios give one-paragraph errors that name the field; the CLI
exits with status 2 and prints no traceback."""

import subprocess
import sys
import textwrap

import floodcrowd
import pytest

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
    (
        "emitter outside",
        None,
        "[[water.emitters]]\ncenter = [5.0, 0.5, 0.5]\ndirection = [1.0, 0.0, 0.0]\nwidth = 0.2\nheight = 0.2\nspeed = 1.0\n",
        "water.emitters[0].center",
    ),
    (
        "emitter speed and rate",
        None,
        "[[water.emitters]]\ncenter = [0.5, 0.5, 0.5]\ndirection = [1.0, 0.0, 0.0]\nwidth = 0.2\nheight = 0.2\nspeed = 1.0\nrate = 2.0\n",
        "water.emitters",
    ),
    ("self-intersecting building", None, "[[buildings]]\npolygon = [[0.0, 0.0], [0.5, 0.2], [0.5, 0.0], [0.0, 0.4]]\nz_max = 1.0\n", "buildings[0].polygon"),
    (
        "block outside domain",
        "max = [0.3, 0.3, 0.3]",
        "max = [0.3, 0.3, 0.3]\n[[water.blocks]]\nmin = [3.0, 3.0, 3.0]\nmax = [4.0, 4.0, 4.0]",
        "water.blocks[1]",
    ),
    ("absurd resolution", "spacing = 0.05", "spacing = 0.0001", "water.spacing"),
    ("unreadable heightfield", None, '[terrain]\nkind = "heightfield"\nfile = "missing_dem.npy"\ncell = 1.0\n', "terrain.file"),
    ("support factor out of range", "spacing = 0.05", "spacing = 0.05\nsupport_factor = 9.0", "water.support_factor"),
    ("bad time step", "spacing = 0.05", "spacing = 0.05\ntime_step = -0.001", "water.time_step"),
    ("unknown eos", "spacing = 0.05", 'spacing = 0.05\neos = "vdw"', "water.eos"),
    ("not TOML", "[meta]", "[meta", "TOML"),
    ("safe zone outside the domain", None, "[[safe_zones]]\npolygon = [[0.5, 0.5], [3.0, 0.5], [3.0, 0.9]]\ncapacity = 10\n", "safe_zones[0].polygon"),
    (
        "agent inside a building",
        None,
        "[[buildings]]\npolygon = [[0.4, 0.4], [0.8, 0.4], [0.8, 0.8], [0.4, 0.8]]\nz_max = 1.0\n[[agents]]\npositions = [[0.1, 0.1], [0.6, 0.6]]\n",
        "agents[0].positions[1]",
    ),
    ("agent group without a place", None, "[[agents]]\ncount = 3\n", "agents[0]"),
    ("bad distribution", None, '[[agents]]\npositions = [[0.1, 0.1]]\nmass = { distribution = "normal", mean = 70.0 }\n', "agents[0].mass"),
    ("unknown buoyancy model", None, '[agent_model]\nbuoyancy = "magic"\n', "agent_model.buoyancy"),
    ("zero capacity", None, "[[safe_zones]]\npolygon = [[0.5, 0.5], [0.9, 0.5], [0.9, 0.9]]\ncapacity = 0\n", "safe_zones[0].capacity"),
]

# issue 14: inputs that cannot hurt (each rejected at `check`, exit 2, the field named)
BLD = "[[buildings]]\npolygon = [[0.4, 0.4], [0.8, 0.4], [0.8, 0.8], [0.4, 0.8]]\nz_max = 1.0\n"
HARMFUL = [
    ("escaping name", 'name = "t"', 'name = "../../../escaped_run"', "meta.name"),
    ("absolute name", 'name = "t"', 'name = "/tmp/escaped_run"', "meta.name"),
    ("infinite duration", "duration = 0.1", "duration = inf", "run.duration"),
    ("safe zone inside a building", None, BLD + "[[safe_zones]]\npolygon = [[0.5, 0.5], [0.7, 0.5], [0.7, 0.7]]\n", "safe_zones[0].polygon"),
    (
        "unreachable safe zone",
        None,
        "[[buildings]]\npolygon = [[0.5, 0.0], [0.6, 0.0], [0.6, 1.0], [0.5, 1.0]]\nz_max = 1.0\n"
        "[[safe_zones]]\npolygon = [[0.7, 0.2], [0.9, 0.2], [0.9, 0.8]]\n[[agents]]\npositions = [[0.1, 0.1]]\nseek_safety = true\n",
        "safe_zones[0].polygon",
    ),
    ("inverted divergence window", None, "[hazard]\ndivergence_low = 0.0\ndivergence_high = -0.1\n", "hazard.divergence_low"),
    ("goal inside a building", None, BLD + "[[agents]]\npositions = [[0.1, 0.1]]\ngoal = [0.6, 0.6]\n", "agents[0].goal"),
    ("goal outside the domain", None, "[[agents]]\npositions = [[0.1, 0.1]]\ngoal = [5.0, 0.5]\n", "agents[0].goal"),
    (
        "navigation hole outside the outer ring",
        None,
        "[navigation]\nouter = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]\nholes = [[[2.0, 2.0], [3.0, 2.0], [3.0, 3.0]]]\n",
        "navigation.holes[0]",
    ),
    ("seed beyond u64", "duration = 0.1", "duration = 0.1\nseed = 123456789012345678901234567890", "run.seed"),
    ("seed as a huge float", "duration = 0.1", "duration = 0.1\nseed = 1.2345678901234568e+29", "run.seed"),
    (
        "distribution min above max",
        None,
        '[[agents]]\npositions = [[0.1, 0.1]]\nmass = { distribution = "uniform", min = 80.0, max = 60.0 }\n',
        "agents[0].mass",
    ),
    (
        "distribution with negative sd",
        None,
        '[[agents]]\npositions = [[0.1, 0.1]]\nmass = { distribution = "normal", mean = 70.0, sd = -1.0 }\n',
        "agents[0].mass",
    ),
    ("known zone that does not exist", None, "[[agents]]\npositions = [[0.1, 0.1]]\nknown_zones = [3]\n", "agents[0].known_zones[0]"),
    ("spawn area outside the domain", None, "[[agents]]\ncount = 2\nspawn = [[0.1, 0.1], [4.0, 0.1], [4.0, 0.9]]\n", "agents[0].spawn[1]"),
]
FAULT = {
    "distribution min above max": "max = 60.0 is below min = 80.0",
    "distribution with negative sd": "sd = -1.0",
    "seed beyond u64": "less than or equal to 18446744073709551615",
    "unreachable safe zone": "reachable",
}


def _write(tmp_path, desc, a, b):
    text = BASE + b if a is None else BASE.replace(a, b, 1)
    p = tmp_path / (desc.replace(" ", "_") + ".toml")
    p.write_text(textwrap.dedent(text))
    return p


@pytest.mark.parametrize("desc,a,b,field", CASES + HARMFUL, ids=[c[0] for c in CASES + HARMFUL])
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
    line = next(i + 1 for i, text in enumerate(p.read_text().splitlines()) if text.startswith("spacing"))
    assert ei.value.line == line and f"line {line}" in str(ei.value)


@pytest.mark.parametrize("desc,a,b,field", CASES[:6] + HARMFUL, ids=[c[0] for c in CASES[:6] + HARMFUL])
def test_cli_check_exits_2_without_traceback(tmp_path, desc, a, b, field):
    p = _write(tmp_path, desc, a, b)
    res = subprocess.run([sys.executable, "-m", "floodcrowd.cli", "check", str(p)], capture_output=True, text=True, cwd=tmp_path)
    assert res.returncode == 2, res.stdout + res.stderr
    assert "Traceback" not in res.stderr and field in res.stderr, res.stderr
    assert FAULT.get(desc, field) in res.stderr, res.stderr


def test_unsafe_name_writes_nothing_outside(tmp_path):
    """`floodcrowd run FILE` (no -o) with an escaping meta.name writes nothing."""
    work = tmp_path / "a" / "b" / "c"
    work.mkdir(parents=True)
    p = _write(work, "escape", 'name = "t"', 'name = "../../../escaped_run"')
    res = subprocess.run([sys.executable, "-m", "floodcrowd.cli", "run", str(p), "-q"], capture_output=True, text=True, cwd=work)
    assert res.returncode == 2 and "meta.name" in res.stderr
    assert not (tmp_path / "escaped_run").exists() and not (work / "runs").exists()


@pytest.mark.parametrize("encoding", ["utf-16", "utf-16-be", "latin-1"])
def test_non_utf8_file_is_a_clear_error(tmp_path, encoding):
    p = tmp_path / "enc.toml"
    p.write_bytes(textwrap.dedent(BASE.replace('name = "t"', 'name = "t"\ndescription = "Überflutung"')).encode(encoding))
    res = subprocess.run([sys.executable, "-m", "floodcrowd.cli", "check", str(p)], capture_output=True, text=True)
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert str(p) in res.stderr and "UTF-8" in res.stderr, res.stderr


def test_utf8_with_byte_order_mark_is_read(tmp_path):
    p = tmp_path / "bom.toml"
    p.write_bytes(b"\xef\xbb\xbf" + textwrap.dedent(BASE).encode())
    assert floodcrowd.load_scenario(p).meta.name == "t"


def test_shipped_scenarios_are_valid(scenarios_dir):
    for p in scenarios_dir.glob("*.toml"):
        floodcrowd.load_scenario(p)


@pytest.mark.parametrize(
    "desc,a,b,field,fault",
    [
        ("unknown CRS", 'crs = "EPSG:32633"', 'crs = "EPSG:999999"', "gis.crs", "pyproj knows none"),
        ("CRS in degrees", 'crs = "EPSG:32633"', 'crs = "EPSG:4326"', "gis.crs", "not WGS 84"),
        (
            "open flood side on a closed face",
            'east = { kind = "outflow" }',
            'east = { kind = "outflow" }\nnorth = { kind = "outflow" }',
            "swe.north.kind",
            "y+",
        ),
    ],
    ids=["unknown CRS", "CRS in degrees", "open flood side on a closed face"],
)
def test_bad_town_inputs_name_the_field(tmp_path, scenarios_dir, desc, a, b, field, fault):
    """Issue 31: town inputs a new user gets wrong end `check` in one line naming the field (a pyproj traceback and
    a silently run conflict before)."""
    import shutil

    shutil.copytree(scenarios_dir / "town", tmp_path / "town")
    text = (scenarios_dir / "town.toml").read_text()
    assert a in text
    p = tmp_path / "town.toml"
    p.write_text(text.replace(a, b, 1))
    r = subprocess.run([sys.executable, "-m", "floodcrowd.cli", "check", str(p)], capture_output=True, text=True)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "Traceback" not in r.stderr and field in r.stderr and fault in r.stderr, r.stderr
