"""Maps for navigation studies: walkable outer rings with holes, read from
``scenarios/maps/*.toml`` or generated (seeded).

Map file format::

    [map]
    name = "village"
    description = "..."
    outer = [[0.0, 0.0], [400.0, 0.0], [400.0, 400.0], [0.0, 400.0]]   # [m]
    holes = [[[x, y], ...], ...]                                      # obstacles [m]
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import tomllib

MAP_DIR = Path(__file__).resolve().parent / "scenarios" / "maps"


@dataclass
class Map:
    """A walkable area: ``outer`` ring and ``holes`` (lists of (x, y) [m])."""

    name: str
    outer: list
    holes: list = field(default_factory=list)
    description: str = ""

    def navmesh(self, merge: bool = True, radius: float = 0.0):
        """The map's navigation mesh (convex polygons; ``merge=False``: bare
        triangles); ``radius`` [m] > 0: the area eroded by a body of that radius."""
        from floodcrowd.nav import NavMesh

        return NavMesh.from_polygons(self.outer, self.holes, merge=merge, radius=radius)

    def to_toml(self) -> str:
        def ring(r):
            return "[" + ", ".join(f"[{x:.4f}, {y:.4f}]" for x, y in r) + "]"

        lines = ["[map]", f'name = "{self.name}"', f'description = "{self.description}"', f"outer = {ring(self.outer)}", "holes = ["]
        lines += [f"  {ring(h)}," for h in self.holes]
        lines.append("]")
        return "\n".join(lines) + "\n"


def load_map(name_or_path) -> Map:
    """A map by name (from ``scenarios/maps``) or path."""
    p = Path(name_or_path)
    if not p.exists():
        p = MAP_DIR / f"{name_or_path}.toml"
    d = tomllib.loads(p.read_text())["map"]
    return Map(d.get("name", p.stem), [tuple(v) for v in d["outer"]], [[tuple(v) for v in h] for h in d.get("holes", [])], d.get("description", ""))


def mulberry32(seed: int):
    """The 32-bit generator used by the Recast anchor (``bench_recast.mjs``), bit for bit."""
    a = seed & 0xFFFFFFFF

    def imul(x, y):
        return (x * y) & 0xFFFFFFFF

    def nxt() -> float:
        nonlocal a
        a = (a + 0x6D2B79F5) & 0xFFFFFFFF
        t = imul(a ^ (a >> 15), 1 | a)
        t = ((t + imul(t ^ (t >> 7), 61 | t)) & 0xFFFFFFFF) ^ t
        return ((t ^ (t >> 14)) & 0xFFFFFFFF) / 4294967296.0

    return nxt


def village(size: float = 400.0, buildings: int = 400, min_side: float = 3.0, max_side: float = 12.0, gap: float = 2.5, seed: int = 1) -> Map:
    """Rectangular buildings (sides in [min_side, max_side] m), at least ``gap`` m
    apart and from the border, by rejection sampling: the same scene as the
    Recast anchor's ``makeBuildings`` for the same seed."""
    rng = mulberry32(seed)
    out = []
    attempts = 0
    while len(out) < buildings and attempts < 200000:
        attempts += 1
        w = min_side + (max_side - min_side) * rng()
        d = min_side + (max_side - min_side) * rng()
        x0 = gap + (size - 2 * gap - w) * rng()
        y0 = gap + (size - 2 * gap - d) * rng()
        b = (x0, y0, x0 + w, y0 + d)
        if all(not (b[0] < o[2] + gap and o[0] < b[2] + gap and b[1] < o[3] + gap and o[1] < b[3] + gap) for o in out):
            out.append(b)
    holes = [[(x0, y0), (x1, y0), (x1, y1), (x0, y1)] for x0, y0, x1, y1 in out]
    return Map(
        "village",
        [(0.0, 0.0), (size, 0.0), (size, size), (0.0, size)],
        holes,
        f"{size:.0f} m square village, {len(out)} buildings {min_side}-{max_side} m, >= {gap} m apart (seed {seed})",
    )


def obstacle_field(size: float = 100.0, n: int = 60, seed: int = 2) -> Map:
    """Random convex obstacles (rotated rectangles and triangles) at least 2 m apart."""
    rng = np.random.default_rng(seed)
    holes, centers = [], []
    while len(holes) < n:
        c = rng.uniform(6, size - 6, 2)
        r = rng.uniform(1.0, 3.5)
        if any(np.linalg.norm(c - o) < r + orr + 2.0 for o, orr in centers):
            continue
        k = int(rng.choice([3, 4, 5]))
        ang = np.sort(rng.uniform(0, 2 * np.pi, k))
        if np.max(np.diff(np.r_[ang, ang[0] + 2 * np.pi])) > np.pi * 0.95:
            continue
        holes.append([(float(c[0] + r * np.cos(a)), float(c[1] + r * np.sin(a))) for a in ang])
        centers.append((c, r))
    return Map(
        "obstacles", [(0.0, 0.0), (size, 0.0), (size, size), (0.0, size)], holes, f"{size:.0f} m square field of {n} random convex obstacles (seed {seed})"
    )


def bent_corridor() -> Map:
    """A 3 m wide corridor with five bends (a zig-zag), about 120 m long."""
    w = 3.0
    pts = [(0.0, 0.0), (30.0, 0.0), (30.0, 25.0), (60.0, 25.0), (60.0, 5.0), (90.0, 5.0), (90.0, 30.0)]
    left, right = [], []
    # offset the centre line by ±w/2 (axis-aligned legs, so corners are exact)
    for i, p in enumerate(pts):
        d_in = np.subtract(p, pts[i - 1]) if i > 0 else np.subtract(pts[1], p)
        d_out = np.subtract(pts[i + 1], p) if i + 1 < len(pts) else d_in
        n_in = np.array([-d_in[1], d_in[0]]) / np.linalg.norm(d_in)
        n_out = np.array([-d_out[1], d_out[0]]) / np.linalg.norm(d_out)
        n = n_in + n_out
        n = n / max(np.dot(n, n_in), 1e-9)
        left.append(tuple(np.add(p, n * w / 2)))
        right.append(tuple(np.subtract(p, n * w / 2)))
    outer = right + left[::-1]
    return Map("corridor", [(float(x), float(y)) for x, y in outer], [], "3 m wide corridor with five right-angle bends")
