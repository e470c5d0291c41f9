"""Windows of 3D SPH in a shallow-water flood (issue 35) from the scenario
file: the `[[windows]]` keys and their errors at `floodcrowd check`, and a run
directory that holds both waters (the flood's grid frames and the window's
particle frames, its box in world.json, its seams in the summary)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from floodcrowd import load_scenario
from floodcrowd.errors import ScenarioError
from floodcrowd.runs import run_to_dir
from floodcrowd.simulation import Simulation

CHANNEL = """
[run]
duration = {duration}
output_rate = 2.0
seed = 1

[domain]
min = [0.0, 0.0, 0.0]
max = [30.0, 3.0, 3.0]
closed = ["y-", "y+", "z-", "z+"]

[water]
model = "swe"

[[water.blocks]]
min = [0.0, 0.0, 0.0]
max = [30.0, 3.0, 0.4]
velocity = [0.5, 0.0, 0.0]

[swe]
cell = 0.5
west = {{ kind = "inflow", discharge = [[0.0, 0.6]] }}
east = {{ kind = "outflow" }}

[[windows]]
{window}

[[agents]]
positions = [[20.0, 1.5]]
goal = [8.0, 1.5]
height = 1.71
mass = 68.7
"""


def channel(tmp_path, duration=6.0, window="min = [10.0, 0.0]\nmax = [18.0, 3.0]\nspacing = 0.15\nspin_up = 1.0"):
    p = tmp_path / "channel.toml"
    p.write_text(CHANNEL.format(duration=duration, window=window))
    return p


@pytest.mark.parametrize(
    "window, field, fault",
    [
        ("min = [10.0, 0.0]\nmax = [40.0, 3.0]", "windows[0]", "inside the domain"),
        ("min = [10.0, 0.0]\nmax = [10.5, 3.0]", "windows[0]", "four support radii"),
        ("min = [10.0, 0.0]\nmax = [18.0, 3.0]\nspacing = -0.1", "windows[0].spacing", "greater than 0"),
        ("min = [10.0, 0.0]", "max", "required"),
    ],
)
def test_a_bad_window_is_refused_naming_the_field(tmp_path, window, field, fault):
    with pytest.raises(ScenarioError) as e:
        sc = load_scenario(channel(tmp_path, window=window))
        sc.check_world()
    msg = str(e.value)
    assert field in msg and fault in msg and "channel.toml" in msg, msg


def test_a_window_in_an_sph_scene_is_refused(tmp_path):
    text = channel(tmp_path).read_text().replace('model = "swe"', 'model = "sph"\nspacing = 0.1')
    text = text[: text.index("[swe]")] + text[text.index("[[windows]]") :]
    p = tmp_path / "sph.toml"
    p.write_text(text)
    with pytest.raises(ScenarioError) as e:
        load_scenario(p).check_world()
    assert "windows[0]" in str(e.value) and "swe" in str(e.value), str(e.value)


def test_the_run_directory_holds_the_flood_and_the_windows_water(tmp_path):
    # d = 0.15 m in 0.4 m of water, 1 s of spin-up then 6 s: the seams carry
    # the flood's 0.6 m³/s within 10 % (the core's test holds 5 % at d = 0.1 m),
    # and the wader walking up the channel crosses into the window
    sim = Simulation(load_scenario(channel(tmp_path)))
    out = tmp_path / "run"
    summary = run_to_dir(sim, out, progress=False)
    assert summary["status"] == "complete"
    world = json.loads((out / "world.json").read_text())
    assert world["windows"][0]["min"] == [10.0, 0.0] and world["windows"][0]["max"] == [18.0, 3.0]
    assert sorted((out / "flood").glob("frame_*.npz")), "the flood's grid frames"
    wdir = out / "windows" / "window_0"
    frames = sorted(wdir.glob("frame_*.npz"))
    index = json.loads((wdir / "index.json").read_text())
    # it opens at the first step: every frame after the first has its water
    assert len(frames) == len(index) == summary["frames"] - 1 and index[0]["frame"] == 1
    with np.load(frames[-1]) as f:
        pos = f["positions"]
        assert len(pos) > 1000 and pos[:, 0].min() >= 10.0 - 1e-3 and pos[:, 0].max() <= 18.0 + 1e-3
        assert float(f["speed"].max()) < 2.0, "no spray at the seams"
    win = summary["windows"][0]
    assert win["opened_at_s"] == 0.0 and win["inlets"] > 0 and win["outlets"] > 0
    r = win["rates_m3_per_s"]
    assert r["swe_in"] == pytest.approx(0.6, rel=0.02) and r["swe_out"] == pytest.approx(0.6, rel=0.02)
    assert r["sph_in"] == pytest.approx(r["swe_in"], rel=0.1) and r["sph_out"] == pytest.approx(r["swe_out"], rel=0.1), r
    with np.load(wdir / "balance.npz") as b:
        assert b["time"][-1] == pytest.approx(6.0, abs=0.05)
    ev = json.loads((out / "summary.json").read_text())["windows"][0]
    assert ev["crossings"] >= 1, "the wader entered the window"
    # depth and speed on 1 m cells against the flood's where both hold (no person near, off the seams)
    vs = ev["vs_flood"]
    assert vs["cells"] > 20 and abs(vs["depth_rel_diff_median"]) < 0.1 and abs(vs["speed_rel_diff_median"]) < 0.1, vs
    q = ev["water_quality"]  # 1.5 (0.5 + √(2 g 0.4)) = 4.95 m/s
    assert q["plausible"] and q["speed_bound"] == pytest.approx(4.95, abs=0.1) and q["max_speed"] < q["speed_bound"], q
    # the viewer's data: the window's box, and its particles with the water frames
    from floodcrowd.viewer import RunData

    data = RunData(out)
    info = data.info()
    assert info["has_water"] and info["flood"] is not None and info["windows"][0]["max"] == [18.0, 3.0]
    water = np.frombuffer(data.water(index[-1]["frame"]), dtype="<f4").reshape(-1, 4)
    assert len(water) == index[-1]["particles"] and np.all((water[:, 0] >= 10.0 - 1e-3) & (water[:, 0] <= 18.0 + 1e-3))
    assert data.water(0) == b"", "before it opens the window has no water"
    # the report's maps draw the window's box (dashed)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from floodcrowd.report import _base_map
    from floodcrowd.runs import load_run

    fig, ax = plt.subplots()
    _base_map(ax, load_run(out), colorbar=False)
    boxes = [line.get_xydata().tolist() for line in ax.lines if line.get_linestyle() == "--"]
    plt.close(fig)
    assert [[10.0, 0.0], [18.0, 0.0], [18.0, 3.0], [10.0, 3.0], [10.0, 0.0]] in boxes, boxes


def test_the_study_gives_each_crossers_verdict_with_and_without_the_window(tmp_path):
    from floodcrowd.studies import format_study, study

    p = channel(tmp_path)
    p.write_text(p.read_text() + '\n[control]\ndescription = "no window"\nset = ["windows=[]"]\n')
    runs = study(p)
    crossers = runs[0]["window_crossers"]
    assert [c["agent"] for c in crossers] == [0] and crossers[0]["entered_at_s"] > 0
    for k in ("with_window", "without"):
        v = crossers[0][k]
        # the wader (0.4 m at 0.5 m/s, far below the Xia threshold) keeps their footing either way
        assert v["state"] in ("walking", "wading") and v["lost_footing_at_s"] is None
        assert 0.3 < v["in_box_upright"]["max_depth_m"] < 0.5 and v["in_box_upright"]["max_water_force_n"] > 10
    assert "1 crossed a window of 3D water" in format_study("channel", runs)
