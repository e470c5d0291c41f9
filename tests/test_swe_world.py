"""People on the shallow-water flood (issue 16) from the scenario file: the
`[water] model = "swe"` keys and their errors, a run directory of a
shallow-water run (flood/ frames, hazard maxima, the volume it keeps), and
the shipped town read from its GIS files."""

from __future__ import annotations

import json

import numpy as np
import pytest
from floodcrowd import load_scenario
from floodcrowd.errors import ScenarioError
from floodcrowd.runs import load_run, run_to_dir
from floodcrowd.simulation import Simulation

STREET = """
[run]
duration = {duration}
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
{swe}

[[buildings]]
polygon = [[40.0, 0.0], [46.0, 0.0], [46.0, 4.0], [40.0, 4.0]]
z_max = 4.0

[[agents]]
count = 12
spawn = [[24.0, 2.0], [36.0, 2.0], [36.0, 10.0], [24.0, 10.0]]
goal = [76.0, 8.0]
{extra}
"""


def street(tmp_path, duration=6.0, swe="", extra=""):
    p = tmp_path / "street.toml"
    p.write_text(STREET.format(duration=duration, swe=swe, extra=extra))
    return p


@pytest.mark.parametrize(
    "text, field",
    [
        ("[swe]\ncell = 1.0\n", "water.model"),  # [swe] without the model
        (
            '[water]\nmodel = "swe"\n[[water.emitters]]\ncenter = [1.0, 1.0, 0.5]\ndirection = [1.0, 0.0, 0.0]\nwidth = 1.0\nheight = 0.5\nspeed = 1.0\n',
            "water.emitters",
        ),
        ('[water]\nmodel = "swe"\n[swe]\ncell = 1.0\nwest = { kind = "inflow" }\n', "discharge"),
        ('[water]\nmodel = "swe"\n[swe]\ncell = 1.0\nwest = { kind = "level", level = [[10.0, 1.0], [5.0, 2.0]] }\n', "increasing time"),
        ('[water]\nmodel = "swe"\n[swe]\ncell = -1.0\n', "swe.cell"),
        ('[water]\nmodel = "swe"\n[swe]\nrain = [[0.0, -5.0]]\n', "rain"),
    ],
)
def test_bad_shallow_water_keys_name_the_field(text, field):
    base = "[run]\nduration = 1.0\n[domain]\nmin = [0.0, 0.0, 0.0]\nmax = [10.0, 10.0, 2.0]\n"
    with pytest.raises(ScenarioError) as e:
        load_scenario({**__import__("tomllib").loads(base + text)})
    assert field in str(e.value), str(e.value)


def test_flat_ground_needs_a_cell(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text('[run]\nduration = 1.0\n[domain]\nmin = [0.0, 0.0, 0.0]\nmax = [10.0, 10.0, 2.0]\n[water]\nmodel = "swe"\n')
    with pytest.raises(ScenarioError) as e:
        load_scenario(p).check_world()
    assert "swe.cell" in str(e.value) and str(p) in str(e.value)


def test_a_shallow_water_run_writes_its_flood_and_keeps_its_volume(tmp_path):
    sc = load_scenario(street(tmp_path))
    sim = Simulation(sc, threads=1)
    v0 = sim.world.swe_state()["budget"]["volume"]
    assert v0 == pytest.approx(16.0 * 12.0 * np.float32(1.6), rel=1e-6)  # the block, to the f32 of its top
    # one WaterView for both models: no particles here, the grid and its frames instead
    assert sim.water.model == "swe" and not sim.water.particles and sim.water.present and len(sim.water) == 0
    arrays, entry = sim.water.frame(0.05)
    assert arrays["depth"].sum() * 0.5**2 == pytest.approx(v0, rel=1e-5) and entry["volume_m3"] == pytest.approx(v0, rel=1e-12)
    assert sim.water.grid()["blocked"].sum() == 12 * 8 and sim.water.map_cell(0.1) == 0.5
    out = tmp_path / "run"
    summary = run_to_dir(sim, out, progress=False)
    assert summary["status"] == "complete"
    st = sim.world.swe_state()
    # a closed box: the volume stays, to round-off
    assert st["budget"]["volume"] == pytest.approx(v0, rel=1e-12)
    run = load_run(out)
    grid = run.flood_grid()
    assert grid["bed"].shape == (24, 160) and grid["blocked"].sum() == 12 * 8  # the building's 6 m x 4 m
    frames = list(run.flood_frames())
    assert len(frames) == 7 and frames[0][1].shape == (24, 160)
    assert all(f[1][grid["blocked"]].max() == 0.0 for f in frames), "no water in a building"
    # the surge front moves down the street, and reaches the people
    fronts = [np.nonzero((f[1] > 0.01).any(axis=0))[0].max() * 0.5 for f in frames]
    assert all(b >= a for a, b in zip(fronts, fronts[1:])) and fronts[-1] > 30.0, fronts
    df = run.agents()
    assert df[df["frame"] == 6]["depth"].max() > 0.1
    hz = run.hazard()
    assert hz["max_depth"].max() == pytest.approx(1.6, abs=0.01) and float(hz["cell"]) == 0.5
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["water_model"] == "swe" and list(meta["stage_timings_s"]) == ["swe", "windows", "hazard", "coupling", "agents"]
    assert not (out / "water").exists(), "no particle frames"


def test_the_flood_goes_to_paraview_with_its_depth_velocity_and_hazard(tmp_path):
    import subprocess
    import sys

    import meshio

    out = tmp_path / "run"
    run_to_dir(Simulation(load_scenario(street(tmp_path, duration=3.0)), threads=1), out, progress=False)
    res = subprocess.run([sys.executable, "-m", "floodcrowd.cli", "export", str(out), "--vtk"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    # it names what it wrote: the flood's series, no particles
    assert "flood.pvd" in res.stdout and "water.pvd" not in res.stdout, res.stdout
    vtk = out / "vtk"
    assert not (vtk / "water.pvd").exists()
    run = load_run(out)
    grid, frames = run.flood_grid(), list(run.flood_frames())
    files = sorted(vtk.glob("flood_*.vtu"))
    assert len(files) == len(frames) == 4 and (vtk / "flood.pvd").read_text().count("<DataSet") == 4
    wet_depth = run.scenario["agent_model"]["wet_depth"]
    import re

    stamps = [float(x) for x in re.findall(r'timestep="([^"]+)"', (vtk / "flood.pvd").read_text())]
    for f, stamp, (t, depth, u, v) in zip(files, stamps, frames):
        assert stamp == pytest.approx(t, abs=1e-5)
        m = meshio.read(f)
        d = m.cell_data["depth"][0].astype(float).ravel()  # (meshio: one component as (n, 1))
        wet = (depth >= wet_depth) & ~grid["blocked"]
        # every wet cell once, none dry: the frame's volume over the wet cells
        assert len(d) == wet.sum() and d.sum() * 0.25 == pytest.approx(depth[wet].astype(float).sum() * 0.25, rel=1e-6)
        # each quad on its own cell: its centre (x, y) is the cell's
        centre = m.points[m.cells_dict["quad"]][:, :, :2].mean(axis=1)
        i, j = np.floor(centre[:, 0] / 0.5).astype(int), np.floor(centre[:, 1] / 0.5).astype(int)
        assert np.allclose(d, depth[j, i], rtol=1e-6)
        vel = m.cell_data["velocity"][0]
        assert np.allclose(vel[:, 0], u[j, i].astype(float), atol=1e-3) and np.allclose(vel[:, 1], v[j, i].astype(float), atol=1e-3)
        # FD2320: HR = d (v + 0.5) + DF with a debris factor of 0, 0.5 or 1
        speed = np.hypot(vel[:, 0], vel[:, 1])
        df = m.cell_data["hazard_rating"][0].ravel() - d * (speed + 0.5)
        assert np.all(np.min(np.abs(df[:, None] - [0.0, 0.5, 1.0]), axis=1) < 1e-3), np.unique(df.round(3))
        # the surface: the nodes of a quad no lower than the bed, no higher than the block's top
        z = m.points[m.cells_dict["quad"]][:, :, 2]
        assert z.min() >= -1e-6 and z.max() <= 1.6 + 1e-3


def test_a_shallow_water_run_resumes_to_the_same_trajectories(tmp_path):
    from floodcrowd.runs import resume_run

    p = street(tmp_path, duration=4.0, extra="").read_text().replace("output_rate = 1.0", "output_rate = 1.0\nblock_frames = 2\ncheckpoint_interval = 1.0")
    src = tmp_path / "r.toml"
    src.write_text(p)
    full = tmp_path / "full"
    run_to_dir(Simulation(load_scenario(src), threads=1), full, progress=False)
    part = tmp_path / "part"
    sim = Simulation(load_scenario(src), threads=1)
    run_to_dir(sim, part, progress=False, until=2.5)
    # as a SIGTERM at 2.5 s leaves it (tests/test_interrupt.py kills real runs)
    meta = json.loads((part / "metadata.json").read_text())
    (part / "metadata.json").write_text(json.dumps({**meta, "status": "interrupted"}))
    resume_run(part, progress=False)
    a, b = load_run(full).agents(), load_run(part).agents()
    assert len(a) == len(b)
    np.testing.assert_array_equal(a[["x", "y"]].to_numpy(), b[["x", "y"]].to_numpy())
    fa, fb = list(load_run(full).flood_frames()), list(load_run(part).flood_frames())
    np.testing.assert_array_equal(fa[-1][1], fb[-1][1])


def test_the_town_is_read_from_its_gis_files():
    from floodcrowd import town
    from floodcrowd._floodcrowd import ground_heights
    from floodcrowd.scenario import scenario_path

    sc = load_scenario(scenario_path("town"))
    assert sc.is_swe and len(sc.buildings) == len(town.buildings())
    shelters = [z for z in sc.safe_zones if not z.refuge]
    assert [(z.name, z.capacity) for z in shelters] == [(n, c) for n, _, c in town.SHELTERS]
    # a refuge upstairs in each building of 3 storeys or more (9 and 12 m; [refuges], issue 33), after the shelters
    tall = sum(h >= 9.0 for _, h in town.buildings())
    assert sum(z.refuge for z in sc.safe_zones) == tall == 177 and not any(z.refuge for z in sc.safe_zones[:3])
    # the GIS layer's type: the 3-storey refuges light, the 4-storey masonry (docs/shelters.md)
    kinds = {(z.name.split("(")[1], z.building.type) for z in sc.safe_zones if z.refuge}
    assert kinds == {("3 storeys)", "light"), ("4 storeys)", "masonry")}, kinds
    # the shelters came in WGS 84 and are back on their boxes [m] to a few cm
    for z, (_, b, _) in zip(shelters, town.SHELTERS):
        xy = np.asarray(z.polygon)
        assert np.allclose([xy[:, 0].min(), xy[:, 1].min(), xy[:, 0].max(), xy[:, 1].max()], b, atol=0.05)
    assert sum(g.count for g in sc.agents) == 2000 and len(sc.agents) == len(town.DISTRICTS)
    # warned by the siren at 2 minutes and the door-to-door teams (issue 33), not by a group's own time
    assert all(g.seek_safety and "warning_time" not in g.model_fields_set for g in sc.agents)
    assert sc.warnings.sirens[0].start == 120.0 and sc.warnings.compliance == 0.7 and sc.warnings.door_to_door
    # the DEM placed by the [gis] origin: the ground is the generator's own
    hf = sc.heightfield()
    h = np.asarray(hf["heights"], dtype=np.float32).reshape(hf["ny"], hf["nx"])
    pts = np.array([[500.0, 500.0], [123.0, 877.0], [250.0, 250.0]])
    got = ground_heights(tuple(hf["origin"]), float(hf["cell"]), h, pts)
    np.testing.assert_allclose(got[:1], town.ground(500.0, 500.0), atol=1e-4)
    assert abs(got[1] - town.ground(123.0, 877.0)) < 0.05  # between nodes: bilinear
    cfg = sc.world_config(threads=1)
    assert cfg["swe"]["boundaries"]["west"]["kind"] == "level" and cfg["swe"]["params"]["cell"] == 5.0


def test_gis_spawn_areas_take_the_group_keys_but_not_their_own(tmp_path):
    import shutil

    from floodcrowd.scenario import scenario_path

    src = scenario_path("town")
    shutil.copytree(src.parent / "town", tmp_path / "town")
    bad = tmp_path / "town.toml"
    bad.write_text(src.read_text().replace("min_distance = 1.0", "min_distance = 1.0\ncount = 5"))
    with pytest.raises(ScenarioError, match="gis.group: 'count' comes from each feature"):
        load_scenario(bad)
    bad.write_text(src.read_text().replace("min_distance = 1.0", "min_distance = -1.0"))
    with pytest.raises(ScenarioError, match="gis.group.min_distance"):
        load_scenario(bad)


def test_the_towns_hazard_maps_are_georeferenced_where_its_gis_files_are(tmp_path):
    rasterio = pytest.importorskip("rasterio")
    from floodcrowd import town
    from floodcrowd.hazard_maps import export_hazard_geotiffs
    from floodcrowd.scenario import scenario_path

    # the town's flood alone, for its first minute (no people)
    sc = load_scenario(scenario_path("town"), ['gis.spawns=""', "run.duration=60.0", "hazard.interval=10.0"])
    assert not sc.agents
    out = tmp_path / "town"
    run_to_dir(Simulation(sc, threads=2), out, progress=False)
    paths = export_hazard_geotiffs(out)
    assert {p.name for p in paths} == {"max_depth_m.tif", "max_speed_m_s.tif", "max_hazard_rating.tif", "arrival_time_s.tif"}
    with rasterio.open(out / "geotiff" / "max_depth_m.tif") as r:
        assert r.crs.to_epsg() == 32633
        # the top-left corner: the domain's north-west corner in UTM 33N
        assert (r.transform.c, r.transform.f, r.transform.a) == pytest.approx((town.ORIGIN[0], town.ORIGIN[1] + 1000.0, 5.0))
        depth = r.read(1)[::-1]  # row 0 south
    # the water came in from the west, along the river (the channel near y = 250 m at x = 0)
    j = int(town.river_y(2.5) // 5.0)
    assert depth[j, 0] > 1.0 and depth[-1, 0] == 0.0


def test_convergence_of_a_shallow_water_scene_runs_its_cell_sizes(tmp_path):
    """`validate convergence` on a shallow-water scene varies `swe.cell` (coarse
    to fine), pools the seeds' people, blocks each building by its covered area
    at every cell size (the 6 m × 4 m house: 24 m² of blocked cells at 1 and
    0.5 m) and measures the change between the two finest."""
    from floodcrowd.validate import SWE_VERDICT_FLOORS, convergence, relative_change

    r = convergence(str(street(tmp_path, duration=3.0)), spacings=[0.5, 1.0], seeds=[0, 1])
    assert r["model"] == "swe" and [row["cell_m"] for row in r["resolutions"]] == [1.0, 0.5]
    for row in r["resolutions"]:
        c = row["cell_m"]
        assert row["cells"] == round(80 * 12 / c**2) and row["blocked_cells"] * c**2 == pytest.approx(24.0)
        assert row["agents"] == 24 and 0.0 <= row["share_safe"] <= 1.0 and 0.0 <= row["share_lost_footing"] <= 1.0
    a, b = r["resolutions"]
    want = {k: relative_change(a[k], b[k], f) for k, f in SWE_VERDICT_FLOORS.items()}
    assert r["changes_finest"] == want and r["max_change_finest"] == max(want.values())
