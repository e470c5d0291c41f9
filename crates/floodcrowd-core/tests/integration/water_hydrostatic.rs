//! Water at rest in a box settles to hydrostatic pressure ρ0 g d (SPEC §S3 validation).
use super::common::*;
use serde_json::json;

#[test]
fn water_at_rest_is_hydrostatic_at_mid_depth() {
    let mut w = world(box_scene(
        [0.3, 0.3, 0.5],
        json!([{"min": [0.0, 0.0, 0.0], "max": [0.3, 0.3, 0.3]}]),
        json!({"spacing": 0.015, "stiffness": 1000.0}),
    ));
    w.advance_to(1.5, None).unwrap();
    let top = w.water.pos.iter().map(|p| p.z).fold(f32::MIN, f32::max) + 0.5 * 0.015;
    let mid = 0.5 * top;
    let (mut s, mut n) = (0.0f64, 0);
    for (x, &p) in w.water.pos.iter().zip(&w.water.p) {
        if (x.z - mid).abs() < 0.015 && x.x > 0.06 && x.x < 0.24 && x.y > 0.06 && x.y < 0.24 {
            s += p as f64;
            n += 1;
        }
    }
    assert!(n > 20);
    let measured = s / n as f64;
    let expected = 1000.0 * 9.81 * (top - mid) as f64;
    eprintln!("mid-depth pressure {measured:.1} Pa vs ρ0 g d = {expected:.1} Pa ({n} particles)");
    assert!((measured - expected).abs() / expected < 0.10, "{measured} vs {expected}");
    // and it is at rest
    let vmax = w.water.vel.iter().map(|v| v.length()).fold(0.0f32, f32::max);
    assert!(vmax < 0.1, "max speed {vmax}");
}
