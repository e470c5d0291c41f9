//! People on the shallow-water flood (issue 16): what a body senses of an
//! exact steady flow, the Xia verdicts it gives, the detectors on the grid,
//! determinism and checkpoints of a shallow-water world.
use floodcrowd_core::agents::AgentState;
use floodcrowd_core::sim::{World, WorldConfig};
use serde_json::{json, Value};

/// A flat 60 m × 10 m channel of uniform flow `depth` [m] at `speed` [m/s]
/// along x (inflow of exactly that discharge in the west, free outflow in the
/// east: an exact steady state of the scheme), with `agents`.
fn channel(depth: f64, speed: f64, agents: Value) -> World {
    let cfg = json!({
        "domain": {"bounds": {"min": [0.0, 0.0, 0.0], "max": [60.0, 10.0, 5.0]}, "closed": ["y-", "y+", "z-", "z+"]},
        "water": {"spacing": 0.1},
        "blocks": [{"min": [0.0, 0.0, 0.0], "max": [60.0, 10.0, depth], "velocity": [speed, 0.0, 0.0]}],
        "agents": agents,
        "swe": {
            "params": {"cell": 0.5},
            "boundaries": {"west": {"kind": "inflow", "discharge": [[0.0, depth * speed * 10.0]]}, "east": {"kind": "outflow"}},
        },
    });
    let cfg: WorldConfig = serde_json::from_value(cfg).expect("a valid configuration");
    World::new(cfg).expect("the world builds")
}

fn adult(x: f64, y: f64) -> Value {
    // REFERENCES §1.1: a 1.71 m, 68.7 kg adult in 0.4 m of water topples from 1.63 m/s (Xia et al. 2014)
    json!({"position": [x, y], "height": 1.71, "mass": 68.7, "departure": 1.0e6})
}

/// A 100 m × 10 m channel on the bed slope that carries `depth` [m] at
/// `speed` [m/s] as its normal (Manning) flow: S = (U n / h^(2/3))², fed at that
/// discharge in the west, a free outflow in the east, dry at the start.
fn sloped_channel(depth: f64, speed: f64, n: f64, agents: Value) -> World {
    let cfg = json!({
        "domain": {"bounds": {"min": [0.0, 0.0, 0.0], "max": [100.0, 10.0, 5.0]}, "closed": ["y-", "y+", "z-", "z+"]},
        "water": {"spacing": 0.1},
        "terrain": super::common::manning_channel_terrain(depth, speed, n, 100.0, 10.0, 1.0),
        "agents": agents,
        "swe": {
            "params": {"cell": 1.0, "manning": n},
            "boundaries": {"west": {"kind": "inflow", "discharge": [[0.0, depth * speed * 10.0]]}, "east": {"kind": "outflow"}},
        },
    });
    World::new(serde_json::from_value(cfg).expect("a valid configuration")).expect("the world builds")
}

#[test]
fn a_body_in_normal_flow_senses_the_manning_depth_and_keeps_its_footing_below_the_xia_threshold_only() {
    // 0.6 m deep at 0.8 and 1.6 m/s (n = 0.03; slopes 0.0011 and 0.0046): the
    // depth is Manning's normal depth (q n / √S)^(3/5), independent of the
    // solver; the adult topples from 1.12 m/s at 0.6 m (REFERENCES §1.1)
    for (speed, upright) in [(0.8, true), (1.6, false)] {
        let mut w = sloped_channel(0.6, speed, 0.03, json!([adult(60.0, 5.0), adult(60.0, 3.0)]));
        w.advance_to(400.0, None).unwrap();
        let s = w.shallow().unwrap();
        // the last 40 m (the bodies stand at 60 m) at the normal depth and speed
        let tail: Vec<usize> = (0..s.h.len()).filter(|&k| (60..100).contains(&(k % s.nx))).collect();
        let (hmin, hmax) = tail.iter().fold((f64::MAX, f64::MIN), |(a, b), &k| (a.min(s.h[k]), b.max(s.h[k])));
        eprintln!(
            "u = {speed} m/s: depth {hmin:.4}..{hmax:.4} m over 60-100 m; sensed {:?}; states {:?}",
            w.agents().sensed_depth,
            w.agents().state
        );
        assert!((hmin - 0.6).abs() < 0.01 && (hmax - 0.6).abs() < 0.01, "normal depth 0.6 m");
        for i in 0..2 {
            assert!((w.agents().sensed_depth[i] - 0.6).abs() < 0.01, "{}", w.agents().sensed_depth[i]);
            assert!((w.agents().sensed_flow[i].x - speed).abs() < 0.05 * speed && w.agents().sensed_flow[i].y.abs() < 0.01);
            assert_eq!(w.agents().state[i].is_upright(), upright, "u = {speed} m/s: {:?}", w.agents().state[i]);
        }
        if !upright {
            assert!(w.agents().state.iter().all(|s| matches!(s, AgentState::Unstable | AgentState::Swept)));
        }
    }
}

#[test]
fn still_water_gives_archimedes_and_no_drag() {
    // a 1.71 m, 68.7 kg adult under 1.8 m of still water: the lift is the
    // weight of the water its whole body displaces, so weight / lift is its
    // mean density over the water's, which for people is 1.0–1.1 (fat about
    // 0.9 g/cm³, lean tissue and bone about 1.1); in 0.6 m the lift is a part of it
    let (m, g) = (68.7, 9.81);
    let lift = |depth: f64| {
        let mut w = channel(depth, 0.0, json!([adult(30.0, 5.0)]));
        w.advance_to(1.0, None).unwrap();
        let f = w.agents().water_force[0];
        // no drag but that of the body's own drift (it stands: below 0.01 N)
        assert!(f.x.abs() < 0.01 && f.y.abs() < 0.01, "no drag in still water: {f:?}");
        f.z
    };
    let (full, part) = (lift(1.8), lift(0.6));
    let density = m * g / full;
    eprintln!("lift {full:.1} N under 1.8 m (mean density {:.0} kg/m³), {part:.1} N in 0.6 m", 1000.0 * density);
    assert!((1.0..1.1).contains(&density), "mean body density {density} of the water's");
    // below the waist less than half the body's volume, more than a third of it
    // by the depth's share (legs taper: the 35 % of the height under water hold less than 35 %)
    assert!(part > 0.15 * full && part < 0.35 * full, "{part} of {full}");
}

#[test]
fn flow_over_a_step_is_flagged_as_a_level_drop_at_the_step_only() {
    // the hazard fields from the grid: uniform discharge 1 m²/s over a bed that
    // drops 0.6 m at x = 30 m; a steady flow, put on the grid directly
    use floodcrowd_core::swe::{ShallowWater, SweParams};
    let (nx, ny, cell) = (120, 10, 0.5);
    let bed: Vec<f64> = (0..nx * ny).map(|k| if (k % nx) as f64 * cell < 30.0 { 0.0 } else { -0.6 }).collect();
    let mut s = ShallowWater::new(SweParams::default(), nx, ny, cell, [0.0, 0.0], bed).unwrap();
    // depth 0.8 m before the step, 1.1 m after it (the surface falls 0.3 m + a margin)
    for k in 0..nx * ny {
        s.h[k] = if s.bed[k] < 0.0 { 1.1 } else { 0.8 };
        s.hu[k] = 1.0;
    }
    let f = floodcrowd_core::sim::swe_hazard_fields(&s, 0.05);
    let wet: Vec<bool> = f.depth.iter().map(|&d| d >= 0.05).collect();
    let p = floodcrowd_core::hazard::HazardParams { fall_limit: 0.5, drop_limit: 0.25, ..Default::default() };
    let f = f.detect(&wet, &[], &p);
    let flagged: Vec<f32> = (0..nx * ny).filter(|&c| f.drop[c]).map(|c| f.center(c).x).collect();
    eprintln!(
        "drop flagged in {} cells at x {:?}",
        flagged.len(),
        flagged.iter().fold((f32::MAX, f32::MIN), |(a, b), &x| (a.min(x), b.max(x)))
    );
    assert!(flagged.len() >= ny, "the step's row is flagged");
    assert!(flagged.iter().all(|&x| (29.0..31.0).contains(&x)), "only at the step");
    // the same depth over a flat bed: nothing
    let mut flat = s.clone();
    (flat.bed, flat.h, flat.hu) = (vec![0.0; nx * ny], vec![0.8; nx * ny], vec![0.8; nx * ny]);
    let g = floodcrowd_core::sim::swe_hazard_fields(&flat, 0.05).detect(&vec![true; nx * ny], &[], &p);
    assert!(g.drop.iter().all(|&x| !x) && g.whirlpool.iter().all(|&x| !x));
}

/// A dam break down a street with people, for determinism and checkpoints.
fn dam_break_street(threads: usize) -> World {
    let people: Vec<Value> =
        (0..12).map(|k| json!({"position": [22.0 + 2.0 * (k % 6) as f64, 4.0 + 2.0 * (k / 6) as f64], "goal": [58.0, 5.0]})).collect();
    let cfg = json!({
        "domain": {"bounds": {"min": [0.0, 0.0, 0.0], "max": [60.0, 10.0, 5.0]}, "closed": ["x-", "y-", "y+", "z-", "z+"]},
        "water": {"spacing": 0.1},
        "blocks": [{"min": [0.0, 0.0, 0.0], "max": [12.0, 10.0, 1.5]}],
        "agents": people,
        "buildings": [{"polygon": [[30.0, 0.0], [34.0, 0.0], [34.0, 3.0], [30.0, 3.0]], "z_min": -1.0, "z_max": 4.0}],
        "swe": {"params": {"cell": 0.5, "manning": 0.03}, "boundaries": {"east": {"kind": "outflow"}}},
        "threads": threads,
        "seed": 3,
    });
    World::new(serde_json::from_value(cfg).unwrap()).unwrap()
}

#[test]
fn a_shallow_water_world_is_deterministic_and_resumes_from_a_checkpoint_bit_for_bit() {
    let run = |threads: usize| {
        let mut w = dam_break_street(threads);
        w.advance_to(6.0, None).unwrap();
        (w.agents().pos.clone(), w.shallow().unwrap().h.clone(), w.agents().state.clone())
    };
    let (a, b) = (run(1), run(1));
    assert_eq!(a, b, "the same seed and threads: the same run");
    let c = run(2);
    assert_eq!(a.1, c.1, "the flood is the same on any thread count");
    // the building's cells stay dry, and the flood reached the people
    let w = dam_break_street(1);
    let s = w.shallow().unwrap();
    assert!(s.blocked.iter().filter(|&&b| b).count() == 8 * 6, "{} blocked cells", s.blocked.iter().filter(|&&b| b).count());
    assert!(a.2.iter().any(|s| !matches!(s, AgentState::Walking)), "the flood reaches the street: {:?}", a.2);
    // to 3 s, on to 6 s; and the same with a checkpoint at 3 s restored in a
    // fresh world (as `floodcrowd run --resume` does at a frame's time)
    let mut w = dam_break_street(1);
    w.advance_to(3.0, None).unwrap();
    let ck = w.checkpoint();
    w.advance_to(6.0, None).unwrap();
    let a = (w.agents().pos.clone(), w.shallow().unwrap().h.clone());
    let mut r = dam_break_street(1);
    r.restore(&ck).unwrap();
    r.advance_to(6.0, None).unwrap();
    let rh = r.shallow().unwrap().h.clone();
    let first = rh.iter().zip(&a.1).position(|(x, y)| x != y);
    eprintln!("resumed: first differing cell {first:?}, time {} vs {}", r.shallow().unwrap().time, r.clock().time);
    assert!(first.is_none(), "the flood after the checkpoint");
    assert_eq!(r.agents().pos, a.0, "the people after the checkpoint");
}

#[test]
fn a_cell_is_blocked_when_buildings_cover_at_least_half_of_it() {
    // 1 m cells; a building over [2.3, 5] × [2.3, 5]: the corner cell (2, 2) is
    // covered 0.7 × 0.7 = 49 % though its centre is inside (open), the edge
    // cells 70 % (blocked), the inner four fully; two houses sharing a wall
    // half-cover the cells along it, each 30 %: 60 % together (blocked)
    let cfg = json!({
        "domain": {"bounds": {"min": [0.0, 0.0, 0.0], "max": [10.0, 10.0, 5.0]}, "closed": ["x-", "x+", "y-", "y+", "z-", "z+"]},
        "water": {"spacing": 0.1},
        "buildings": [
            {"polygon": [[2.3, 2.3], [5.0, 2.3], [5.0, 5.0], [2.3, 5.0]], "z_min": -1.0, "z_max": 4.0},
            {"polygon": [[7.0, 1.0], [7.3, 1.0], [7.3, 4.0], [7.0, 4.0]], "z_min": -1.0, "z_max": 4.0},
            {"polygon": [[7.7, 1.0], [8.0, 1.0], [8.0, 4.0], [7.7, 4.0]], "z_min": -1.0, "z_max": 4.0},
        ],
        "swe": {"params": {"cell": 1.0}},
    });
    let w = World::new(serde_json::from_value(cfg).unwrap()).unwrap();
    let s = w.shallow().unwrap();
    let blocked = |i: usize, j: usize| s.blocked[j * 10 + i];
    assert!(!blocked(2, 2), "49 % covered, centre inside: open");
    assert!([(2, 3), (2, 4), (3, 2), (4, 2)].iter().all(|&(i, j)| blocked(i, j)), "70 % covered");
    assert!([(3, 3), (3, 4), (4, 3), (4, 4)].iter().all(|&(i, j)| blocked(i, j)));
    assert!((1..4).all(|j| blocked(7, j)), "two footprints of 30 % each in one cell");
    assert!(!blocked(5, 3) && !blocked(6, 2) && !blocked(8, 2), "cells the footprints do not reach stay open");
    assert_eq!(s.blocked.iter().filter(|&&b| b).count(), 8 + 3);
}

#[test]
fn a_flood_read_from_frames_is_linear_in_time_between_them_and_held_after_the_last() {
    use floodcrowd_core::sim::FloodSeries;
    // a 20 m × 4 m grid of 1 m cells with a building on cell (5, 1)
    let cfg = json!({
        "domain": {"bounds": {"min": [0.0, 0.0, 0.0], "max": [20.0, 4.0, 5.0]}, "closed": []},
        "water": {"spacing": 0.1},
        "buildings": [{"polygon": [[5.0, 1.0], [6.0, 1.0], [6.0, 2.0], [5.0, 2.0]], "z_min": -1.0, "z_max": 3.0}],
        "agents": [{"position": [12.3, 2.6], "height": 1.71, "mass": 68.7, "departure": 1.0e6}],
        "swe": {"params": {"cell": 1.0}, "external": true},
    });
    let mut w = World::new(serde_json::from_value(cfg).unwrap()).unwrap();
    // no frames: a clear error, not a still flood
    assert!(w.step(None).is_err());
    let n = 80;
    // frames at 0 s and 10 s: depth 0.2 → 0.6 m, u 0 → 1 m/s, v = −0.5 m/s, everywhere (also in the building)
    let frame = |d: f32, u: f32, v: f32| (vec![d; n], vec![u; n], vec![v; n]);
    let (d0, u0, v0) = frame(0.2, 0.0, -0.5);
    let (d1, u1, v1) = frame(0.6, 1.0, -0.5);
    let cat = |a: Vec<f32>, b: Vec<f32>| [a, b].concat();
    let bad =
        FloodSeries::new(vec![0.0, 10.0], cat(d0.clone(), vec![-0.1; n]), cat(u0.clone(), u1.clone()), cat(v0.clone(), v1.clone()), n);
    assert!(bad.is_err(), "a negative depth is refused");
    assert!(FloodSeries::new(vec![10.0, 0.0], cat(d0.clone(), d1.clone()), cat(u0.clone(), u1.clone()), cat(v0.clone(), v1.clone()), n)
        .is_err());
    let series = FloodSeries::new(vec![0.0, 10.0], cat(d0, d1), cat(u0, u1), cat(v0, v1), n).unwrap();
    w.set_flood_series(series).unwrap();
    w.advance_to(2.5, None).unwrap();
    let s = w.shallow().unwrap();
    let k_building = 20 + 5;
    assert!(s.blocked[k_building] && s.h[k_building] == 0.0, "no water in the building");
    let open = (0..n).filter(|&k| !s.blocked[k]);
    let f32r = |x: f32| x as f64;
    for k in open {
        assert!((s.h[k] - (0.75 * f32r(0.2) + 0.25 * f32r(0.6))).abs() < 1e-12, "{}", s.h[k]);
        assert!((s.hu[k] / s.h[k] - 0.25).abs() < 1e-12 && (s.hv[k] / s.h[k] + 0.5).abs() < 1e-12);
    }
    assert!((w.agents().sensed_depth[0] - 0.3).abs() < 1e-7 && (w.agents().sensed_flow[0].x - 0.25).abs() < 1e-7);
    w.advance_to(14.0, None).unwrap();
    let s = w.shallow().unwrap();
    assert!((s.h[0] - f32r(0.6)).abs() < 1e-12 && (s.hu[0] / s.h[0] - 1.0).abs() < 1e-12, "held after the last frame");
}
