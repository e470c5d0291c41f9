"""A flood read from another model's results (``[water] model = "file"``, issue 16).

For users who already have a flood model they trust: the depth and velocity
of an ANUGA ``.sww`` file (netCDF 3, read with ``scipy.io.netcdf_file``) or of
a time series of GeoTIFF rasters (``[[file.frames]]``: depth [m], u and v
[m/s], read with tifffile) are resampled once onto the people's flood grid
(the grid of ``[water] model = "swe"``: square cells of ``file.cell`` over the
domain) and handed to the core, which sets the grid to the flood at each
people's step, linear in time between frames (``sim/flood.rs``,
``FloodSeries``). Everything downstream (sensing, Xia stability, hazard
fields, eq. 14, run directory, report, viewer) is the one of the computed
flood.

Decisions (documented in ``docs/shallow-water.md``):

- **Where.** A file's coordinates are those of the scenario's CRS; the
  ``[gis] origin`` (0, 0 without ``[gis]``) is subtracted, as for the DEM and
  the layers. An ``.sww`` file's points are offset by its ``xllcorner`` and
  ``yllcorner``. Nothing is reprojected: write the flood in the scenario's CRS.
- **In space.** ``.sww``: the vertex values (ANUGA's smoothed output) linear
  on each triangle at the cell centres (the triangle holding a centre is
  found with matplotlib's trifinder); depth = max(stage − elevation, 0) and
  momentum are interpolated, the velocity is momentum / depth where the
  depth is above 1 mm (ANUGA's ``minimum_allowed_height``), else 0. Rasters:
  bilinear between pixel centres. Outside the file's mesh or raster, or on
  its no-data cells, the ground is dry.
- **In time.** Scenario time t is the file's time ``t + file.start``; the
  frames are kept from the last one at or before t = 0 to the first one at or
  after the run's end. Before the first frame the flood is the first frame,
  after the last it stays the last (``floodcrowd check`` says when the file
  ends before the run).
- **Ground.** The people walk on the scenario's terrain; the depth is the
  file's. Use the DEM the flood was computed on so that both agree.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

#: depth below which a velocity is not computed from momentum / depth [m] (ANUGA's minimum_allowed_height)
MIN_DEPTH = 1e-3


@dataclass
class FloodFrames:
    """Frames on the flood grid: ``times [(T,) f64]`` [s] on the scenario's
    clock, ``depth`` [m], ``u``, ``v`` [m/s] ``[(T, ny, nx) f32]``."""

    times: np.ndarray
    depth: np.ndarray
    u: np.ndarray
    v: np.ndarray


@dataclass
class FileInfo:
    """What ``floodcrowd check`` tells of a flood file: its kind, frame times
    [s] on the scenario's clock, and its extent (x0, y0, x1, y1) [m] in the
    scenario's frame."""

    kind: str
    times: np.ndarray
    extent: tuple[float, float, float, float]


class FloodFileError(ValueError):
    """A flood file that cannot be used: ``field`` names the scenario key."""

    def __init__(self, field: str, message: str, value: Optional[str] = None):
        super().__init__(message)
        self.field = field
        self.value = value


def _sww_arrays(path: Path, names: tuple[str, ...]) -> dict:
    from scipy.io import netcdf_file

    try:
        f = netcdf_file(path, "r", mmap=False)
    except FileNotFoundError:
        raise FloodFileError("file.sww", f"not found: {path}", str(path)) from None
    except Exception as e:  # not netCDF 3 (netCDF 4 / HDF5 is not read)
        raise FloodFileError("file.sww", f"{path} is not a netCDF 3 .sww file ({e}); ANUGA writes netCDF 3 (64-bit offset)", str(path)) from None
    with f:
        missing = [n for n in ("x", "y", "volumes", "time", *names) if n not in f.variables]
        if missing:
            raise FloodFileError("file.sww", f"{path} has no variable {missing[0]!r}: not an ANUGA .sww file", str(path))
        out = {n: np.array(f.variables[n].data) for n in ("x", "y", "volumes", "time", *names)}
        attrs = f._attributes
        out["offset"] = (float(attrs.get("xllcorner", 0.0)), float(attrs.get("yllcorner", 0.0)))
        out["starttime"] = float(attrs.get("starttime", 0.0))
    return out


def _sww_info(path: Path, origin, start: float) -> FileInfo:
    a = _sww_arrays(path, ())
    x = a["x"].astype(float) + a["offset"][0] - origin[0]
    y = a["y"].astype(float) + a["offset"][1] - origin[1]
    t = a["time"].astype(float) + a["starttime"] - start
    return FileInfo("ANUGA .sww", t, (float(x.min()), float(y.min()), float(x.max()), float(y.max())))


def _raster(path: Path, field: str, origin):
    """(values [(ny, nx)] row 0 south, NaN on no-data; origin of pixel (0, 0)'s centre [m]; cell [m])."""
    import tifffile

    from floodcrowd.terrain import geotiff_transform

    if not path.is_file():
        raise FloodFileError(field, f"not found: {path}", str(path))
    try:
        geo = geotiff_transform(path)
        with tifffile.TiffFile(path) as tf:
            page = tf.pages[0]
            a = np.asarray(page.asarray(), dtype=np.float64)
            nd = page.tags.get(42113)
    except Exception as e:
        raise FloodFileError(field, f"{path} is not a readable GeoTIFF ({e})", str(path)) from None
    if geo is None:
        raise FloodFileError(field, f"{path} has no georeference (ModelPixelScale and ModelTiepoint tags, square pixels)", str(path))
    if a.ndim == 3:
        a = a[..., 0]
    a = a[::-1].copy()  # rows north to south -> row 0 south
    if nd is not None:
        text = str(nd.value).strip("\x00 ")
        try:
            nodata = float(text)
        except ValueError:
            raise FloodFileError(field, f"{path} has a GDAL_NODATA tag {text!r} that is not a number", str(path)) from None
        a[a == nodata] = np.nan
    a[~np.isfinite(a)] = np.nan
    (x0, y0), cell = geo
    return a, (x0 - origin[0], y0 - origin[1]), cell


def _frames(spec) -> list:
    """``(index in [[file.frames]], frame)`` in time order."""
    return sorted(enumerate(spec.frames), key=lambda f: f[1].time)


def _rasters_info(spec, base: Path, origin, start: float) -> FileInfo:
    frames = _frames(spec)
    i0, f0 = frames[0]
    a, (x0, y0), cell = _raster(base / f0.depth, f"file.frames[{i0}].depth", origin)
    ny, nx = a.shape
    t = np.array([f.time for _, f in frames], dtype=float) - start
    return FileInfo("GeoTIFF frames", t, (x0 - 0.5 * cell, y0 - 0.5 * cell, x0 + (nx - 0.5) * cell, y0 + (ny - 0.5) * cell))


def scenario_frame(scenario) -> tuple[Path, tuple[float, float]]:
    """Where the scenario's ``[file]`` paths are relative to, and the point of
    the CRS that is its (0, 0) (``[gis] origin``, else (0, 0)) [m]."""
    base = scenario._source.parent if scenario._source else Path.cwd()
    return base, (tuple(scenario.gis.origin) if scenario.gis is not None else (0.0, 0.0))


def file_info(scenario) -> FileInfo:
    """The frames' times and extent of the scenario's ``[file]`` (raises :class:`FloodFileError`)."""
    spec = scenario.file
    base, origin = scenario_frame(scenario)
    if spec.sww is not None:
        return _sww_info(base / spec.sww, origin, spec.start)
    return _rasters_info(spec, base, origin, spec.start)


def _kept(times: np.ndarray, duration: float) -> np.ndarray:
    """Indices of the frames a run of ``duration`` [s] reads (module docs)."""
    lo = np.searchsorted(times, 0.0, side="right") - 1
    hi = np.searchsorted(times, duration, side="left")
    return np.arange(max(lo, 0), min(hi, len(times) - 1) + 1)


def _centres(grid: dict) -> tuple[np.ndarray, np.ndarray]:
    ny, nx = grid["depth"].shape
    (ox, oy), c = grid["origin"], grid["cell"]
    xs = ox + (np.arange(nx) + 0.5) * c
    ys = oy + (np.arange(ny) + 0.5) * c
    return np.meshgrid(xs, ys)


def _read_sww(path: Path, grid: dict, origin, start: float, duration: float) -> FloodFrames:
    import matplotlib.tri as mtri

    a = _sww_arrays(path, ("elevation", "stage", "xmomentum", "ymomentum"))
    x = a["x"].astype(float) + a["offset"][0] - origin[0]
    y = a["y"].astype(float) + a["offset"][1] - origin[1]
    tri = mtri.Triangulation(x, y, a["volumes"].astype(np.int64))
    X, Y = _centres(grid)
    where = tri.get_trifinder()(X.ravel(), Y.ravel())
    inside = where >= 0
    # barycentric weights of each cell centre in its triangle (once; every frame is then a gather)
    v = a["volumes"][np.where(inside, where, 0)]
    (xa, ya), (xb, yb), (xc, yc) = ((x[v[:, k]], y[v[:, k]]) for k in range(3))
    px, py = X.ravel(), Y.ravel()
    det = (yb - yc) * (xa - xc) + (xc - xb) * (ya - yc)
    det = np.where(np.abs(det) > 0, det, 1.0)
    w0 = ((yb - yc) * (px - xc) + (xc - xb) * (py - yc)) / det
    w1 = ((yc - ya) * (px - xc) + (xa - xc) * (py - yc)) / det
    w = np.stack([w0, w1, 1.0 - w0 - w1], axis=1) * inside[:, None]

    def at(q: np.ndarray) -> np.ndarray:
        return (q[v] * w).sum(axis=1)

    times = a["time"].astype(float) + a["starttime"] - start
    keep = _kept(times, duration)
    shape = grid["depth"].shape
    elev = a["elevation"].astype(float)
    out = [np.zeros((len(keep), *shape), np.float32) for _ in range(3)]
    for n, k in enumerate(keep):
        e = elev[k] if elev.ndim == 2 else elev
        h = at(np.maximum(a["stage"][k].astype(float) - e, 0.0))
        hu, hv = at(a["xmomentum"][k].astype(float)), at(a["ymomentum"][k].astype(float))
        wet = h > MIN_DEPTH
        safe = np.where(wet, h, 1.0)
        out[0][n] = np.maximum(h, 0.0).reshape(shape)
        out[1][n] = np.where(wet, hu / safe, 0.0).reshape(shape)
        out[2][n] = np.where(wet, hv / safe, 0.0).reshape(shape)
    return FloodFrames(times[keep], *out)


def _resample(values: np.ndarray, r_origin, r_cell: float, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Bilinear between pixel centres at (X, Y); NaN outside the raster or next to no-data."""
    from scipy.ndimage import map_coordinates

    i = (X - r_origin[0]) / r_cell
    j = (Y - r_origin[1]) / r_cell
    return map_coordinates(values, [j.ravel(), i.ravel()], order=1, mode="constant", cval=np.nan).reshape(X.shape)


def _read_rasters(spec, base: Path, grid: dict, origin, duration: float) -> FloodFrames:
    frames = _frames(spec)
    times = np.array([f.time for _, f in frames], dtype=float) - spec.start
    keep = _kept(times, duration)
    X, Y = _centres(grid)
    shape = grid["depth"].shape
    out = [np.zeros((len(keep), *shape), np.float32) for _ in range(3)]
    for n, k in enumerate(keep):
        i, f = frames[k]
        d = _resample(*_raster(base / f.depth, f"file.frames[{i}].depth", origin), X, Y)
        if np.nanmin(d, initial=0.0) < 0:
            raise FloodFileError(
                f"file.frames[{i}].depth",
                f"{base / f.depth} has negative depths (min {np.nanmin(d):.3g} m): a depth raster [m], not a level",
                str(base / f.depth),
            )
        dry = ~np.isfinite(d)
        out[0][n] = np.where(dry, 0.0, d)
        for c, name in ((1, "u"), (2, "v")):
            p = getattr(f, name)
            if p is not None:
                q = _resample(*_raster(base / p, f"file.frames[{i}].{name}", origin), X, Y)
                out[c][n] = np.where(dry | ~np.isfinite(q), 0.0, q)
    return FloodFrames(times[keep], *out)


def read_flood(scenario, grid: dict) -> FloodFrames:
    """The scenario's ``[file]`` flood on ``grid`` (the world's ``swe_state()``:
    origin [m], cell [m], depth ``(ny, nx)``), the frames a run of
    ``run.duration`` reads (raises :class:`FloodFileError`)."""
    spec = scenario.file
    base, origin = scenario_frame(scenario)
    duration = float(scenario.run.duration)
    if spec.sww is not None:
        return _read_sww(base / spec.sww, grid, origin, spec.start, duration)
    return _read_rasters(spec, base, grid, origin, duration)


def install(sim, frames: Optional[FloodFrames] = None) -> FloodFrames:
    """Read the scenario's flood (unless ``frames`` is given) and give it to the
    simulation's world; returns the frames."""
    fr = frames if frames is not None else read_flood(sim.scenario, sim.world.swe_state())
    sim.world.set_flood_series(
        np.ascontiguousarray(fr.times, dtype=np.float64),
        np.ascontiguousarray(fr.depth, dtype=np.float32),
        np.ascontiguousarray(fr.u, dtype=np.float32),
        np.ascontiguousarray(fr.v, dtype=np.float32),
    )
    return fr
