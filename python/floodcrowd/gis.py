"""GIS output (issue 16): georeferenced GeoTIFF rasters that QGIS and GDAL
open, written with tifffile (no GDAL needed to write).

A grid here is ``(ny, nx)`` with row 0 at the *south* (the run directory's
and the core's convention); a GeoTIFF is north up, so rows are flipped on
writing. The georeference: ModelPixelScale (cell, cell), a ModelTiepoint at
the top-left corner of the top-left pixel, and GeoKeys naming the EPSG code
of a projected CRS (PixelIsArea). Without an EPSG code the raster carries
the transform only (a local, metric frame).
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np

# GeoTIFF keys (OGC GeoTIFF 1.1): GTModelType, GTRasterType, ProjectedCSType
_GT_MODEL_TYPE, _GT_RASTER_TYPE, _PROJECTED_CS_TYPE = 1024, 1025, 3072
_MODEL_PROJECTED, _RASTER_PIXEL_IS_AREA = 1, 1


def write_geotiff(
    path: Path,
    grid: np.ndarray,
    origin: tuple[float, float],
    cell: float,
    epsg: Optional[int] = None,
    nodata: Optional[float] = None,
) -> Path:
    """Write ``grid [(ny, nx)]`` (row 0 south) as a float32 GeoTIFF whose cell
    (0, 0) has its south-west corner at ``origin`` (x, y) [m] and edge ``cell``
    [m], in the projected CRS ``epsg`` (e.g. 32633, UTM 33N) when given."""
    import tifffile

    a = np.asarray(grid, dtype=np.float32)
    if a.ndim != 2 or a.size == 0:
        raise ValueError(f"a GeoTIFF needs a non-empty 2D grid, got shape {a.shape}")
    if not (cell > 0 and np.isfinite(cell)):
        raise ValueError(f"cell = {cell}: a cell edge > 0 [m]")
    ny = a.shape[0]
    x0, y0 = float(origin[0]), float(origin[1])
    keys = [1, 1, 0, 0]  # header: version 1.1.0, then the number of keys
    entries = [(_GT_MODEL_TYPE, 0, 1, _MODEL_PROJECTED), (_GT_RASTER_TYPE, 0, 1, _RASTER_PIXEL_IS_AREA)]
    if epsg is not None:
        entries.append((_PROJECTED_CS_TYPE, 0, 1, int(epsg)))
    keys[3] = len(entries)
    for e in entries:
        keys.extend(e)
    tags = [
        (33550, "d", 3, (float(cell), float(cell), 0.0), False),  # ModelPixelScale
        (33922, "d", 6, (0.0, 0.0, 0.0, x0, y0 + ny * float(cell), 0.0), False),  # ModelTiepoint: top-left corner
        (34735, "H", len(keys), tuple(keys), False),  # GeoKeyDirectory
    ]
    if nodata is not None:
        tags.append((42113, "s", 0, f"{nodata}", False))  # GDAL_NODATA
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tifffile.imwrite(tmp, a[::-1], extratags=tags, photometric="minisblack")
    tmp.replace(path)
    return path


def export_hazard_geotiffs(run_dir, out: Optional[Path] = None, epsg: Optional[int] = None, offset=(0.0, 0.0)) -> list[Path]:
    """The run's hazard maps (per-cell maxima over the frames: depth [m],
    speed [m/s], hazard rating) as GeoTIFFs in ``out`` (default
    ``RUN/geotiff``). The run's coordinates are local: ``offset`` (x, y) [m]
    places them in the CRS ``epsg``."""
    from floodcrowd.runs import load_run

    run = load_run(run_dir)
    hz = run.hazard()
    if hz is None:
        raise ValueError(f"{run_dir}: the run has no water, so no hazard maps")
    out = Path(out) if out is not None else Path(run_dir) / "geotiff"
    origin = (float(hz["origin"][0]) + offset[0], float(hz["origin"][1]) + offset[1])
    cell = float(hz["cell"])
    return [
        write_geotiff(out / f"{name}.tif", hz[key], origin, cell, epsg)
        for name, key in (("max_depth_m", "max_depth"), ("max_speed_m_s", "max_speed"), ("max_hazard_rating", "max_hr"))
    ]
