"""The Python navigation API (issue 3): names, shapes, properties."""

import numpy as np
import pytest
from floodcrowd.maps import bent_corridor, load_map, village
from floodcrowd.nav import METHODS, Costs, NavError, NavMesh
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.path import Path as MplPath

SQUARE = [(0, 0), (20, 0), (20, 20), (0, 20)]
HOLE = [(8, 8), (12, 8), (12, 12), (8, 12)]


def test_mesh_arrays_and_locate_against_point_in_polygon():
    mesh = NavMesh.from_polygons(SQUARE, holes=[HOLE])
    assert mesh.vertices.shape[1] == 2 and mesh.portals.shape[1:] == (2, 2)
    assert len(mesh.polygons) == len(mesh) == len(mesh.neighbors) < len(mesh.triangles)
    # the merged polygons tile the same area as the triangles: 20² − 4²
    assert mesh.areas.sum() == pytest.approx(400 - 16)
    assert all(len(p) == len(n) >= 3 for p, n in zip(mesh.polygons, mesh.neighbors))
    rng = np.random.default_rng(0)
    pts = rng.uniform(-2, 22, size=(2000, 2))
    got = mesh.locate(pts)
    # brute force: inside the square and outside the hole (points on edges are excluded by the sampler's measure-zero odds)
    inside = MplPath(SQUARE).contains_points(pts) & ~MplPath(HOLE).contains_points(pts)
    assert np.array_equal(got >= 0, inside)
    polys = mesh.polygons
    for p, k in zip(pts[inside], got[inside]):
        t = mesh.vertices[polys[k]]
        assert MplPath(t).contains_point(p, radius=1e-9) or MplPath(t[::-1]).contains_point(p, radius=1e-9)
    # the bare triangulation locates the same points
    tri = NavMesh.from_polygons(SQUARE, holes=[HOLE], merge=False)
    assert len(tri) == len(tri.triangles) and np.array_equal(tri.locate(pts) >= 0, inside)


@settings(max_examples=30, deadline=None)
@given(st.floats(0.5, 19.5), st.floats(0.5, 19.5), st.floats(0.5, 19.5), st.floats(0.5, 19.5), st.sampled_from(METHODS))
def test_every_method_starts_and_ends_at_the_query(sx, sy, gx, gy, method):
    mesh = NavMesh.from_polygons(SQUARE, holes=[HOLE])
    if (mesh.locate([[sx, sy], [gx, gy]]) < 0).any():
        return
    p = mesh.find_path((sx, sy), (gx, gy), method=method, radius=0.25)
    assert np.allclose(p.points[0], (sx, sy)) and np.allclose(p.points[-1], (gx, gy))
    assert not p.partial
    assert p.length >= np.hypot(gx - sx, gy - sy) - 1e-9
    assert p.turns >= 0 and p.max_turn <= p.total_rotation + 1e-12


def test_funnel_is_shortest_of_the_three_on_shipped_maps():
    for name in ("corridor", "village", "obstacles"):
        mesh = load_map(name).navmesh()
        v = mesh.vertices
        rng = np.random.default_rng(1)
        pts = rng.uniform(v.min(0), v.max(0), size=(400, 2))
        pts = pts[mesh.locate(pts) >= 0][:40]
        s, g = pts[0::2], pts[1::2]
        lens = {m: np.array([p.length for p in mesh.find_paths(s, g, method=m)]) for m in METHODS}
        assert (lens["funnel"] <= lens["midpoint"] + 1e-9).all() and (lens["funnel"] <= lens["min_rotation"] + 1e-9).all()


def test_costs_steer_the_route_and_blocked_goals_are_partial():
    mesh = NavMesh.from_polygons(SQUARE, holes=[HOLE])
    free = mesh.find_path((1, 10), (19, 10), method="funnel")
    side = np.sign(np.mean(free.points[:, 1]) - 10)
    # make every polygon on that side expensive: the route moves to the other side of the hole
    c = np.array([mesh.vertices[p].mean(axis=0) for p in mesh.polygons])
    costs = np.where(np.sign(c[:, 1] - 10) == side, 50.0, 0.0)
    steered = mesh.find_path((1, 10), (19, 10), method="funnel", costs=costs)
    assert np.sign(np.mean(steered.points[:, 1]) - 10) == -side
    blocked = Costs.uniform(mesh)
    goal = (18.7, 19.3)
    gt = mesh.locate([goal])[0]
    blocked.passable[gt] = False
    p = mesh.find_path((1, 1), goal, costs=blocked)
    assert p.partial and gt not in p.polygons
    assert mesh.locate([p.points[-1]])[0] == p.polygons[-1] or np.linalg.norm(p.points[-1] - goal) < 1e-9


def test_batched_equals_single_and_bad_queries_give_errors():
    mesh = NavMesh.from_polygons(SQUARE, holes=[HOLE])
    s = np.array([[1.0, 1.0], [1.0, 19.0], [5.0, 5.0]])
    g = np.array([[19.0, 19.0], [19.0, 1.0], [30.0, 30.0]])
    out = mesh.find_paths(s, g, method="min_rotation")
    assert np.array_equal(out[0].points, mesh.find_path(s[0], g[0]).points)
    assert isinstance(out[2], NavError)
    with pytest.raises(NavError, match="outside the walkable area"):
        mesh.find_path((5, 5), (30, 30))
    with pytest.raises(ValueError, match="unknown path method"):
        mesh.find_path((1, 1), (2, 2), method="zigzag")
    with pytest.raises(NavError, match="self-intersecting"):
        NavMesh.from_polygons([(0, 0), (10, 5), (10, 0), (0, 10)])
    with pytest.raises(NavError, match="not inside"):
        NavMesh.from_polygons(SQUARE, holes=[[(18, 18), (25, 18), (25, 25), (18, 25)]])


def test_terrain_lifts_points_to_3d():
    heights = np.add.outer(np.zeros(21), np.arange(21) * 0.1)  # z = 0.1 x
    mesh = NavMesh.from_polygons(SQUARE, holes=[HOLE], terrain={"origin": (0, 0), "cell": 1.0, "heights": heights})
    p = mesh.find_path((1, 1), (19, 19), method="funnel")
    assert p.points.shape[1] == 3 and np.allclose(p.points[:, 2], 0.1 * p.points[:, 0])


def test_village_generator_matches_the_recast_anchor_scene():
    v = village()  # seed 1: the anchor's scene
    assert len(v.holes) == 400
    built = sum((h[1][0] - h[0][0]) * (h[2][1] - h[1][1]) for h in v.holes) / 400.0**2
    assert abs(built - 0.132) < 0.0005  # RESULTS.md: 13.2 % built
    assert len(bent_corridor().navmesh()) > 0


def test_paths_compare_writes_figure_and_table(tmp_path):
    import csv
    import subprocess
    import sys

    res = subprocess.run([sys.executable, "-m", "floodcrowd.cli", "paths", "compare", "-o", str(tmp_path), "--pairs", "60"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    with open(tmp_path / "path_metrics.csv") as f:
        rows = list(csv.DictReader(f))
    assert {r["map"] for r in rows} == {"corridor", "village", "obstacles"} and len(rows) == 9
    for m in {r["map"] for r in rows}:
        by = {r["method"]: r for r in rows if r["map"] == m}
        # the funnel's is the exact shortest path (tests/test_nav_exact.py), and the
        # paths compared are the walked ones, their turns at the mitred corners
        # rounded after the method (docs/navigation.md): the funnel's is then the
        # shortest on average and on almost every pair (98-100 % of 1000 measured)
        assert float(by["funnel"]["length_mean"]) <= min(float(by["midpoint"]["length_mean"]), float(by["min_rotation"]["length_mean"])) + 1e-9
        assert float(by["funnel"]["least_length_share"]) >= 0.95
    assert (tmp_path / "fig2_path_methods.png").stat().st_size > 20_000
