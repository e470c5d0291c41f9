//! The agents as structure-of-arrays state (SPEC §S4), their own forces (crowd
//! pressure and traction, walls, the active walking force, the casual force,
//! decay) and their states and events (SPEC §S6). The water's loads arrive from
//! `sim` as one force per agent together with the sensed depth and flow; this
//! module never sees a water particle.

//!
//! The agents' module is split by concept (issue 14): `state` (the SoA, states,
//! events, paths), `zones`, `walls`, `index` (neighbours), `random`, `forces`,
//! `motion` (eq. 13, the sensing filter), `verdicts` (S6). This module keeps
//! the names where they were.

pub use super::forces::*;
pub use super::index::*;
pub use super::motion::*;
pub use super::random::*;
pub use super::state::*;
pub use super::verdicts::*;
pub use super::walls::*;
pub use super::zones::*;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agents::model::AgentModel;
    use glam::{DVec2, DVec3};

    fn spec(x: f64, y: f64) -> AgentSpec {
        AgentSpec::at([x, y])
    }

    #[test]
    fn body_contact_forces_are_equal_and_opposite() {
        let mut a = Agents::default();
        a.push(&spec(0.0, 0.0), 0.0);
        a.push(&spec(0.45, 0.1), 0.0);
        a.vel[0] = DVec3::new(0.3, -0.2, 0.0);
        a.vel[1] = DVec3::new(-0.4, 0.5, 0.0);
        // isotropic, so the social term is symmetric too
        let mut model = AgentModel::default();
        model.social.anisotropy = 1.0;
        let mut out = Vec::new();
        let index = AgentIndex::build(&a, 1.1);
        crowd_forces(&a, &index, &Walls::default(), &model, &[DVec2::ZERO; 2], 0.01, &mut out);
        assert!(out[0].length() > 1000.0, "overlapping bodies push hard: {}", out[0]);
        assert!((out[0] + out[1]).length() < 1e-9 * out[0].length());
    }

    #[test]
    fn a_lone_walker_reaches_its_free_speed_and_decay_stops_an_idle_one() {
        let mut a = Agents::default();
        a.push(&spec(0.0, 0.0), 0.0);
        let mut model = AgentModel::default();
        model.social.casual_force = 0.0;
        let ground = |_: f64, _: f64| 0.0;
        for step in 0..500 {
            let inp = StepInputs { model: &model, ground: &ground, gravity: 9.81, seed: 1, step, time: 0.0, dt: 0.01 };
            step_agents(&mut a, &[DVec2::X], &[0.0], &inp);
        }
        assert!((a.vel[0].x - 1.34).abs() < 1e-3, "speed {}", a.vel[0].x);
        // with nothing acting (a swept agent in still, dry air), v decays as λ^t
        a.state[0] = AgentState::Swept;
        let v0 = a.vel[0].x;
        for step in 0..100 {
            let inp = StepInputs { model: &model, ground: &ground, gravity: 9.81, seed: 1, step, time: 0.0, dt: 0.01 };
            step_agents(&mut a, &[DVec2::ZERO], &[0.0], &inp);
        }
        assert!((a.vel[0].x / v0 - model.social.decay).abs() < 1e-9, "decayed to {}", a.vel[0].x / v0);
    }

    #[test]
    fn casual_force_stays_in_its_disc_and_is_reproducible() {
        let mut max: f64 = 0.0;
        for s in 0..2000u64 {
            let r = 5.0 * hash_uniform(7, 3, s, 0).sqrt();
            max = max.max(r);
            assert_eq!(hash_uniform(7, 3, s, 0), hash_uniform(7, 3, s, 0));
        }
        assert!(max < 5.0 && max > 4.9);
    }
}
