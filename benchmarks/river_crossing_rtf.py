#!/usr/bin/env python3
"""Real-time factor of the river crossing with 100 people (issue 12).

Runs ``scenarios/river_crossing.toml`` with ``agents[0].count = 100`` at the
default resolution (d = 0.1 m, 5 layers in the 0.5 m river), at the demo's
(0.125 m) and at the preview's (0.2 m), each after its 2 s spin-up, and reports
per resolution: water particles, simulated seconds per wall second of the run
after the spin-up (the clock the goals are stated in: issue 34 asks ≥ 0.5 at the default,
≥ 2.0 at preview on 2 cores), steps, mean step, mean DFSPH iterations and the
water-quality audit. No output is written (the recorder's cost is not the
solver's); ``--repeat`` runs each resolution several times and keeps the
fastest (the 2-vCPU VM's speed varies by up to 2× between minutes).

There is no anchor for the coupled run (no established tool couples SPH water
with pedestrians); the solver alone is compared with pySPlisHSPlasH in
``sph_vs_splishsplash.py``.

The JSON (``--json``) has ``rtf_default``, ``rtf_demo``, ``rtf_preview`` and the
per-stage wall times of each (``stages_*``, the world's stage names), beside
the full rows.

Usage: .venv/bin/python benchmarks/river_crossing_rtf.py [--json PATH] [--repeat 1]
"""

from __future__ import annotations

import argparse
import json
import time

RESOLUTIONS = (("default", 0.1, 4.0), ("demo", 0.125, 8.0), ("preview", 0.2, 8.0))
"""(name, spacing [m], simulated seconds after the spin-up)."""


def run_one(spacing: float, duration: float, agents: int, threads: int, seed: int) -> dict:
    from floodcrowd.quality import Audit, bounds
    from floodcrowd.scenario import load_scenario, scenario_path
    from floodcrowd.simulation import Simulation

    over = [f"water.spacing={spacing}", f"run.duration={duration}", f"agents[0].count={agents}", f"run.seed={seed}"]
    sc = load_scenario(scenario_path("river_crossing"), overrides=over)
    sim = Simulation(sc, threads)
    t0 = time.perf_counter()
    sim.spin_up()
    spin_wall = time.perf_counter() - t0
    audit = Audit(bounds(sc, sim.config))
    steps0, its0, stages0 = sim.step_count, sim.world.solver_stats(), sim.timers()
    t0 = time.perf_counter()
    sim.run(progress=False, on_frame=lambda s, k: audit.frame(s.world), output_rate=10.0)
    wall = time.perf_counter() - t0
    its = sim.world.solver_stats()
    stages = {k: v - stages0.get(k, 0.0) for k, v in sim.timers().items() if isinstance(v, float)}
    steps = sim.step_count - steps0
    solves = max(its["solves"] - its0["solves"], 1)
    return {
        "spacing_m": spacing,
        "particles": sim.world.num_particles,
        "agents": agents,
        "simulated_s": duration,
        "wall_s": wall,
        "realtime_factor": duration / wall,
        "steps": steps,
        "mean_dt_ms": 1e3 * duration / max(steps, 1),
        "density_iterations": (its["density_iterations_total"] - its0["density_iterations_total"]) / solves,
        "divergence_iterations": (its["divergence_iterations_total"] - its0["divergence_iterations_total"]) / solves,
        "spin_up_wall_s": spin_wall,
        "stage_wall_s": stages,
        "water_quality": audit.summary(),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--agents", type=int, default=100)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=1, help="runs per resolution; the fastest counts")
    ap.add_argument("--only", default=None, help="comma-separated resolution names (default, demo, preview)")
    ap.add_argument("--json", default=None, help="also write the rows to this file")
    args = ap.parse_args()
    only = set(args.only.split(",")) if args.only else None
    rows = []
    for name, d, dur in RESOLUTIONS:
        if only and name not in only:
            continue
        runs = [run_one(d, dur, args.agents, args.threads, args.seed) for _ in range(args.repeat)]
        best = min(runs, key=lambda r: r["wall_s"])
        best["resolution"] = name
        best["wall_s_all"] = [r["wall_s"] for r in runs]
        rows.append(best)
        q = best["water_quality"]
        print(
            f"{name:8s} d = {d:.3f} m: {best['particles']:,} particles, {args.agents} agents, {dur:g} s in "
            f"{best['wall_s']:.1f} s wall -> real-time factor {best['realtime_factor']:.3f}; {best['steps']} steps "
            f"({best['mean_dt_ms']:.1f} ms), iterations density {best['density_iterations']:.1f} / divergence "
            f"{best['divergence_iterations']:.1f}; spin-up {best['spin_up_wall_s']:.1f} s; fastest particle "
            f"{q['max_speed']:.1f} m/s (bound {q['speed_bound']:.1f}), worst frame {100 * q['share_above_surface']:.2f} % above "
            f"the surface, {100 * q['share_faster_than_bound']:.2f} % faster",
            flush=True,
        )
    if args.json:
        # the keys (34): the real-time factor per resolution, and its stage times
        keys = {f"rtf_{r['resolution']}": r["realtime_factor"] for r in rows}
        keys.update({f"stages_{r['resolution']}": r["stage_wall_s"] for r in rows})
        with open(args.json, "w") as f:
            json.dump({**keys, "rows": rows}, f, indent=1)


if __name__ == "__main__":
    main()
