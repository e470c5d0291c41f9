"""The RiMEA verification of the crowd model (issue 30), written from the
guideline's own test definitions (RiMEA, *Richtlinie für Mikroskopische
Entfluchtungsanalysen*, version 3.0.0, 2016, tests 1–15), plus the
fundamental diagram against Weidmann (1993), door flows against the
bottleneck experiments and a counterflow.

Each test builds its scene as a scenario (no water), runs it, measures what
the guideline says to measure and applies the criterion the guideline states;
where it states only an expectation, the criterion written here says how the
expectation is read (docs/crowd.md has the table). Where a scene differs from
the guideline (fewer people where the guideline's would pack the 0.25 m bodies
tighter than they can stand, a periodic corridor for the 1000 m one), the
test's ``note`` says so.

``run_all(quick=True)`` runs smaller scenes (fewer people, shorter corridors)
for the test suite; ``floodcrowd validate rimea`` runs the full ones.
"""

from __future__ import annotations

import contextlib
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from floodcrowd.scenario import load_scenario
from floodcrowd.simulation import ACTIVE, Simulation, State

R = 0.25  # the default body radius [m]


def weidmann(rho, v0: float = 1.34, gamma: float = 1.913, rho_max: float = 5.4):
    """Weidmann's (1993) walking speed [m/s] at density ``rho`` [P/m²] (REFERENCES §4)."""
    rho = np.asarray(rho, dtype=float)
    return np.where(rho < rho_max, v0 * (1.0 - np.exp(-gamma * (1.0 / np.maximum(rho, 1e-9) - 1.0 / rho_max))), 0.0)


@dataclass
class TestResult:
    """One verification test: what it checks, what it measured, its verdict."""

    key: str  # "1" … "15", "fd", "doors", "counterflow"
    name: str
    criterion: str
    passed: Optional[bool]  # None: not applicable
    values: dict = field(default_factory=dict)
    verdict: str = ""
    note: str = ""
    wall_s: float = 0.0

    def as_dict(self) -> dict:
        return {
            "key": self.key,
            "name": self.name,
            "criterion": self.criterion,
            "passed": self.passed,
            "values": self.values,
            "verdict": self.verdict,
            "note": self.note,
            "wall_s": self.wall_s,
        }


@dataclass
class Frames:
    """Positions ``[(F, A, 2)]`` [m], velocities ``[(F, A, 2)]`` [m/s] and state codes ``[(F, A)]`` every ``1/rate`` s."""

    t: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    state: np.ndarray
    sim: Simulation
    overlap: float  # largest overlap of two active bodies seen after the start [fraction of R]

    def longest_standstill(self, after: float = 0.0) -> float:
        """The longest time [s] any active agent stood (below 0.05 m/s) after ``after`` [s]:
        in a queue that moves it is seconds; a deadlock keeps it to the end."""
        if len(self.t) < 2:
            return 0.0
        dt = float(np.median(np.diff(self.t)))
        still = (np.linalg.norm(self.vel, axis=2) < 0.05) & np.isin(self.state, ACTIVE) & (self.t >= after)[:, None]
        run_, best = np.zeros(still.shape[1]), 0.0
        for row in still:
            run_ = np.where(row, run_ + dt, 0.0)
            best = max(best, float(run_.max()))
        return best


# ------------------------------------------------------------------ scenes
def scene(
    outer,
    agents: list[dict],
    *,
    holes=(),
    duration: float = 300.0,
    stairs=(),
    periodic=(),
    zones=(),
    seed: int = 0,
    overrides=(),
):
    """A crowd-only scenario on the walkable polygon ``outer`` [m]; ``zones``: polygons [m] where people
    leave the scene on entering (an exit's area beyond its line: a point goal shared by many is a queue of its own)."""
    o = np.asarray(outer, float)
    lo, hi = o.min(axis=0), o.max(axis=0)
    pad = 0.0 if periodic else 1.0
    data = {
        "meta": {"name": "rimea"},
        "run": {"duration": duration, "seed": seed},
        "domain": {"min": [lo[0] - pad, lo[1] - pad, 0.0], "max": [hi[0] + pad, hi[1] + pad, 3.0], "closed": [], "periodic": list(periodic)},
        "navigation": {"outer": [list(map(float, p)) for p in outer], "holes": [[list(map(float, p)) for p in h] for h in holes]},
        "agents": agents,
        "stairs": list(stairs),
        "safe_zones": [{"polygon": [list(map(float, p)) for p in z], "capacity": 100000, "name": f"exit {k}"} for k, z in enumerate(zones)],
    }
    return load_scenario(data, overrides=list(overrides))


def run(sc, rate: float = 10.0, until: Optional[float] = None, stop_when_out: bool = True) -> Frames:
    """Run ``sc`` and record every ``1/rate`` s, stopping once nobody is active."""
    from floodcrowd.studies import worst_overlap

    sim = Simulation(sc)
    r = sim.agents.bodies["radius"]
    t, pos, vel, st = [], [], [], []
    worst = [-1.0]

    def frame(s: Simulation, k: int) -> None:
        p, v, c = s.agents.positions, s.agents.velocities, s.agents.state_codes
        t.append(s.time)
        pos.append(p[:, :2].copy())
        vel.append(v[:, :2].copy())
        st.append(c.copy())
        act = np.isin(c, ACTIVE)
        # from the first step on (a start the scene packs tighter is the scene's, not the model's)
        if act.sum() > 1 and k > 0:
            worst[0] = max(worst[0], worst_overlap(p[act, :2], r[act]))
        if stop_when_out and not act.any():
            raise StopIteration

    with contextlib.suppress(StopIteration):
        sim.run(until=until, progress=False, on_frame=frame, output_rate=rate)
    return Frames(np.array(t), np.array(pos), np.array(vel), np.array(st), sim, worst[0])


def crossing_times(fr: Frames, test: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """When each agent first satisfies ``test(positions [(A, 2)]) -> [(A,) bool]`` (or left on foot), NaN if never."""
    out = np.full(fr.pos.shape[1], np.nan)
    for k in range(len(fr.t)):
        new = np.isnan(out) & (test(fr.pos[k]) | (fr.state[k] == State.EXITED))
        out[new] = fr.t[k]
    return out


def steady_flow(t: np.ndarray, lo: float = 0.1, hi: float = 0.9) -> float:
    """Flow [P/s] between the ``lo`` and ``hi`` shares of the crossings ``t``."""
    t = np.sort(t[np.isfinite(t)])
    if len(t) < 10:
        return float("nan")
    a, b = int(lo * len(t)), int(hi * len(t)) - 1
    return float((b - a) / (t[b] - t[a])) if t[b] > t[a] else float("nan")


def density_in(fr: Frames, box) -> np.ndarray:
    """Persons per m² of active bodies in the box ``((x0, y0), (x1, y1))`` per frame."""
    (x0, y0), (x1, y1) = box
    p = fr.pos
    act = np.isin(fr.state, ACTIVE)
    inside = act & (p[..., 0] >= x0) & (p[..., 0] <= x1) & (p[..., 1] >= y0) & (p[..., 1] <= y1)
    return inside.sum(axis=1) / ((x1 - x0) * (y1 - y0))


def box(x0, y0, x1, y1):
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def union_outer(*rects) -> list:
    """The outline of the union of rectangles ``(x0, y0, x1, y1)`` (one polygon, no holes)."""
    import shapely
    from shapely.geometry import box as sbox

    u = shapely.union_all([sbox(*r) for r in rects]).normalize()
    u = shapely.simplify(u, 1e-9)
    if u.geom_type != "Polygon" or len(u.interiors):
        raise ValueError("the rectangles must make one polygon without holes")
    return [list(p) for p in list(u.exterior.coords)[:-1]]


def _timed(f):
    def wrap(*a, **k) -> TestResult:
        t0 = time.perf_counter()
        r = f(*a, **k)
        r.wall_s = time.perf_counter() - t0
        return r

    wrap.__name__ = f.__name__
    wrap.__doc__ = f.__doc__
    return wrap


def _band(v, lo, hi) -> bool:
    return bool(np.isfinite(v) and lo <= v <= hi)


# ------------------------------------------------------------------ tests 1-3
@_timed
def test_1(quick: bool = False) -> TestResult:
    """Test 1: one person at 1.33 m/s along a 2 m × 40 m corridor takes 26–34 s."""
    fr = run(scene(box(-2, 0, 42, 2), [{"positions": [[-1.0, 1.0]], "goal": [41.5, 1.0], "arrival": "exit", "speed": 1.33}]))
    t0 = crossing_times(fr, lambda p: p[:, 0] >= 0.0)[0]
    t1 = crossing_times(fr, lambda p: p[:, 0] >= 40.0)[0]
    T = t1 - t0
    ok = _band(T, 26.0, 34.0)
    return TestResult("1", "Speed in a corridor", "40 m at 1.33 m/s in 26–34 s", ok, {"travel_time_s": T}, f"40 m in {T:.2f} s")


def _stairs(up: bool) -> TestResult:
    # a flight of 8 m run and 6 m rise (10 m along the incline), 2 m wide, between 2 m landings
    share = 0.5 if up else 0.6
    flight = {"polygon": box(0, 0, 8, 2), "up": [1.0 if up else -1.0, 0.0], "rise": 6.0}
    fr = run(scene(box(-2, 0, 10, 2), [{"positions": [[-1.5, 1.0]], "goal": [9.5, 1.0], "arrival": "exit", "speed": 1.34}], stairs=[flight]))
    t0 = crossing_times(fr, lambda p: p[:, 0] >= 0.0)[0]
    t1 = crossing_times(fr, lambda p: p[:, 0] >= 8.0)[0]
    T = t1 - t0
    v = share * 1.34  # along the incline
    lo, hi = 10.0 / (1.05 * v), 10.0 / (0.95 * v)
    key, what = ("2", "up") if up else ("3", "down")
    return TestResult(
        key,
        f"Speed {what} stairs",
        f"10 m along the incline at {v:.2f} m/s ({share} of 1.34, Fruin 1971) within ±5 % of the speed: {lo:.2f}–{hi:.2f} s",
        _band(T, lo, hi),
        {"travel_time_s": T, "stair_speed_m_s": v, "horizontal_speed_m_s": 8.0 / T if T > 0 else None},
        f"10 m of stairs {what} in {T:.2f} s ({10.0 / T:.2f} m/s along the incline)",
        "the guideline leaves the stair speed to the model; 1.05 / 0.95 of the speed is test 1's tolerance",
    )


@_timed
def test_2(quick: bool = False) -> TestResult:
    """Test 2: speed up a flight of stairs (10 m along the incline)."""
    return _stairs(True)


@_timed
def test_3(quick: bool = False) -> TestResult:
    """Test 3: speed down a flight of stairs (10 m along the incline)."""
    return _stairs(False)


# ------------------------------------------------------------------ test 4: the fundamental diagram
def amorphous(n: int, L: float, W: float, seed: int = 0, margin: float = 0.3, sweeps: int = 400) -> list:
    """``n`` positions at random in a corridor periodic along x (``L × W`` [m]),
    pushed apart until no two bodies of radius R overlap (each overlapping pair
    apart by half the excess each, the corridor's walls ``margin`` away): a
    crowd without lanes or rows, as a 2D crowd stands, for the fundamental
    diagram (a lattice starts the csm in lanes it keeps, docs/crowd.md)."""
    from scipy.spatial import cKDTree

    rng = np.random.default_rng(seed)
    p = np.column_stack([rng.uniform(0, L, n), rng.uniform(margin, W - margin, n)])
    d0 = 2 * R * 1.005
    for _ in range(sweeps):
        img = np.vstack([p, p + [L, 0], p - [L, 0]])
        pairs = cKDTree(img).query_pairs(d0, output_type="ndarray")
        pairs = pairs[(pairs[:, 0] < n) | (pairs[:, 1] < n)]
        if len(pairs) == 0:
            break
        a, b = pairs[:, 0], pairs[:, 1]
        dv = img[a] - img[b]
        d = np.linalg.norm(dv, axis=1)
        push = (dv / np.maximum(d, 1e-9)[:, None]) * (0.5 * (d0 - d))[:, None] * 1.01
        move = np.zeros_like(p)
        np.add.at(move, a % n, push)
        np.add.at(move, b % n, -push)
        p += move
        p[:, 0] %= L
        p[:, 1] = np.clip(p[:, 1], margin, W - margin)
    return p.tolist()


def block(n: int, x0: float, y0: float, x1: float, y1: float, seed: int = 0, margin: float = 0.3) -> list:
    """``n`` positions on a staggered lattice filling the box (``margin`` [m]
    from its edges, jittered by ±3 mm): even rows of ``per`` points ``dx``
    apart, odd rows of ``per − 1`` at their midpoints, the rows ``dy`` apart,
    chosen for the widest spacing: for the start areas that RiMEA packs
    tighter than random placement can."""
    L, W = x1 - x0 - 2 * margin, y1 - y0 - 2 * margin
    best = None
    for rows in range(1, n + 1):
        dy = W / (rows - 1) if rows > 1 else math.inf
        even, odd = (rows + 1) // 2, rows // 2
        per = max(1, math.ceil((n + odd) / rows))  # even * per + odd * (per - 1) >= n
        while even * per + odd * (per - 1) < n:
            per += 1
        dx = L / (per - 1) if per > 1 else math.inf
        d = min(dx, math.hypot(dx / 2, dy) if rows > 1 else math.inf, 2 * dy if rows > 2 else math.inf)
        if per == 1 and rows == 1:
            d = math.inf
        if best is None or d > best[0]:
            best = (d, rows, per, dx, dy)
    d, rows, per, dx, dy = best
    if d < 2 * R:
        raise ValueError(f"{n} bodies of {R} m do not fit {x1 - x0} m × {y1 - y0} m")
    pts = []
    for r in range(rows):
        y = y0 + margin + (r * dy if rows > 1 else W / 2)
        xs = [k * dx for k in range(per)] if r % 2 == 0 else [(k + 0.5) * dx for k in range(per - 1)]
        pts += [[x0 + margin + (x if per > 1 else L / 2), y] for x in xs]
    rng = np.random.default_rng(seed)
    return (np.array(pts[:n]) + rng.uniform(-0.003, 0.003, (n, 2))).tolist()


def fd_point(rho: float, L: float = 20.0, W: float = 4.0, warm: float = 10.0, measure: float = 60.0, seed: int = 0, overrides=()) -> dict:
    """Walkers at density ``rho`` [P/m²] in a periodic corridor ``L × W`` [m],
    free speeds uniform in 1.2–1.4 m/s (RiMEA 4: "as equal as possible, e.g.
    1.2–1.4 m/s"):
    the mean speed along the corridor [m/s] over ``measure`` s after ``warm`` s
    (RiMEA 4: 60 s after the first 10 s), classical method over the whole
    corridor (the periodic corridor holds the density exactly) and in a
    2 m × 2 m area at its middle (RiMEA's measuring area)."""
    n = int(round(rho * L * W))
    sc = scene(
        box(0, 0, L, W),
        [{"positions": amorphous(n, L, W, seed=seed), "direction": [1.0, 0.0], "speed": {"distribution": "uniform", "min": 1.2, "max": 1.4}}],
        periodic=["x"],
        duration=warm + measure,
        seed=seed,
        overrides=overrides,
    )
    fr = run(sc, rate=5.0, stop_when_out=False)
    late = fr.t >= warm
    v = fr.vel[late, :, 0]
    p = fr.pos[late]
    area = (np.abs(p[..., 0] - L / 2) <= 1.0) & (np.abs(p[..., 1] - W / 2) <= 1.0)
    v_area = float(v[area].mean()) if area.any() else float("nan")
    return {
        "density": n / (L * W),
        "speed": float(v.mean()),
        "area_density": float(area.sum(axis=1).mean() / 4.0),
        "area_speed": v_area,
        "agents": n,
        "overlap": fr.overlap,
    }


@_timed
def test_4(quick: bool = False) -> TestResult:
    """Test 4: the fundamental diagram in a periodic corridor (and its RMS against Weidmann 1993)."""
    rhos = [0.5, 1.0, 2.0, 3.0, 4.0] if quick else [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0]
    seeds = [0] if quick else [0, 1]
    pts = []
    for r in rhos:
        runs = [fd_point(r, measure=20.0 if quick else 60.0, seed=s) for s in seeds]
        pts.append({k: float(np.mean([q[k] for q in runs])) for k in runs[0]})
    rho = np.array([p["density"] for p in pts])
    v = np.array([p["speed"] for p in pts])
    rmse = float(np.sqrt(np.mean((v - weidmann(rho)) ** 2)))
    falls = bool(np.all(np.diff(v) <= 0.01))
    return TestResult(
        "4",
        "Fundamental diagram",
        "the guideline asks for the diagram (no bound): it is measured, and the speed falls with the density",
        falls,
        {"points": pts, "fd_rmse_weidmann": rmse, "speed_at_2": float(np.interp(2.0, rho, v)), "seeds": seeds},
        f"speed falls from {v[0]:.2f} to {v[-1]:.2f} m/s over {rho[0]:.1f}–{rho[-1]:.1f} P/m²; {np.interp(2.0, rho, v):.2f} m/s at 2 P/m² "
        f"(Weidmann {float(weidmann(2.0)):.2f})",
        "a periodic corridor of 20 m × 4 m stands for RiMEA's 1000 m × 10 m; free speeds 1.2–1.4 m/s; people start at random, "
        "pushed apart (no lanes); "
        "5 and 6 P/m² are beyond the packing of 0.25 m bodies (4.6 P/m²)",
    )


def fd_against_weidmann(fd: TestResult) -> TestResult:
    """Beyond RiMEA: the fundamental diagram of test 4 against Weidmann (1993), RMS ≤ 0.15 m/s over 0.5–4 P/m²."""
    rmse = fd.values.get("fd_rmse_weidmann", float("nan"))
    pts = fd.values.get("points", [])
    worst = max(pts, key=lambda p: abs(p["speed"] - float(weidmann(p["density"])))) if pts else None
    return TestResult(
        "fd",
        "Fundamental diagram against Weidmann",
        "RMS against Weidmann (1993) ≤ 0.15 m/s over 0.5–4 P/m² (issue 30)",
        bool(rmse <= 0.15),
        {"fd_rmse_weidmann": rmse},
        f"RMS {rmse:.3f} m/s"
        + (f"; largest gap at {worst['density']:.1f} P/m²: {worst['speed']:.2f} against {float(weidmann(worst['density'])):.2f} m/s" if worst else ""),
        wall_s=0.0,
    )


# ------------------------------------------------------------------ test 5: pre-movement
@_timed
def test_5(quick: bool = False) -> TestResult:
    """Test 5: ten people in an 8 m × 5 m room set off at their pre-movement times (uniform 10–100 s)."""
    rng = np.random.default_rng(5)
    delays = np.sort(rng.uniform(10.0, 100.0, 10))
    pos = [[1.0 + 1.5 * (k % 5), 1.25 + 2.5 * (k // 5)] for k in range(10)]
    outer = union_outer((0, 0, 8, 5), (8, 2, 8.25, 3), (8.25, 0, 12, 5))
    groups = [{"positions": [pos[k]], "goal": [11.5, 2.5], "arrival": "exit", "premovement": float(delays[k])} for k in range(10)]
    fr = run(scene(outer, groups, duration=130.0), rate=20.0)
    moved = np.full(10, np.nan)
    for k in range(len(fr.t)):
        sp = np.linalg.norm(fr.vel[k], axis=1)
        new = np.isnan(moved) & (sp > 0.05)
        moved[new] = fr.t[k]
    err = moved - delays
    ok = bool(np.all(np.isfinite(err)) and np.all(err >= -1e-9) and np.all(err <= 0.2))
    return TestResult(
        "5",
        "Pre-movement time",
        "each of 10 people sets off at its pre-movement time (uniform 10–100 s), not before and within 0.2 s after",
        ok,
        {"delays_s": delays.tolist(), "set_off_s": moved.tolist(), "worst_lag_s": float(np.nanmax(np.abs(err)))},
        f"set off within {np.nanmax(err):.2f} s after their times, none early",
    )


# ------------------------------------------------------------------ test 6: corner
@_timed
def test_6(quick: bool = False) -> TestResult:
    """Test 6: twenty people walk round a left-hand corner of a 2 m wide corridor without passing through its walls."""
    outer = [[0, 0], [12, 0], [12, 12], [10, 12], [10, 2], [0, 2]]
    fr = run(scene(outer, [{"positions": [[0.3 + 0.6 * k, 0.5 + 1.0 * r] for r in range(2) for k in range(10)], "goal": [11, 11.6], "arrival": "exit"}]))
    p = fr.pos
    act = np.isin(fr.state, ACTIVE)
    # the body into the wall block inside the corner (x < 10, y > 2) by more than 5 % of its radius:
    # R minus the centre's distance to the block (negative inside it), or its centre out of the corridor
    ox, oy = np.maximum(p[..., 0] - 10.0, 0.0), np.maximum(2.0 - p[..., 1], 0.0)
    inside = (ox == 0) & (oy == 0)
    dist = np.where(inside, -np.minimum(10.0 - p[..., 0], p[..., 1] - 2.0), np.hypot(ox, oy))
    worst = float(np.max(np.where(act, R - dist, -np.inf)))
    out_of = bool(np.any(act & ((p[..., 0] < -1e-6) | (p[..., 0] > 12 + 1e-6) | (p[..., 1] < -1e-6) | (p[..., 1] > 12 + 1e-6))))
    arrived = int((fr.state[-1] == State.EXITED).sum())
    ok = worst <= 0.05 * R and not out_of and arrived == 20
    return TestResult(
        "6",
        "Movement round a corner",
        "all 20 round the corner; no body into the corner's walls by more than 5 % of its radius",
        ok,
        {"arrived": arrived, "deepest_into_wall_m": worst},
        f"{arrived}/20 round the corner; deepest into the inner wall {max(worst, 0.0) * 100:.1f} cm",
    )


# ------------------------------------------------------------------ test 7: demographics
# RiMEA 3.0 table of walking speeds by age group [m/s] (min, max), as JuPedSim's test 7 reads it
AGE_SPEEDS = {
    "under 30": (0.58, 1.61, 1.095, 0.2),
    "30-50": (1.41, 1.54, 1.475, 0.02),
    "over 50": (0.68, 1.41, 1.045, 0.13),
    "impaired": (0.46, 0.76, 0.61, 0.05),
}


@_timed
def test_7(quick: bool = False) -> TestResult:
    """Test 7: people of four age groups walk a corridor at speeds drawn from the guideline's table."""
    n = 20 if quick else 50
    groups = []
    for k, (name, (lo, hi, mean, sd)) in enumerate(AGE_SPEEDS.items()):
        y = 1.0 + 2.0 * k
        groups.append(
            {
                "name": name,
                "positions": block(n, 0, y - 0.95, 24, y + 0.95, seed=70 + k, margin=0.27),
                "goal_line": [[79.5, y - 0.8], [79.5, y + 0.8]],
                "arrival": "exit",
                "speed": {"distribution": "normal", "mean": mean, "sd": sd, "min": lo, "max": hi},
            }
        )
    # one lane of 2 m per group, walls between them (people of one group only meet their own)
    holes = [box(-0.5, 2.0 * k - 0.05, 80.5, 2.0 * k + 0.05) for k in range(1, 4)]
    sc = scene(box(-1, 0, 81, 8), groups, holes=holes)
    want = np.array([a["speed"] for a in sc.expand_agents()])
    gid = np.array([a["group"] for a in sc.expand_agents()])
    fr = run(sc, rate=10.0)
    t0 = crossing_times(fr, lambda p: p[:, 0] >= 30.0)
    t1 = crossing_times(fr, lambda p: p[:, 0] >= 60.0)
    got = 30.0 / (t1 - t0)
    rows, ok = {}, True
    for k, (name, (lo, hi, _mean, _sd)) in enumerate(AGE_SPEEDS.items()):
        m = gid == k
        rows[name] = {"min": float(np.nanmin(got[m])), "max": float(np.nanmax(got[m])), "mean": float(np.nanmean(got[m])), "table": [lo, hi]}
        # a walker behind slower ones in a 2 m lane may be held below its speed (10 %); the fastest keep to the table
        ok &= bool(np.nanmin(got[m]) >= 0.9 * lo and np.nanmax(got[m]) <= hi * 1.02)
    rel = np.abs(got / want - 1.0)
    ok &= bool(np.nanmedian(rel) <= 0.05)
    return TestResult(
        "7",
        "Demographic speeds",
        "the speeds walked (over 30 m) keep to each group's range of the guideline's table (–10 % for slowing behind slower walkers), "
        "the median walker within 5 % of its own speed",
        ok,
        {"groups": rows, "median_rel_error": float(np.nanmedian(rel))},
        "; ".join(f"{k} {v['min']:.2f}–{v['max']:.2f} m/s" for k, v in rows.items()),
        "RiMEA 3.0 leaves the table to the tool; the age groups and bounds are those of JuPedSim's test 7",
    )


# ------------------------------------------------------------------ test 8: parameter study
@_timed
def test_8(quick: bool = False) -> TestResult:
    """Test 8 (on one floor): a corridor with six rooms of four people; the evacuation time falls as the free speed rises."""
    # rooms above the corridor, each behind a 1 m door in a 0.2 m wall; the exit at the corridor's east end
    rects = [(0, 0, 24, 2)] + [(4 * k + 0.5, 2.2, 4 * k + 3.5, 6) for k in range(6)] + [(4 * k + 1.5, 2.0, 4 * k + 2.5, 2.2) for k in range(6)]
    outer = union_outer(*rects)
    times = {}
    for v0 in (0.75, 1.0, 1.25):
        groups = [
            {
                "count": 4,
                "spawn": box(4 * k + 0.5, 2.2, 4 * k + 3.5, 6),
                "min_distance": 0.7,
                "wall_distance": 0.35,
                "goal": [23.6, 1.0],
                "arrival": "exit",
                "speed": v0,
            }
            for k in range(6)
        ]
        fr = run(scene(outer, groups, seed=8))
        times[v0] = float(fr.t[-1]) if (fr.state[-1] == State.EXITED).all() else float("nan")
    T = [times[v] for v in (0.75, 1.0, 1.25)]
    ok = bool(np.all(np.isfinite(T)) and T[0] > T[1] > T[2])
    return TestResult(
        "8",
        "Parameter study",
        "the evacuation time falls as the free speed rises (0.75, 1.0, 1.25 m/s)",
        ok,
        {"evacuation_time_s": {str(k): v for k, v in times.items()}},
        ", ".join(f"{k} m/s: {v:.1f} s" for k, v in times.items()),
        "the guideline's three-storey building asks for stairwells between floors; floodcrowd plans on one floor, "
        "so its floor's rooms and corridor stand for it",
    )


# ------------------------------------------------------------------ test 9: four exits, then two
def _room_with_doors(doors_top, doors_bottom, W=30.0, H=20.0, width=1.0, wall=0.25, out=2.0):
    """A W × H room with 1 m doors on its top and bottom walls (door centres x), each opening into a small area outside."""
    rects = [(0, 0, W, H)]
    exits = []
    for x in doors_top:
        rects += [(x - width / 2, H, x + width / 2, H + wall), (x - 1.5, H + wall, x + 1.5, H + wall + out)]
        exits.append([x, H + wall + out - 0.5])
    for x in doors_bottom:
        rects += [(x - width / 2, -wall, x + width / 2, 0), (x - 1.5, -wall - out, x + 1.5, -wall)]
        exits.append([x, -wall - out + 0.5])
    return union_outer(*rects), exits


@_timed
def test_9(quick: bool = False) -> TestResult:
    """Test 9: a 30 m × 20 m room empties through four 1 m doors, then through two: about twice as long."""
    n = 300 if quick else 1000
    T = {}
    for doors in (4, 2):
        top = [4.5, 25.5] if doors == 4 else []
        outer, exits = _room_with_doors(top, [4.5, 25.5])
        g = {"positions": block(n, 2, 2, 28, 18, seed=9), "exits": exits, "arrival": "exit"}
        fr = run(scene(outer, [g], duration=900.0, seed=9), rate=2.0)
        T[doors] = float(fr.t[-1]) if (fr.state[-1] == State.EXITED).all() else float("nan")
    ratio = T[2] / T[4]
    return TestResult(
        "9",
        "Large room, four exits then two",
        "with two of the four doors closed the room takes about twice as long to empty: ratio 1.6–2.4",
        _band(ratio, 1.6, 2.4),
        {"four_doors_s": T[4], "two_doors_s": T[2], "ratio": ratio, "agents": n},
        f"{T[4]:.0f} s with four doors, {T[2]:.0f} s with two: ratio {ratio:.2f}",
        "" if not quick else "300 people (quick)",
    )


# ------------------------------------------------------------------ test 10: assigned exits
@_timed
def test_10(quick: bool = False) -> TestResult:
    """Test 10: 23 people in 12 rooms off a 1 m corridor each leave by the exit assigned to them."""
    # rooms 3 m × 5 m (room 3 1.8 m wide) on both sides of a corridor 1 m wide along y = 5..6, walls
    # 0.2 m, doors 0.9 m; the main exit, a 1.2 m passage south off the corridor between rooms 2 and 3,
    # the second at the corridor's east end. Rooms 1-6 south, 7-12 north; 1-4 and 7-10 use the main exit
    south = [(0.0, 3.0), (3.0, 3.0), (7.4, 1.8), (9.2, 3.0), (12.2, 3.0), (15.2, 3.0)]
    north = [(3.0 * k, 3.0) for k in range(6)]
    rects = [(0, 5, 18.8, 6), (6.1, -1.0, 7.3, 5.0), (18.8, 5, 21, 6)]
    rooms = [(x, w, 0) for x, w in south] + [(x, w, 1) for x, w in north]
    for x, w, side in rooms:
        c = x + w / 2
        if side == 0:
            rects += [(x + 0.1, 0, x + w - 0.1, 4.9), (c - 0.45, 4.9, c + 0.45, 5.0)]
        else:
            rects += [(x + 0.1, 6.1, x + w - 0.1, 11), (c - 0.45, 6.0, c + 0.45, 6.1)]
    outer = union_outer(*rects)
    main, second = [6.7, -0.5], [20.5, 5.5]
    groups = []
    for k, (x, w, side) in enumerate(rooms):
        num = k + 1
        count = 1 if num == 3 else 2
        y0 = 1.2 if side == 0 else 7.2
        pts = [[x + w / 2, y0 + 2.2 * j] for j in range(count)]
        goal = main if num in (1, 2, 3, 4, 7, 8, 9, 10) else second
        groups.append({"name": f"room {num}", "positions": pts, "goal": goal, "arrival": "exit"})
    sc = scene(outer, groups, duration=120.0)
    gid = np.array([a["group"] for a in sc.expand_agents()])
    fr = run(sc, rate=10.0)
    by_main = crossing_times(fr, lambda p: p[:, 1] <= 0.0)
    by_second = crossing_times(fr, lambda p: p[:, 0] >= 19.5)
    ev = fr.sim.agents.events()
    out = ev[ev["to"] == "exited"]
    xs_out = dict(zip(out["agent"].astype(int), out["x"].to_numpy()))
    wrong = 0
    for i, g in enumerate(gid):
        num = g + 1
        to_main = num in (1, 2, 3, 4, 7, 8, 9, 10)
        x = xs_out.get(i)
        if x is None or (to_main and not x < 10.0) or (not to_main and not x > 18.0):
            wrong += 1
    n = len(gid)
    return TestResult(
        "10",
        "Assigned escape routes",
        "every one of the 23 leaves by its assigned exit",
        wrong == 0,
        {"agents": n, "wrong_exit_or_not_out": wrong, "main_exit": int(np.isfinite(by_main).sum()), "second_exit": int(np.isfinite(by_second).sum())},
        f"{n - wrong}/{n} by their assigned exits",
    )


# ------------------------------------------------------------------ test 11: exit choice
@_timed
def test_11(quick: bool = False) -> TestResult:
    """Test 11: people packed on the left of a 30 m × 20 m room choose between a near and a far exit."""
    n = 250 if quick else 450
    outer = union_outer((0, 0, 30, 20), (21, 20, 22, 21), (27, 20, 28, 21))
    g = {"positions": block(n, 2, 2, 15, 18, seed=11), "exits": [[21.5, 20.8], [27.5, 20.8]], "arrival": "exit"}
    fr = run(scene(outer, [g], duration=600.0, seed=11), rate=2.0)
    ev = fr.sim.agents.events()
    x = ev[ev["to"] == "exited"]["x"].to_numpy()
    n1, n2 = int((x < 24.5).sum()), int((x >= 24.5).sum())
    queue = float(density_in(fr, ((20.0, 18.0), (23.0, 20.0))).max())
    ok = queue >= 2.0 and n2 >= 0.1 * n
    return TestResult(
        "11",
        "Choice of escape route",
        "a queue forms at the near exit (≥ 2 P/m² in front of it) and some people (≥ 10 %) take the far exit",
        ok,
        {"near_exit": n1, "far_exit": n2, "queue_density": queue, "agents": n, "evacuation_time_s": float(fr.t[-1])},
        f"{n1} by the near exit, {n2} by the far one; {queue:.1f} P/m² in front of the near one",
        f"{n} people (RiMEA: 1000 packed, beyond what 0.25 m bodies hold in the 13 m × 16 m start area); the guideline also expects "
        "'most' at the near exit: with the expected-wait rule the two exits share the crowd about evenly, each finishing near the other",
    )


# ------------------------------------------------------------------ test 12: no jam after the bottleneck
@_timed
def test_12(quick: bool = False) -> TestResult:
    """Test 12: room 1 → 1 m × 5 m corridor → room 2 → 1 m exit: congestion only before the corridor."""
    outer = union_outer((0, 0, 10, 10), (10, 4.5, 15, 5.5), (15, 0, 25, 10), (25, 4.5, 25.25, 5.5), (25.25, 2, 28, 8))
    n = 150
    g = {"positions": block(n, 0, 0, 5, 10, seed=12), "goal": [27.5, 5.0], "arrival": "exit"}
    fr = run(scene(outer, [g], duration=400.0, seed=12), rate=10.0)
    j_corr = steady_flow(crossing_times(fr, lambda p: p[:, 0] >= 15.0))
    j_exit = steady_flow(crossing_times(fr, lambda p: p[:, 0] >= 25.125))
    before_exit = float(density_in(fr, ((23.0, 4.0), (25.0, 6.0))).max())
    before_corr = float(density_in(fr, ((8.0, 4.0), (10.0, 6.0))).max())
    ok = bool(j_exit >= j_corr - 0.05 and before_exit < 2.0 and before_corr > before_exit)
    return TestResult(
        "12",
        "Effect of bottlenecks",
        "congestion only before the corridor: the exit passes the corridor's flow (within 0.05 P/s) and the density before it stays below 2 P/m²",
        ok,
        {"flow_corridor": j_corr, "flow_exit": j_exit, "peak_density_before_exit": before_exit, "peak_density_before_corridor": before_corr},
        f"corridor {j_corr:.2f} P/s, exit {j_exit:.2f} P/s; peak {before_corr:.1f} P/m² before the corridor, {before_exit:.1f} before the exit",
    )


# ------------------------------------------------------------------ test 13: congestion before stairs
@_timed
def test_13(quick: bool = False) -> TestResult:
    """Test 13: a room empties into a 12 m × 2 m corridor that ends in stairs up: a queue grows at the stairs."""
    outer = union_outer((0, 0, 8, 5), (8, 1.5, 20, 3.5), (20, 1.5, 23, 3.5), (23, 1.5, 25, 3.5))
    n = 100 if quick else 150
    flight = {"polygon": box(20, 1.5, 23, 3.5), "up": [1.0, 0.0], "rise": 2.0}
    g = {"positions": block(n, 0, 0, 8, 5, seed=13), "goal": [24.5, 2.5], "arrival": "exit"}
    fr = run(scene(outer, [g], stairs=[flight], duration=600.0, seed=13), rate=5.0)
    j_corr = steady_flow(crossing_times(fr, lambda p: p[:, 0] >= 9.0))
    j_stairs = steady_flow(crossing_times(fr, lambda p: p[:, 0] >= 20.5))
    foot = density_in(fr, ((18.0, 1.5), (20.0, 3.5)))
    # the queue in the corridor's last 6 m before the stairs, when a quarter and when three
    # quarters of the people have entered the corridor: it grows while the room empties
    entered = np.sort(crossing_times(fr, lambda p: p[:, 0] >= 9.0))
    act = np.isin(fr.state, ACTIVE)
    waiting = (act & (fr.pos[..., 0] >= 14.0) & (fr.pos[..., 0] < 20.0)).sum(axis=1)
    q1, q3 = (int(waiting[np.searchsorted(fr.t, entered[int(f * (n - 1))])]) for f in (0.25, 0.75))
    grows = q3 > q1
    ok = bool(j_stairs < j_corr - 0.05 and foot.max() >= 2.0 and grows)
    queue = {"queue_quarter_in": q1, "queue_three_quarters_in": q3}
    return TestResult(
        "13",
        "Congestion before stairs",
        "the stairs pass less than the corridor (by more than 0.05 P/s) and a queue (≥ 2 P/m²) forms at their foot and grows while the room empties",
        ok,
        {"flow_corridor": j_corr, "flow_stairs": j_stairs, "peak_density_at_foot": float(foot.max()), **queue},
        f"corridor {j_corr:.2f} P/s, stairs {j_stairs:.2f} P/s; up to {foot.max():.1f} P/m² at the foot, {q1} → {q3} queuing",
        "stairs 3 m run, 2 m rise (2 m wide), speed up 0.5 of the free speed along the incline",
    )


@_timed
def test_14(quick: bool = False) -> TestResult:
    """Test 14: route choice between floors; not applicable (one walkable floor)."""
    return TestResult(
        "14",
        "Choice of route via stairs",
        "documentation only in the guideline: short route by two flights, or a long one on the same floor",
        None,
        {},
        "not applicable: floodcrowd's people walk on one floor (stairs are flights in the plan, not links between storeys)",
    )


# ------------------------------------------------------------------ test 15: a large crowd round a corner
@_timed
def test_15(quick: bool = False) -> TestResult:
    """Test 15: 500 people round a left-hand corner of a 20 m wide street take between the inner and the outer walk."""
    n = 200 if quick else 500
    W = 20.0
    # the start area 6 m × 20 m is the first 6 m of each; the walk counts from its front edge (x = 6 m)
    corner = [[0, 0], [6 + 34 + W, 0], [6 + 34 + W, W + 12], [6 + 34, W + 12], [6 + 34, W], [0, W]]
    # each case: the walkable polygon, each person's goal from its start's y, the measuring line and the
    # exit's area beyond it (people leave on entering it: 50 sharing a goal point queued there, 500 on one line's
    # points 0.04 m apart jammed before it)
    cases = {
        "short": (box(0, 0, 6 + 44 + 2, W), lambda y: [6 + 44 + 1.5, y], lambda p: p[:, 0] >= 6 + 44, box(6 + 44 + 0.5, 0, 6 + 44 + 2, W)),
        "long": (box(0, 0, 6 + 75.4 + 2, W), lambda y: [6 + 75.4 + 1.5, y], lambda p: p[:, 0] >= 6 + 75.4, box(6 + 75.4 + 0.5, 0, 6 + 75.4 + 2, W)),
        # 34 m on, then a 20 m wide leg turning left (north): 10 m beyond the corner on its inside;
        # each keeps its side of the street (from y across the start to W - y across the leg)
        "corner": (corner, lambda y: [6 + 34 + (W - y), W + 11.5], lambda p: p[:, 1] >= W + 10, box(6 + 34, W + 10.5, 6 + 34 + W, W + 12)),
    }
    start = np.array(block(n, 0, 0, 6, W, seed=15))
    T = {}
    for name, (outer, goal, line, exit_area) in cases.items():
        groups = [{"positions": [p.tolist()], "goal": goal(float(np.clip(p[1], 0.5, W - 0.5))), "arrival": "exit"} for p in start]
        fr = run(scene(outer, groups, duration=400.0, seed=15, zones=[exit_area]), rate=5.0)
        t = crossing_times(fr, line)
        T[name] = float(np.nanmax(t)) if np.isfinite(t).all() else float("nan")
    ok = bool(np.isfinite(list(T.values())).all() and T["short"] <= T["corner"] <= T["long"])
    return TestResult(
        "15",
        "Large crowd round a corner",
        "the corner's time lies between the short and the long straight walks (its inner and outer lengths)",
        ok,
        {"times_s": T, "agents": n},
        f"short {T['short']:.1f} s, corner {T['corner']:.1f} s, long {T['long']:.1f} s",
    )


# ------------------------------------------------------------------ beyond RiMEA: doors and counterflow
def door_flow(width: float, n: int, seed: int = 0, overrides=()) -> dict:
    """Steady flow [P/s] of ``n`` people through a door of ``width`` [m] in a
    0.25 m wall (the room sized for about 1.5 P/m²), between the 10 % and
    90 % crossings of the door's middle line."""
    depth = 10.0
    W = max(10.0, math.ceil(n / 1.5 / depth))
    y0, y1 = W / 2 - width / 2, W / 2 + width / 2
    outer = union_outer((0, 0, depth, W), (depth, y0, depth + 0.25, y1), (depth + 0.25, 0, depth + 6.25, W))
    g = {"count": n, "spawn": box(0, 0, depth, W), "min_distance": 0.6, "wall_distance": 0.3, "goal": [depth + 5.75, W / 2], "arrival": "exit"}
    fr = run(scene(outer, [g], duration=900.0, seed=seed, overrides=overrides), rate=20.0)
    t = crossing_times(fr, lambda p: p[:, 0] >= depth + 0.125)
    J = steady_flow(t)
    return {
        "width": width,
        "agents": n,
        "flow": J,
        "specific_flow": J / width,
        "all_out": bool(np.isfinite(t).all()),
        "overlap": fr.overlap,
        "longest_standstill_s": fr.longest_standstill(after=1.0),
    }


@_timed
def test_doors(quick: bool = False) -> TestResult:
    """Door flows against the bottleneck experiments (Seyfried et al. 2009, Rupprecht et al. 2011, Kretz et al. 2006)."""
    widths = [0.8, 1.0, 2.0] if quick else [0.8, 1.0, 1.5, 2.0, 2.5]
    rows = [door_flow(w, 150) for w in widths]
    big = [door_flow(w, 500) for w in ([1.0] if quick else [1.0, 2.0])]
    js = np.array([r["specific_flow"] for r in rows])
    in_band = bool(np.all((js >= 1.2) & (js <= 1.9)))
    by_crowd = [abs(b["flow"] / next(r["flow"] for r in rows if r["width"] == b["width"]) - 1.0) for b in big]
    steady = bool(max(by_crowd) < 0.15)
    prop = bool(np.all(np.abs(js / js.mean() - 1.0) <= 0.2))
    return TestResult(
        "doors",
        "Door flows",
        "specific flow 1.2–1.9 P/(m·s) for widths 0.8–2.5 m; within 15 % between 150 and 500 people waiting; J ∝ width within 20 %",
        in_band and steady and prop,
        {
            "by_width": rows,
            "by_crowd": big,
            "change_150_500": by_crowd,
            "specific_flow_1m": float(js[widths.index(1.0)]),
            "specific_flow_2m": float(js[widths.index(2.0)]),
        },
        ", ".join(f"{r['width']} m: {r['specific_flow']:.2f}" for r in rows) + f" P/(m·s); 150 → 500 people: {max(by_crowd) * 100:.0f} %",
    )


def lane_order(pos: np.ndarray, direction: np.ndarray, half_width: float = R, window: float = 5.0) -> float:
    """Rex & Löwen's (2007) lane order parameter of the walkers at ``pos [(N, 2)]``
    moving along ±x (``direction [(N,)]`` = ±1): per walker, of the others within
    ``window`` [m] along x and ``half_width`` [m] across, ``((same − other)/(same + other))²``,
    averaged (1: lanes, about 0 for a random mix of the two directions)."""
    phi = []
    for i in range(len(pos)):
        d = pos - pos[i]
        m = (np.abs(d[:, 1]) < half_width) & (np.abs(d[:, 0]) < window)
        m[i] = False
        if m.sum() == 0:
            continue
        same = (direction[m] == direction[i]).sum()
        other = m.sum() - same
        phi.append(((same - other) / (same + other)) ** 2)
    return float(np.mean(phi)) if phi else float("nan")


@_timed
def test_counterflow(quick: bool = False) -> TestResult:
    """Counterflow: 100 + 100 people cross a 4 m × 30 m corridor from both ends (from holding areas beyond them)."""
    n = 60 if quick else 100
    L, W = 30.0, 4.0
    outer = box(-14, 0, L + 14, W)
    groups = [
        {
            "name": "east",
            "count": n,
            "spawn": box(-14, 0, 0, W),
            "min_distance": 0.52,
            "wall_distance": 0.3,
            "goal_line": [[L + 13.6, 0.3], [L + 13.6, W - 0.3]],
            "arrival": "exit",
        },
        {
            "name": "west",
            "count": n,
            "spawn": box(L, 0, L + 14, W),
            "min_distance": 0.52,
            "wall_distance": 0.3,
            "goal_line": [[-13.6, 0.3], [-13.6, W - 0.3]],
            "arrival": "exit",
        },
    ]
    sc = scene(outer, groups, duration=600.0)
    fr = run(sc, rate=2.0)
    g = np.array([a["group"] for a in sc.expand_agents()])
    dirn = np.where(g == 0, 1.0, -1.0)
    arrived = int((fr.state[-1] == State.EXITED).sum())
    # the lane order while both streams fill the corridor (at least 20 people of each in it)
    phis, rho, speed = [], [], []
    for k in range(len(fr.t)):
        inside = np.isin(fr.state[k], ACTIVE) & (fr.pos[k][:, 0] >= 0) & (fr.pos[k][:, 0] <= L)
        if (inside & (g == 0)).sum() >= 20 and (inside & (g == 1)).sum() >= 20:
            phis.append(lane_order(fr.pos[k][inside], dirn[inside]))
            rho.append(inside.sum() / (L * W))
            speed.append(float(np.mean(np.abs(fr.vel[k][inside, 0]))))
    phi = float(np.mean(phis)) if phis else float("nan")
    share = arrived / (2 * n)
    return TestResult(
        "counterflow",
        "Counterflow",
        "all arrive; lanes form (Rex & Löwen's order parameter above 0.5 while both streams fill the corridor)",
        bool(share == 1.0 and phi > 0.5),
        {
            "counterflow_arrived_share": share,
            "lane_order": phi,
            "mean_density": float(np.mean(rho)) if rho else None,
            "mean_speed": float(np.mean(speed)) if speed else None,
            "time_s": float(fr.t[-1]),
            "longest_standstill_s": fr.longest_standstill(after=1.0),
        },
        f"{arrived}/{2 * n} arrived in {fr.t[-1]:.0f} s; lane order {phi:.2f}" + (f" at {np.mean(rho):.2f} P/m², {np.mean(speed):.2f} m/s" if rho else ""),
        "Zhang et al. (2012, BFR) measure 0.8–1.2 m/s at 1–2 P/m² in bidirectional flow with lanes",
    )


TESTS = [
    test_1,
    test_2,
    test_3,
    test_4,
    test_5,
    test_6,
    test_7,
    test_8,
    test_9,
    test_10,
    test_11,
    test_12,
    test_13,
    test_14,
    test_15,
    test_doors,
    test_counterflow,
]


def run_all(quick: bool = False, only: Optional[list] = None, progress: Optional[Callable[[TestResult], None]] = None) -> dict:
    """Run the RiMEA tests 1–15, the door flows and the counterflow; the
    summary's ``rimea_pass`` / ``rimea_total`` count the applicable RiMEA tests."""
    results = []
    for f in TESTS:
        key = f.__name__.removeprefix("test_")
        if only and key not in only:
            continue
        try:
            r = f(quick=quick)
        except Exception as e:  # a test that cannot run is a failed test, not a lost suite
            r = TestResult(key, f.__doc__.split(":")[0] if f.__doc__ else key, "", False, {}, f"could not run: {type(e).__name__}: {e}")
        results.append(r)
        if progress:
            progress(r)
        if r.key == "4" and r.values:
            results.append(fd_against_weidmann(r))
            if progress:
                progress(results[-1])
    rimea = [r for r in results if r.key.isdigit() and r.passed is not None]
    by = {r.key: r for r in results}
    out = {
        "guideline": "RiMEA 3.0.0 (2016), tests 1-15",
        "quick": quick,
        "rimea_pass": sum(bool(r.passed) for r in rimea),
        "rimea_total": len(rimea),
        "tests": [r.as_dict() for r in results],
    }
    if "4" in by:
        out["fd_rmse_weidmann"] = by["4"].values["fd_rmse_weidmann"]
        out["speed_at_2_per_m2"] = by["4"].values["speed_at_2"]
    if "doors" in by:
        out["specific_flow_1m"] = by["doors"].values["specific_flow_1m"]
        out["specific_flow_2m"] = by["doors"].values["specific_flow_2m"]
    if "counterflow" in by:
        out["counterflow_arrived_share"] = by["counterflow"].values["counterflow_arrived_share"]
        out["lane_order"] = by["counterflow"].values["lane_order"]
    return out


def markdown_table(summary: dict) -> str:
    """The verdicts as a Markdown table (docs/crowd.md)."""
    rows = ["| test | criterion | measured | verdict |", "|---|---|---|---|"]
    for t in summary["tests"]:
        mark = "n/a" if t["passed"] is None else ("**pass**" if t["passed"] else "**FAIL**")
        name = f"{t['key']}. {t['name']}" if t["key"].isdigit() else t["name"]
        rows.append(f"| {name} | {t['criterion']} | {t['verdict']} | {mark} |")
    return "\n".join(rows) + "\n"


def plot(summary: dict, path: Path) -> Path:
    """The fundamental diagram against Weidmann, the door flows against the experiments, and the verdicts."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from floodcrowd.report import save_figure

    by = {t["key"]: t for t in summary["tests"]}
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    a = axes[0]
    rr = np.linspace(0.3, 5.0, 100)
    a.plot(rr, weidmann(rr), "k-", label="Weidmann (1993)")
    if "4" in by:
        pts = by["4"]["values"]["points"]
        a.plot([p["density"] for p in pts], [p["speed"] for p in pts], "o", color="tab:blue", label="floodcrowd (periodic corridor)")
        a.set_title(f"Fundamental diagram: RMS {by['4']['values']['fd_rmse_weidmann']:.3f} m/s")
    a.set_xlabel("density [P/m²]")
    a.set_ylabel("speed [m/s]")
    a.legend()
    a.grid(alpha=0.3)
    b = axes[1]
    b.axhspan(1.2, 1.9, color="tab:green", alpha=0.15, label="experiments 1.2–1.9 P/(m·s)")
    if "doors" in by:
        rows = by["doors"]["values"]["by_width"]
        b.plot([r["width"] for r in rows], [r["specific_flow"] for r in rows], "o-", label="150 waiting")
        big = by["doors"]["values"]["by_crowd"]
        b.plot([r["width"] for r in big], [r["specific_flow"] for r in big], "s", label="500 waiting")
    b.set_xlabel("door width [m]")
    b.set_ylabel("specific flow [P/(m·s)]")
    b.set_ylim(0, 2.5)
    b.legend()
    b.grid(alpha=0.3)
    b.set_title("Door flows")
    c = axes[2]
    c.axis("off")
    lines = [f"RiMEA 3.0: {summary['rimea_pass']} of {summary['rimea_total']} applicable tests pass"]
    for t in summary["tests"]:
        mark = "n/a " if t["passed"] is None else ("pass" if t["passed"] else "FAIL")
        v = t["verdict"] if len(t["verdict"]) <= 46 else t["verdict"][:45] + "…"  # (the panel's width; rimea.json has it whole)
        lines.append(f"{mark}  {t['key']:>11}  {v}")
    c.text(0.0, 1.0, "\n".join(lines), va="top", family="monospace", fontsize=7)
    return save_figure(fig, path, dpi=110)
