//! Blow-up detection fires with a clear error on a deliberately unstable scene.
use super::common::*;
use floodcrowd_core::error::BlowUpKind;
use floodcrowd_core::FloodcrowdError;
use serde_json::json;

#[test]
fn too_large_fixed_step_is_reported_with_step_particle_and_cause() {
    let mut w = world(box_scene(
        [1.0, 0.1, 0.6],
        json!([{"min": [0.0, 0.0, 0.0], "max": [0.3, 0.1, 0.5]}]),
        json!({"spacing": 0.02, "stiffness": 400.0, "time_step": 0.02}),
    ));
    let err = (0..500).find_map(|_| w.step(None).err()).expect("the scene must blow up");
    let msg = err.to_string();
    eprintln!("{msg}");
    match err {
        FloodcrowdError::BlowUp { kind, step, particle, .. } => {
            assert!(matches!(kind, BlowUpKind::CflViolation | BlowUpKind::RunawaySpeed | BlowUpKind::NonFinite | BlowUpKind::InsideSolid));
            assert!(msg.contains(&format!("step {step}")) && msg.contains(&format!("particle {particle}")));
            assert!(msg.contains("Likely cause"));
        }
        other => panic!("expected a blow-up, got {other}"),
    }
}

#[test]
fn stable_scene_does_not_trip_the_detector() {
    let mut w = world(box_scene(
        [1.0, 0.1, 0.6],
        json!([{"min": [0.0, 0.0, 0.0], "max": [0.3, 0.1, 0.5]}]),
        json!({"spacing": 0.02, "stiffness": 2500.0}),
    ));
    w.advance_to(0.5, None).unwrap();
}
