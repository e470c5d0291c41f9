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
2. Sweep on a LocalCluster of 1 worker, then of 2 workers (one thread each),
   into fresh study directories. The cluster's start-up is timed apart from
   the sweep itself.
3. The machine's own ceiling, no Dask: the members split over two OS
   processes started at once (plain runs); work / this wall is the best
   speed-up any scheduler could get from these cores at that moment.
4. The plain runs again.
The VM's speed drifts by ±25 % from minute to minute, so steps 1-4 make one
cycle, repeated ``--repeats`` times, and every ratio is formed within a cycle.
Printed per cycle: each wall time, the speed-up (1 worker / 2 workers; goal
>= 1.8x on 2 cores for members of 10 s or more), the ceiling of step 3 and the
overhead per member ((1-worker sweep − mean plain) / members); then the median
speed-up.

Usage: .venv/bin/python benchmarks/sweep_scaling.py [--members 4] [--scenario dam_break] [--duration 0.6] [--repeats 2] [--set KEY=VALUE ...]
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import platform
import subprocess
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
    ap.add_argument("--repeats", type=int, default=2, help="cycles of all measurements (the VM's speed drifts)")
    args = ap.parse_args()

    from distributed import Client, LocalCluster
    from floodcrowd.runs import run_to_dir
    from floodcrowd.scenario import load_scenario
    from floodcrowd.simulation import Simulation
    from floodcrowd.sweeps import base_scenario, load_sweep, members, sweep

    spec_dict = {"sweep": {"scenario": args.scenario, "replicates": args.members, "set": list(args.set) + [f"run.duration={args.duration}"]}}
    spec, _ = load_sweep(spec_dict)
    scen = base_scenario(spec, None)
    ms = members(spec)
    print(
        f"sweep: {len(ms)} members of {scen.name} ({args.duration} s simulated each), one thread per member; "
        f"{os.cpu_count()} cores, {platform.processor() or platform.machine()}, Python {platform.python_version()}",
        flush=True,
    )

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)

        def plain_runs(tag):
            walls = []
            for m in ms:
                t0 = time.perf_counter()
                sim = Simulation(load_scenario(scen, overrides=m.overrides), 1)
                run_to_dir(sim, tmp / tag / m.name, progress=False)
                walls.append(time.perf_counter() - t0)
            print(f"  plain, one after the other ({tag}): {sum(walls):.2f} s ({', '.join(f'{w:.1f}' for w in walls)})", flush=True)
            return sum(walls)

        def two_processes(tag):
            # the machine's ceiling: the members over two OS processes at once, no Dask
            code = (
                "import json, sys; from floodcrowd.sweeps import run_member; a = json.loads(sys.argv[1]); "
                "[run_member(m, a['text'], a['source'], a['out'], 1) for m in a['members']]"
            )
            t0 = time.perf_counter()
            arg = lambda k: json.dumps({"text": scen.read_text(), "source": str(scen), "out": str(tmp / tag), "members": [m.model_dump() for m in ms[k::2]]})
            procs = [subprocess.Popen([sys.executable, "-c", code, arg(k)]) for k in (0, 1)]
            if any(p.wait() for p in procs):
                raise RuntimeError("a plain process failed")
            wall = time.perf_counter() - t0
            print(f"  two plain processes at once ({tag}): {wall:.2f} s", flush=True)
            return wall

        def on_dask(n, tag):
            t0 = time.perf_counter()
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.ERROR)
            client = Client(cluster)
            client.wait_for_workers(n)
            start = time.perf_counter() - t0
            t0 = time.perf_counter()
            df = sweep(spec_dict, tmp / tag, client=client, progress=False)
            wall = time.perf_counter() - t0
            client.close()
            cluster.close()
            bad = df[df["status"] != "complete"]
            if len(bad):
                raise RuntimeError(bad[["member", "status", "error"]].to_string())
            print(f"  sweep on {n} worker(s) ({tag}): {wall:.2f} s (cluster start-up {start:.2f} s apart)", flush=True)
            return wall, start

        # the VM's speed drifts from minute to minute: every figure is taken in each
        # of --repeats cycles, and the ratios are formed within a cycle
        cycles = []
        for c in range(args.repeats):
            print(f"cycle {c + 1}:", flush=True)
            p1 = plain_runs(f"plain{c}")
            w1, s1 = on_dask(1, f"one{c}")
            w2, s2 = on_dask(2, f"two{c}")
            r2 = two_processes(f"procs{c}")
            p2 = plain_runs(f"plain{c}b")
            cycles.append(dict(plain=0.5 * (p1 + p2), plain_first=p1, plain_last=p2, one=w1, two=w2, procs=r2, start=max(s1, s2)))

    n = len(ms)
    print()
    print(
        "| cycle | plain, one after the other [s] (before / after) | sweep, 1 worker [s] | sweep, 2 workers [s] "
        "| two plain processes at once [s] | speed-up 2 vs 1 worker | ceiling: plain / two processes "
        "| overhead per member, 1 worker vs plain [s] |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for k, c in enumerate(cycles, 1):
        print(
            f"| {k} | {c['plain_first']:.1f} / {c['plain_last']:.1f} | {c['one']:.1f} | {c['two']:.1f} | {c['procs']:.1f} | {c['one'] / c['two']:.2f}x | "
            f"{c['plain'] / c['procs']:.2f}x | {(c['one'] - c['plain']) / n:+.2f} ({100 * (c['one'] - c['plain']) / c['plain']:+.1f}%) |"
        )
    sp = sorted(c["one"] / c["two"] for c in cycles)
    print()
    print(
        f"speed-up 2 workers vs 1, median over {len(cycles)} cycles: {sp[len(sp) // 2]:.2f}x (range {sp[0]:.2f}-{sp[-1]:.2f}; goal >= 1.8x; "
        f"members {cycles[0]['plain'] / n:.1f} s each); cluster start-up <= {max(c['start'] for c in cycles):.2f} s"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
