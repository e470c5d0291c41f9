"""Navigation meshes and paths (SPEC §S5.1–§S5.3).

>>> from floodcrowd.nav import NavMesh
>>> mesh = NavMesh.from_polygons([(0, 0), (20, 0), (20, 20), (0, 20)], holes=[[(8, 8), (12, 8), (12, 12), (8, 12)]])
>>> path = mesh.find_path((1, 1), (19, 19), method="min_rotation", radius=0.25)
>>> path.points, path.length, path.total_rotation

The mesh is immutable; flood and crowd state enter a query as per-polygon
``costs`` (eq. 14, ``Cost ≥ 0``; effort is ∫(1 + cost) dl) and a ``passable``
mask. Units: metres and radians.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional, Sequence, Union

import numpy as np

from floodcrowd._floodcrowd import NavError  # noqa: F401  (re-exported)
from floodcrowd._floodcrowd import NavMesh as _NativeNavMesh

METHODS = ("min_rotation", "midpoint", "funnel")


def _ring(r) -> np.ndarray:
    a = np.asarray(r, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 2:
        raise ValueError(f"a ring must be a sequence of (x, y) points, got shape {a.shape}")
    return np.ascontiguousarray(a)


def _rings_of(outer, holes):
    """Accept sequences of (x, y) or a shapely Polygon (its interiors become holes)."""
    if hasattr(outer, "exterior") and hasattr(outer, "interiors"):
        holes = [list(i.coords) for i in outer.interiors] + list(holes or [])
        outer = list(outer.exterior.coords)
    holes = [list(h.exterior.coords) if hasattr(h, "exterior") else h for h in (holes or [])]
    return _ring(outer), [_ring(h) for h in holes]


@dataclass
class Terrain:
    """Heights ``[(ny, nx)]`` [m] on nodes spaced ``cell`` [m] from ``origin`` (x0, y0) [m]."""

    origin: tuple
    cell: float
    heights: np.ndarray

    def height(self, xy: np.ndarray) -> np.ndarray:
        """Bilinear ground height at points ``[(N, 2)]`` [m] (the core's ``Heightfield::height``)."""
        from floodcrowd._floodcrowd import ground_heights

        h = np.ascontiguousarray(self.heights, dtype=np.float32)
        return ground_heights(tuple(map(float, self.origin)), float(self.cell), h, np.ascontiguousarray(xy[:, :2], dtype=np.float64)).astype(np.float64)


@dataclass(slots=True)
class Path:
    """A path from a query. ``points`` is ``(K, 2)``, or ``(K, 3)`` on a terrain."""

    points: np.ndarray
    polygons: np.ndarray
    partial: bool
    cost: float
    _mesh: "NavMesh" = field(repr=False)
    _metrics: Optional[dict] = field(default=None, repr=False)

    def _m(self) -> dict:
        if self._metrics is None:
            self._metrics = self._mesh._native.measure(np.ascontiguousarray(self.points[:, :2]))
        return self._metrics

    @property
    def length(self) -> float:
        """Horizontal length [m]."""
        return self._m()["length"]

    @property
    def total_rotation(self) -> float:
        """Σ|Δθ| [rad]."""
        return self._m()["total_rotation"]

    @property
    def turns(self) -> int:
        """Heading changes above 1°."""
        return self._m()["turns"]

    @property
    def max_turn(self) -> float:
        """Largest heading change [rad]."""
        return self._m()["max_turn"]

    @property
    def min_clearance(self) -> float:
        """Smallest distance to a wall [m]."""
        return self._m()["min_clearance"]


class NavMesh:
    """The walkable area as convex polygons: the triangles of a constrained Delaunay
    triangulation, merged (Hertel–Mehlhorn, longest shared edge first) unless
    ``merge=False``."""

    def __init__(self, native: _NativeNavMesh, terrain: Optional[Terrain] = None):
        self._native = native
        self.terrain = terrain

    @classmethod
    def from_polygons(cls, outer, holes: Sequence = (), terrain: Union[None, Terrain, dict] = None, merge: bool = True, radius: float = 0.0) -> "NavMesh":
        """From an outer ring and holes (sequences of (x, y) [m] or shapely Polygons).
        ``terrain`` (a :class:`Terrain` or a dict with origin, cell, heights) lifts
        path points to 3D; ``merge=False`` keeps the bare triangles as polygons.
        ``radius`` [m] > 0 builds the mesh of the area eroded by a body of that
        radius: every path on it keeps at least ``radius`` from every wall (a
        query's own ``radius`` then shrinks portals only by what exceeds it),
        passages narrower than ``2 radius`` are closed, and a start or goal
        within ``radius`` of the mesh is moved onto it.
        Raises :class:`NavError` on invalid rings, or when nothing is left at ``radius``."""
        o, hs = _rings_of(outer, holes)
        if isinstance(terrain, dict):
            terrain = Terrain(tuple(terrain["origin"]), float(terrain["cell"]), np.asarray(terrain["heights"]))
        return cls(_NativeNavMesh.from_polygons(o, hs, merge, float(radius)), terrain)

    @property
    def radius(self) -> float:
        """The body radius the walkable area was eroded by [m] (0: the area itself)."""
        return self._native.radius

    def __len__(self) -> int:
        return len(self._native)

    @property
    def vertices(self) -> np.ndarray:
        """``[(V, 2) f64]`` [m]."""
        return self._native.vertices

    @property
    def polygons(self) -> list:
        """Vertex indices of each polygon, counter-clockwise: a list of ``[(k,) i64]``."""
        v, off = self._native.polygon_vertices, self._native.polygon_offsets
        return np.split(v, off[1:-1])

    @property
    def neighbors(self) -> list:
        """The polygon across each edge (edge ``k`` runs from vertex ``k`` to ``k + 1``),
        −1 at a wall: a list of ``[(k,) i64]``, aligned with :attr:`polygons`."""
        v, off = self._native.edge_neighbors, self._native.polygon_offsets
        return np.split(v, off[1:-1])

    @property
    def areas(self) -> np.ndarray:
        """``[(P,) f64]`` polygon areas [m²]."""
        return self._native.areas

    @property
    def triangles(self) -> np.ndarray:
        """``[(T, 3) i64]`` the constrained Delaunay triangles, counter-clockwise."""
        return self._native.triangles

    @property
    def triangle_polygon(self) -> np.ndarray:
        """``[(T,) i64]`` the polygon each triangle was merged into."""
        return self._native.triangle_polygon

    @property
    def portals(self) -> np.ndarray:
        """``[(E, 2, 2) f64]`` the shared edges as segments [m]."""
        return self._native.portals.reshape(-1, 2, 2)

    def locate(self, points) -> np.ndarray:
        """Polygon index of each point ``(N, 2)`` [m], −1 outside: ``[(N,) i64]``."""
        p = np.ascontiguousarray(np.atleast_2d(np.asarray(points, dtype=np.float64)))
        return self._native.locate(p)

    @staticmethod
    def _filter(costs, passable):
        if costs is not None and hasattr(costs, "passable"):
            costs, passable = costs.cost, costs.passable
        c = None if costs is None else np.ascontiguousarray(costs, dtype=np.float64)
        p = None if passable is None else np.ascontiguousarray(passable, dtype=bool)
        return c, p

    def _path(self, d: dict) -> Path:
        pts = d["points"]
        if self.terrain is not None:
            pts = np.column_stack([pts, self.terrain.height(pts)])
        return Path(pts, d["polygons"], d["partial"], d["cost"], self)

    def find_path(self, start, goal, method: str = "min_rotation", radius: float = 0.25, costs=None, passable=None) -> Path:
        """Least-effort path from ``start`` to ``goal`` (x, y) [m] for a body of
        ``radius`` [m]; ``method`` is one of "min_rotation", "midpoint", "funnel".
        ``costs``: per-polygon costs ``(P,)`` (or a :class:`Costs`); ``passable``: mask ``(P,)``.
        An unreachable goal gives the best path toward it with ``partial == True``."""
        c, p = self._filter(costs, passable)
        d = self._native.find_path(tuple(map(float, start[:2])), tuple(map(float, goal[:2])), method, float(radius), c, p)
        return self._path(d)

    def find_paths(self, starts, goals, method: str = "min_rotation", radius: float = 0.25, costs=None, passable=None, threads: int = 0) -> list:
        """Batched :meth:`find_path`, in parallel over ``threads`` (0 = all cores).
        A query without any path (start or goal outside) gives a :class:`NavError` in its slot."""
        c, p = self._filter(costs, passable)
        s = np.ascontiguousarray(np.asarray(starts, dtype=np.float64)[:, :2])
        g = np.ascontiguousarray(np.asarray(goals, dtype=np.float64)[:, :2])
        d = self._native.find_paths(s, g, method, float(radius), c, p, threads)
        pts, po = d["points"], d["point_offsets"].tolist()
        if self.terrain is not None:
            pts = np.column_stack([pts, self.terrain.height(pts)])
        polys, go = d["polygons"], d["polygon_offsets"].tolist()
        partial, cost, errors = d["partial"].tolist(), d["cost"].tolist(), d["errors"]
        return [
            NavError(errors[i]) if i in errors else Path(pts[po[i] : po[i + 1]], polys[go[i] : go[i + 1]], partial[i], cost[i], self)
            for i in range(len(partial))
        ]

    def costs_from_crowd_and_water(self, agents, water_positions, water_velocities, alpha: float = 1.0, beta: float = 1.0, wet_cell: float = 0.1) -> np.ndarray:
        """Per-polygon costs of SPEC eq. 14: α · agents per m² + β · mean water speed
        [m/s] × wet fraction (water columns counted on a ``wet_cell`` [m] grid)."""
        a = np.ascontiguousarray(np.asarray(agents, dtype=np.float64).reshape(-1, 2))
        wp = np.ascontiguousarray(np.asarray(water_positions, dtype=np.float32).reshape(-1, 3))
        wv = np.ascontiguousarray(np.asarray(water_velocities, dtype=np.float32).reshape(-1, 3))
        return self._native.costs_from_crowd_and_water(a, wp, wv, float(alpha), float(beta), float(wet_cell))


@dataclass
class Costs:
    """A query filter: per-polygon ``cost`` ``(P,)`` (≥ 0) and ``passable`` mask ``(P,)``."""

    cost: np.ndarray
    passable: np.ndarray

    @classmethod
    def uniform(cls, mesh: NavMesh) -> "Costs":
        return cls(np.zeros(len(mesh)), np.ones(len(mesh), dtype=bool))
