#!/usr/bin/env python3
"""Sweep scaling on Dask (issue 7): the same sweep with 1 and with 2 workers,
the speed-up, and the overhead per member against plain runs.

The sweep: ``--members`` replicates (seeds) of one scenario, each member on
one thread (the sweep's default), so every member does the same work:
by default the dam break (scenarios/dam_break.toml, 4,446 particles) run to
``--duration`` 1.2 s, about 10-15 s a member on one core of the 2-vCPU VM.

1. Plain: each member run in this process, one after the other, exactly as
   ``floodcrowd run --threads 1`` runs it (Simulation + run directory); the
   sum of their wall times is the work.
2. Sweep on a LocalCluster of 1 worker, then of 2 workers (one thread each),
   into fresh study directories. The cluster's start-up is timed apart from
   the sweep itself.
Printed: each wall time, the speed-up (1 worker / 2 workers; goal >= 1.8x on 2
cores for members of 10 s or more) and the overhead per member
((1-worker sweep − plain) / members).

Usage: .venv/bin/python benchmarks/sweep_scaling.py [--members 4] [--scenario dam_break] [--duration 1.2] [--set KEY=VALUE ...]
"""

from __future__ import annotations

import argparse
import logging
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
    ap.add_argument("--duration", type=float, default=1.2, help="simulated seconds per member")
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
        # 1. plain runs, one after the other
        plain = []
        for m in ms:
            t0 = time.perf_counter()
            sim = Simulation(load_scenario(scen, overrides=m.overrides), 1)
            run_to_dir(sim, tmp / "plain" / m.name, progress=False)
            plain.append(time.perf_counter() - t0)
            print(f"  plain member {m.index}: {plain[-1]:.2f} s", flush=True)
        work = sum(plain)
        # 2. the sweep on 1 and 2 workers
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
            print(f"  sweep on {n} worker(s): {walls[n]:.2f} s (cluster start-up {starts[n]:.2f} s apart)", flush=True)

    mean = work / len(ms)
    print()
    print("| run | wall [s] | per member [s] |")
    print("|---|---|---|")
    print(f"| plain runs, one after the other | {work:.2f} | {mean:.2f} |")
    for n in (1, 2):
        print(f"| sweep, LocalCluster of {n} worker(s) | {walls[n]:.2f} (+{starts[n]:.2f} start-up) | {walls[n] / len(ms):.2f} |")
    print()
    print(f"speed-up 2 workers vs 1: {walls[1] / walls[2]:.2f}x (goal >= 1.8x for members of 10 s or more; members here {mean:.1f} s)")
    print(f"overhead per member (1-worker sweep - plain) / members: {(walls[1] - work) / len(ms):+.3f} s ({100 * (walls[1] - work) / work:+.1f}%)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
