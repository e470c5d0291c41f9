//! Emitted − removed = present (SPEC §S3: the water budget balances).
use super::common::*;
use serde_json::json;

#[test]
fn emitter_and_sink_balance() {
    let v = json!({
        "domain": {"bounds": {"min": [0.0, 0.0, 0.0], "max": [1.2, 0.3, 0.4]}, "closed": ["y-", "y+", "z-", "x-"]},
        "water": {"spacing": 0.02, "stiffness": 2500.0},
        "blocks": [{"min": [0.0, 0.0, 0.0], "max": [0.3, 0.3, 0.1]}],
        "emitters": [{"center": [0.05, 0.15, 0.2], "direction": [1.0, 0.0, 0.0], "width": 0.2, "height": 0.1, "speed": 1.5}],
        "sinks": [{"min": [0.9, 0.0, 0.0], "max": [1.0, 0.3, 0.4]}],
    });
    let mut w = world(v);
    let n0 = w.water.len() as u64;
    w.advance_to(1.0, None).unwrap();
    let b = &w.budget;
    assert_eq!(b.initial, n0);
    assert!(b.emitted > 1000, "emitted {}", b.emitted);
    assert!(b.removed_by_sink[0] > 0, "the sink removed nothing");
    assert_eq!(b.initial + b.emitted - b.removed(), w.water.len() as u64);
    // the patch delivers at most speed × area × time (one layer per slot each time
    // the last one moved a spacing); a slot whose place is still taken by water
    // that the pool slowed down is skipped (measured 2026-12-16: 3,291 of 3,750)
    let slots = 10 * 5;
    let layers = (1.5f64 * 1.0 / 0.02).floor() as u64;
    assert!(b.emitted <= slots * layers + slots, "emitted {}", b.emitted);
    assert!(b.emitted as f64 >= 0.8 * (slots * layers) as f64, "emitted {}", b.emitted);
}
