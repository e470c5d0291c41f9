//! A window of 3D SPH in a shallow-water flood (issue 35): a straight channel
//! modelled twice, all in shallow water and with an SPH window in its middle.
use floodcrowd_core::sim::{World, WorldConfig};
use serde_json::json;

/// A flat channel 40 m × 3 m of uniform flow 0.4 m deep at 0.5 m/s along x
/// (inflow of that discharge in the west, free outflow in the east: an exact
/// steady state of the scheme, flood cell 0.5 m), with `windows`.
fn channel(windows: serde_json::Value) -> World {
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
