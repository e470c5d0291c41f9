"""The water is the flow its scenario describes (issue 12).

- Every shipped water scenario, at a coarse resolution, for its first seconds:
  no frame with more than 0.5 % of the particles above the plausible surface or
  faster than the plausible bound (`floodcrowd.quality`, bounds from the
  scenario alone). The full check at the default resolution is
  `floodcrowd validate river-flow` (docs/water.md).
- The river held by its inlet and outlet buffers: 0.5 m deep at 5 m/s in the
  middle of the reach (cross-section and mean speed within 15 %).
- A spin-up runs the water alone first, is recorded, and the clock starts at 0.
"""

import pytest
from floodcrowd.quality import Audit, bounds
from floodcrowd.scenario import ScenarioError, load_scenario
from floodcrowd.simulation import Simulation

# (scenario, coarse spacing [m], seconds): coarse but resolving the flow
WATER_SCENARIOS = [
    ("dam_break", 0.025, 0.4),
    ("river", 0.2, 2.0),
    ("river_crossing", 0.2, 2.0),
    ("flood_path_planning", 0.125, 5.0),  # the flood enters at t = 3 s; 4 layers (at 0.2 m, 2.5 layers: 0.7 % above the surface)
    ("level_drop", 0.15, 2.0),
    ("whirlpool", 0.1, 2.0),
]


@pytest.mark.parametrize("name,spacing,seconds", WATER_SCENARIOS)
def test_shipped_water_scenarios_pass_the_audit(scenarios_dir, name, spacing, seconds):
    sc = load_scenario(scenarios_dir / f"{name}.toml", overrides=[f"water.spacing={spacing}", f"run.duration={seconds}", "run.spin_up=0"])
    sim = Simulation(sc)
    audit = Audit(bounds(sc, sim.config))
    sim.run(progress=False, on_frame=lambda s, k: audit.frame(s.world), output_rate=10.0)
    q = audit.summary()
    assert q["share_above_surface"] <= 0.005, q
    assert q["share_faster_than_bound"] <= 0.005, q


def test_river_holds_its_depth_and_speed(scenarios_dir):
    from floodcrowd.validate import river_flow

    # d = 0.125 m: 4 whole layers in the 0.5 m river (at 0.2 m an inlet holds round(2.5) = 3
    # layers, 20 % too much water, and the river runs 6.9 m/s: measured)
    r = river_flow(scenarios_dir / "river.toml", spacing=0.125, duration=4.0)
    assert abs(r.area_error) < 0.15, (r.area, r.nominal_area)
    assert abs(r.speed_error) < 0.15, (r.speed, r.stated_speed)
    assert r.quality["max_speed"] <= r.quality["speed_bound"], r.quality


def test_the_density_solve_converges_in_every_step_of_a_river_held_by_buffers(scenarios_dir):
    # the inlet's layers enter at the rest distance from the closed face behind it:
    # 0.75 d from it (before) they summed 1.41 rho0 with the face's samples, a
    # compression that the imposed velocity cannot undo, and one step in ten ran
    # the density solve to its cap (100 iterations, measured at d = 0.2 m)
    sc = load_scenario(scenarios_dir / "river.toml", overrides=["water.spacing=0.2", "run.duration=1.5"])
    sim = Simulation(sc)
    cap = int(sim.config["water"].get("max_iterations", 100))
    its = []
    while sim.time < 1.5:
        sim.world.step()
        its.append(sim.world.solver_stats()["density_iterations"])
    assert max(its) < cap, max(its)
    assert sum(its) / len(its) < 5, sum(its) / len(its)


def test_spin_up_runs_the_water_first_and_the_clock_starts_at_zero(scenarios_dir, tmp_path):
    from floodcrowd.runs import load_run, run_to_dir

    sc = load_scenario(scenarios_dir / "river_crossing.toml", overrides=["water.spacing=0.2", "run.duration=0.5", "run.spin_up=1.0", "agents[0].count=3"])
    sim = Simulation(sc)
    n0 = sim.world.num_particles
    summary = run_to_dir(sim, tmp_path / "run", progress=False)
    assert summary["spin_up"]["duration_s"] == 1.0 and summary["spin_up"]["steps"] > 0, summary
    assert abs(summary["simulated_time_s"] - 0.5) < 1e-6, summary
    run = load_run(tmp_path / "run")
    assert run.metadata["spin_up"]["duration_s"] == 1.0
    df = run.agents()
    assert df["time"].min() == 0.0
    # the people were placed after the spin-up: nobody had lost footing before the clock started
    assert (run.events()["time"] >= 0).all()
    # the river ran: water entered through the inlet during the spin-up
    assert sim.budget()["emitted"] > 0 and n0 > 0
    b = sim.budget()
    assert b["initial"] + b["emitted"] - sum(b["removed_by_sink"]) - b["removed_open"] - sum(b["removed_by_outlet"]) - b["removed_by_bodies"] == b["present"]


def test_check_rejects_an_emitter_buried_in_the_terrain(scenarios_dir, tmp_path):
    from floodcrowd.cli import main

    text = (scenarios_dir / "whirlpool.toml").read_text()
    sc = load_scenario(scenarios_dir / "whirlpool.toml")
    e = sc.water.emitters[0]
    # move the patch down so that most of it lies below the channel bed
    low = e.center[2] - 0.8 * e.height - 0.3
    text = text.replace(f"center = [{e.center[0]}, {e.center[1]}, {e.center[2]}]", f"center = [{e.center[0]}, {e.center[1]}, {low}]")
    bad = tmp_path / "buried.toml"
    bad.write_text(text)
    assert bad.read_text() != (scenarios_dir / "whirlpool.toml").read_text(), "the edit did not apply"
    with pytest.raises(ScenarioError) as ei:
        load_scenario(bad).check_world()
    msg = str(ei.value)
    assert "water.emitters[0]" in msg and "buried.toml" in msg and "mostly inside" in msg, msg
    assert main(["check", str(bad)]) == 2


def test_check_rejects_an_outlet_against_a_closed_face(scenarios_dir, tmp_path):
    """An outlet's water leaves through its downstream face; against a closed
    domain face it is pushed into a wall at the imposed speed (a trial of the
    level-drop channel blew up at step 7 that way)."""
    from floodcrowd.cli import main

    text = (scenarios_dir / "river.toml").read_text()
    old = 'closed = ["x-", "y-", "y+", "z-"]'
    assert old in text
    bad = tmp_path / "shut.toml"
    bad.write_text(text.replace(old, 'closed = ["x-", "x+", "y-", "y+", "z-"]'))
    with pytest.raises(ScenarioError) as ei:
        load_scenario(bad).check_world()
    msg = str(ei.value)
    assert "water.outlets[0]" in msg and "shut.toml" in msg and '"x+"' in msg and "domain.closed" in msg, msg
    assert main(["check", str(bad)]) == 2
    # the shipped river (x+ open) passes
    load_scenario(scenarios_dir / "river.toml").check_world()


def test_a_dfsph_run_says_when_its_solves_stopped_at_the_cap(tmp_path, capsys):
    """Issue 31: summary.json's `solver` counts the steps whose solve stopped at
    water.max_iterations above its tolerance, and the summary line says so. A
    falling column with 2 iterations allowed cannot reach 0.1 % compression;
    with the default cap it does."""
    from conftest import small_box
    from floodcrowd.cli import _print_summary
    from floodcrowd.runs import run_to_dir

    s, full = {}, {}
    for cap in (2, 100):
        d = small_box(solver="dfsph", max_iterations=cap, min_iterations=1)
        d["water"].pop("stiffness")
        full[cap] = run_to_dir(Simulation(load_scenario(d)), tmp_path / f"cap{cap}", progress=False)
        s[cap] = full[cap]["solver"]
    low, ok = s[2], s[100]
    assert low["density_iterations_max"] == 2 and low["capped_steps"] > 0 and 0 < low["capped_steps_share"] <= 1
    assert low["density_error_max"] > 1e-3
    assert ok["capped_steps"] == 0 and ok["density_iterations_max"] < 100
    assert ok["density_iterations_mean"] <= ok["density_iterations_max"] and ok["density_error_max"] <= 1e-3 * 1.01
    capsys.readouterr()
    _print_summary(full[2])
    out = capsys.readouterr().out
    assert "stopped at water.max_iterations" in out and "SUSPECT" in out, out
    _print_summary(full[100])
    assert "every solve converged" in capsys.readouterr().out
