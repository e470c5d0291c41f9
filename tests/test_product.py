"""The product around a run (issue 5): report, ParaView export, CLI."""

import subprocess
import sys
import xml.etree.ElementTree as ET

import floodcrowd
import meshio
import numpy as np
import pytest
from floodcrowd.export import export_vtk
from floodcrowd.report import make_report
from floodcrowd.runs import run_to_dir

SMALL = {
    "meta": {"name": "small"},
    "run": {"duration": 0.6, "output_rate": 10.0, "seed": 1},
    "domain": {"min": [0.0, 0.0, 0.0], "max": [3.0, 2.0, 1.0], "closed": ["x-", "x+", "y-", "y+", "z-"]},
    "water": {"spacing": 0.08, "blocks": [{"min": [0.0, 0.0, 0.0], "max": [1.0, 2.0, 0.4], "velocity": [0.5, 0.0, 0.0]}]},
    "agents": [{"positions": [[1.8, 0.5], [2.2, 1.0], [1.6, 1.5]], "goal": [2.8, 1.0]}],
    "safe_zones": [{"name": "dry corner", "polygon": [[2.6, 0.6], [3.0, 0.6], [3.0, 1.4], [2.6, 1.4]], "capacity": 2}],
}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("runs") / "small"
    run_to_dir(floodcrowd.Simulation.from_scenario(SMALL), d, progress=False)
    return d


def test_report_is_one_self_contained_page(run_dir):
    page = make_report(run_dir)
    text = page.read_text()
    assert text.count("data:image/png;base64,") >= 6
    for name in ("evacuated.png", "time_to_safety.png", "states.png", "trajectories.png", "hazard_map.png", "water_depth.png"):
        assert (page.parent / name).stat().st_size > 1000
    assert "src='http" not in text and 'src="http' not in text


def test_vtk_export_reads_back_with_meshio(run_dir):
    out = export_vtk(run_dir)
    run = floodcrowd.load_run(run_dir)
    frames = list(run.water_frames())
    water = sorted(out.glob("water_*.vtu"))
    assert len(water) == len(frames)
    for (_t, p, speed, _ids), f in zip(frames, water):
        m = meshio.read(f)
        assert np.allclose(m.points, p) and np.allclose(m.point_data["speed"].ravel(), speed.astype(np.float32))
    traj = run.agents()
    last = traj["frame"].max()
    a = meshio.read(out / f"agents_{last:05d}.vtu")
    d = traj[traj["frame"] == last]
    assert np.allclose(a.points[:, :2], d[["x", "y"]].to_numpy(), atol=1e-5)
    assert np.array_equal(a.point_data["state"].ravel(), d["state"].cat.codes.to_numpy())
    terrain = meshio.read(out / "terrain.vtu")
    assert terrain.cells[0].type == "quad"
    for pvd in ("water.pvd", "agents.pvd"):
        files = [e.get("file") for e in ET.parse(out / pvd).getroot().iter("DataSet")]
        assert files and all((out / f).exists() for f in files)


def test_cli_lists_every_command():
    res = subprocess.run([sys.executable, "-m", "floodcrowd.cli", "--help"], capture_output=True, text=True)
    for cmd in ("run", "check", "report", "export", "validate", "scenarios", "paths", "demo"):
        assert cmd in res.stdout


def test_hazard_fields_bound_what_the_agents_met(run_dir):
    run = floodcrowd.load_run(run_dir)
    hz = run.hazard()
    assert hz["max_depth"].shape == hz["max_hr"].shape and hz["cell"] > 0
    # the block stood 0.4 m deep (5 layers of 0.08 m) at 0.5 m/s at t = 0: the map's
    # deepest cell holds that depth, and its highest HR is at least FD2320's
    # (urban debris factor) for the block as it was set up
    assert abs(hz["max_depth"].max() - 0.4) <= 0.04, hz["max_depth"].max()
    from floodcrowd._floodcrowd import hazard_rating

    assert (hz["max_hr"] >= 0).all() and hz["max_hr"].max() >= 0.95 * hazard_rating(0.4, 0.5, "urban")


def test_geotiff_heightfield_with_its_georeference(tmp_path):
    import tifffile

    # 4 x 3 nodes, 2 m apart, north-up: the first raster row is the northern edge
    h = np.array([[3.0, 3.0, 3.0, 3.0], [2.0, 2.0, 2.0, 2.0], [1.0, 1.0, 1.0, 1.0]], dtype=np.float32)
    tags = [(33550, "d", 3, (2.0, 2.0, 0.0), False), (33922, "d", 6, (0.0, 0.0, 0.0, 99.0, 206.0, 0.0), False)]
    tifffile.imwrite(tmp_path / "dem.tif", h, extratags=tags)
    sc = floodcrowd.load_scenario(
        {
            "run": {"duration": 1.0},
            "domain": {"min": [100.0, 200.0, 0.0], "max": [106.0, 204.0, 5.0]},
            "terrain": {"kind": "heightfield", "file": str(tmp_path / "dem.tif")},
            "water": {"spacing": 0.2},
        }
    )
    hf = sc.heightfield()
    assert hf["cell"] == 2.0 and hf["origin"] == [100.0, 201.0]
    grid = np.array(hf["heights"]).reshape(hf["ny"], hf["nx"])
    assert grid[0, 0] == 1.0 and grid[-1, 0] == 3.0  # heights run with y: south first
