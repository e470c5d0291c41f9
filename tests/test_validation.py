"""The water against published data and physical invariants at scenario scale."""

import json
import subprocess
import sys

import floodcrowd
import numpy as np
from conftest import ROOT
from floodcrowd.validate import front_position, martin_moyce_table


def test_martin_moyce_table_is_the_published_one():
    T, Z = martin_moyce_table()
    assert len(T) == 16 and T[0] == 0 and Z[0] == 1.0 and abs(T[-1] - 3.33) < 1e-9 and abs(Z[-1] - 4.11) < 1e-9


def test_front_ignores_isolated_spray():
    rng = np.random.default_rng(0)
    body = rng.uniform([0, 0, 0], [1.0, 0.1, 0.1], size=(3000, 3)).astype(np.float32)
    spray = np.array([[1.8, 0.05, 0.05]], dtype=np.float32)
    x = front_position(np.vstack([body, spray]), h=0.04)
    assert 0.95 < x <= 1.0


def test_dam_break_front_matches_martin_moyce(tmp_path):
    res = subprocess.run([sys.executable, "-m", "floodcrowd.cli", "validate", "dam-break", "-o", str(tmp_path)], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr
    fig = json.loads((tmp_path / "dam_break_front.json").read_text())
    print(res.stdout)
    assert fig["rms_Z"] <= 0.25
    assert (tmp_path / "dam_break_front.png").stat().st_size > 10_000
    # the front advances monotonically (within one spacing) and starts at the column face
    Z = np.array(fig["Z"])
    assert abs(Z[0] - 1.0) < 0.1
    assert (np.diff(Z) > -fig["spacing_m"] / fig["a_m"]).all()


def test_river_keeps_water_out_of_the_terrain_and_balances():
    sc = floodcrowd.load_scenario(ROOT / "scenarios" / "river.toml")
    sc.water.spacing = 0.2  # coarsest resolution that still makes a river
    sc.domain.max = (8.0, 6.0, 3.0)
    sc.water.blocks[0].max = (8.0, 4.5, 0.6)
    sim = floodcrowd.Simulation(sc)
    cfg = sim.config["terrain"]
    heights = np.array(cfg["heights"]).reshape(cfg["ny"], cfg["nx"])
    for _ in range(6):
        sim.run(until=sim.time + 0.1, progress=False)
        p = sim.water.positions
        # the channel is uniform along x: the ground under a particle is the profile at its y
        ys = cfg["origin"][1] + np.arange(cfg["ny"]) * cfg["cell"]
        ground = np.interp(p[:, 1], ys, heights[:, 0])
        assert (p[:, 2] >= ground - 1e-4).all(), (p[:, 2] - ground).min()
    b = sim.budget()
    assert b["emitted"] > 0 and b["removed_open"] > 0
    assert b["initial"] + b["emitted"] - b["removed_open"] - sum(b["removed_by_sink"]) == b["present"]
    # the river flows downstream at about the inflow speed
    v = sim.water.velocities
    assert 3.0 < np.median(v[:, 0]) < 6.5


def test_convergence_pools_the_agents_of_every_seed():
    """`validate convergence --seeds N`: each resolution runs once per seed and
    its verdicts pool their agents; the pooled share is the mean of the
    per-seed shares (equal group sizes) and the pooled median HR is the median
    over every agent of every run."""
    from floodcrowd.validate import convergence

    over = ["agents[0].count=3", "run.spin_up=0.5"]
    pooled = convergence("river_crossing", spacings=[0.2], duration=3.0, overrides=over, seeds=[0, 1])["resolutions"][0]
    one = [convergence("river_crossing", spacings=[0.2], duration=3.0, overrides=over + [f"run.seed={s}"])["resolutions"][0] for s in (0, 1)]
    assert pooled["agents"] == 6 and pooled["seeds"] == [0, 1]
    assert abs(pooled["share_lost_footing"] - np.mean([r["share_lost_footing"] for r in one])) < 1e-12
    # the pooled mean first loss weighs each run's mean by its number of losses
    n = [round(r["share_lost_footing"] * 3) for r in one]
    if sum(n):
        want = sum(k * r["mean_first_loss_s"] for k, r in zip(n, one) if k) / sum(n)
        assert abs(pooled["mean_first_loss_s"] - want) < 1e-9, (pooled, one)
    else:
        assert pooled["mean_first_loss_s"] is None
