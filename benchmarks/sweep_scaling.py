#!/usr/bin/env python3
"""Sweep scaling on Dask (issue 7): the same sweep with 1 and with 2 workers,
the speed-up, and the overhead per member against plain runs.

The sweep: ``--members`` replicates (seeds) of one scenario, each member on
one thread (the sweep's default), so every member does the same work:
by default the dam break (scenarios/dam_break.toml, 4,446 particles) run to
``--duration`` 0.6 s, about 11 s a member on one core of the 2-vCPU VM.

1. Plain: each member run in this process, one after the other, exactly as
   ``floodcrowd run --threads 1`` runs it (Simulation + run directory); the
   sum of their wall times is the work.
2. The machine's own ceiling, no Dask: the members split over two OS
   processes started at once (plain runs); work / this wall is the best
   speed-up any scheduler could get from these cores.
3. Sweep on a LocalCluster of 1 worker, then of 2 workers (one thread each),
   into fresh study directories. The cluster's start-up is timed apart from
   the sweep itself.
4. The plain runs again (the VM's speed drifts: both plain figures are shown).
Printed: each wall time, the speed-up (1 worker / 2 workers; goal >= 1.8x on 2
cores for members of 10 s or more), the ceiling of step 2 and the overhead
per member ((1-worker sweep − plain) / members).

Usage: .venv/bin/python benchmarks/sweep_scaling.py [--members 4] [--scenario dam_break] [--duration 0.6] [--set KEY=VALUE ...]
"""

from __future__ import annotations

import argparse
import json
import logging
import subprocess
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--members", type=int, default=4)
    ap.add_argument("--scenario", default="dam_break")
    ap.add_argument("--duration", type=float, default=0.6, help="simulated seconds per member")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = ap.parse_args()

    from distributed import Client, LocalCluster

    from floodcrowd.runs import run_to_dir
    from floodcrowd.scenario import load_scenario
    from floodcrowd.simulation import Simulation
    from floodcrowd.sweeps import _scenario_path, load_sweep, members, sweep

    spec_dict = {"sweep": {"scenario": args.scenario, "replicates": args.members, "set": list(args.set) + [f"run.duration={args.duration}"]}}
    spec, _ = load_sweep(spec_dict)
    scen = _scenario_path(spec, None)
    ms = members(spec)
    print(f"sweep: {len(ms)} members of {scen.name} ({args.duration} s simulated each), one thread per member; "
          f"{os.cpu_count()} cores, {platform.processor() or platform.machine()}, Python {platform.python_version()}", flush=True)

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        def plain_runs(tag):
            walls = []
            for m in ms:
                t0 = time.perf_counter()
                sim = Simulation(load_scenario(scen, overrides=m.overrides), 1)
                run_to_dir(sim, tmp / tag / m.name, progress=False)
                walls.append(time.perf_counter() - t0)
                print(f"  plain member {m.index} ({tag}): {walls[-1]:.2f} s", flush=True)
            return sum(walls)

        # 1. plain runs, one after the other
        work = plain_runs("plain")
        # 2. the machine's ceiling: the members over two OS processes at once, no Dask
        code = ("import json, sys; from floodcrowd.sweeps import run_member; a = json.loads(sys.argv[1]); "
                "[run_member(m, a['text'], a['source'], a['out'], 1) for m in a['members']]")
        t0 = time.perf_counter()
        procs = [subprocess.Popen([sys.executable, "-c", code, json.dumps({"text": scen.read_text(), "source": str(scen), "out": str(tmp / "two"),
                                                                        "members": [m.model_dump() for m in ms[k::2]]})]) for k in (0, 1)]
        if any(p.wait() for p in procs):
            print("a plain process failed", file=sys.stderr)
            return 1
        ceiling = time.perf_counter() - t0
        print(f"  two plain processes at once: {ceiling:.2f} s", flush=True)
        # 3. the sweep on 1 and 2 workers
        walls, starts = {}, {}
        for n in (1, 2):
            t0 = time.perf_counter()
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.ERROR)
            client = Client(cluster)
            client.wait_for_workers(n)
            starts[n] = time.perf_counter() - t0
            t0 = time.perf_counter()
            df = sweep(spec_dict, tmp / f"study{n}", client=client, progress=False)
            walls[n] = time.perf_counter() - t0
            client.close()
            cluster.close()
            bad = df[df["status"] != "complete"]
            if len(bad):
                print(bad[["member", "status", "error"]].to_string(), file=sys.stderr)
                return 1
            print(f"  sweep on {n} worker(s): {walls[n]:.2f} s (cluster start-up {starts[n]:.2f} s apart); "
                  f"member walls inside the workers {df['wall_s'].sum():.2f} s", flush=True)
        # 4. plain again
        work2 = plain_runs("plain2")

    mean = work / len(ms)
    print()
    print("| run | wall [s] | per member [s] |")
    print("|---|---|---|")
    print(f"| plain runs, one after the other (before / after) | {work:.2f} / {work2:.2f} | {mean:.2f} / {work2 / len(ms):.2f} |")
    print(f"| the same members in two plain processes at once (no Dask) | {ceiling:.2f} | |")
    for n in (1, 2):
        print(f"| sweep, LocalCluster of {n} worker(s) | {walls[n]:.2f} (+{starts[n]:.2f} start-up) | {walls[n] / len(ms):.2f} |")
    print()
    plain = 0.5 * (work + work2)
    print(f"speed-up 2 workers vs 1: {walls[1] / walls[2]:.2f}x (goal >= 1.8x for members of 10 s or more; members here {plain / len(ms):.1f} s)")
    print(f"the machine's ceiling (plain / two processes at once): {plain / ceiling:.2f}x; 2-worker sweep vs plain: {plain / walls[2]:.2f}x")
    print(f"overhead per member (1-worker sweep - mean plain) / members: {(walls[1] - plain) / len(ms):+.3f} s ({100 * (walls[1] - plain) / plain:+.1f}%)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
