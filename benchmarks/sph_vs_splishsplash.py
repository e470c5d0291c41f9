#!/usr/bin/env python3
"""floodcrowd's WCSPH and DFSPH against pySPlisHSPlasH's on the same dam break.

The scenes are the anchor's (``../shared/anchors/sph/``): a 1 x 2 x 1 m block of
water in a 4 x 3 x 1 m closed box, particle radius r = 0.0202 m (24,288 fluid
particles) and 0.013 m (99,900), spacing 2r, support radius 4r, fixed
dt = 0.0005 s, linear EOS with k = 400 m²/s² (SPlisHSPlasH: stiffness 4e5,
exponent 1), 1000 steps, 2 threads each, Akinci boundary particles on both
sides. floodcrowd places its particles on the same lattice (first layer 1.5 d
from the walls, centred across the depth); its frame is z-up where the
anchor's is y-up. Only stepping is timed (after one warm-up step) on both.

Usage:
    .venv/bin/python benchmarks/sph_vs_splishsplash.py               # both sizes
    .venv/bin/python benchmarks/sph_vs_splishsplash.py --sizes 25k --steps 300
    ... --anchor-python /path/to/python-with-pysplishsplash  (else a venv is made
        in benchmarks/.venv-anchor with pysplishsplash==2.19.0 from PyPI)

Prints one row per engine and size and the ratio of particle-steps/s.

DFSPH (issue 12): the anchor's ``dambreak_dfsph_cfl_*`` scenes, both engines
from rest to t = 0.5 s with CFL-limited steps (SPlisHSPlasH: cflMethod 1,
cflFactor 1, dt in [1e-4, 5e-3] s, i.e. dt = 0.4 · 2r / max|v|; floodcrowd:
``cfl = 0.2`` on h = 4r, the same step, max_dt 5e-3 s), the same solver
tolerances (mean density error 0.01 %, divergence 0.1 %), the same lattice.
It prints simulated seconds per wall second of both, their ratio and the
front positions at the end. ``--json PATH`` writes, per size, ``wcsph_ratio``
(particle-steps/s, ours over theirs) and ``dfsph_sim_per_wall_ratio``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ANCHOR_DIR = ROOT.parent / "shared" / "anchors" / "sph"
SIZES = {"25k": (0.0202, (23, 48, 22)), "100k": (0.013, (37, 75, 36))}


def _front(pos) -> float | None:
    low = pos[:, 2] < 0.15
    return float(sorted(pos[low][:, 0])[int(0.995 * low.sum())]) if low.any() else None


def _world(size: str, threads: int, water: dict):
    import floodcrowd

    r, (nx, nh, nd) = SIZES[size]
    d = 2 * r
    # columns at min + (i + 1/2) d (the first 1.5 d from the back wall, as the
    # anchor's); in z the block rests on the floor and holds round(H / d) layers
    block = {
        "min": [-2.0 + d, -(nd / 2) * d, 0.0],
        "max": [-2.0 + d + (nx + 0.5) * d, -(nd / 2) * d + (nd + 0.5) * d, nh * d],
    }
    cfg = {
        "domain": {"bounds": {"min": [-2.0, -0.5, 0.0], "max": [2.0, 0.5, 3.0]}, "closed": ["x-", "x+", "y-", "y+", "z-", "z+"]},
        "water": {"spacing": d, "support_factor": 2.0, **water},
        "blocks": [block],
        "threads": threads,
    }
    t0 = time.perf_counter()
    w = floodcrowd.World(json.dumps(cfg))
    load = time.perf_counter() - t0
    n = w.num_particles
    assert n == nx * nh * nd, f"lattice has {n} particles, expected {nx * nh * nd}"
    return w, load


def ours_dfsph(size: str, until: float, threads: int) -> dict:
    w, load = _world(
        size,
        threads,
        {
            "solver": "dfsph",
            "density_tolerance": 1e-4,
            "divergence_tolerance": 1e-3,
            "viscosity": 10.0,
            "time_step": "adaptive",
            "cfl": 0.2,
            "max_dt": 0.005,
            "min_dt": 1e-4,
        },
    )
    w.step()  # warm-up, as the anchor's first step
    t_start, s0 = w.time, w.step_count
    t0 = time.perf_counter()
    w.advance_to(until)
    wall = time.perf_counter() - t0
    st = w.solver_stats()
    steps = w.step_count - s0
    return {
        "engine": "floodcrowd DFSPH",
        "size": size,
        "fluid": w.num_particles,
        "boundary": w.num_boundary,
        "steps": steps,
        "wall_s": wall,
        "load_s": load,
        "sim_s": w.time - t_start,
        "sim_per_wall": (w.time - t_start) / wall,
        "dt_mean": (w.time - t_start) / steps,
        "front_x": _front(w.positions()),
        "pressure_iters_mean": st["density_iterations_total"] / st["solves"],
        "divergence_iters_mean": st["divergence_iterations_total"] / st["solves"],
        "stages_s": w.timers(),
    }


def ours(size: str, steps: int, threads: int) -> dict:
    w, load = _world(size, threads, {"stiffness": 400.0, "time_step": 0.0005})
    n = w.num_particles
    w.step()  # warm-up, as the anchor's first step
    t0 = time.perf_counter()
    w.advance_to(1e9, steps)
    wall = time.perf_counter() - t0
    pos = w.positions()
    return {
        "engine": "floodcrowd",
        "size": size,
        "fluid": n,
        "boundary": w.num_boundary,
        "steps": steps,
        "wall_s": wall,
        "load_s": load,
        "steps_per_s": steps / wall,
        "particle_steps_per_s": n * steps / wall,
        "front_x": _front(pos),
        "stages_s": w.timers(),
    }


def anchor_python(explicit: str | None) -> str:
    if explicit:
        return str(Path(explicit).absolute())
    venv = ROOT / "benchmarks" / ".venv-anchor"
    py = venv / "bin" / "python"
    if not py.exists():
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        subprocess.run([str(py), "-m", "pip", "install", "--quiet", "pysplishsplash==2.19.0", "numpy"], check=True)
    return str(py)


def _run_anchor(py: str, scene: str, args: list[str], threads: int) -> dict:
    """One pySPlisHSPlasH run through the anchor's bench_sph.py; its RESULT line."""
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    res = subprocess.run([py, "bench_sph.py", str(ANCHOR_DIR / "scenes" / scene), *args], cwd=ANCHOR_DIR, env=env, capture_output=True, text=True)
    line = next((x for x in res.stdout.splitlines() if x.startswith("RESULT ")), None)
    if line is None:
        raise RuntimeError(f"pySPlisHSPlasH run failed:\n{res.stdout[-2000:]}\n{res.stderr[-2000:]}")
    return json.loads(line[len("RESULT ") :])


def anchor(py: str, size: str, steps: int, threads: int) -> dict:
    r = _run_anchor(py, f"dambreak_wcsph_{size}.json", ["--steps", str(steps)], threads)
    return {
        "engine": "pySPlisHSPlasH 2.19.0 WCSPH",
        "size": size,
        "fluid": r["n_fluid"],
        "boundary": r["n_boundary"],
        "steps": r["steps"],
        "wall_s": r["stepping_wall_s"],
        "steps_per_s": r["steps_per_s"],
        "particle_steps_per_s": r["particle_steps_per_s"],
        "front_x": r["front_x"],
    }


def anchor_dfsph(py: str, size: str, until: float, threads: int) -> dict:
    r = _run_anchor(py, f"dambreak_dfsph_cfl_{size}.json", ["--until", str(until)], threads)
    return {
        "engine": "pySPlisHSPlasH 2.19.0 DFSPH",
        "size": size,
        "fluid": r["n_fluid"],
        "boundary": r["n_boundary"],
        "steps": r["steps"],
        "wall_s": r["stepping_wall_s"],
        "sim_s": r["sim_time_end"] - r["sim_time_start"],
        "sim_per_wall": r["sim_seconds_per_wall_second"],
        "dt_mean": r["dt_mean"],
        "front_x": r["front_x"],
        "pressure_iters_mean": r["pressure_iters_mean"],
        "divergence_iters_mean": r["divergence_iters_mean"],
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="25k,100k")
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--anchor-python", default=None)
    ap.add_argument("--skip-anchor", action="store_true")
    ap.add_argument("--until", type=float, default=0.5, help="DFSPH: simulated time of both runs [s]")
    ap.add_argument("--only", choices=["wcsph", "dfsph"], default=None, help="run one comparison only")
    ap.add_argument("--json", default=None, help="also write the rows to this file")
    args = ap.parse_args()
    rows = []
    py = None if args.skip_anchor else anchor_python(args.anchor_python)
    drows = []
    figures = {}
    for size in args.sizes.split(","):
        fig = figures.setdefault(size, {})
        # (comparison, our run, the anchor's, the figure compared, its JSON key, rows)
        runs = [
            (
                "wcsph",
                lambda: ours(size, args.steps, args.threads),
                lambda: anchor(py, size, args.steps, args.threads),
                "particle_steps_per_s",
                "wcsph_ratio",
                rows,
            ),
            (
                "dfsph",
                lambda: ours_dfsph(size, args.until, args.threads),
                lambda: anchor_dfsph(py, size, args.until, args.threads),
                "sim_per_wall",
                "dfsph_sim_per_wall_ratio",
                drows,
            ),
        ]
        for name, run_ours, run_anchor, metric, key, out in runs:
            if args.only not in (None, name):
                continue
            o = run_ours()
            out.append(o)
            if py:
                a = run_anchor()
                out.append(a)
                o["ratio"] = fig[key] = o[metric] / a[metric]
                if name == "dfsph":
                    fig["dfsph_front_diff"] = o["front_x"] / a["front_x"] - 1 if a["front_x"] and o["front_x"] else None
    print(f"\nWCSPH dam break, {args.steps} steps, dt 0.0005 s, {args.threads} threads ({time.strftime('%Y-%m-%d')}, {os.uname().nodename})")
    print("| engine | size | fluid particles | boundary particles | steps/s | particle-steps/s | ratio ours/anchor | front x at end [m] |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        ratio = f"{r['ratio']:.2f}" if "ratio" in r else ""
        fx = f"{r['front_x']:.2f}" if r.get("front_x") is not None else ""
        print(
            f"| {r['engine']} | {r['size']} | {r['fluid']:,} | {r['boundary']:,} | {r['steps_per_s']:.2f} | {r['particle_steps_per_s']:.3g} | {ratio} | {fx} |"
        )
    if drows:
        print(f"\nDFSPH dam break to t = {args.until} s, CFL steps, tolerances 0.01 % / 0.1 %, {args.threads} threads")
        print(
            "| engine | size | fluid particles | steps | mean dt [ms] | iterations density / divergence "
            "| simulated s per wall s | ratio ours/anchor | front x at end [m] |"
        )
        print("|---|---|---|---|---|---|---|---|---|")
        for r in drows:
            ratio = f"{r['ratio']:.2f}" if "ratio" in r else ""
            fx = f"{r['front_x']:.3f}" if r.get("front_x") is not None else ""
            print(
                f"| {r['engine']} | {r['size']} | {r['fluid']:,} | {r['steps']} | {1000 * r['dt_mean']:.2f} | "
                f"{r['pressure_iters_mean']:.1f} / {r['divergence_iters_mean']:.1f} | {r['sim_per_wall']:.4f} | {ratio} | {fx} |"
            )
    for r in rows + drows:
        if "stages_s" in r:
            tot = sum(r["stages_s"].values())
            print(f"{r['engine']} {r['size']} stage shares: " + ", ".join(f"{k} {v / tot:.0%}" for k, v in r["stages_s"].items()))
    if args.json:
        Path(args.json).write_text(json.dumps({**figures, "rows": rows + drows}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
