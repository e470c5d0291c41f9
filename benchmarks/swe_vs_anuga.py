#!/usr/bin/env python3
"""floodcrowd's shallow-water backend against ANUGA on the same town dam break.

Scene (the anchor's, ``../shared/anchors/swe/anuga_town.py``): a 1 km × 1 km
floodplain sloping gently to the east (z = 0.001 (1000 − x) m), a 2 m deep
reservoir on its west quarter (x < 250 m) released at t = 0, 20 square 30 m
buildings (seeded, the anchor's generator), Manning n = 0.03, walls all round,
600 s simulated. ANUGA 4.1.0 (``pip install anuga==4.1.0`` into
``benchmarks/.venv-anuga`` on first use; sequential, its default flow
algorithm) on ``rectangular_cross_domain`` meshes of about 20k and 80k
triangles; floodcrowd on square grids with the same number of cells
(140² = 19,600 and 282² = 79,524), buildings as blocked cells (ANUGA: 5 m
high ground, which the 2 m flood never overtops), second order, 2 threads.
Both in the same run; figures: cell (triangle) updates per second, simulated
seconds per wall second, and the depth at five gauges at the end.

Each engine runs ``--repeat`` times (default 3), alternating, and the fastest
run of each counts (as ``timeit`` does): the VM's speed varies by up to 2x
between minutes, and the best of a few runs is the least disturbed one.

Usage: .venv/bin/python benchmarks/swe_vs_anuga.py [--duration 600] [--repeat 3] [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
VENV = ROOT / "benchmarks" / ".venv-anuga"
L = 1000.0
GAUGES = [(300.0, 500.0), (450.0, 250.0), (600.0, 750.0), (800.0, 400.0), (950.0, 900.0)]
SIZES = {"20k": (100.0, 140), "80k": (25.0, 282)}  # ANUGA max triangle area [m²], our cells per side

ANUGA_SCRIPT = r"""
import sys, time, json
import numpy as np
import anuga
area, duration = float(sys.argv[1]), float(sys.argv[2])
gauges = json.loads(sys.argv[3])
L = 1000.0
m = int(L / np.sqrt(2 * area))
domain = anuga.rectangular_cross_domain(m, m, len1=L, len2=L)
rng = np.random.default_rng(1)
blds = [(rng.uniform(350, 950), rng.uniform(50, 950)) for _ in range(20)]
def elevation(x, y):
    z = 0.001 * (L - x)
    for bx, by in blds:
        z = np.where((abs(x - bx) < 15) & (abs(y - by) < 15), 5.0, z)
    return z
domain.set_quantity('elevation', elevation)
domain.set_quantity('friction', 0.03)
domain.set_quantity('stage', lambda x, y: np.where(x < 250, 2.0 + 0.001 * (L - x), elevation(x, y)))
Br = anuga.Reflective_boundary(domain)
domain.set_boundary({'left': Br, 'right': Br, 'top': Br, 'bottom': Br})
domain.set_name('anuga_town_bench'); domain.set_datadir('/tmp')
domain.store = False
steps = 0
t0 = time.time()
for t in domain.evolve(yieldstep=10.0, finaltime=duration):
    steps += domain.number_of_steps
wall = time.time() - t0
stage = domain.get_quantity('stage').get_values(interpolation_points=gauges)
elev = domain.get_quantity('elevation').get_values(interpolation_points=gauges)
print(json.dumps({"triangles": len(domain), "steps": steps, "wall_s": wall, "depths": [float(max(s - e, 0.0)) for s, e in zip(stage, elev)]}))
"""


def ensure_anuga() -> Path:
    py = VENV / "bin" / "python"
    if not py.exists():
        subprocess.run([sys.executable, "-m", "venv", str(VENV)], check=True)
    if subprocess.run([str(py), "-c", "import anuga"], capture_output=True).returncode != 0:
        subprocess.run([str(py), "-m", "pip", "install", "--quiet", "anuga==4.1.0"], check=True)
    return py


def run_anuga(py: Path, area: float, duration: float) -> dict:
    out = subprocess.run([str(py), "-c", ANUGA_SCRIPT, str(area), str(duration), json.dumps(GAUGES)], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def buildings() -> list[tuple[float, float]]:
    rng = np.random.default_rng(1)
    return [(rng.uniform(350, 950), rng.uniform(50, 950)) for _ in range(20)]


def run_ours(n: int, duration: float, threads: int) -> dict:
    from floodcrowd._floodcrowd import ShallowWater

    dx = L / n
    xc = (np.arange(n) + 0.5) * dx
    x, y = np.meshgrid(xc, xc)
    bed = 0.001 * (L - x)
    blocked = np.zeros_like(bed, dtype=bool)
    for bx, by in buildings():
        blocked |= (abs(x - bx) < 15) & (abs(y - by) < 15)
    w = ShallowWater(bed, dx, (0.0, 0.0), json.dumps({"manning": 0.03}))
    w.set_blocked(blocked)
    h = np.where(x < 250.0, 2.0, 0.0)
    h[blocked] = 0.0
    w.set_state(h)
    t0 = time.perf_counter()
    w.advance_to(duration)
    wall = time.perf_counter() - t0
    depths = w.sample(np.array(GAUGES))[:, 0]
    return {"cells": n * n, "steps": w.steps, "wall_s": wall, "depths": depths.tolist(), "volume_m3": w.volume}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=600.0, help="simulated time [s]")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--sizes", default="20k,80k")
    ap.add_argument("--repeat", type=int, default=3, help="runs of each engine, alternating; the fastest counts")
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    os.environ.setdefault("RAYON_NUM_THREADS", str(args.threads))
    py = ensure_anuga()
    fig: dict = {
        "duration_s": args.duration,
        "gauges_m": GAUGES,
        "date": time.strftime("%Y-%m-%d"),
        "machine": f"{os.uname().nodename}, {os.cpu_count()} cores",
        "repeat": args.repeat,
    }
    rows = []
    worst = 0.0
    for key in args.sizes.split(","):
        area, n = SIZES[key]
        runs_a, runs_o = [], []
        for _ in range(max(args.repeat, 1)):
            runs_a.append(run_anuga(py, area, args.duration))
            runs_o.append(run_ours(n, args.duration, args.threads))
        a = min(runs_a, key=lambda r: r["wall_s"])
        o = min(runs_o, key=lambda r: r["wall_s"])
        a["wall_s_all"] = [r["wall_s"] for r in runs_a]
        o["wall_s_all"] = [r["wall_s"] for r in runs_o]
        a_rate = a["triangles"] * a["steps"] / a["wall_s"]
        o_rate = o["cells"] * o["steps"] / o["wall_s"]
        # depth difference at the gauges, relative to ANUGA's depth there (gauges ANUGA keeps wet)
        diffs = [abs(od - ad) / ad for od, ad in zip(o["depths"], a["depths"]) if ad > 0.05]
        worst = max([worst, *diffs])
        fig[f"ratio_cell_updates_{key}"] = o_rate / a_rate
        fig[f"anuga_{key}"] = {**a, "updates_per_s": a_rate, "sim_per_wall": args.duration / a["wall_s"]}
        fig[f"ours_{key}"] = {**o, "updates_per_s": o_rate, "sim_per_wall": args.duration / o["wall_s"]}
        rows.append((key, a, o, a_rate, o_rate, max(diffs) if diffs else float("nan")))
    fig["gauge_depth_diff_max"] = worst
    print(f"\nTown dam break, 1 km x 1 km, {args.duration:.0f} s simulated ({fig['date']}, {fig['machine']})")
    print("| size | engine | cells | steps | wall [s] | updates/s | simulated s per wall s | ratio (updates/s) | gauge depths [m] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for key, a, o, ar, orate, d in rows:
        gd = lambda v: ", ".join(f"{x:.3f}" for x in v)  # noqa: E731
        head = f"| {key} | ANUGA 4.1.0 (1 process) | {a['triangles']:,} | {a['steps']:,} | {a['wall_s']:.1f} | {ar:.2e} |"
        print(f"{head} {args.duration / a['wall_s']:.1f} | 1.00 | {gd(a['depths'])} |")
        print(
            f"| {key} | floodcrowd swe ({args.threads} threads) | {o['cells']:,} | {o['steps']:,} | {o['wall_s']:.1f} | {orate:.2e} | "
            f"{args.duration / o['wall_s']:.1f} | {orate / ar:.2f} | {gd(o['depths'])} (largest difference {100 * d:.1f} %) |"
        )
    for key, a, o, *_ in rows:
        walls = lambda r: ", ".join(f"{w:.1f}" for w in r["wall_s_all"])  # noqa: E731
        print(f"{key}: wall of each run [s]: ANUGA {walls(a)}; floodcrowd {walls(o)} (the fastest of each counts)")
    if args.json:
        Path(args.json).write_text(json.dumps(fig, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
