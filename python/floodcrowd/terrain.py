"""Terrain sources for scenarios: flat ground, heightfield files and procedural
shapes, all turned into one regular height grid (the core's ``Heightfield``)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np


def channel(
    length: float,
    width: float,
    bed_width: float,
    bank_height: float,
    bank_slope_width: float,
    cell: float,
    origin=(0.0, 0.0),
    bed_z: float = 0.0,
    step_x: Optional[float] = None,
    step_height: float = 0.0,
) -> np.ndarray:
    """A straight channel along x: a flat bed of ``bed_width`` [m] at ``bed_z``
    [m], centred in y, whose banks rise linearly to ``bed_z + bank_height`` over
    ``bank_slope_width`` [m] and stay flat beyond. Returns heights
    ``[(ny, nx) f32]`` on nodes spaced ``cell`` [m] from ``origin``. With
    ``step_x`` [m], the whole section drops by ``step_height`` [m] from there
    on (a sudden fall of the riverbed, scenario 4)."""
    nx = int(round(length / cell)) + 1
    ny = int(round(width / cell)) + 1
    y = origin[1] + np.arange(ny) * cell
    yc = origin[1] + 0.5 * width
    off = np.abs(y - yc) - 0.5 * bed_width
    rise = np.clip(off / max(bank_slope_width, 1e-9), 0.0, 1.0) * bank_height
    z = bed_z + rise
    out = np.repeat(z[:, None], nx, axis=1)
    if step_x is not None and step_height:
        x = origin[0] + np.arange(nx) * cell
        out = out - np.where(x >= step_x, step_height, 0.0)[None, :]
    return out.astype(np.float32)


def basin(
    length: float,
    width: float,
    center,
    radius: float,
    depth: float,
    cell: float,
    origin=(0.0, 0.0),
    rim_z: float = 0.0,
    flat_radius: float = 0.0,
) -> np.ndarray:
    """A round hollow in flat ground at ``rim_z`` [m] (a sunken plaza, a pond
    with a drain; scenario 3): the floor falls linearly from the rim at
    ``radius`` [m] round ``center`` (x, y) [m] to ``rim_z - depth`` [m] at
    ``flat_radius`` [m] and is flat inside that. Returns heights ``[(ny, nx)
    f32]`` on nodes spaced ``cell`` [m] from ``origin``."""
    nx = int(round(length / cell)) + 1
    ny = int(round(width / cell)) + 1
    x = origin[0] + np.arange(nx) * cell
    y = origin[1] + np.arange(ny) * cell
    r = np.hypot(x[None, :] - center[0], y[:, None] - center[1])
    slope = max(radius - flat_radius, 1e-9)
    sink = np.clip((radius - r) / slope, 0.0, 1.0) * depth
    return (rim_z - sink).astype(np.float32)


def geotiff_transform(path: Path):
    """(origin (x, y) of the south-west node [m], cell [m]) from a GeoTIFF's
    ModelPixelScale and ModelTiepoint tags, or None when it has none (or the
    pixels are not square)."""
    import tifffile

    with tifffile.TiffFile(path) as tf:
        page = tf.pages[0]
        scale = page.tags.get(33550)
        tie = page.tags.get(33922)
        if scale is None or tie is None:
            return None
        sx, sy = float(scale.value[0]), float(scale.value[1])
        i, j, _, x, y, _ = (float(v) for v in tie.value[:6])
        ny = page.shape[0]
        if abs(sx - sy) > 1e-9 * max(sx, sy):
            return None
        # tie point (i, j) -> (x, y) is the top-left corner of pixel (i, j); nodes at pixel centres
        x0 = x - i * sx + 0.5 * sx
        y_top = y + j * sy - 0.5 * sy
        return (x0, y_top - (ny - 1) * sy), sx


def load_heights(path: Path) -> np.ndarray:
    """Read a height grid ``[(ny, nx)]`` [m] from ``.npy``, ``.csv`` / ``.txt``
    (comma- or whitespace-separated rows, first row = lowest y), a PNG
    (grey level 0..1, scaled later) or a GeoTIFF (first band, north up).
    Raises ``ValueError`` with the reason."""
    suffix = path.suffix.lower()
    if suffix == ".npy":
        a = np.load(path)
    elif suffix in (".csv", ".txt"):
        text = path.read_text()
        delim = "," if "," in text.splitlines()[0] else None
        a = np.loadtxt(path, delimiter=delim, ndmin=2)
    elif suffix in (".tif", ".tiff"):
        import tifffile

        a = np.asarray(tifffile.imread(path))
        if a.ndim == 3:
            a = a[..., 0]
        a = a[::-1]  # raster rows run north to south; heights run with y
    elif suffix == ".png":
        import matplotlib.image as mpimg

        img = mpimg.imread(path)
        a = img if img.ndim == 2 else img[..., :3].mean(axis=2)
        a = a[::-1]  # image rows run top-down; heights run with y
    else:
        raise ValueError(f"unsupported heightfield format '{suffix}' (use .npy, .csv, .txt, .png or .tif/.tiff GeoTIFF)")
    a = np.asarray(a, dtype=np.float32)
    if a.ndim != 2 or a.shape[0] < 2 or a.shape[1] < 2:
        raise ValueError(f"a heightfield must be a 2D grid of at least 2 x 2 values, got shape {a.shape}")
    if not np.isfinite(a).all():
        raise ValueError("the heightfield contains NaN or infinite values")
    return a
