"""GIS input (issue 16): buildings and safe zones from GeoJSON / GeoPackage
layers, reprojected to the scenario's metric CRS, with heights and
capacities from their attributes, and clear errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

pyogrio = pytest.importorskip("pyogrio")
from floodcrowd import load_scenario  # noqa: E402
from floodcrowd.errors import ScenarioError  # noqa: E402
from pyproj import Transformer  # noqa: E402
from shapely.geometry import Polygon, box  # noqa: E402

# a street 60 m x 30 m in UTM 33N, its south-west corner at (500000, 5000000)
X0, Y0 = 500_000.0, 5_000_000.0


def _write(path, geoms, fields, crs):
    from floodcrowd.gis import write_polygons

    write_polygons(path, geoms, fields, crs)


TOML = """
[run]
duration = 1.0
seed = 0

[domain]
min = [0.0, 0.0, 0.0]
max = [60.0, 30.0, 10.0]
closed = []

[[agents]]
count = 5
spawn = [[1, 12], [10, 12], [10, 18], [1, 18]]
seek_safety = true

[gis]
crs = "EPSG:32633"
origin = [500000.0, 5000000.0]
{extra}
"""


def test_buildings_and_shelters_come_from_their_layers(tmp_path):
    # buildings in lon/lat (as OpenStreetMap ships them), shelters in UTM
    to_ll = Transformer.from_crs("EPSG:32633", "EPSG:4326", always_xy=True)
    blocks = [box(X0 + 10, Y0 + 20, X0 + 30, Y0 + 28), box(X0 + 35, Y0 + 2, X0 + 50, Y0 + 10)]
    ll = [Polygon(np.column_stack(to_ll.transform(*np.asarray(b.exterior.coords).T))) for b in blocks]
    _write(tmp_path / "buildings.geojson", ll, {"height": np.array([12.5, np.nan])}, "EPSG:4326")
    _write(tmp_path / "shelters.gpkg", [box(X0 + 52, Y0 + 20, X0 + 58, Y0 + 28)], {"capacity": np.array([30]), "name": np.array(["school"])}, "EPSG:32633")
    src = tmp_path / "town.toml"
    extra = 'buildings = "buildings.geojson"\nsafe_zones = "shelters.gpkg"\nbuilding_height = 6.0'
    src.write_text(TOML.format(extra=extra))
    sc = load_scenario(src)
    assert len(sc.buildings) == 2 and len(sc.safe_zones) == 1
    # back in local metres: the corners round-trip through lon/lat to within a millimetre
    first, second = sorted(sc.buildings, key=lambda b: min(x for x, _ in b.polygon))
    a = np.array(first.polygon)
    assert np.allclose(a.min(axis=0), [10, 20], atol=1e-3) and np.allclose(a.max(axis=0), [30, 28], atol=1e-3)
    assert first.z_max == pytest.approx(12.5) and second.z_max == pytest.approx(6.0)  # no height: the default
    z = sc.safe_zones[0]
    assert z.name == "school" and z.capacity == 30 and np.allclose(np.array(z.polygon).min(axis=0), [52, 20])
    # the run directory's resolved scenario holds them, without the [gis] table
    r = sc.resolved()
    assert "gis" not in r and len(r["buildings"]) == 2
    json.dumps(r)
    sc.check_world()  # the core builds the world with them (agents, navigation round the buildings)


def test_terraced_houses_merge_and_the_domain_cuts(tmp_path):
    # two houses sharing a wall (5 m and 9 m high) and one running past the domain's east edge
    houses = [box(X0 + 12, Y0 + 10, X0 + 17, Y0 + 18), box(X0 + 17, Y0 + 10, X0 + 22, Y0 + 18), box(X0 + 50, Y0 + 10, X0 + 70, Y0 + 18)]
    _write(tmp_path / "houses.gpkg", houses, {"height": np.array([5.0, 9.0, 7.0])}, "EPSG:32633")
    src = tmp_path / "town.toml"
    src.write_text(TOML.format(extra='buildings = "houses.gpkg"'))
    sc = load_scenario(src)
    assert len(sc.buildings) == 2
    terrace, cut = sorted(sc.buildings, key=lambda b: min(x for x, _ in b.polygon))
    assert Polygon(terrace.polygon).area == pytest.approx(80.0) and terrace.z_max == pytest.approx(9.0)
    assert max(x for x, _ in cut.polygon) == pytest.approx(60.0) and Polygon(cut.polygon).area == pytest.approx(80.0)
    sc.check_world()


def test_gis_faults_are_named(tmp_path):
    src = tmp_path / "town.toml"
    src.write_text(TOML.format(extra='buildings = "missing.geojson"'))
    with pytest.raises(ScenarioError, match="gis.buildings = 'missing.geojson': no such file"):
        load_scenario(src)
    _write(tmp_path / "ll.geojson", [box(15.0, 45.0, 15.001, 45.001)], {"height": np.array([5.0])}, "EPSG:4326")
    src.write_text(TOML.format(extra='buildings = "ll.geojson"').replace('crs = "EPSG:32633"', 'crs = "EPSG:4326"'))
    with pytest.raises(ScenarioError, match="metric CRS"):
        load_scenario(src)
    src.write_text(TOML.format(extra='buildings = "ll.geojson"').replace('crs = "EPSG:32633"', 'crs = "EPSG:2263"'))
    with pytest.raises(ScenarioError, match="in metres"):
        load_scenario(src)
    _write(tmp_path / "closed.geojson", [box(X0 + 1, Y0 + 1, X0 + 5, Y0 + 5)], {"capacity": np.array([0])}, "EPSG:32633")
    src.write_text(TOML.format(extra='safe_zones = "closed.geojson"'))
    with pytest.raises(ScenarioError, match="capacity ≥ 1"):
        load_scenario(src)
