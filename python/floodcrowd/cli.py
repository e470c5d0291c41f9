"""The ``floodcrowd`` command line.

    floodcrowd run SCENARIO.toml -o RUN_DIR   run a scenario, write a run directory
    floodcrowd check SCENARIO.toml            validate a scenario without running it
    floodcrowd validate dam-break             Martin & Moyce surge-front comparison
    floodcrowd validate flume                 one person in a steady flow vs Xia 2014
    floodcrowd scenarios                      list the built-in scenarios
    floodcrowd demo                           the flagship scenario with a summary

Errors in input are printed as one paragraph and exit with status 2, never a
traceback; a simulation that blows up exits with status 3.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import tomllib

from floodcrowd.scenario import SCENARIO_DIR
from floodcrowd.scenario import scenario_path as _builtin


def _write_figures(path: str, text: str) -> None:
    """Write a command's figures to ``--json PATH``, making its folder first."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(text)


def cmd_run(args) -> int:
    from floodcrowd.errors import ScenarioError
    from floodcrowd.runs import resume_run, run_to_dir
    from floodcrowd.scenario import load_scenario
    from floodcrowd.simulation import Simulation

    if args.resume:
        if args.scenario or args.set or args.duration is not None or args.output_rate is not None or args.output:
            raise ScenarioError("--resume RUN_DIR goes on with that run as it was configured: give no scenario, -o, --set, --duration or --output-rate with it")
        print(f"resuming {args.resume} from its last checkpoint", file=sys.stderr)
        try:
            summary = resume_run(args.resume, threads=args.threads, progress=not args.quiet)
        except KeyboardInterrupt as e:
            from floodcrowd.errors import exit_status

            print(f"interrupted ({e or 'SIGINT'}); what was written is in {args.resume} (marked incomplete; --resume again)", file=sys.stderr)
            return exit_status(e)
        _print_summary(summary)
        return 0
    if not args.scenario:
        raise ScenarioError("floodcrowd run: give a scenario (a TOML file or a built-in name), or --resume RUN_DIR")

    sc = load_scenario(_builtin(args.scenario), overrides=args.set)
    if args.duration is not None:
        sc.run.duration = args.duration
    if args.output_rate is not None:
        sc.run.output_rate = args.output_rate
    out = Path(args.output or f"runs/{sc.meta.name}")
    sim = Simulation(sc, args.threads)
    print(
        f"{sc.meta.name}: {sim.world.num_particles} water particles, {sim.world.num_boundary} boundary samples, "
        f"h = {sim.world.support_radius:.4f} m, {sim.world.num_agents} agents, {sim.world.threads} threads -> {out}",
        file=sys.stderr,
    )
    try:
        summary = run_to_dir(sim, out, progress=not args.quiet)
    except KeyboardInterrupt as e:
        from floodcrowd.errors import exit_status

        print(f"interrupted ({e or 'SIGINT'}) at t = {sim.time:.3f} s; what was written is in {out} (marked incomplete)", file=sys.stderr)
        return exit_status(e)
    _print_summary(summary)
    return 0


def _print_summary(s: dict) -> None:
    b = s["water_budget"]
    removed = sum(b["removed_by_sink"]) + b["removed_open"] + sum(b.get("removed_by_outlet", [])) + b.get("removed_by_bodies", 0)
    print(
        f"status: {s['status']}; simulated {s['simulated_time_s']:.3f} s in {s['wall_time_s']:.1f} s wall "
        f"({s['steps']} steps, {s['steps_per_s']:.1f} steps/s); {s['frames']} frames"
    )
    print(f"water: {b['initial']} initial + {b['emitted']} emitted - {removed} removed = {b['present']} present")
    if s.get("spin_up"):
        su = s["spin_up"]
        print(f"spin-up: the water ran {su['duration_s']:.1f} s alone first ({su['steps']} steps, {su['wall_s']:.1f} s wall)")
    if s.get("water_quality"):
        from floodcrowd.quality import describe

        print(describe(s["water_quality"]))
    if s.get("solver"):
        v = s["solver"]
        capped = (
            f"; {v['capped_steps']} steps ({100 * v['capped_steps_share']:.1f} %) stopped at water.max_iterations above the tolerance"
            " -> SUSPECT (raise water.max_iterations or lower the time step)"
            if v["capped_steps"]
            else "; every solve converged"
        )
        print(
            f"DFSPH: {v['density_iterations_mean']:.1f} density / {v['divergence_iterations_mean']:.1f} divergence iterations a step "
            f"(at most {v['density_iterations_max']} / {v['divergence_iterations_max']}), worst density error "
            f"{100 * v['density_error_max']:.3f} %{capped}"
        )
    a = s.get("agents") or {}
    if a:
        states = ", ".join(f"{n} {k}" for k, n in a["by_state"].items() if n)
        print(f"agents: {a['agents']} ({states}); {a['events']} events; largest hazard rating met {a['max_hazard_met']:.2f}")


def cmd_check(args) -> int:
    from floodcrowd.scenario import load_scenario

    sc = load_scenario(_builtin(args.scenario))
    sc.world_config()  # resolves the terrain too, so an unreadable file fails here
    sc.check_world()  # and the core's geometry checks (emitters, inlets, agents on the walkable area)
    from floodcrowd.water import describe

    water = describe(sc)
    n_agents = sum(g.count or len(g.positions or []) for g in sc.agents)
    print(
        f"{args.scenario}: OK ({sc.meta.name}: {water}, {len(sc.buildings)} buildings, terrain {sc.terrain.kind}, "
        f"{n_agents} agents in {len(sc.agents)} groups, {len(sc.safe_zones)} safe zones)"
    )
    if args.print_resolved:
        print(json.dumps(sc.resolved(), indent=2))
    return 0


def _validate_swe(args) -> int:
    """The shallow-water backend against Ritter, Stoker, Thacker, a lake at rest (issue 16), the bumps and MacDonald (issue 31)."""
    from floodcrowd.swe_validation import as_json, validate_swe

    v = validate_swe()
    out = Path(args.output)
    pngs = v.plot(out)
    text = as_json(v)
    (out / "swe_validation.json").write_text(text)
    if args.json:
        _write_figures(args.json, text)
    f = v.figures()
    print("shallow water (2D solver, second order, HLL + hydrostatic reconstruction):")
    for name, d in (("Ritter (dry bed)", v.ritter), ("Stoker (wet bed)", v.stoker)):
        errs = ", ".join(f"{n}: {100 * e:.2f} %" for n, e in zip(d.cells, d.l1_rel))
        print(f"  {name}: L1 depth error / mean depth at t = 4 s: {errs} cells; order {', '.join(f'{o:.2f}' for o in d.order)}")
        dist = ", ".join(f"{n}: {100 * e:.2f} %" for n, e in zip(d.cells, d.l1_rel_disturbed))
        fronts = ", ".join(f"{n}: {e:.3f} m" for n, e in zip(d.cells, d.front_error_m))
        what = "front (1 mm deep)" if d is v.ritter else "shock"
        print(f"    over the disturbed region only: {dist}; {what} position error {fronts}")
    th = v.thacker
    print(
        f"  Thacker's bowl ({th.cells} cells, 3 periods): period {th.period_measured:.4f} s against {th.period:.4f} s "
        f"({100 * th.period_error:.3f} %), wet/dry front within {th.front_error_max * 1000:.1f} mm ({100 * th.front_error_rel:.2f} % of a), "
        f"swing of the centre of mass in the last period {100 * th.amplitude_error:.2f} % off the exact one"
    )
    print(f"  lake at rest over bumps, islands and a building: largest speed {f['lake_at_rest_max_speed']:.2e} m/s after 20 s")
    if v.bump is not None:
        print(
            f"  subcritical flow over a bump (SWASHES, {v.bump.cells} cells): L1 depth error {100 * v.bump.l1_rel:.4f} % of the mean depth, "
            f"discharge within {v.bump.discharge_error:.4f} m²/s of 4.42"
        )
    if v.jump is not None:
        j = v.jump
        print(
            f"  transcritical flow over the bump with a jump ({j.cells} cells): jump at {j.jump_x:.3f} m against {j.jump_x_exact:.3f} m "
            f"({1000 * j.error_m:.0f} mm), L1 {100 * j.l1_rel_outside:.3f} % of the mean depth 0.5 m or more from it"
        )
    if v.macdonald is not None:
        m = v.macdonald
        print(
            f"  MacDonald's flow with Manning friction (1 km, {m.cells} cells): L1 {100 * m.l1_rel:.3f} % of the mean depth, "
            f"discharge within {m.discharge_error:.3f} m²/s of 2"
        )
    print(f"plots: {', '.join(map(str, pngs))}")
    return 0


def cmd_validate(args) -> int:
    if args.case == "river-flow":
        return _validate_river_flow(args)
    if args.case == "convergence":
        return _validate_convergence(args)
    if args.case == "bottleneck":
        return _validate_bottleneck(args)
    if args.case == "river-crossing":
        return _validate_river(args)
    if args.case == "flume":
        return _validate_flume(args)
    if args.case == "swe":
        return _validate_swe(args)
    if args.case == "rimea":
        return _validate_rimea(args)
    from floodcrowd.validate import dam_break, dam_break_passes

    r = dam_break(spacing=args.spacing, threads=args.threads, solver=args.solver)
    out = Path(args.output)
    png = r.plot(out / "dam_break_front.png")
    (out / "dam_break_front.json").write_text(
        json.dumps(
            {
                "rms_Z": r.rms,
                "a_m": r.a,
                "spacing_m": r.spacing,
                "particles": r.particles,
                "steps": r.steps,
                "wall_s": r.wall_s,
                "T": r.T.tolist(),
                "Z": r.Z.tolist(),
            },
            indent=2,
        )
    )
    print(
        f"dam break vs Martin & Moyce 1952 (n^2 = 2): RMS error in Z over T in [0, {r.table_T[-1]:.2f}] = {r.rms:.3f} "
        f"({r.particles} particles, d = {r.spacing} m, {r.steps} steps, {r.wall_s:.1f} s); plot: {png}"
    )
    return 0 if dam_break_passes(r, args.tolerance) else 1


def _validate_river_flow(args) -> int:
    from floodcrowd.quality import describe
    from floodcrowd.validate import river_flow, river_flow_passes

    r = river_flow(args.scenario or "river_crossing", spacing=args.spacing, duration=args.duration or 8.0, threads=args.threads)
    print(
        f"{r.scenario} at d = {r.spacing} m, reach {r.x_range[0]:.1f}-{r.x_range[1]:.1f} m, last half of {r.simulated_s:.0f} s "
        f"({r.particles} particles, {r.wall_s:.0f} s wall with the spin-up, {r.simulated_s / r.wall_s:.3f}x real time):"
    )
    print(f"  cross-section {r.area:.3f} m² vs {r.nominal_area:.3f} m² at the stated depth ({100 * r.area_error:+.1f} %)")
    print(f"  mean streamwise speed {r.speed:.2f} m/s vs {r.stated_speed:.2f} m/s stated ({100 * r.speed_error:+.1f} %)")
    print("  " + describe(r.quality))
    if args.json:
        _write_figures(args.json, json.dumps(r.as_dict(), indent=2))
    return 0 if river_flow_passes(r) else 1


def _validate_flume(args) -> int:
    from floodcrowd.flume import DEPTHS, SPEEDS, flume, flume_passes, format_flume, plot_flume

    depths = [float(x) for x in args.depths.split(",")] if args.depths else list(DEPTHS)
    speeds = [float(x) for x in args.speeds.split(",")] if args.speeds else list(SPEEDS)
    r = flume(depths, speeds, bisect=args.bisect, threads=args.threads, log=print)
    print(format_flume(r))
    png = plot_flume(r, Path(args.output) / "flume.png")
    f = lambda v: "-" if v is None else f"{100 * v:.1f} %"  # noqa: E731
    print(
        f"sensed vs imposed: depth {f(r['depth_error_max'])}, speed {f(r['speed_error_max'])} at worst; "
        f"onset vs Xia 2014 {f(r['onset_error_max'])} at worst; {r['false_losses']} losses of footing below the curve; "
        f"body force vs the analytic drag at the imposed flow {f(r.get('drag_error_max'))}, at the flow upstream "
        f"{f(r.get('drag_error_vs_upstream_max'))} at worst "
        f"({r['choked_cells']} choked cells judged against their upstream flow: depth {f(r['depth_error_vs_upstream_max'])}, "
        f"speed {f(r['speed_error_vs_upstream_max'])}); plot: {png}"
    )
    if args.json:
        _write_figures(args.json, json.dumps(r, indent=2))
    return 0 if flume_passes(r) else 1


def _validate_convergence(args) -> int:
    from floodcrowd.validate import convergence, convergence_passes

    name = args.scenario or "river_crossing"
    import math

    d = args.spacing  # the finest spacing (default the scenario's): 2 d, √2 d and d are run
    seeds = list(range(args.seeds)) if args.seeds and args.seeds > 1 else None
    r = convergence(name, spacings=[2 * d, math.sqrt(2) * d, d] if d else None, duration=args.duration, threads=args.threads, seeds=seeds)
    f = lambda v, p=2: "-" if v is None else f"{v:.{p}f}"  # noqa: E731
    if r.get("model") == "swe":
        pooled = f"; seeds 0-{args.seeds - 1} pooled, {r['resolutions'][0]['agents']} people per cell size" if seeds else ""
        print(f"{name}: verdicts by shallow-water cell (coarse to fine{pooled})")
        print("| cell [m] | cells | blocked | share safe | lost footing | mean time to safety [s] | wall [s] | real-time factor |")
        print("|---|---|---|---|---|---|---|---|")
        for row in r["resolutions"]:
            print(
                f"| {row['cell_m']:.2f} | {row['cells']} | {row['blocked_cells']} | {f(row['share_safe'], 3)} | {f(row['share_lost_footing'], 4)} | "
                f"{f(row['mean_time_to_safety_s'], 1)} | {row['wall_s']:.0f} | {f(row['real_time_factor'], 1)} |"
            )
    else:
        pooled = f"; seeds 0-{args.seeds - 1} pooled, {r['resolutions'][0].get('agents')} agents per resolution" if seeds else ""
        print(f"{name}: verdicts by resolution (coarse to fine{pooled})")
        print("| d [m] | particles | lost footing | mean first loss [s] | median highest HR | wall [s] |")
        print("|---|---|---|---|---|---|")
        for row in r["resolutions"]:
            print(
                f"| {row['spacing_m']:.3f} | {row['particles']} | {f(row['share_lost_footing'])} | {f(row['mean_first_loss_s'])} | "
                f"{f(row['median_max_hazard'])} | {row['wall_s']:.0f} |"
            )
    ch = ", ".join(f"{k} {100 * v:.0f} %" for k, v in r["changes_finest"].items())
    print(f"change between the two finest: {ch}; largest {100 * r['max_change_finest']:.0f} %")
    if args.json:
        _write_figures(args.json, json.dumps(r, indent=2))
    return 0 if convergence_passes(r, args.tolerance) else 1


def _validate_rimea(args) -> int:
    from floodcrowd.rimea import plot, run_all

    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    only = [k.strip() for k in args.only.split(",")] if args.only else None

    def line(r) -> None:
        mark = "n/a " if r.passed is None else ("pass" if r.passed else "FAIL")
        print(f"{mark}  {r.key:>11}  {r.name}: {r.verdict}  ({r.wall_s:.0f} s)", flush=True)

    s = run_all(quick=args.quick, only=only, progress=line)
    (out / "rimea.json").write_text(json.dumps(s, indent=2))
    png = plot(s, out / "rimea.png")
    print(f"RiMEA 3.0: {s['rimea_pass']} of {s['rimea_total']} applicable tests pass; figures: {out / 'rimea.json'}, {png}")
    if args.json:
        _write_figures(args.json, json.dumps(s, indent=2))
    return 0 if all(t["passed"] is not False for t in s["tests"]) else 1


def _validate_bottleneck(args) -> int:
    from floodcrowd.studies import bottleneck, bottleneck_passes, plot_bottleneck

    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    results = [bottleneck(seed) for seed in range(args.seeds or 5)]
    rows = ["| seed | crossings | steady flow J [p/s] | last crossing [s] | worst overlap [R] | wall [s] |", "|---|---|---|---|---|---|"]
    for r in results:
        rows.append(f"| {r.seed} | {len(r.crossings)} | {r.flow:.2f} | {r.crossings[-1]:.1f} | {r.worst_overlap:.3f} | {r.wall_s:.1f} |")
    flows = np.array([r.flow for r in results])
    print("\n".join(rows))
    print(
        f"steady flow over {len(results)} seeds: {flows.mean():.2f} ± {flows.std():.2f} p/s "
        f"(experiments 1.3–1.9 p/s for a 1 m door; JuPedSim CFSM defaults 1.04, time_gap 0.5 s: 1.77)"
    )
    with (out / "bottleneck_series.csv").open("w") as f:
        f.write("seed,time_s,crossings,flow_last_5s_p_s\n")
        for r in results:
            for t, n, j in r.series():
                f.write(f"{r.seed},{t:.1f},{n},{j:.3f}\n")
    png = plot_bottleneck(results, out / "bottleneck_flow.png")
    print(f"time series: {out / 'bottleneck_series.csv'}; plot: {png}")
    return 0 if bottleneck_passes(flows, args.tolerance) else 1


def _validate_river(args) -> int:
    from floodcrowd._floodcrowd import hazard_rating
    from floodcrowd.studies import CROSSING_HR_ERROR_MAX, format_crossing, river_crossing, write_crossing_csv

    # each river at 5 particle layers (issue 12) unless --spacing sets both
    calm_d, fast_d = (args.spacing, args.spacing) if args.spacing else (0.05, 0.1)
    # the crossers in one line on the bank, args.apart apart (0: at random in a 12 m reach)
    if not args.apart >= 0:
        print(f"error: --apart {args.apart}: give a distance between the crossers >= 0 m (0: at random)", file=sys.stderr)
        return 2
    apart = args.apart if args.apart > 0 else None
    # a free-slip bed, as the flume's: a flat bed with the scenario's friction
    # (boundary_viscosity 0.5 Pa·s) carries no uniform river, its middle slows
    # (the calm river from 0.45 to 0.32 m/s in 8 s halfway along a 32 m reach,
    # measured); a real river runs down the slope that its friction takes
    bed = ["water.boundary_viscosity=0"]
    runs = [
        river_crossing(0.25, 0.5, args.agents, calm_d, name="calm: 0.25 m at 0.5 m/s", threads=args.threads, apart=apart, overrides=bed),
        river_crossing(0.5, 5.0, args.agents, fast_d, name="fast: 0.5 m at 5 m/s", threads=args.threads, apart=apart, overrides=bed),
    ]
    print(format_crossing(runs))
    for r, d in zip(runs, (calm_d, fast_d)):
        print(
            f"{r.name}: {r.crossed}/{len(r.rows)} crossed, {r.unstable} lost their footing "
            f"({r.particles} water particles at d = {d} m, {r.simulated_s:.0f} s simulated in {r.wall_s:.0f} s wall)"
        )
    calm, fast = runs
    # the calm river's highest hazard ratings against FD2320 at the imposed depth
    # and speed, with the scenario's land use (issue 13: within 10 %)
    land = calm.land_use
    ref = float(hazard_rating(calm.depth, calm.speed, land))
    hr = np.array([row["max_hazard"] for row in calm.rows], dtype=float)
    err = np.abs(hr / ref - 1.0)
    within = int((err <= CROSSING_HR_ERROR_MAX).sum())
    print(
        f"calm: highest HR {hr.min():.2f}-{hr.max():.2f} against FD2320 {ref:.3f} at the imposed "
        f"{calm.depth} m and {calm.speed} m/s ({land}): {within}/{len(hr)} within 10 % (worst {100 * err.max():.0f} %)"
    )
    csv_path = write_crossing_csv(runs, Path(args.output) / "river_crossing.csv")
    print(f"table: {csv_path}")
    if args.json:
        figures = {
            "runs": [
                {"name": r.name, "depth_m": r.depth, "speed_m_s": r.speed, "spacing_m": d, "apart_m": apart, "particles": r.particles, "rows": r.rows}
                for r, d in zip(runs, (calm_d, fast_d))
            ],
            "calm_hr_reference": ref,
            "calm_hr_error_max": float(err.max()),
            "calm_hr_within_10pct": within,
        }
        _write_figures(args.json, json.dumps(figures, indent=2))
    ok = calm.unstable == 0 and fast.unstable == len(fast.rows) and within == len(hr)
    return 0 if ok else 1


def cmd_report(args) -> int:
    from floodcrowd.report import make_report, make_study_report

    study = (Path(args.run) / "study.parquet").exists()
    page = make_study_report(args.run, args.output) if study else make_report(args.run, args.output)
    print(f"report: {page} (PNGs beside it)")
    return 0


def cmd_sweep(args) -> int:
    from floodcrowd.sweeps import format_table, load_sweep, sweep

    spec, path = load_sweep(args.sweep)  # a bad sweep file: main() prints the error and exits 2
    out = Path(args.output or f"studies/{spec.sweep.name or path.stem}")
    try:
        df = sweep(path, out, scheduler=args.scheduler, workers=args.workers, progress=not args.quiet)
    except KeyboardInterrupt as e:
        from floodcrowd.errors import exit_status

        print(f"interrupted ({e or 'SIGINT'}); finished members are in {out}/study.parquet (rerun the same command to resume)", file=sys.stderr)
        return exit_status(e)
    print(f"study: {out}/study.parquet ({df.attrs['ran']} members run, {df.attrs['skipped']} already complete, {df.attrs['wall_s']:.1f} s)")
    print(format_table(df, [q.key for q in spec.parameters]))
    if "sensitivity" in df.attrs:
        from floodcrowd.sensitivity import summary_lines

        result = json.loads(Path(df.attrs["sensitivity"]).read_text())
        print(f"sensitivity ({result['method']}, {result['points']} points): {df.attrs['sensitivity']}")
        for outcome, text in summary_lines(result):
            print(f"  {outcome}: {text}")
    print(f"report: floodcrowd report {out}")
    return 1 if (df["status"] == "failed").any() else 0


def cmd_export(args) -> int:
    from floodcrowd.export import export_vtk

    if not (args.vtk or args.geotiff):
        print("error: choose a format: --vtk (ParaView) or --geotiff (hazard maps for QGIS)", file=sys.stderr)
        return 2
    if args.vtk:
        out = export_vtk(args.run, args.output)
        series = ", ".join(sorted(f.name for f in out.glob("*.pvd")))
        print(f"ParaView files: {out} (open {series + ' and ' if series else ''}terrain.vtu)")
    if args.geotiff:
        from floodcrowd.hazard_maps import export_hazard_geotiffs

        try:
            paths = export_hazard_geotiffs(args.run, Path(args.output) if args.output else None, args.epsg, tuple(args.offset))
        except ValueError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        print("GeoTIFF hazard maps: " + ", ".join(map(str, paths)))
    return 0


def cmd_view(args) -> int:
    from floodcrowd.viewer import serve

    serve(args.run, port=args.port, open_browser=not args.no_browser)
    return 0


def cmd_video(args) -> int:
    from floodcrowd.video import cli_main

    return cli_main(args)


def cmd_study(args) -> int:
    from floodcrowd.studies import format_study, study

    try:
        runs = study(args.scenario, seed=args.seed, duration=args.duration, threads=args.threads, overrides=args.set)
    except (ValueError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(format_study(Path(args.scenario).stem, runs))
    if args.json:
        _write_figures(args.json, json.dumps(runs, indent=2))
    return 0


def cmd_scenarios(args) -> int:
    for p in sorted(SCENARIO_DIR.glob("*.toml")):
        try:
            desc = tomllib.loads(p.read_text()).get("meta", {}).get("description", "")
        except tomllib.TOMLDecodeError:
            desc = "(unreadable)"
        print(f"{p.stem:<22} {desc}")
    return 0


DEMO_OVERRIDES = ["water.spacing=0.125", "run.duration=8.0"]
"""The flagship scenario at demo resolution (d = 0.125 m, 4 whole layers in the 0.5 m river;
8 s after a 2 s spin-up: about 50 s on 2 cores)."""


def cmd_params(args) -> int:
    from floodcrowd.scenario import parameter_tables_markdown

    print(parameter_tables_markdown(), end="")
    return 0


def cmd_demo(args) -> int:
    from floodcrowd.report import make_report
    from floodcrowd.runs import run_to_dir
    from floodcrowd.scenario import load_scenario
    from floodcrowd.simulation import Simulation
    from floodcrowd.validate import dam_break

    out = Path(args.output)
    sc = load_scenario(SCENARIO_DIR / "river_crossing.toml", overrides=DEMO_OVERRIDES)
    sim = Simulation(sc)
    run_dir = out / "river_crossing"
    print(
        f"demo: {sc.meta.description} (demo resolution: {', '.join(DEMO_OVERRIDES)}); "
        f"{sim.world.num_particles} water particles, {sim.world.num_agents} agents -> {run_dir}"
    )
    summary = run_to_dir(sim, run_dir, progress=not args.quiet)
    _print_summary(summary)
    page = make_report(run_dir)
    r = dam_break()
    png = r.plot(out / "dam_break_front.png")
    print(f"water validation: dam-break surge front vs Martin & Moyce 1952, RMS error in Z = {r.rms:.3f} (plot: {png})")
    print(f"report: {page}")
    print(f"view it: floodcrowd view {run_dir}    ParaView: floodcrowd export {run_dir} --vtk")
    return 0


def cmd_paths_compare(args) -> int:
    from floodcrowd.paths import compare, figure2, format_table, write_table

    out = Path(args.output)
    merge = not args.triangles
    erode = not (args.shrunk or args.triangles)
    png = figure2(out / "fig2_path_methods.png", merge=merge, erode=erode)
    rows = compare(pairs=args.pairs, radius=args.radius, seed=args.seed, merge=merge, erode=erode)
    write_table(rows, out / "path_metrics.csv")
    print(format_table(rows))
    print(f"figure: {png}; table: {out / 'path_metrics.csv'}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="floodcrowd", description="Crowd evacuation in flowing floodwater (SPH water).")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a scenario and write a run directory")
    r.add_argument("scenario", nargs="?", help="scenario TOML file, or the name of a built-in scenario")
    r.add_argument("-o", "--output", help="run directory (default runs/<name>)")
    r.add_argument(
        "--resume",
        metavar="RUN_DIR",
        default=None,
        help="go on with an interrupted or killed run from its last checkpoint (run.checkpoint_interval); same threads, same result",
    )
    r.add_argument("--threads", type=int, default=None, help="worker threads (default: the scenario's, 0 = all cores)")
    r.add_argument("--duration", type=float, default=None, help="override the simulated duration [s]")
    r.add_argument("--output-rate", type=float, default=None, help="override the frame rate [frames per simulated s]")
    r.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    r.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scenario value, e.g. --set agents[0].count=100 --set water.spacing=0.15 (repeatable)",
    )
    r.set_defaults(func=cmd_run)
    c = sub.add_parser("check", help="validate a scenario file without running it")
    c.add_argument("scenario")
    c.add_argument("--print-resolved", action="store_true", help="print the scenario with defaults filled in")
    c.set_defaults(func=cmd_check)
    v = sub.add_parser(
        "validate", help="compare with published data: the dam break (water), the bottleneck and RiMEA (crowd), a river crossing (people in water)"
    )
    v.add_argument("case", choices=["dam-break", "bottleneck", "river-crossing", "river-flow", "convergence", "flume", "swe", "rimea"])
    v.add_argument("scenario", nargs="?", default=None, help="river-flow, convergence: the scenario (default river_crossing)")
    v.add_argument("--duration", type=float, default=None, help="river-flow (default 8 s), convergence (default the scenario's): simulated time [s]")
    v.add_argument("--json", default=None, metavar="PATH", help="river-flow, river-crossing, convergence, flume, rimea: write the figures as JSON")
    v.add_argument("-o", "--output", default="runs/validation", help="where the plot and figures go")
    v.add_argument("--spacing", type=float, default=None, help="particle spacing [m]; convergence: the finest spacing or shallow-water cell (2 d, √2 d, d)")
    v.add_argument("--threads", type=int, default=None)
    v.add_argument(
        "--tolerance",
        type=float,
        default=None,
        help="dam break: exit 1 if the RMS error in Z is above this (0.25); bottleneck: widen 1.2–2.0 p/s by this; "
        "convergence: the largest allowed change (0.10)",
    )
    v.add_argument("--solver", default=None, choices=["paper", "wcsph", "dfsph"], help="dam break: the water solver (default the scenario's, paper)")
    v.add_argument(
        "--seeds",
        type=int,
        default=None,
        help="bottleneck: seeds to run (default 5); convergence: run each resolution with seeds 0..N-1, pooling their agents (default: once)",
    )
    v.add_argument("--agents", type=int, default=10, help="river crossing: agents per river")
    v.add_argument(
        "--apart",
        type=float,
        default=3.0,
        help="river crossing: the crossers stand in one line on the bank this far apart [m] and set off together, each "
        "in water the others have not disturbed (the reach grows to fit); 0: at random on the bank of a 12 m reach",
    )
    v.add_argument("--depths", default=None, help="flume: comma-separated depths [m] (default 0.2,0.4,0.6,0.8,1.0)")
    v.add_argument("--speeds", default=None, help="flume: comma-separated speeds [m/s] (default 0.5,1,1.5,2,3,4)")
    v.add_argument("--quick", action="store_true", help="rimea: the smaller scenes of the test suite (fewer people, shorter runs)")
    v.add_argument("--only", default=None, help="rimea: comma-separated tests to run (1..15, doors, counterflow)")
    v.add_argument("--bisect", type=int, default=3, help="flume: bisection runs per depth to refine the onset (3: the bracket is 1/8 of the grid step)")
    v.set_defaults(func=cmd_validate)
    pa = sub.add_parser("paths", help="path-planning studies")
    pa_sub = pa.add_subparsers(dest="paths_command", required=True)
    pc = pa_sub.add_parser("compare", help="the paper's Fig. 2 and a metrics table of min_rotation, midpoint and funnel")
    pc.add_argument("-o", "--output", default="runs/paths")
    pc.add_argument("--pairs", type=int, default=1000, help="random start/goal pairs per map")
    pc.add_argument("--radius", type=float, default=0.25, help="body radius [m]")
    pc.add_argument("--seed", type=int, default=0)
    pc.add_argument("--triangles", action="store_true", help="plan on the bare triangles of the area's own mesh (portals shrunk by the radius)")
    pc.add_argument(
        "--shrunk", action="store_true", help="the paper's set-up: the area's own mesh, portals shrunk by the radius (default: the mesh eroded by it)"
    )
    pc.set_defaults(func=cmd_paths_compare)
    rp = sub.add_parser("report", help="PNG figures and one self-contained HTML page of a run or of a sweep's study")
    rp.add_argument("run", help="run directory, or a sweep's study directory")
    rp.add_argument("-o", "--output", default=None, help="where to write (default RUN/report)")
    rp.set_defaults(func=cmd_report)
    sw = sub.add_parser("sweep", help="run a sweep (many scenarios x seeds) on Dask: one run directory per member and study.parquet")
    sw.add_argument("sweep", help="sweep TOML file (docs/studies.md)")
    sw.add_argument("-o", "--output", default=None, help="study directory (default studies/NAME); rerun to resume")
    sw.add_argument("--scheduler", default=None, metavar="ADDRESS", help="an existing Dask scheduler, e.g. tcp://head:8786 (default: a LocalCluster)")
    sw.add_argument("--workers", type=int, default=None, help="LocalCluster workers (default: one per core, one thread each)")
    sw.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    sw.set_defaults(func=cmd_sweep)
    ex = sub.add_parser("export", help="export a run for other tools (ParaView)")
    ex.add_argument("run", help="run directory")
    ex.add_argument("--vtk", action="store_true", help="VTK XML .vtu per frame plus .pvd collections (ParaView)")
    ex.add_argument("--geotiff", action="store_true", help="the hazard maps (max depth, speed, hazard rating) as GeoTIFFs (QGIS)")
    ex.add_argument("--epsg", type=int, default=None, help="--geotiff: the projected CRS of the run's coordinates (e.g. 32633)")
    ex.add_argument("--offset", type=float, nargs=2, default=(0.0, 0.0), metavar=("X", "Y"), help="--geotiff: where the run's (0, 0) lies in that CRS [m]")
    ex.add_argument("-o", "--output", default=None, help="where to write (default RUN/vtk, RUN/geotiff)")
    ex.set_defaults(func=cmd_export)
    vw = sub.add_parser("view", help="the web viewer of a run, served on 127.0.0.1")
    vw.add_argument("run", help="run directory")
    vw.add_argument("--port", type=int, default=8765, help="port (0: any free one)")
    vw.add_argument("--no-browser", action="store_true", help="do not open a browser")
    vw.set_defaults(func=cmd_view)
    vd = sub.add_parser("video", help="an MP4 of a run as the viewer draws it (headless Chromium, ffmpeg)")
    vd.add_argument("run", help="run directory")
    vd.add_argument("-o", "--output", help="the MP4 to write (default RUN/video.mp4)")
    vd.add_argument("--fps", type=float, default=10.0, help="frames per second of the video")
    vd.add_argument("--every", type=int, default=1, help="take every N-th frame of the run")
    vd.add_argument("--size", default="1280x720", help="WIDTHxHEIGHT [px], even numbers")
    vd.add_argument("--overlay", default="speed", choices=["speed", "depth", "hazard"], help="what colours the flood")
    vd.add_argument("--camera", default="oblique", choices=["oblique", "top"], help="camera preset")
    vd.add_argument("--view", default=None, help="the viewer's camera as its address gives it, e.g. 'cam=500,-400,700&target=500,500,0'")
    vd.add_argument("--chromium", default=None, help="the Chromium to drive (default: CHROMIUM, or chromium on the PATH)")
    vd.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    vd.set_defaults(func=cmd_video)
    st = sub.add_parser("study", help="run a scenario and its [control] (one behaviour off, same seed) and compare")
    st.add_argument("scenario", help="scenario TOML file or built-in name")
    st.add_argument("--seed", type=int, default=None)
    st.add_argument("--duration", type=float, default=None)
    st.add_argument("--threads", type=int, default=None)
    st.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a scenario value in both runs (repeatable)")
    st.add_argument("--json", default=None, help="write the figures as JSON")
    st.set_defaults(func=cmd_study)
    s = sub.add_parser("scenarios", help="list the built-in scenarios")
    s.set_defaults(func=cmd_scenarios)
    pp = sub.add_parser("params", help="the declared [agent_model] and [hazard] parameters as Markdown tables (docs/scenario-format.md)")
    pp.set_defaults(func=cmd_params)
    d = sub.add_parser("demo", help="run the flagship scenario on built-in defaults and print a summary")
    d.add_argument("-o", "--output", default="runs/demo")
    d.add_argument("-q", "--quiet", action="store_true")
    d.set_defaults(func=cmd_demo)
    return p


def main(argv=None) -> int:
    from floodcrowd.errors import BlowUpError, FloodcrowdError, ScenarioError, exit_status, handle_stop_signals

    args = build_parser().parse_args(argv)
    handle_stop_signals()  # SIGTERM and SIGHUP stop a run as Ctrl-C does
    try:
        return args.func(args)
    except ScenarioError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except BlowUpError as e:
        print(f"error: {e}", file=sys.stderr)
        return 3
    except (FloodcrowdError, FileNotFoundError) as e:  # a missing run directory or file: the message names it
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as e:
        print(f"interrupted ({e or 'SIGINT'})", file=sys.stderr)
        return exit_status(e)


if __name__ == "__main__":
    sys.exit(main())
