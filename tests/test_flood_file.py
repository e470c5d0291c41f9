"""A flood read from another model's results (`[water] model = "file"`, issue 16):
an analytic flood written as an ANUGA-layout .sww and as GeoTIFF frames comes
back on the people's grid and at the people exactly where linear
interpolation is exact; a real ANUGA 4.1 result (tests/data/anuga_dam.sww,
made by tests/data/make_anuga_sww.py) keeps its water volume on our grid;
bad [file] keys name their field; a resumed run reads the file again."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from floodcrowd import load_scenario
from floodcrowd.errors import ScenarioError
from floodcrowd.runs import load_run, run_to_dir
from floodcrowd.simulation import Simulation

DATA = Path(__file__).parent / "data"

SCENE = """
[run]
duration = {duration}
output_rate = 1.0
seed = 3
{run}

[domain]
min = [0.0, 0.0, 0.0]
max = [100.0, 50.0, 5.0]

[water]
model = "file"

[file]
cell = 2.0
{file}

[[agents]]
positions = [[21.0, 13.0], [57.0, 31.0], [83.0, 9.0]]
warning_time = 1000.0
{extra}
"""

# the analytic flood: depth and velocity linear in x, y and t (so linear interpolation is exact)
ORIGIN = (500000.0, 5100000.0)


def depth(x, y, t):
    return 0.2 + 0.004 * x + 0.002 * y + 0.01 * t


def u(x, y, t):
    return 0.5 + 0.01 * x - 0.004 * y + 0.02 * t


def v(x, y, t):
    return -0.2 + 0.003 * x + 0.006 * y - 0.01 * t


TIMES = (0.0, 10.0, 30.0)


def write_sww(path: Path, times=TIMES, starttime=0.0, shift=0.0, crs_origin=(0.0, 0.0), xll=(0.0, 0.0)):
    """An ANUGA-layout .sww (netCDF 3, vertex values) of the analytic flood
    over a 110 m x 60 m triangle mesh on a bed of elevation 1 - 0.01 x: the
    scenario's point (x, y) is the CRS point (x, y) + `crs_origin`, stored
    relative to `xll` (the file's xllcorner, yllcorner); file times `times`
    [s] are stored relative to `starttime`, and hold the analytic flood of
    time `times + shift`."""
    from scipy.io import netcdf_file

    xs, ys = np.linspace(-5.0, 105.0, 23), np.linspace(-5.0, 55.0, 13)
    X, Y = np.meshgrid(xs, ys)
    x, y = X.ravel(), Y.ravel()
    nx = len(xs)
    tris = []
    for j in range(len(ys) - 1):
        for i in range(nx - 1):
            a, b, c, d = j * nx + i, j * nx + i + 1, (j + 1) * nx + i + 1, (j + 1) * nx + i
            tris += [(a, b, c), (a, c, d)]
    elev = 1.0 - 0.01 * x
    t = np.asarray(times, dtype=float)
    with netcdf_file(path, "w", version=2) as f:
        f.xllcorner, f.yllcorner, f.starttime = float(xll[0]), float(xll[1]), float(starttime)
        f.createDimension("number_of_points", len(x))
        f.createDimension("number_of_volumes", len(tris))
        f.createDimension("number_of_vertices", 3)
        f.createDimension("number_of_timesteps", len(t))
        stored = (("x", x + crs_origin[0] - xll[0]), ("y", y + crs_origin[1] - xll[1]), ("elevation", elev))
        for name, val in stored:
            f.createVariable(name, "f", ("number_of_points",))[:] = val
        f.createVariable("volumes", "i", ("number_of_volumes", "number_of_vertices"))[:] = np.array(tris)
        f.createVariable("time", "d", ("number_of_timesteps",))[:] = t - starttime
        tt = t[:, None] + shift
        h = depth(x[None], y[None], tt)
        f.createVariable("stage", "f", ("number_of_timesteps", "number_of_points"))[:] = elev[None] + h
        f.createVariable("xmomentum", "f", ("number_of_timesteps", "number_of_points"))[:] = h * u(x[None], y[None], tt)
        f.createVariable("ymomentum", "f", ("number_of_timesteps", "number_of_points"))[:] = h * v(x[None], y[None], tt)
    return path


def scene(tmp_path, file: str, duration=20.0, run="", extra="") -> Path:
    p = tmp_path / "scene.toml"
    p.write_text(SCENE.format(duration=duration, file=file, run=run, extra=extra))
    return p


def check_frames_and_people(out: Path, tol_depth: float, tol_vel: float):
    run = load_run(out)
    grid = run.flood_grid()
    ny, nx = grid["bed"].shape
    assert (ny, nx) == (25, 50)
    xs = grid["origin"][0] + (np.arange(nx) + 0.5) * grid["cell"]
    ys = grid["origin"][1] + (np.arange(ny) + 0.5) * grid["cell"]
    X, Y = np.meshgrid(xs, ys)
    frames = list(run.flood_frames())
    assert len(frames) == 21
    for t, d, fu, fv in frames:
        np.testing.assert_allclose(d, depth(X, Y, t), atol=tol_depth)
        np.testing.assert_allclose(fu, u(X, Y, t), atol=tol_vel)  # stored as f16
        np.testing.assert_allclose(fv, v(X, Y, t), atol=tol_vel)
    # at the people, after their reaction-time filter (a lag of about sensing_time x 0.01 m/s)
    df = run.agents()
    last = df[df["frame"] == df["frame"].max()].sort_values("id")
    t = float(last["time"].iloc[0])
    np.testing.assert_allclose(last["depth"], depth(last["x"], last["y"], t), rtol=0.05)


def frames_of(run_dir: Path):
    return list(load_run(run_dir).flood_frames())


def test_an_sww_flood_comes_back_on_the_grid_and_at_the_people(tmp_path):
    # in a projected CRS whose point ORIGIN is the scenario's (0, 0), stored relative to an xllcorner/yllcorner
    write_sww(tmp_path / "flood.sww", crs_origin=ORIGIN, xll=(ORIGIN[0] - 1000.0, ORIGIN[1] - 500.0))
    text = 'sww = "flood.sww"\n\n[gis]\norigin = [{}, {}]\n'.format(*ORIGIN)
    sc = load_scenario(scene(tmp_path, text))
    sim = Simulation(sc, threads=1)
    out = tmp_path / "run"
    summary = run_to_dir(sim, out, progress=False)
    assert summary["status"] == "complete"
    check_frames_and_people(out, 2e-5, 2e-3)
    # what each person senses (bilinear between cell centres: exact for a linear field), up to
    # how far the water pushed them in the last step after they sensed it (< 3 cm)
    p, t = sim.world.agent_positions(), sim.world.time
    np.testing.assert_allclose(sim.world.agent_sensed_depths(), depth(p[:, 0], p[:, 1], t), atol=2e-4)
    f = sim.world.agent_sensed_flows()
    np.testing.assert_allclose(f[:, 0], u(p[:, 0], p[:, 1], t), atol=5e-4)
    np.testing.assert_allclose(f[:, 1], v(p[:, 0], p[:, 1], t), atol=5e-4)
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["water_model"] == "file"


def test_geotiff_frames_come_back_on_the_grid(tmp_path):
    from floodcrowd.gis import write_geotiff

    # rasters of 1 m pixels over the domain and beyond, pixel centres at half metres
    xs, ys = np.arange(-3.5, 104.0, 1.0), np.arange(-3.5, 54.0, 1.0)
    X, Y = np.meshgrid(xs, ys)
    lines = []
    for k, t in enumerate(TIMES):
        for name, f in (("d", depth), ("u", u), ("v", v)):
            write_geotiff(tmp_path / f"{name}{k}.tif", f(X, Y, t), (-4.0, -4.0), 1.0, epsg=32633)
        lines.append(f'[[file.frames]]\ntime = {t}\ndepth = "d{k}.tif"\nu = "u{k}.tif"\nv = "v{k}.tif"\n')
    sc = load_scenario(scene(tmp_path, "\n".join(lines)))
    out = tmp_path / "run"
    run_to_dir(Simulation(sc, threads=1), out, progress=False)
    check_frames_and_people(out, 2e-5, 2e-3)


def test_the_file_clock_and_the_last_frame(tmp_path):
    # file times 100/110/130 s (stored relative to starttime 100) hold the flood of scenario time T - 105;
    # file.start = 105 makes them the scenario's -5/5/25 s; after the last frame the flood holds it
    write_sww(tmp_path / "f.sww", times=(100.0, 110.0, 130.0), starttime=100.0, shift=-105.0)
    sc = load_scenario(scene(tmp_path, 'sww = "f.sww"\nstart = 105.0', duration=30.0))
    out = tmp_path / "run"
    run_to_dir(Simulation(sc, threads=1), out, progress=False)
    grid = load_run(out).flood_grid()
    c = grid["origin"][0] + 0.5 * grid["cell"], grid["origin"][1] + 0.5 * grid["cell"]
    got = {round(t): d[0, 0] for t, d, _, _ in frames_of(out)}
    for t in (0, 5, 12, 25):
        assert got[t] == pytest.approx(depth(*c, t), abs=2e-5), t
    assert got[30] == pytest.approx(depth(*c, 25.0), abs=2e-5), "held after the last frame"


def test_a_real_anuga_result_keeps_its_volume_on_the_grid(tmp_path):
    from scipy.io import netcdf_file

    shutil.copy(DATA / "anuga_dam.sww", tmp_path / "anuga_dam.sww")
    p = tmp_path / "anuga.toml"
    p.write_text(
        """
[run]
duration = 60.0
output_rate = 0.1

[domain]
min = [0.0, 0.0, -1.0]
max = [200.0, 100.0, 5.0]

[water]
model = "file"

[file]
sww = "anuga_dam.sww"
cell = 2.0

[gis]
origin = [1000.0, 2000.0]
"""
    )
    out = tmp_path / "run"
    run_to_dir(Simulation(load_scenario(p), threads=1), out, progress=False)
    # ANUGA's own volume: centroid depth x triangle area
    with netcdf_file(tmp_path / "anuga_dam.sww", "r", mmap=False) as f:
        x, y, tri = (np.array(f.variables[k].data) for k in ("x", "y", "volumes"))
        area = 0.5 * np.abs((x[tri[:, 1]] - x[tri[:, 0]]) * (y[tri[:, 2]] - y[tri[:, 0]]) - (x[tri[:, 2]] - x[tri[:, 0]]) * (y[tri[:, 1]] - y[tri[:, 0]]))
        hc = np.array(f.variables["stage_c"].data) - np.array(f.variables["elevation_c"].data)[None]
        volumes = (np.maximum(hc, 0) * area[None]).sum(axis=1)
    # a closed basin (ANUGA's initial stage rounds the dam's edge: 4,775 m³ of the nominal 5,125)
    assert volumes.max() - volumes.min() < 1e-3 * volumes[0]
    frames = frames_of(out)
    assert len(frames) == 7
    ours = [d.sum() * 4.0 for _, d, _, _ in frames]
    for t, a, b in zip([f[0] for f in frames], ours, volumes):
        assert a == pytest.approx(b, rel=1e-3), t
    # the wave has moved east and the water flows east at the front
    # the wave at 10 s: east of x = 60 m, behind Ritter's dry-bed front 50 + 2 sqrt(g 1 m) 10 s = 112.6 m,
    # the water flowing east
    t, d, fu, _ = frames[1]
    front = (np.nonzero((d > 0.01).any(axis=0))[0].max() + 0.5) * 2.0
    assert 60.0 < front < 112.6 and fu[d > 0.05].mean() > 0.1, (t, front)


def test_a_resumed_run_reads_its_file_again(tmp_path):
    from floodcrowd.runs import resume_run

    write_sww(tmp_path / "flood.sww")
    src = scene(tmp_path, 'sww = "flood.sww"', duration=4.0, run="block_frames = 2\ncheckpoint_interval = 1.0")
    full, part = tmp_path / "full", tmp_path / "part"
    run_to_dir(Simulation(load_scenario(src), threads=1), full, progress=False)
    run_to_dir(Simulation(load_scenario(src), threads=1), part, progress=False, until=2.5)
    meta = json.loads((part / "metadata.json").read_text())
    (part / "metadata.json").write_text(json.dumps({**meta, "status": "interrupted"}))
    resume_run(part, progress=False)
    a, b = load_run(full).agents(), load_run(part).agents()
    np.testing.assert_array_equal(a[["x", "y", "depth"]].to_numpy(), b[["x", "y", "depth"]].to_numpy())
    np.testing.assert_array_equal(frames_of(full)[-1][1], frames_of(part)[-1][1])


@pytest.mark.parametrize(
    "file, extra, field",
    [
        ('sww = "missing.sww"', "", "file.sww"),
        ('sww = "not_netcdf.sww"', "", "file.sww"),
        ('sww = "far.sww"', "", "file.sww"),
        ('sww = "flood.sww"\n[[file.frames]]\ntime = 0.0\ndepth = "d.tif"', "", "file"),
        ('[[file.frames]]\ntime = 0.0\ndepth = "d.tif"\nu = "u.tif"', "", "file.frames[0]"),
        ('[[file.frames]]\ntime = 0.0\ndepth = "nowhere.tif"', "", "file.frames[0].depth"),
        ('sww = "flood.sww"\n[swe]\ncell = 2.0', "", "water.model"),
        ('sww = "flood.sww"\n[[water.blocks]]\nmin = [0.0, 0.0, 0.0]\nmax = [1.0, 1.0, 1.0]', "", "water.blocks"),
    ],
)
def test_bad_file_keys_name_their_field(tmp_path, file, extra, field):
    write_sww(tmp_path / "flood.sww")
    write_sww(tmp_path / "far.sww", crs_origin=(5000.0, 0.0))
    (tmp_path / "not_netcdf.sww").write_text("hello")
    with pytest.raises(ScenarioError) as e:
        load_scenario(scene(tmp_path, file, extra=extra))
    assert e.value.field == field, str(e.value)
    assert "scene.toml" in str(e.value)


def test_a_file_table_needs_the_file_model(tmp_path):
    write_sww(tmp_path / "flood.sww")
    p = scene(tmp_path, 'sww = "flood.sww"')
    p.write_text(p.read_text().replace('model = "file"', 'model = "swe"'))
    with pytest.raises(ScenarioError) as e:
        load_scenario(p)
    assert e.value.field == "water.model"


def test_check_tells_the_frames_and_when_the_file_ends_before_the_run(tmp_path):
    import subprocess
    import sys

    write_sww(tmp_path / "flood.sww")
    p = scene(tmp_path, 'sww = "flood.sww"', duration=45.0)
    res = subprocess.run([sys.executable, "-m", "floodcrowd.cli", "check", str(p)], capture_output=True, text=True, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "ANUGA .sww: 3 frames, t = 0..30 s" in res.stdout and "on 2.0 m cells" in res.stdout, res.stdout
    assert "the file ends at 30 s, before the run's 45 s" in res.stdout, res.stdout
    # a missing file: exit 2, the field named, no traceback
    p.write_text(p.read_text().replace('"flood.sww"', '"gone.sww"'))
    res = subprocess.run([sys.executable, "-m", "floodcrowd.cli", "check", str(p)], capture_output=True, text=True, cwd=tmp_path)
    assert res.returncode == 2 and "file.sww" in res.stderr and "Traceback" not in res.stderr, res.stderr
