"""`floodcrowd paths compare`: the paper's Fig. 2 (the three path methods on one
map) and a table of path metrics over random start/goal pairs on the maps in
``scenarios/maps``."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from floodcrowd.maps import MAP_DIR, load_map
from floodcrowd.nav import METHODS, NavMesh

METRICS = ("length", "total_rotation", "turns", "max_turn", "min_clearance")


def random_pairs(mesh: NavMesh, n: int, seed: int, min_distance: float = 0.0):
    """``n`` start/goal pairs uniform over the walkable area [m]."""
    rng = np.random.default_rng(seed)
    v = mesh.vertices
    lo, hi = v.min(axis=0), v.max(axis=0)
    out = []
    while len(out) < 2 * n:
        p = rng.uniform(lo, hi, size=(4 * n, 2))
        out.extend(p[mesh.locate(p) >= 0])
    pts = np.array(out[: 2 * n])
    s, g = pts[0::2], pts[1::2]
    if min_distance > 0:
        keep = np.linalg.norm(s - g, axis=1) >= min_distance
        s, g = s[keep], g[keep]
    return s, g


def compare(maps=None, pairs: int = 1000, radius: float = 0.25, seed: int = 0, merge: bool = True, erode: bool = True) -> list[dict]:
    """Per map and method: mean and median of each metric over ``pairs`` queries.
    ``erode`` (default): on the mesh eroded by ``radius`` (the exact corridors
    agents plan on, clearance by construction); else on the area's own mesh
    with portals shrunk by ``radius`` (the paper's set-up; ``merge=False``: its
    bare triangles). The pairs lie on the eroded area either way, and the
    smallest clearance is measured to the map's own walls."""
    names = maps or sorted(p.stem for p in MAP_DIR.glob("*.toml"))
    rows = []
    for k, name in enumerate(names):
        m = load_map(name)
        mesh = m.navmesh(merge, radius if erode else 0.0)
        s, g = random_pairs(m.navmesh(True, radius), pairs, seed + k)
        for method in METHODS:
            paths = mesh.find_paths(s, g, method=method, radius=radius)
            vals = {mt: np.array([getattr(p, mt) for p in paths], dtype=float) for mt in METRICS}
            row = {"map": name, "method": method, "pairs": len(paths)}
            for mt in METRICS:
                row[f"{mt}_mean"] = float(vals[mt].mean())
                row[f"{mt}_median"] = float(np.median(vals[mt]))
            row["min_clearance_min"] = float(vals["min_clearance"].min())
            row["below_radius_share"] = float(np.mean(vals["min_clearance"] < radius - 1e-3))
            # how often this method has the least rotation / length of the three on the same pair
            rows.append(row)
            row["_vals"] = vals
        # per-pair wins
        for m in ("total_rotation", "length"):
            stack = np.vstack([r["_vals"][m] for r in rows[-3:]])
            best = stack.min(axis=0)
            for i, r in enumerate(rows[-3:]):
                r[f"least_{m}_share"] = float(np.mean(stack[i] <= best + 1e-9))
    for r in rows:
        r.pop("_vals")
    return rows


def write_table(rows: list[dict], path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def format_table(rows: list[dict]) -> str:
    head = (
        "| map | method | pairs | length mean/median [m] | rotation mean/median [rad] | turns mean/median "
        "| max turn mean [rad] | min clearance mean / worst [m] | closer than r | least rotation | shortest |"
    )
    lines = [head, "|" + "---|" * 11]
    for r in rows:
        lines.append(
            f"| {r['map']} | {r['method']} | {r['pairs']} | {r['length_mean']:.2f} / {r['length_median']:.2f} | "
            f"{r['total_rotation_mean']:.3f} / {r['total_rotation_median']:.3f} | {r['turns_mean']:.2f} / {r['turns_median']:.0f} | "
            f"{r['max_turn_mean']:.3f} | {r['min_clearance_mean']:.3f} / {r['min_clearance_min']:.3f} | "
            f"{100 * r['below_radius_share']:.0f}% | {100 * r['least_total_rotation_share']:.0f}% | "
            f"{100 * r['least_length_share']:.0f}% |"
        )
    return "\n".join(lines)


def figure2(path: Path, map_name: str = "village", start=(1.5, 1.5), goal=(118.5, 118.5), radius: float = 0.25, merge: bool = True, erode: bool = True) -> Path:
    """The three methods on one map (the paper's Fig. 2), on the mesh eroded by
    ``radius`` (``erode``) or on the area's own mesh with shrunk portals."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection

    m = load_map(map_name)
    mesh = m.navmesh(merge, radius if erode else 0.0)
    fig, ax = plt.subplots(figsize=(7.5, 7.5))
    polys = [mesh.vertices[p] for p in mesh.polygons]
    ax.add_collection(PolyCollection(polys, facecolor="#f3f3f0", edgecolor="#cfcfc8", linewidth=0.4))
    ax.add_collection(PolyCollection([np.array(h) for h in m.holes], facecolor="#8a8a84", edgecolor="none"))
    colors = {"min_rotation": "tab:red", "midpoint": "tab:blue", "funnel": "tab:green"}
    for method in METHODS:
        p = mesh.find_path(start, goal, method=method, radius=radius)
        ax.plot(
            p.points[:, 0],
            p.points[:, 1],
            "-o",
            ms=2.5,
            lw=1.6,
            color=colors[method],
            label=f"{method}: {p.length:.1f} m, rotation {p.total_rotation:.2f} rad, {p.turns} turns",
        )
    ax.plot(*start, "ks")
    ax.plot(*goal, "k*", ms=12)
    ax.set_aspect("equal")
    ax.autoscale()
    ax.legend(loc="lower right", fontsize=8)
    how = "mesh eroded by the radius" if erode else "portals shrunk by the radius"
    ax.set_title(f"Path methods on '{map_name}' (radius {radius} m, {how})")
    from floodcrowd.report import save_figure

    return save_figure(fig, path, dpi=130)
