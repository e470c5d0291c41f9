"""Crowd studies with published expectations (issue 4):

- :func:`bottleneck`: the flow of 100 people through a 1 m door (SPEC §S8;
  experiments 1.3–1.9 p/s, the JuPedSim anchor 1.04 p/s with CFSM defaults),
  with the time series of door crossings;
- :func:`river_crossing`: people wading into a calm and a fast river, and the
  depth and speed at which each one lost its footing, against the Xia et al.
  (2014) thresholds of its own body.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from floodcrowd.scenario import SCENARIO_DIR, load_scenario, read_toml_text, scenario_path
from floodcrowd.simulation import ACTIVE, EVACUATED, GONE, STATES, Simulation, State, outcome

DOOR_LINE_X = 10.125  # the middle of the door passage [10, 10.25] (as the anchor measures)


def worst_overlap(p: np.ndarray, r: np.ndarray) -> float:
    """Largest overlap of two bodies at positions ``p [(N, 2)]`` [m] with radii
    ``r [(N,)]`` [m], as a fraction of the smaller radius (negative: none touch)."""
    if len(p) < 2:
        return float("-inf")
    from scipy.spatial import cKDTree

    # only pairs closer than the two largest radii can touch (a town's 2,000
    # people: a dense N x N matrix per frame was most of a study's time)
    tree = cKDTree(p)
    pairs = tree.query_pairs(2.0 * float(r.max()), output_type="ndarray")
    if len(pairs) == 0:
        # none touch: the closest pair's (negative) overlap
        d, j = tree.query(p, k=2)
        return float(np.max((r + r[j[:, 1]] - d[:, 1]) / np.minimum(r, r[j[:, 1]])))
    a, b = pairs[:, 0], pairs[:, 1]
    d = np.linalg.norm(p[a] - p[b], axis=1)
    return float(np.max((r[a] + r[b] - d) / np.minimum(r[a], r[b])))


# a 1 m door's steady flow [P/s]: Seyfried et al. 2009, Kretz et al. 2006 (1.2-2.0)
BOTTLENECK_FLOW = (1.2, 2.0)
# the calm river's highest hazard rating against FD2320 at the imposed flow (relative)
CROSSING_HR_ERROR_MAX = 0.10


def bottleneck_passes(flows, tolerance: Optional[float] = None) -> bool:
    """Every seed's steady flow within :data:`BOTTLENECK_FLOW`, widened by ``tolerance`` [P/s]."""
    lo, hi = BOTTLENECK_FLOW
    w = tolerance or 0.0
    return all(lo - w <= j <= hi + w for j in flows)


@dataclass
class BottleneckResult:
    """Door crossings of one bottleneck run."""

    seed: int
    crossings: np.ndarray  # times of the door crossings [s], sorted
    n_agents: int
    worst_overlap: float  # largest overlap seen in any recorded frame [fraction of R]
    wall_s: float

    @property
    def flow(self) -> float:
        """Steady flow J = 80 / (t₉₀ − t₁₀) [persons/s] (the anchor's definition)."""
        t = self.crossings
        return float(80.0 / (t[89] - t[9])) if len(t) >= 90 else float("nan")

    def series(self, window: float = 5.0) -> list[tuple[float, int, float]]:
        """(time [s], crossings so far, flow over the last ``window`` s [p/s]) every second."""
        t = self.crossings
        end = float(np.ceil(t[-1])) if len(t) else 0.0
        out = []
        for s in np.arange(1.0, end + 1.0):
            n = int(np.searchsorted(t, s, side="right"))
            m = int(np.searchsorted(t, s - window, side="right"))
            out.append((float(s), n, (n - m) / window))
        return out


def bottleneck(seed: int = 0, scenario: Optional[Path] = None, rate: float = 50.0) -> BottleneckResult:
    """Run the bottleneck scenario with ``seed``; door crossings are taken from
    the positions every ``1/rate`` s (the first frame with x ≥ 10.125 m)."""
    import time

    sc = load_scenario(scenario or SCENARIO_DIR / "bottleneck.toml", overrides=[f"run.seed={seed}"])
    sim = Simulation(sc)
    n = sim.world.num_agents
    crossed = np.full(n, np.nan)
    worst = [0.0]
    radius = sim.agents.bodies["radius"]

    def frame(s: Simulation, k: int) -> None:
        p = s.agents.positions
        st = s.agents.state_codes
        new = np.isnan(crossed) & ((p[:, 0] >= DOOR_LINE_X) | (st == State.EXITED))
        crossed[new] = s.time
        active = np.isin(st, ACTIVE)
        worst[0] = max(worst[0], worst_overlap(p[active, :2], radius[active]))

    t0 = time.perf_counter()
    until = sc.run.duration
    sim.run(until=until, progress=False, on_frame=frame, output_rate=rate)
    return BottleneckResult(seed, np.sort(crossed[~np.isnan(crossed)]), n, worst[0], time.perf_counter() - t0)


def plot_bottleneck(results: list[BottleneckResult], path: Path) -> Path:
    """Cumulative crossings and windowed flow against time, one line per seed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for r in results:
        s = np.array(r.series())
        a.step(s[:, 0], s[:, 1], where="post", label=f"seed {r.seed}: J = {r.flow:.2f} p/s")
        b.plot(s[:, 0], s[:, 2], lw=1)
    a.set_xlabel("t [s]")
    a.set_ylabel("door crossings")
    a.legend(fontsize=8)
    b.axhspan(1.3, 1.9, color="tab:green", alpha=0.15, label="experiments, 1 m door (1.3–1.9 p/s)")
    b.axhline(1.04, color="k", ls="--", lw=1, label="JuPedSim CFSM defaults (1.04 p/s)")
    b.set_xlabel("t [s]")
    b.set_ylabel("flow over the last 5 s [p/s]")
    b.legend(fontsize=8)
    fig.suptitle("Bottleneck: 100 agents, 1 m door")
    from floodcrowd.report import save_figure

    return save_figure(fig, path, dpi=120)


@dataclass
class CrossingResult:
    """One river-crossing run: the river, and what happened to each agent."""

    name: str
    depth: float  # water depth set in the channel [m]
    speed: float  # river speed [m/s]
    rows: list[dict] = field(default_factory=list)  # one per agent
    land_use: str = "urban"  # the scenario's FD2320 land use
    particles: int = 0
    wall_s: float = 0.0
    simulated_s: float = 0.0

    @property
    def crossed(self) -> int:
        return sum(r["final_state"] == "safe" for r in self.rows)

    @property
    def unstable(self) -> int:
        return sum(r["lost_footing_t"] is not None for r in self.rows)


def river_crossing(
    depth: float,
    speed: float,
    agents: int = 10,
    spacing: float = 0.1,
    duration: float = 12.0,
    length: float = 12.0,
    seed: int = 0,
    name: Optional[str] = None,
    threads: Optional[int] = None,
    spin_up: Optional[float] = None,
    apart: Optional[float] = None,
    overrides: Sequence[str] = (),
) -> CrossingResult:
    """The river-crossing scenario with the river ``depth`` [m] flowing at
    ``speed`` [m/s] (initial block, inlet and outlet buffers), ``agents`` people,
    water ``spacing`` [m], a reach ``length`` [m] (the agents spawn at random on
    the near bank along its middle), ``spin_up`` [s] of water alone first
    (default: the scenario's); ``overrides`` (``KEY=VALUE``, as ``--set``) go
    last.

    With ``apart`` [m] the people stand instead in one line on the near bank
    (y = 2.5 m), one every ``apart`` metres from x = 2.5 m, and set off together;
    the reach is lengthened to 2.5 m past the last of them (``length`` is then a
    minimum). Crossing side by side, each walks in water the others have not
    touched: what one does to the river drifts downstream at ``speed`` and
    reaches the next one's path ``apart / speed`` seconds later, after that one
    has passed (6 s for 3 m in the calm 0.5 m/s river)."""
    import time

    import tomllib

    path = SCENARIO_DIR / "river_crossing.toml"
    if apart is not None:
        if not apart > 0:
            raise ValueError(f"river_crossing: apart = {apart} m; give a distance > 0 m between the crossers")
        xs = [2.5 + apart * k for k in range(agents)]
        length = max(length, xs[-1] + 2.5)
    over = [
        f"water.spacing={spacing}",
        f"water.blocks[0].max=[{length}, 8.5, {depth}]",
        f"water.blocks[0].velocity=[{speed}, 0.0, 0.0]",
        f"water.inlets[0].velocity=[{speed}, 0.0, 0.0]",
        f"water.inlets[0].surface={depth}",
        f"water.inlets[0].max=[{max(0.6, 3 * spacing)}, 8.5, 1.0]",
        f"water.outlets[0].velocity=[{speed}, 0.0, 0.0]",
        f"water.outlets[0].min=[{length - max(0.6, 3 * spacing)}, 3.5, -0.1]",
        f"water.outlets[0].max=[{length}, 8.5, 1.5]",
        f"domain.max=[{length}, 12.0, 3.0]",
        f"agents[0].goal_line=[[0.5, 10.0], [{length - 0.5}, 10.0]]",
        f"run.seed={seed}",
        f"run.duration={duration}",
    ]
    if spin_up is not None:
        over.append(f"run.spin_up={spin_up}")
    if apart is None:  # at random on the near bank along the reach's middle
        spawn = f"[[1.5, 2.0], [{length - 1.5}, 2.0], [{length - 1.5}, 3.3], [1.5, 3.3]]"
        sc = load_scenario(path, overrides=over + [f"agents[0].count={agents}", f"agents[0].spawn={spawn}", *overrides])
    else:  # one line on the near bank: explicit positions instead of the spawn polygon
        data = tomllib.loads(read_toml_text(path))
        crossers = data["agents"][0]
        for key in ("spawn", "count", "min_distance"):
            crossers.pop(key)
        crossers["positions"] = [[x, 2.5] for x in xs]
        sc = load_scenario(data, overrides=over + list(overrides))
    sim = Simulation(sc, threads)
    t0 = time.perf_counter()
    sim.run(until=duration, progress=False)
    wall = time.perf_counter() - t0
    res = CrossingResult(
        name or f"{depth} m at {speed} m/s",
        depth,
        speed,
        particles=sim.world.num_particles,
        wall_s=wall,
        simulated_s=duration,
        land_use=sc.agent_model.land_use,
    )
    bodies = sim.agents.bodies
    states = sim.agents.states
    ev = sim.agents.events()
    falls = ev[ev["to"].isin(["unstable", "swept"])].groupby("agent").first() if len(ev) else None
    for i, inst in enumerate(sim.agents.instabilities()):  # agent ids are their indices
        where = (float(falls.loc[i, "x"]), float(falls.loc[i, "y"]), float(falls.loc[i, "z"])) if falls is not None and i in falls.index else None
        res.rows.append(
            {
                "agent": i,
                "height_m": float(bodies["height"][i]),
                "mass_kg": float(bodies["mass"][i]),
                "final_state": str(states[i]),
                "lost_footing_t": None if inst is None else inst["time"],
                "depth_m": None if inst is None else inst["depth"],
                "speed_m_s": None if inst is None else inst["speed"],
                "xia_sliding_m_s": None if inst is None else inst["sliding"],
                "xia_toppling_m_s": None if inst is None else inst["toppling"],
                "max_hazard": float(sim.agents.max_hazard[i]),
                "lost_footing_at": where,
            }
        )
    return res


def format_crossing(results: list[CrossingResult]) -> str:
    """A Markdown table, one row per agent of every run."""
    lines = [
        "| river | agent | H [m] | m [kg] | end state | lost footing at t [s] | depth [m] | flow [m/s] | Xia U_c,s [m/s] | Xia U_c,t [m/s] | max HR |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    f = lambda v, p=2: "" if v is None else f"{v:.{p}f}"  # noqa: E731
    for r in results:
        for row in r.rows:
            lines.append(
                f"| {r.name} | {row['agent']} | {row['height_m']:.2f} | {row['mass_kg']:.0f} | {row['final_state']} | "
                f"{f(row['lost_footing_t'], 1)} | {f(row['depth_m'])} | {f(row['speed_m_s'])} | {f(row['xia_sliding_m_s'])} | "
                f"{f(row['xia_toppling_m_s'])} | {row['max_hazard']:.2f} |"
            )
    return "\n".join(lines)


def write_crossing_csv(results: list[CrossingResult], path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        w = None
        for r in results:
            for row in r.rows:
                row = {"river": r.name, "river_depth_m": r.depth, "river_speed_m_s": r.speed, **row}
                if w is None:
                    w = csv.DictWriter(fh, fieldnames=list(row))
                    w.writeheader()
                w.writerow(row)
    return path


def study(
    scenario,
    seed: Optional[int] = None,
    duration: Optional[float] = None,
    rate: Optional[float] = None,
    threads: Optional[int] = None,
    overrides: Sequence[str] = (),
) -> list[dict]:
    """Run a scenario and its ``[control]`` (the same seed, one behaviour switched
    off) and return one dict of figures per run: fraction safe (and its series),
    mean time to safety, replans, agents that reacted to a hazard, the largest
    overlap of two bodies [fraction of R], steps inside a building, and whether
    any safe zone ended over capacity, measured ``rate`` times per simulated
    second [1/s] (default: 5, or the scenario's own output rate where lower:
    the town's every 5 s). ``overrides`` (``KEY=VALUE``, as ``--set``) apply
    to both runs."""
    import time

    from floodcrowd._floodcrowd import points_in_ring  # the core's point-in-polygon

    path = scenario_path(scenario)
    base = [] if seed is None else [f"run.seed={seed}"]
    if duration is not None:
        base.append(f"run.duration={duration}")
    base += list(overrides)
    sc0 = load_scenario(path, overrides=base)
    if sc0.control is None:
        raise ValueError(f"{path}: no [control] table: nothing to compare with")
    rate = rate if rate is not None else min(5.0, float(sc0.run.output_rate))
    out = []
    ctl = sc0.control
    # the hazard region: fixed by [control], or the whirlpool area the detector
    # finds in the behaviour-on run (its first flagged area: centre and
    # DetectionR), used for both runs
    region = None if ctl.region_center is None else (np.asarray(ctl.region_center, dtype=float), float(ctl.region_radius))
    verdicts = []  # per run, each person's verdict (for the window's crossers, issue 35)
    for label, extra in (("behaviour on", []), (f"control: {sc0.control.description}", sc0.control.set)):
        sc = load_scenario(path, overrides=base + list(extra))
        sim = Simulation(sc, threads)
        n = sim.world.num_agents
        windows = len(sim.world.windows())
        entered = np.full(n, np.nan)  # when each first became a body in a window's water [s]
        # what each met while in a window's box (the first run's boxes, in both runs):
        # the largest depth [m], flow speed [m/s] and water force [N] while upright
        boxes = [(np.asarray(w.min, dtype=float), np.asarray(w.max, dtype=float)) for w in sc0.windows]
        met = np.zeros((n, 3))
        feet = [np.asarray(b.polygon, dtype=float) for b in sc.buildings]
        r = sim.agents.bodies["radius"]
        series, worst, inside = [], [0.0], [0]
        reacted = {1: np.zeros(n, dtype=bool), 2: np.zeros(n, dtype=bool)}  # whirlpool, level drop
        beyond = np.zeros(n, dtype=bool)
        line = ctl.count_beyond_x
        track = []  # (time [s], positions, states) per frame, for the region afterwards

        def frame(s, k):
            st = s.agents.state_codes
            series.append((s.time, float(np.mean(st == State.SAFE))))
            p = s.agents.positions[:, :2]
            act = np.isin(st, ACTIVE)
            worst[0] = max(worst[0], worst_overlap(p[act], r[act]))
            for f in feet:
                inside[0] += int(points_in_ring(f, np.ascontiguousarray(p[~np.isin(st, GONE)], dtype=float)).sum())
            for kind, seen in reacted.items():
                seen |= s.agents.behaviour["reacting"] == kind
            for j in range(windows):
                ins = s.world.window_inside(j)
                entered[np.isnan(entered) & ins] = s.time
            if boxes:
                inb = np.zeros(n, dtype=bool)
                for lo, hi in boxes:
                    inb |= np.all((p >= lo) & (p <= hi), axis=1)
                inb &= np.isin(st, (State.WALKING, State.WADING))
                if inb.any():
                    wf = np.linalg.norm(s.agents.water_force[:, :2], axis=1)
                    for c, v in enumerate((s.agents.depth, s.agents.flow_speed, wf)):
                        met[inb, c] = np.maximum(met[inb, c], v[inb])
            if line is not None:
                beyond[:] |= (p[:, 0] > line) & np.isin(st, (State.WADING, State.UNSTABLE, State.SWEPT))  # in the water beyond the line
            if ctl.region is not None or region is not None:
                track.append((s.time, p.copy(), st.copy()))
            if ctl.region == "whirlpool" and region is None and label == "behaviour on":
                hz = s.hazard_fields()
                if hz is not None and hz["whirlpool"].any():
                    cell = int(np.flatnonzero(hz["whirlpool"].ravel())[0])
                    centre = hz["points"][int(hz["whirlpool_point"].ravel()[cell])]
                    found[0] = (np.asarray(centre, dtype=float), float(hz["detection_radius"]))

        found = [None]

        t0 = time.perf_counter()
        sim.run(progress=False, on_frame=frame, output_rate=rate)
        if region is None and found[0] is not None:
            region = found[0]
        left_at = np.full(n, np.nan)  # first time outside the hazard region [s]
        if region is not None:
            for t, p, st in track:
                out_now = (np.hypot(p[:, 0] - region[0][0], p[:, 1] - region[0][1]) > region[1]) | np.isin(st, EVACUATED)
                left_at[np.isnan(left_at) & out_now] = t
        o = outcome(sim)
        inst = sim.agents.instabilities()
        verdicts.append(
            {
                "state": [STATES[c] for c in sim.agents.state_codes],
                "lost_footing_at_s": [None if x is None else float(x["time"]) for x in inst],
                "lost_footing_in": [None if x is None else (round(float(x["depth"]), 3), round(float(x["speed"]), 3)) for x in inst],
                "max_hazard": sim.agents.max_hazard.tolist(),
                "entered": entered,
                "met": met,
            }
        )
        occ = sim.safe_zone_occupants()
        caps = np.array([z.capacity for z in sc.safe_zones])
        out.append(
            {
                "run": label,
                "agents": n,
                "safe": o["safe"],
                "fraction_safe": o["safe"] / n if n else float("nan"),
                "mean_time_to_safety_s": o["mean_time_to_safety_s"] if np.isfinite(o["mean_time_to_safety_s"]) else None,
                "replans": int(sim.agents.behaviour["replans"].sum()),
                "reacted_to_hazard": int((reacted[1] | reacted[2]).sum()),
                "reacted_to_whirlpool": int(reacted[1].sum()),
                "reacted_to_drop": int(reacted[2].sum()),
                "lost_footing": o["lost_footing"],
                "carried_away": o["carried_away"],
                # issue 33: those lost where they sheltered, and those upstairs in a refuge at the end
                "casualty": o["casualty"],
                "upstairs": int(sum(int(occ[k]) for k, z in enumerate(sc.safe_zones) if z.refuge)),
                "worst_overlap_R": worst[0],
                "positions_inside_buildings": inside[0],
                "over_capacity": bool((occ > caps).any()) if len(caps) else False,
                "beyond_x": None if line is None else int(beyond.sum()),
                "line_x": line,
                "left_region": None if region is None else int(np.isfinite(left_at).sum()),
                "mean_time_to_leave_region_s": float(np.nanmean(left_at)) if np.isfinite(left_at).any() else None,
                "region_radius": None if region is None else region[1],
                "region_center": None if region is None else [float(v) for v in region[0]],
                "series": series,
                "wall_s": time.perf_counter() - t0,
            }
        )
    crossed = np.flatnonzero(np.isfinite(verdicts[0]["entered"]))
    if len(crossed) and len(verdicts) == 2:
        # each person who was a body in a window's water: the verdict with the
        # window (3D water there) and in the control without it (the flood's)
        def verdict(v, i):
            d, u, f = (round(float(x), 3) for x in v["met"][i])
            return {
                "state": v["state"][i],
                "lost_footing_at_s": v["lost_footing_at_s"][i],
                "max_hazard": round(float(v["max_hazard"][i]), 3),
                # the depth [m] and flow speed [m/s] it met when it lost its footing (Xia 2014)
                "lost_footing_in": v["lost_footing_in"][i],
                "in_box_upright": {"max_depth_m": d, "max_flow_speed_m_s": u, "max_water_force_n": f},
            }

        out[0]["window_crossers"] = [
            {"agent": int(i), "entered_at_s": float(verdicts[0]["entered"][i]), "with_window": verdict(verdicts[0], i), "without": verdict(verdicts[1], i)}
            for i in crossed
        ]
    return out


def format_study(name: str, runs: list[dict]) -> str:
    keys = [
        ("fraction safe", lambda r: f"{r['fraction_safe']:.2f} ({r['safe']}/{r['agents']})"),
        ("mean time to safety [s]", lambda r: "" if r["mean_time_to_safety_s"] is None else f"{r['mean_time_to_safety_s']:.1f}"),
        ("replans", lambda r: str(r["replans"])),
        ("reacted to a hazard (whirlpool, level drop)", lambda r: f"{r['reacted_to_hazard']} ({r['reacted_to_whirlpool']}, {r['reacted_to_drop']})"),
        ("lost footing", lambda r: str(r["lost_footing"])),
        ("carried away by the water", lambda r: str(r["carried_away"])),
        ("upstairs in a refuge / lost where they sheltered", lambda r: f"{r.get('upstairs', 0)} / {r.get('casualty', 0)}"),
        ("in the water beyond x", lambda r: "" if r["beyond_x"] is None else f"{r['beyond_x']} (x > {r['line_x']} m)"),
        ("out of the hazard region", lambda r: "" if r["left_region"] is None else f"{r['left_region']}/{r['agents']} (r > {r['region_radius']} m)"),
        ("mean time to leave it [s]", lambda r: "" if r["mean_time_to_leave_region_s"] is None else f"{r['mean_time_to_leave_region_s']:.1f}"),
        ("worst overlap [R]", lambda r: f"{r['worst_overlap_R']:.3f}"),
        ("positions inside buildings", lambda r: str(r["positions_inside_buildings"])),
        ("a zone over capacity", lambda r: str(r["over_capacity"])),
        ("wall [s]", lambda r: f"{r['wall_s']:.1f}"),
    ]
    lines = [f"| {name} | " + " | ".join(r["run"] for r in runs) + " |", "|---|" + "---|" * len(runs)]
    for k, f in keys:
        lines.append(f"| {k} | " + " | ".join(f(r) for r in runs) + " |")
    # fraction safe at quarters of the run
    t_end = runs[0]["series"][-1][0] if runs[0]["series"] else 0
    for q in (0.25, 0.5, 0.75):
        t = q * t_end
        vals = []
        for r in runs:
            s = [f for (tt, f) in r["series"] if tt <= t + 1e-9]
            vals.append(f"{s[-1]:.2f}" if s else "")
        lines.append(f"| fraction safe at t = {t:.0f} s | " + " | ".join(vals) + " |")
    crossers = runs[0].get("window_crossers")
    if crossers:
        # issue 35: per person who crossed a window of 3D water, the verdict there and on the flood alone
        lost = [sum((c[k]["lost_footing_at_s"] is not None) for c in crossers) for k in ("with_window", "without")]
        differ = sum((c["with_window"]["lost_footing_at_s"] is None) != (c["without"]["lost_footing_at_s"] is None) for c in crossers)
        both = [c for c in crossers if c["with_window"]["lost_footing_at_s"] is not None and c["without"]["lost_footing_at_s"] is not None]
        shift = [c["with_window"]["lost_footing_at_s"] - c["without"]["lost_footing_at_s"] for c in both]
        when = f"; where both lost it, {min(shift):+.1f} to {max(shift):+.1f} s with the window" if shift else ""
        lines += [
            "",
            f"{len(crossers)} crossed a window of 3D water: lost footing {lost[0]} with it, {lost[1]} on the flood alone; "
            f"the verdict differs for {differ}{when}",
            "",
            "| agent | entered [s] | with the window: state, lost footing at [s] (in depth, flow), largest HR; in the box upright "
            "(every frame): depth [m], flow [m/s], force [N] | flood alone: the same |",
            "|---|---|---|---|",
        ]

        def cell(v):
            at = "-"
            if v["lost_footing_at_s"] is not None:
                dl, ul = v["lost_footing_in"]
                at = f"{v['lost_footing_at_s']:.1f} (in {dl:.2f} m at {ul:.2f} m/s)"
            m = v["in_box_upright"]
            return f"{v['state']}, {at}, {v['max_hazard']:.2f}; {m['max_depth_m']:.2f}, {m['max_flow_speed_m_s']:.2f}, {m['max_water_force_n']:.0f}"

        for c in crossers:
            lines.append(f"| {c['agent']} | {c['entered_at_s']:.1f} | {cell(c['with_window'])} | {cell(c['without'])} |")
    return "\n".join(lines)
