"""The run directory is the contract (issue 14): a run with --set overrides of
the terrain and of the bodies is reported, exported and viewed with what ran,
from the run directory alone (the scenario file deleted after the run)."""

import subprocess
import sys

import floodcrowd
import meshio
import numpy as np
import pytest
from floodcrowd.export import export_vtk
from floodcrowd.report import _terrain, make_report
from floodcrowd.viewer import RunData

SCENE = """
[meta]
name = "contract"
[run]
duration = 1.0
output_rate = 10.0
[domain]
min = [0.0, 0.0, -0.5]
max = [6.0, 3.0, 2.0]
closed = ["x-", "x+", "y-", "y+", "z-"]
[water]
spacing = 0.1
[[water.blocks]]
min = [0.0, 1.0, -0.5]
max = [2.0, 2.0, 0.1]
[hazard]
interval = 0.25
[[agents]]
positions = [[4.0, 0.4], [4.5, 2.6]]
goal = [5.5, 0.4]
"""

OVERRIDES = [
    'terrain.kind="channel"',
    "terrain.cell=0.25",
    "terrain.bed_width=1.0",
    "terrain.bank_height=0.5",
    "terrain.bank_slope_width=0.5",
    "terrain.bed_z=-0.5",
    "agents[0].radius=0.19",
    "agents[0].height=1.23",
]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("contract")
    scen = tmp / "contract.toml"
    scen.write_text(SCENE)
    out = tmp / "run"
    cmd = [sys.executable, "-m", "floodcrowd.cli", "run", str(scen), "-o", str(out), "-q"]
    for o in OVERRIDES:
        cmd += ["--set", o]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    scen.unlink()  # from here on only the run directory
    return floodcrowd.load_run(out)


def test_terrain_is_the_overridden_one(run):
    ext, h = _terrain(run)
    # the channel as overridden: bed at -0.5 m, banks 0.5 m above it, 0.25 m cells
    assert h.min() == pytest.approx(-0.5) and h.max() == pytest.approx(0.0)
    assert ext[0] == 0.0 and ext[1] == pytest.approx(6.0) and h.shape[1] == 25
    page = make_report(run.dir)
    assert (page.parent / "trajectories.png").stat().st_size > 1000
    vtk = export_vtk(run.dir)
    z = meshio.read(vtk / "terrain.vtu").points[:, 2]
    assert z.min() == pytest.approx(-0.5) and z.max() == pytest.approx(0.0)


def test_bodies_are_the_overridden_ones(run):
    b = run.bodies()
    assert np.allclose(b["radius"], 0.19) and np.allclose(b["height"], 1.23)
    info = RunData(run.dir).info()
    assert info["radius"] == [0.19, 0.19] and info["height"] == [1.23, 1.23]
    assert info["terrain"] is not None and min(info["terrain"]["heights"]) == pytest.approx(-0.5)
    vtk = run.dir / "vtk"
    m = meshio.read(sorted(vtk.glob("agents_*.vtu"))[0])
    assert np.allclose(m.point_data["radius"], 0.19) and np.allclose(m.point_data["height"], 1.23)


def test_hazard_fields_are_recorded_per_refresh(run):
    fields = list(run.hazard_fields())
    # refreshes every 0.25 s over 1 s, recorded at the first frame after each
    assert len(fields) >= 4
    times = [f["time"] for _, f in fields]
    assert np.all(np.diff(times) > 0)
    frame, f = fields[-1]
    assert f["depth"].shape == f["whirlpool"].shape == f["surface"].shape
    assert f["depth"].max() > 0.1  # the block's water, up to 0.6 m deep in the channel
