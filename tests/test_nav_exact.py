"""Exact corridors and clearance by construction on the shipped maps (issue 15),
against an oracle of its own: shapely's geometry and a visibility graph over
the maps' corners (nothing from the navigation code)."""

from __future__ import annotations

import heapq

import numpy as np
import pytest
from floodcrowd.maps import MAP_DIR, load_map
from floodcrowd.paths import random_pairs
from shapely.geometry import LineString, Point, Polygon

MAPS = sorted(p.stem for p in MAP_DIR.glob("*.toml"))


def _area(m) -> Polygon:
    return Polygon(m.outer, [h for h in m.holes])


def _corners(area: Polygon) -> list[tuple[float, float]]:
    """Corners a shortest path can bend at: convex corners of the holes, reflex ones of the outer ring."""
    out = []
    for k, ring in enumerate([area.exterior, *area.interiors]):
        pts = np.asarray(ring.coords)[:-1]
        sign = 1.0 if ring.is_ccw else -1.0
        for i in range(len(pts)):
            a, b, c = pts[i - 1], pts[i], pts[(i + 1) % len(pts)]
            turn = sign * ((b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]))
            if (k == 0 and turn < 0) or (k > 0 and turn > 0):
                out.append((float(b[0]), float(b[1])))
    return out


def _shortest(area: Polygon, corners, s, g) -> float:
    """Euclidean shortest path length [m] by Dijkstra over the visibility graph."""
    nodes = [tuple(s), tuple(g), *corners]
    seen = {}

    def visible(i, j):
        key = (min(i, j), max(i, j))
        if key not in seen:
            seen[key] = area.covers(LineString([nodes[i], nodes[j]]))
        return seen[key]

    dist = {0: 0.0}
    heap = [(0.0, 0)]
    done = set()
    while heap:
        d, a = heapq.heappop(heap)
        if a in done:
            continue
        if a == 1:
            return d
        done.add(a)
        for b in range(len(nodes)):
            if b in done or b == a:
                continue
            nd = d + float(np.hypot(nodes[b][0] - nodes[a][0], nodes[b][1] - nodes[a][1]))
            if nd < dist.get(b, np.inf) and visible(a, b):
                dist[b] = nd
                heapq.heappush(heap, (nd, b))
    return np.inf


def _length(points) -> float:
    return float(np.sum(np.linalg.norm(np.diff(points[:, :2], axis=0), axis=1)))


@pytest.mark.parametrize("name", MAPS)
def test_funnel_is_the_exact_shortest_path_on_the_shipped_maps(name):
    m = load_map(name)
    area = _area(m)
    corners = _corners(area)
    mesh = m.navmesh()
    s, g = random_pairs(mesh, 25, seed=7)
    for p, q in zip(s, g):
        path = mesh.find_path(p, q, method="funnel", radius=0.0)
        best = _shortest(area, corners, p, q)
        assert abs(_length(path.points) - best) <= 1e-6 * max(best, 1.0), (name, p, q, _length(path.points), best)


@pytest.mark.parametrize("name", MAPS)
@pytest.mark.parametrize("radius", [0.25, 0.4])
def test_every_method_keeps_the_radius_from_the_walls_on_the_eroded_mesh(name, radius):
    m = load_map(name)
    area = _area(m)
    mesh = m.navmesh(radius=radius)
    assert mesh.radius == radius
    # start and goal at least the radius from every wall
    pts = [
        p
        for p in np.random.default_rng(3).uniform(area.bounds[:2], area.bounds[2:], size=(4000, 2))
        if area.boundary.distance(Point(p)) >= radius and area.covers(Point(p))
    ]
    s, g = np.array(pts[0:60:2]), np.array(pts[1:60:2])
    if name == "obstacles":
        # a pair whose rounded funnel path passed an acute triangle's corner at
        # 0.14 m on the mitred mesh (issue 34 item 6, `paths compare` seed 1)
        s, g = np.vstack([s, [25.23856144, 26.33716867]]), np.vstack([g, [1.46158952, 89.78384083]])
    worst = np.inf
    for method in ("min_rotation", "funnel", "midpoint"):
        for p, q in zip(s, g):
            path = mesh.find_path(p, q, method=method, radius=radius)
            line = LineString(path.points[:, :2])
            assert area.covers(line), (name, method, p, q)
            worst = min(worst, area.boundary.distance(line))
    assert worst >= radius - 1e-3, f"{name}: a path passes {worst:.4f} m from a wall (radius {radius})"
