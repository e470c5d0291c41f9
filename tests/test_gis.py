"""GeoTIFF hazard maps (issue 16): written with tifffile, read back with
rasterio (GDAL, as QGIS reads them): the values, the CRS and the transform."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

rasterio = pytest.importorskip("rasterio")
from affine import Affine  # noqa: E402
from floodcrowd.gis import write_geotiff  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def from_origin(west: float, north: float, xsize: float, ysize: float) -> Affine:
    """The north-up transform whose top-left corner is (west, north) [m]."""
    return Affine(xsize, 0.0, west, 0.0, -ysize, north)


def test_a_geotiff_reads_back_with_its_crs_transform_and_values(tmp_path):
    grid = np.arange(12, dtype=float).reshape(3, 4)  # row 0 is the south row
    p = write_geotiff(tmp_path / "g.tif", grid, origin=(500_000.0, 5_000_000.0), cell=2.5, epsg=32633, nodata=-1.0)
    with rasterio.open(p) as r:
        assert r.crs.to_epsg() == 32633
        assert r.transform.almost_equals(from_origin(500_000.0, 5_000_000.0 + 3 * 2.5, 2.5, 2.5))
        assert r.nodata == -1.0
        a = r.read(1)
    # north up: the file's first row is the grid's last (northern) row
    assert np.array_equal(a, grid[::-1].astype(np.float32))
    # the south-west cell's centre samples the grid's (0, 0)
    with rasterio.open(p) as r:
        (v,) = next(r.sample([(500_000.0 + 1.25, 5_000_000.0 + 1.25)]))
    assert v == grid[0, 0]


def test_bad_grids_are_refused(tmp_path):
    with pytest.raises(ValueError, match="2D grid"):
        write_geotiff(tmp_path / "x.tif", np.zeros(3), (0, 0), 1.0)
    with pytest.raises(ValueError, match="cell edge"):
        write_geotiff(tmp_path / "x.tif", np.zeros((2, 2)), (0, 0), 0.0)


def test_a_runs_hazard_maps_export_as_geotiffs(tmp_path):
    run = tmp_path / "run"
    cli = [sys.executable, "-m", "floodcrowd.cli"]
    res = subprocess.run(
        [
            *cli,
            "run",
            str(ROOT / "scenarios" / "dam_break.toml"),
            "-o",
            str(run),
            "--duration",
            "0.3",
            "--set",
            "hazard.interval=0.05",
            "--set",
            "hazard.cell=0.05",
            "-q",
        ],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    res = subprocess.run([*cli, "export", str(run), "--geotiff", "--epsg", "32633", "--offset", "400000", "5600000"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    with np.load(run / "hazard.npz") as z:
        depth, origin, cell = z["max_depth"], z["origin"], float(z["cell"])
    assert depth.max() > 0.1  # the column of water is in the map
    with rasterio.open(run / "geotiff" / "max_depth_m.tif") as r:
        assert r.crs.to_epsg() == 32633
        assert r.transform.almost_equals(from_origin(400_000 + origin[0], 5_600_000 + origin[1] + depth.shape[0] * cell, cell, cell))
        assert np.allclose(r.read(1)[::-1], depth.astype(np.float32))
    for name in ("max_speed_m_s.tif", "max_hazard_rating.tif"):
        assert (run / "geotiff" / name).stat().st_size > 0
    # arrival time: the column's cells at the first refresh, the surge's later and in order along x
    with rasterio.open(run / "geotiff" / "arrival_time_s.tif") as r:
        t = r.read(1)[::-1]
        assert r.crs.to_epsg() == 32633
    row = t[t.shape[0] // 2]
    wet = np.isfinite(row)
    assert wet[0] and row[0] == np.nanmin(t)  # under the column from the start
    assert np.all(np.diff(row[wet]) >= 0)  # the surge reaches cells farther out later
    assert np.nanmax(t) <= 0.3 + 1e-9 and (~wet).any()  # not all the floor within 0.3 s
    # a run without water says so
    dry = tmp_path / "dry"
    subprocess.run([*cli, "run", str(ROOT / "scenarios" / "bottleneck.toml"), "-o", str(dry), "--duration", "0.1", "-q"], capture_output=True, text=True)
    res = subprocess.run([*cli, "export", str(dry), "--geotiff"], capture_output=True, text=True)
    assert res.returncode == 2 and "no water" in res.stderr
