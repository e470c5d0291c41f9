"""The generated town of ``scenarios/town.toml`` (issue 16): a river valley
about 1 km × 1 km with a few hundred buildings, written as the GIS files a
planner would have (no download):

- ``dem.tif``: the terrain, a float32 GeoTIFF in UTM 33N (EPSG:32633),
  north up, nodes at pixel centres;
- ``buildings.gpkg``: building footprints (GeoPackage, EPSG:32633) with a
  ``height`` attribute [m] and a ``type``: the houses of 6 and 9 m (2 and 3
  storeys) are timber-framed (``light``), those of 12 m masonry (a choice of
  this generated town, so that both kinds of failure occur in it);
- ``shelters.geojson``: three shelters (GeoJSON, WGS 84 longitude/latitude,
  reprojected when read) with ``capacity`` and ``name``;
- ``districts.geojson``: the spawn areas (EPSG:32633) with the number of
  ``people`` in each.

The valley: a floodplain falling 3 m over 1 km from west to east (slope
0.003), a meandering river channel 30 m wide and 2.5 m deep near y = 250 m,
ground rising gently to the south and to a hill (10 m higher) in the north,
where two of the shelters stand; the third is on the southern rise. The
scenario's flood comes down the valley from the west (a water level rising
at the upstream edge, as a dam breach upstream would send it).

All coordinates in this module are the scenario's local frame [m]; the
files carry them shifted by :data:`ORIGIN` in EPSG:32633.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: The point of EPSG:32633 (UTM 33N, metres) that is the scenario's (0, 0).
ORIGIN = (500_000.0, 5_100_000.0)
#: Extent of the town [m].
SIZE = 1000.0
#: DEM node spacing [m].
DEM_CELL = 5.0


def river_y(x):
    """Centre line of the river channel at x [m]."""
    return 250.0 + 25.0 * np.sin(2.0 * np.pi * np.asarray(x, dtype=float) / 800.0)


def ground(x, y):
    """Ground height [m] at (x, y) [m] (broadcasting)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    base = 20.0 - 0.003 * x
    d = np.abs(y - river_y(x))
    channel = np.where(d < 15.0, -2.5 * (1.0 - (d / 15.0) ** 2), 0.0)
    north = y > river_y(x)
    s = np.clip((y - 650.0) / 300.0, 0.0, 1.0)
    hill = 10.0 * s * s * (3.0 - 2.0 * s)  # smoothstep
    rise = np.where(north, 0.004 * d + hill, 0.02 * np.maximum(d - 40.0, 0.0))
    return base + channel + rise


SHELTERS = [
    # name, (x0, y0, x1, y1) [m], capacity [people]
    ("school on the hill", (250.0, 900.0, 330.0, 960.0), 900),
    ("church on the hill", (650.0, 880.0, 720.0, 940.0), 700),
    ("sports hall south", (480.0, 40.0, 560.0, 100.0), 600),
]

DISTRICTS = [
    # (x0, y0, x1, y1) [m], people: the town north of the river, and south of it
    ((60.0, 320.0, 480.0, 620.0), 700),
    ((520.0, 320.0, 940.0, 620.0), 700),
    ((100.0, 630.0, 900.0, 800.0), 300),
    ((150.0, 130.0, 850.0, 200.0), 300),
]


def buildings(seed: int = 7) -> list[tuple[np.ndarray, float]]:
    """Footprints ``[(4, 2)]`` [m] and heights [m] of the town's buildings: blocks
    of 60 m × 50 m between 12 m streets, 2 to 6 houses each, none within 35 m
    of the river's centre line, none on the shelters or above y = 850 m."""
    rng = np.random.default_rng(seed)
    out = []
    street, bx, by = 12.0, 60.0, 50.0
    for x0 in np.arange(40.0, SIZE - 40.0 - bx, bx + street):
        for y0 in np.arange(40.0, 850.0 - by, by + street):
            for _ in range(int(rng.integers(2, 7))):
                w, h = rng.uniform(10.0, 22.0), rng.uniform(9.0, 18.0)
                cx, cy = rng.uniform(x0 + w / 2, x0 + bx - w / 2), rng.uniform(y0 + h / 2, y0 + by - h / 2)
                a = rng.uniform(-0.25, 0.25)
                c, s = np.cos(a), np.sin(a)
                ring = np.array([[-w / 2, -h / 2], [w / 2, -h / 2], [w / 2, h / 2], [-w / 2, h / 2]]) @ np.array([[c, s], [-s, c]]) + (cx, cy)
                if np.any(np.abs(ring[:, 1] - river_y(ring[:, 0])) < 35.0):
                    continue
                if any(_overlaps(ring, r, 3.0) for r, _ in out):
                    continue
                if any(_overlaps(ring, np.array([[a0, b0], [a1, b0], [a1, b1], [a0, b1]]), 10.0) for _, (a0, b0, a1, b1), _ in SHELTERS):
                    continue
                out.append((ring, float(rng.choice([6.0, 9.0, 12.0]))))
    return out


def _overlaps(a: np.ndarray, b: np.ndarray, gap: float) -> bool:
    """Whether the boxes round rings ``a`` and ``b`` come closer than ``gap`` [m]."""
    return bool(
        a[:, 0].min() < b[:, 0].max() + gap
        and b[:, 0].min() < a[:, 0].max() + gap
        and a[:, 1].min() < b[:, 1].max() + gap
        and b[:, 1].min() < a[:, 1].max() + gap
    )


def make_town(out_dir, seed: int = 7) -> dict:
    """Write the town's files into ``out_dir``; returns their paths and counts."""
    from pyproj import Transformer
    from shapely.geometry import Polygon, box

    from floodcrowd.gis import write_geotiff
    from floodcrowd.gis import write_polygons as write

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    n = int(round(SIZE / DEM_CELL)) + 1
    xs = np.arange(n) * DEM_CELL
    z = ground(xs[None, :], xs[:, None]).astype(np.float32)
    # nodes at pixel centres: the pixel (0, 0)'s south-west corner half a cell out
    write_geotiff(out / "dem.tif", z, (ORIGIN[0] - 0.5 * DEM_CELL, ORIGIN[1] - 0.5 * DEM_CELL), DEM_CELL, epsg=32633)

    houses = buildings(seed)
    write(
        out / "buildings.gpkg",
        [Polygon(r + ORIGIN) for r, _ in houses],
        {"height": np.array([h for _, h in houses]), "type": np.array(["masonry" if h >= 12.0 else "light" for _, h in houses], dtype=object)},
        "EPSG:32633",
    )
    to_ll = Transformer.from_crs("EPSG:32633", "EPSG:4326", always_xy=True)

    def lonlat(b):
        ring = np.array([[b[0], b[1]], [b[2], b[1]], [b[2], b[3]], [b[0], b[3]]]) + ORIGIN
        lon, lat = to_ll.transform(ring[:, 0], ring[:, 1])
        return Polygon(np.column_stack([lon, lat]))

    write(
        out / "shelters.geojson",
        [lonlat(b) for _, b, _ in SHELTERS],
        {"name": np.array([s[0] for s in SHELTERS]), "capacity": np.array([s[2] for s in SHELTERS])},
        "EPSG:4326",
    )
    write(
        out / "districts.geojson",
        [box(*(np.array(b) + np.array(ORIGIN * 2))) for b, _ in DISTRICTS],
        {"people": np.array([p for _, p in DISTRICTS])},
        "EPSG:32633",
    )
    return {"dir": str(out), "buildings": len(houses), "shelters": len(SHELTERS), "people": sum(p for _, p in DISTRICTS)}


if __name__ == "__main__":  # pragma: no cover - regenerates scenarios/town/
    import sys

    print(make_town(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).resolve().parents[2] / "scenarios" / "town"))
