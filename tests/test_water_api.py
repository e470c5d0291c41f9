"""The Python API over the SPH water: arrays, stepping, run directories."""

import json
import subprocess
import sys

import floodcrowd
import numpy as np
import pytest
from conftest import ROOT, small_box
from floodcrowd.runs import load_water_frames, run_to_dir


def test_arrays_have_documented_shapes_and_dtypes():
    sim = floodcrowd.Simulation.from_scenario(small_box())
    n = len(sim.water)
    assert n > 100
    assert sim.water.positions.shape == (n, 3) and sim.water.positions.dtype == np.float32
    assert sim.water.velocities.shape == (n, 3)
    assert sim.water.densities.shape == (n,) and sim.water.pressures.shape == (n,)
    ids = sim.water.ids
    assert ids.dtype == np.uint32 and len(np.unique(ids)) == n


def test_run_lands_on_frame_times_and_moves_water():
    sim = floodcrowd.Simulation.from_scenario(small_box())
    z0 = sim.water.positions[:, 2].max()
    times = []
    sim.run(until=0.1, progress=False, on_frame=lambda s, k: times.append(s.time), output_rate=50.0)
    assert np.allclose(times, np.arange(6) * 0.02, atol=1e-9)
    assert sim.water.positions[:, 2].max() < z0  # the column collapses
    # densities near rest density once it is moving (weakly compressible)
    rho = sim.water.densities
    assert 900 < np.median(rho) < 1100


def test_same_seed_and_threads_give_identical_positions():
    def run():
        sim = floodcrowd.Simulation.from_scenario(small_box(), threads=2)
        sim.run(until=0.05, progress=False)
        order = np.argsort(sim.water.ids)
        return sim.water.positions[order]

    a, b = run(), run()
    assert a.tobytes() == b.tobytes()


def test_run_directory_round_trip(tmp_path):
    sim = floodcrowd.Simulation.from_scenario(small_box())
    summary = run_to_dir(sim, tmp_path / "run", progress=False)
    assert summary["status"] == "complete"
    meta = json.loads((tmp_path / "run" / "metadata.json").read_text())
    assert meta["status"] == "complete" and meta["threads"] >= 1 and "forces" in meta["stage_timings_s"]
    # every stage of the WCSPH step is timed under its own name, in the order of
    # docs/ARCHITECTURE.md "One step" (issue 32: no time billed to the next stage)
    assert list(summary["stage_timings_s"]) == [
        "grid", "neighbours", "contacts", "density_pressure", "forces", "coupling", "hazard", "time_step", "bed_friction",
        "reactions", "integrate", "open_boundaries", "solids", "agents", "projection", "checks", "sources",
    ]  # fmt: skip
    assert all(t >= 0.0 for t in summary["stage_timings_s"].values())
    frames = list(load_water_frames(tmp_path / "run"))
    assert len(frames) == 6
    t, pos, speed, ids = frames[-1]
    assert abs(t - 0.1) < 1e-9 and pos.shape[0] == speed.shape[0] == ids.shape[0]
    b = summary["water_budget"]
    assert b["initial"] + b["emitted"] - sum(b["removed_by_sink"]) - b["removed_open"] == b["present"]


def test_cli_run_writes_frames(tmp_path):
    out = tmp_path / "r"
    res = subprocess.run(
        [sys.executable, "-m", "floodcrowd.cli", "run", str(ROOT / "scenarios" / "dam_break.toml"), "-o", str(out), "--duration", "0.04", "-q"],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    assert "status: complete" in res.stdout
    assert len(list((out / "water").glob("frame_*.npz"))) == 3


def test_blow_up_raises_a_clear_error():
    sim = floodcrowd.Simulation.from_scenario(small_box(stiffness=400.0, time_step=0.02))
    with pytest.raises(floodcrowd.BlowUpError, match=r"step \d+ .*particle \d+.*Likely cause"):
        for _ in range(300):
            sim.step()
