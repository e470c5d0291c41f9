//! A window of 3D SPH in a shallow-water flood (issue 35): a straight channel
//! modelled twice, all in shallow water and with an SPH window in its middle.
use floodcrowd_core::sim::{World, WorldConfig};
use serde_json::json;

/// A flat channel 40 m × 3 m of uniform flow 0.4 m deep at 0.5 m/s along x
/// (inflow of that discharge in the west, free outflow in the east: an exact
/// steady state of the scheme, flood cell 0.5 m), with `windows`.
fn channel(windows: serde_json::Value) -> World {
    channel_with(windows, json!([]))
}

/// [`channel`] with `agents`.
fn channel_with(windows: serde_json::Value, agents: serde_json::Value) -> World {
    let (depth, speed, width) = (0.4, 0.5, 3.0);
    let cfg = json!({
        "domain": {"bounds": {"min": [0.0, 0.0, 0.0], "max": [40.0, width, 3.0]}, "closed": ["y-", "y+", "z-", "z+"]},
        "water": {"spacing": 0.1},
        "blocks": [{"min": [0.0, 0.0, 0.0], "max": [40.0, width, depth], "velocity": [speed, 0.0, 0.0]}],
        "swe": {
            "params": {"cell": 0.5},
            "boundaries": {"west": {"kind": "inflow", "discharge": [[0.0, depth * speed * width]]}, "east": {"kind": "outflow"}},
        },
        "windows": windows,
        "agents": agents,
    });
    let cfg: WorldConfig = serde_json::from_value(cfg).expect("a valid configuration");
    World::new(cfg).expect("the world builds")
}

#[test]
fn an_sph_window_in_a_channel_carries_the_floods_discharge_depth_and_speed() {
    // d = 0.1 m (four layers in 0.4 m), the window 8 m of the channel's 40 m,
    // 2 s of spin-up, then 12 s following the flood
    let mut w = channel(json!([{"min": [16.0, 0.0], "max": [24.0, 3.0], "spacing": 0.1, "spin_up": 2.0}]));
    // no spray and no explosion at the seams: every half second, the fastest
    // particle and the highest above the flood's surface (0.4 m)
    let (mut vmax, mut zmax) = (0.0f32, 0.0f32);
    for k in 1..=24 {
        w.advance_to(0.5 * k as f64, None).expect("the window runs");
        let p = w.windows()[0].world.as_deref().expect("the window opened at t = 0").particles();
        vmax = p.vel.iter().map(|v| v.length()).fold(vmax, f32::max);
        zmax = p.pos.iter().map(|x| x.z).fold(zmax, f32::max);
    }
    let win = &w.windows()[0];
    let sub = win.world.as_deref().expect("the window opened at t = 0");
    let b = &win.balance;
    // the rates over the last 6 s against the flood's (0.4 × 0.5 × 3 = 0.6 m³/s)
    let k0 = b.time.iter().position(|&t| t >= 6.0).unwrap();
    let k1 = b.time.len() - 1;
    let dt = b.time[k1] - b.time[k0];
    let rate = |v: &[f64]| (v[k1] - v[k0]) / dt;
    let (q_in, q_out, s_in, s_out) = (rate(&b.swe_in), rate(&b.swe_out), rate(&b.sph_in), rate(&b.sph_out));
    let open = b.sph_open[k1];
    eprintln!(
        "flood in {q_in:.4} out {q_out:.4}; SPH in {s_in:.4} out {s_out:.4} m³/s; left by open sides {open:.4} m³; \
         window volume {:.3} → {:.3} m³; {} particles, {} steps",
        b.volume[0],
        b.volume[k1],
        sub.particles().len(),
        sub.clock().step_count
    );
    assert!((q_in - 0.6).abs() < 0.01 && (q_out - 0.6).abs() < 0.01, "the flood's own discharge");
    assert!((s_in / q_in - 1.0).abs() < 0.05, "SPH inflow {s_in} against the flood's {q_in}");
    assert!((s_out / q_out - 1.0).abs() < 0.05, "SPH outflow {s_out} against the flood's {q_out}");
    // depth and speed in the window's middle (a 1 m × 1 m column at x = 20 m, y = 1.5 m)
    let p = sub.particles();
    let mid: Vec<usize> = (0..p.len()).filter(|&i| (p.pos[i].x - 20.0).abs() < 0.5 && (p.pos[i].y - 1.5).abs() < 0.5).collect();
    // the depth as the column's water volume (n d³ over its 1 m²)
    let top = mid.len() as f32 * 0.1f32.powi(3);
    let speed = mid.iter().map(|&i| p.vel[i].x).sum::<f32>() / mid.len() as f32;
    let (depth, u, _) = w.shallow().unwrap().sample(20.0, 1.5);
    eprintln!("middle: SPH depth {top:.3} m, speed {speed:.3} m/s; flood {depth:.3} m, {u:.3} m/s");
    assert!((top as f64 / depth - 1.0).abs() < 0.1, "depth {top} against the flood's {depth}");
    assert!((speed as f64 / u - 1.0).abs() < 0.1, "speed {speed} against the flood's {u}");
    eprintln!("fastest particle {vmax:.2} m/s, highest {zmax:.3} m");
    assert!(vmax < 2.0 && zmax < 0.6, "spray at the seams: {vmax} m/s, {zmax} m");
}

#[test]
fn a_person_walks_through_the_window_and_out_without_a_jump_in_position_state_or_speed() {
    // an adult wades 16 m up the channel's middle against the flow, through the
    // window (x 16-24 m) and out; 0.4 m at 0.5 m/s is far below the Xia
    // threshold (REFERENCES §1.1: 1.63 m/s at 0.4 m for 1.71 m, 68.7 kg)
    let mut w = channel_with(
        json!([{"min": [16.0, 0.0], "max": [24.0, 3.0], "spacing": 0.1, "spin_up": 1.0}]),
        json!([{"position": [28.0, 1.5], "goal": [12.0, 1.5], "height": 1.71, "mass": 68.7}]),
    );
    // per town step: time, position, velocity, in the window, horizontal water force
    let mut rows: Vec<(f64, glam::DVec3, glam::DVec3, bool, f64)> = Vec::new();
    let mut vmax = 0.0f32;
    while w.clock().time < 40.0 && w.agents().pos[0].x > 13.0 {
        w.step(None).expect("the run steps");
        let p = w.windows()[0].world.as_deref().unwrap().particles();
        vmax = p.vel.iter().map(|v| v.length()).fold(vmax, f32::max);
        let a = w.agents();
        assert!(a.state[0].is_upright(), "{:?} at t = {}", a.state[0], w.clock().time);
        let inside = w.windows()[0].inside.first().copied().unwrap_or(false);
        rows.push((w.clock().time, a.pos[0], a.vel[0], inside, a.water_force[0].truncate().length()));
    }
    let crossings: Vec<&str> = w.events().iter().filter(|e| e.cause.contains("window 0")).map(|e| e.cause.as_str()).collect();
    // the largest step beyond what 2 m/s allows, and the speed changes within
    // five steps of each crossing against those of the whole walk
    let mut jump = 0.0f64;
    let mut dv = vec![0.0f64; rows.len()];
    for k in 1..rows.len() {
        let dt = rows[k].0 - rows[k - 1].0;
        jump = jump.max((rows[k].1 - rows[k - 1].1).truncate().length() - 2.0 * dt);
        dv[k] = (rows[k].2 - rows[k - 1].2).truncate().length();
    }
    let seams: Vec<usize> = (1..rows.len()).filter(|&k| rows[k].3 != rows[k - 1].3).collect();
    let near = seams.iter().flat_map(|&k| k.saturating_sub(1)..(k + 5).min(rows.len())).map(|k| dv[k]).fold(0.0, f64::max);
    let far = (0..rows.len()).filter(|k| seams.iter().all(|&s| k + 1 < s || *k > s + 5)).map(|k| dv[k]).fold(0.0, f64::max);
    let mean = |inside: bool| {
        let f: Vec<f64> = rows.iter().filter(|r| r.3 == inside && r.1.x > 13.0 && r.1.x < 27.0).map(|r| r.4).collect();
        (f.iter().sum::<f64>() / f.len().max(1) as f64, f.len())
    };
    let ((f_sph, n_sph), (f_swe, n_swe)) = (mean(true), mean(false));
    eprintln!(
        "{} steps, x {:.2} m at t = {:.1} s; crossings {crossings:?}; jump {jump:.4} m; speed change near the seams {near:.3},          elsewhere {far:.3} m/s; water force in the window {f_sph:.1} N ({n_sph} steps), on the flood {f_swe:.1} N ({n_swe}); \
         fastest water {vmax:.2} m/s",
        rows.len(),
        rows.last().unwrap().1.x,
        rows.last().unwrap().0
    );
    assert_eq!(crossings.len(), 2, "in and out: {crossings:?}");
    assert!(crossings[0].starts_with("entered") && crossings[1].starts_with("left"));
    assert!(jump <= 1e-9, "a jump in position of {jump} m");
    // the water-quality audit's bound (floodcrowd.quality.bounds): 1.5 (u + √(2 g h)) = 4.95 m/s
    let bound = 1.5 * (0.5 + (2.0f32 * 9.81 * 0.4).sqrt());
    assert!(vmax < bound, "the body coming in or going out threw water at {vmax} m/s (bound {bound} m/s)");
    assert!(near <= 1.5 * far + 0.02, "a jump in speed at the seam: {near} m/s against {far} m/s elsewhere");
    // the window's water and the flood's drag law push the wader alike
    assert!(n_sph > 0 && n_swe > 0 && f_sph > 0.5 * f_swe && f_sph < 2.0 * f_swe, "{f_sph} N against {f_swe} N");
}

#[test]
fn a_window_fed_across_two_sides_keeps_its_corners_calm() {
    // uniform flow 0.3 m deep at (0.4, 0.3) m/s over a flat 30 m × 30 m square
    // (inflow of that discharge in the west and the south, free outflow in the
    // east and the north: a steady state of the scheme), a 6 m window in its
    // middle whose west and south sides are both inlets and meet at a corner
    let (depth, u, v, side) = (0.3, 0.4, 0.3, 30.0);
    let cfg = json!({
        "domain": {"bounds": {"min": [0.0, 0.0, 0.0], "max": [side, side, 3.0]}, "closed": ["z-", "z+"]},
        "water": {"spacing": 0.1},
        "blocks": [{"min": [0.0, 0.0, 0.0], "max": [side, side, depth], "velocity": [u, v, 0.0]}],
        "swe": {
            "params": {"cell": 1.0},
            "boundaries": {
                "west": {"kind": "inflow", "discharge": [[0.0, depth * u * side]]},
                "south": {"kind": "inflow", "discharge": [[0.0, depth * v * side]]},
                "east": {"kind": "outflow"},
                "north": {"kind": "outflow"},
            },
        },
        "windows": [{"min": [12.0, 12.0], "max": [18.0, 18.0], "spacing": 0.1, "spin_up": 1.0}],
    });
    let mut w = World::new(serde_json::from_value(cfg).expect("a valid configuration")).expect("the world builds");
    let mut vmax = 0.0f32;
    for k in 1..=16 {
        w.advance_to(0.5 * k as f64, None).expect("the window runs");
        let p = w.windows()[0].world.as_deref().unwrap().particles();
        vmax = p.vel.iter().map(|v| v.length()).fold(vmax, f32::max);
    }
    let win = &w.windows()[0];
    let kinds: Vec<_> = win.seams().iter().map(|s| (s.0, s.3)).collect();
    let b = &win.balance;
    let (k0, k1) = (b.time.iter().position(|&t| t >= 4.0).unwrap(), b.time.len() - 1);
    let rate = |x: &[f64]| (x[k1] - x[k0]) / (b.time[k1] - b.time[k0]);
    eprintln!(
        "seams {:?}; SPH in {:.4} out {:.4}, flood in {:.4} out {:.4} m³/s; fastest water {vmax:.2} m/s",
        kinds.iter().map(|k| format!("{}:{}", k.0, k.1)).collect::<std::collections::BTreeSet<_>>(),
        rate(&b.sph_in),
        rate(&b.sph_out),
        rate(&b.swe_in),
        rate(&b.swe_out)
    );
    assert!(
        kinds.contains(&("x-", "inlet"))
            && kinds.contains(&("y-", "inlet"))
            && kinds.contains(&("x+", "outlet"))
            && kinds.contains(&("y+", "outlet"))
    );
    // the flood's 6 m × 0.3 m × (0.4 + 0.3) = 1.26 m³/s in, the same out
    assert!((rate(&b.sph_in) / rate(&b.swe_in) - 1.0).abs() < 0.05 && (rate(&b.sph_out) / rate(&b.swe_out) - 1.0).abs() < 0.05);
    let bound = 1.5 * (0.5 + (2.0f32 * 9.81 * 0.3).sqrt());
    assert!(vmax < bound, "{vmax} m/s at the corners (bound {bound})");
}

#[test]
fn a_window_on_a_sloped_channel_keeps_the_floods_normal_flow_with_its_bed_friction() {
    // a 60 m × 3 m channel carrying 0.4 m at 1.0 m/s as its Manning normal
    // flow (n = 0.04, S = (U n / h^(2/3))² = 0.0054), fed in the west, free
    // outflow in the east, dry at the start; after 240 s two 12 m windows open
    // on it: one with the flood's bed friction (the default), one without
    let (depth, speed, n, width) = (0.4f64, 1.0f64, 0.04f64, 3.0f64);
    let cell = 0.5;
    let open = 240.0;
    let win = |x0: f64, friction: Option<f64>| {
        let mut v = json!({"min": [x0, 0.0], "max": [x0 + 12.0, width], "spacing": 0.1, "open": open, "spin_up": 2.0});
        if let Some(f) = friction {
            v["bed_manning"] = json!(f);
        }
        v
    };
    let cfg = json!({
        "domain": {"bounds": {"min": [0.0, 0.0, 0.0], "max": [60.0, width, 4.0]}, "closed": ["y-", "y+", "z-", "z+"]},
        "water": {"spacing": 0.1},
        "terrain": super::common::manning_channel_terrain(depth, speed, n, 60.0, width, cell),
        "swe": {
            "params": {"cell": cell, "manning": n},
            "boundaries": {"west": {"kind": "inflow", "discharge": [[0.0, depth * speed * width]]}, "east": {"kind": "outflow"}},
        },
        "windows": [win(14.0, None), win(34.0, Some(0.0))],
    });
    let mut w = World::new(serde_json::from_value(cfg).expect("a valid configuration")).expect("the world builds");
    w.advance_to(open + 14.0, None).expect("the windows run");
    // depth (column volume n d³ over 1 m²) and mean speed on 1 m columns along
    // each window's centre line, against the flood's there
    let profile = |k: usize| -> Vec<(f64, f64, f64, f64)> {
        let win = &w.windows()[k];
        let p = win.world.as_deref().expect("opened").particles();
        let x0 = [14.0, 34.0][k];
        (2..=10)
            .map(|m| {
                let xc = x0 + m as f64;
                let mid: Vec<usize> =
                    (0..p.len()).filter(|&i| (p.pos[i].x as f64 - xc).abs() < 0.5 && (p.pos[i].y - 1.5).abs() < 0.5).collect();
                let h = mid.len() as f64 * 1e-3;
                let u = mid.iter().map(|&i| p.vel[i].x as f64).sum::<f64>() / mid.len().max(1) as f64;
                let (hf, uf, _) = w.shallow().unwrap().sample(xc, 1.5);
                (h, u, hf, uf)
            })
            .collect()
    };
    let (rubbed, free) = (profile(0), profile(1));
    for (name, p) in [("with the flood's friction", &rubbed), ("frictionless", &free)] {
        eprintln!("{name}: {}", p.iter().map(|(h, u, hf, uf)| format!("{h:.3}/{u:.3} ({hf:.3}/{uf:.3})")).collect::<Vec<_>>().join(" "));
    }
    // with the friction the window's water is the flood's normal flow along
    // its whole length (measured: depth −3 %..0 %, speed +2 %..+7 %)
    for &(h, u, hf, uf) in &rubbed {
        assert!((hf - depth).abs() < 0.01 && (uf - speed).abs() < 0.01, "the flood is at its normal flow: {hf} m, {uf} m/s");
        assert!((h / hf - 1.0).abs() < 0.05 && (u / uf - 1.0).abs() < 0.1, "{h} m at {u} m/s against the flood's {hf} m at {uf} m/s");
    }
    // without it the same water runs down the slope faster and shallower
    // (measured: +10 %..+16 %, depth −13 %..−5 %), so the friction is what holds it
    let mean = |p: &[(f64, f64, f64, f64)]| p.iter().map(|x| x.1 / x.3).sum::<f64>() / p.len() as f64;
    assert!(mean(&free) > mean(&rubbed) + 0.05, "frictionless {} against {}", mean(&free), mean(&rubbed));
}
