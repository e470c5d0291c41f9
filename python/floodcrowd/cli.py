"""The ``floodcrowd`` command line.

    floodcrowd run SCENARIO.toml -o RUN_DIR   run a scenario, write a run directory
    floodcrowd check SCENARIO.toml            validate a scenario without running it
    floodcrowd validate dam-break             Martin & Moyce surge-front comparison
    floodcrowd scenarios                      list the built-in scenarios
    floodcrowd demo                           the flagship scenario with a summary

Errors in input are printed as one paragraph and exit with status 2, never a
traceback; a simulation that blows up exits with status 3.
"""

from __future__ import annotations

import argparse
import json
import sys
import tomllib
from pathlib import Path

SCENARIO_DIR = Path(__file__).resolve().parents[2] / "scenarios"


def _builtin(name_or_path: str) -> Path:
    p = Path(name_or_path)
    if p.exists() or p.suffix:
        return p
    cand = SCENARIO_DIR / f"{name_or_path}.toml"
    return cand if cand.exists() else p


def cmd_run(args) -> int:
    from floodcrowd.runs import run_to_dir
    from floodcrowd.scenario import load_scenario
    from floodcrowd.simulation import Simulation

    sc = load_scenario(_builtin(args.scenario))
    if args.duration is not None:
        sc.run.duration = args.duration
    if args.output_rate is not None:
        sc.run.output_rate = args.output_rate
    out = Path(args.output or f"runs/{sc.meta.name}")
    sim = Simulation(sc, args.threads)
    print(f"{sc.meta.name}: {sim.world.num_particles} water particles, {sim.world.num_boundary} boundary samples, "
          f"h = {sim.world.support_radius:.4f} m, {sim.world.threads} threads -> {out}", file=sys.stderr)
    try:
        summary = run_to_dir(sim, out, progress=not args.quiet)
    except KeyboardInterrupt:
        print(f"interrupted at t = {sim.time:.3f} s; what was written is in {out} (marked incomplete)", file=sys.stderr)
        return 130
    _print_summary(summary)
    return 0


def _print_summary(s: dict) -> None:
    b = s["water_budget"]
    print(f"status: {s['status']}; simulated {s['simulated_time_s']:.3f} s in {s['wall_time_s']:.1f} s wall "
          f"({s['steps']} steps, {s['steps_per_s']:.1f} steps/s); {s['frames']} frames")
    print(f"water: {b['initial']} initial + {b['emitted']} emitted - {sum(b['removed_by_sink']) + b['removed_open']} removed "
          f"= {b['present']} present")


def cmd_check(args) -> int:
    from floodcrowd.scenario import load_scenario

    sc = load_scenario(_builtin(args.scenario))
    sc.world_config()  # resolves the terrain too, so an unreadable file fails here
    print(f"{args.scenario}: OK ({sc.meta.name}: {len(sc.water.blocks)} water blocks, {len(sc.water.emitters)} emitters, "
          f"{len(sc.water.sinks)} sinks, {len(sc.buildings)} buildings, terrain {sc.terrain.kind}, "
          f"spacing {sc.water.spacing} m)")
    if args.print_resolved:
        print(json.dumps(sc.resolved(), indent=2))
    return 0


def cmd_validate(args) -> int:
    from floodcrowd.validate import dam_break

    if args.case != "dam-break":
        print(f"unknown validation case '{args.case}'; available: dam-break", file=sys.stderr)
        return 2
    r = dam_break(spacing=args.spacing, threads=args.threads)
    out = Path(args.output)
    png = r.plot(out / "dam_break_front.png")
    (out / "dam_break_front.json").write_text(json.dumps(
        {"rms_Z": r.rms, "a_m": r.a, "spacing_m": r.spacing, "particles": r.particles, "steps": r.steps,
         "wall_s": r.wall_s, "T": r.T.tolist(), "Z": r.Z.tolist()}, indent=2))
    print(f"dam break vs Martin & Moyce 1952 (n^2 = 2): RMS error in Z over T in [0, {r.table_T[-1]:.2f}] = {r.rms:.3f} "
          f"({r.particles} particles, d = {r.spacing} m, {r.steps} steps, {r.wall_s:.1f} s); plot: {png}")
    return 0 if r.rms <= args.tolerance else 1


def cmd_scenarios(args) -> int:
    for p in sorted(SCENARIO_DIR.glob("*.toml")):
        try:
            desc = tomllib.loads(p.read_text()).get("meta", {}).get("description", "")
        except tomllib.TOMLDecodeError:
            desc = "(unreadable)"
        print(f"{p.stem:<22} {desc}")
    return 0


def cmd_demo(args) -> int:
    from floodcrowd.runs import run_to_dir
    from floodcrowd.scenario import load_scenario
    from floodcrowd.simulation import Simulation
    from floodcrowd.validate import dam_break

    out = Path(args.output)
    sc = load_scenario(SCENARIO_DIR / "dam_break.toml")
    sim = Simulation(sc)
    print(f"demo: dam break, {sim.world.num_particles} water particles -> {out / 'dam_break'}")
    summary = run_to_dir(sim, out / "dam_break", progress=not args.quiet)
    _print_summary(summary)
    r = dam_break()
    png = r.plot(out / "dam_break_front.png")
    print(f"validation: surge front vs Martin & Moyce 1952, RMS error in Z = {r.rms:.3f} (plot: {png})")
    print(f"frames: {out / 'dam_break' / 'water'} (load with floodcrowd.runs.load_water_frames)")
    return 0


def cmd_paths_compare(args) -> int:
    from floodcrowd.paths import compare, figure2, format_table, write_table

    out = Path(args.output)
    merge = not args.triangles
    png = figure2(out / "fig2_path_methods.png", merge=merge)
    rows = compare(pairs=args.pairs, radius=args.radius, seed=args.seed, merge=merge)
    write_table(rows, out / "path_metrics.csv")
    print(format_table(rows))
    print(f"figure: {png}; table: {out / 'path_metrics.csv'}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="floodcrowd", description="Crowd evacuation in flowing floodwater (SPH water).")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a scenario and write a run directory")
    r.add_argument("scenario", help="scenario TOML file, or the name of a built-in scenario")
    r.add_argument("-o", "--output", help="run directory (default runs/<name>)")
    r.add_argument("--threads", type=int, default=None, help="worker threads (default: the scenario's, 0 = all cores)")
    r.add_argument("--duration", type=float, default=None, help="override the simulated duration [s]")
    r.add_argument("--output-rate", type=float, default=None, help="override the frame rate [frames per simulated s]")
    r.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    r.set_defaults(func=cmd_run)
    c = sub.add_parser("check", help="validate a scenario file without running it")
    c.add_argument("scenario")
    c.add_argument("--print-resolved", action="store_true", help="print the scenario with defaults filled in")
    c.set_defaults(func=cmd_check)
    v = sub.add_parser("validate", help="compare the water with published data")
    v.add_argument("case", choices=["dam-break"])
    v.add_argument("-o", "--output", default="runs/validation", help="where the plot and figures go")
    v.add_argument("--spacing", type=float, default=None, help="override the particle spacing [m]")
    v.add_argument("--threads", type=int, default=None)
    v.add_argument("--tolerance", type=float, default=0.25, help="exit 1 if the RMS error in Z is above this")
    v.set_defaults(func=cmd_validate)
    pa = sub.add_parser("paths", help="path-planning studies")
    pa_sub = pa.add_subparsers(dest="paths_command", required=True)
    pc = pa_sub.add_parser("compare", help="the paper's Fig. 2 and a metrics table of min_rotation, midpoint and funnel")
    pc.add_argument("-o", "--output", default="runs/paths")
    pc.add_argument("--pairs", type=int, default=1000, help="random start/goal pairs per map")
    pc.add_argument("--radius", type=float, default=0.25, help="body radius [m]")
    pc.add_argument("--seed", type=int, default=0)
    pc.add_argument("--triangles", action="store_true", help="plan on the bare triangles instead of merged convex polygons")
    pc.set_defaults(func=cmd_paths_compare)
    s = sub.add_parser("scenarios", help="list the built-in scenarios")
    s.set_defaults(func=cmd_scenarios)
    d = sub.add_parser("demo", help="run the flagship scenario on built-in defaults and print a summary")
    d.add_argument("-o", "--output", default="runs/demo")
    d.add_argument("-q", "--quiet", action="store_true")
    d.set_defaults(func=cmd_demo)
    return p


def main(argv=None) -> int:
    from floodcrowd.errors import BlowUpError, FloodcrowdError, ScenarioError

    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ScenarioError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except BlowUpError as e:
        print(f"error: {e}", file=sys.stderr)
        return 3
    except FloodcrowdError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
