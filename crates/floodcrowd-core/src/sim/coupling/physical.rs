//! The `physical` load model (SPEC §S4): Archimedes on the submerged volume
//! (Xia et al. 2014 body-volume law) plus quadratic drag on the wetted column;
//! the water gets the exact opposite of the whole load, spread over the water
//! at the legs, and the momentum of water put back out of a body goes to other
//! water, not to the body (issue 13: no double count).

use super::{hand_back, spread, Loads, Touch, WaterSide};
use crate::agents::{body, AgentModel, Agents};
use glam::{DVec3, Vec3};

/// The load on body `i` [N] and its upward part [N] from the depth [m] and flow
/// [m/s] sensed this step; pushes onto `out` the accelerations [m/s²] that give
/// the water the opposite (`f_c`: what the contact forces already put on it).
pub(super) fn body_load(
    agents: &Agents,
    i: usize,
    depth: f64,
    flow: DVec3,
    v_body: DVec3,
    f_c: DVec3,
    touches: &[Touch],
    ring: &[u32],
    w: &WaterSide,
    model: &AgentModel,
    out: &mut Vec<(u32, Vec3)>,
) -> (DVec3, f64) {
    let lift = body::buoyancy(agents.height[i], agents.mass[i], depth, w.rho0 as f64) * (w.g as f64 / body::G);
    let drag = body::drag(agents.radius[i], agents.height[i], depth, flow, v_body, w.rho0 as f64, model.body.drag_coefficient);
    let target = drag + DVec3::Z * lift;
    // the water gets −target in all: −f_c is already on the body, spread the rest
    let corr = target + f_c;
    spread(out, touches, ring, -corr, w.mass);
    (target, lift)
}

/// DFSPH contact impulse `jimp` [N s] of body `i`'s wall share: the body's
/// load is prescribed, so the impulse goes back, evenly, to the water round its
/// legs (`loads.water[i]`, spray left out), at most `cap` [m/s] per particle
/// ([`super::hand_back`]). Spread over the touching particles instead, the push
/// that stopped one particle at the wall became a kick on the others: a spray
/// particle barely inside the kernel got half of its partner's stop, 13 → 26
/// m/s in two steps (river crossing, 100 agents, d = 0.2 m, measured). What the
/// water cannot take (all of it with no water round the legs: spray against a
/// person on dry ground) the body takes, as under `paper`.
pub(super) fn settle_contact(i: usize, jimp: DVec3, dt: f32, mass: f32, vel: &mut [Vec3], loads: &mut Loads, cap: f64) {
    let rest = hand_back(vel, &loads.water[i], -jimp, mass, cap);
    loads.force[i] += rest / dt as f64;
}
