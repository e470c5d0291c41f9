//! The `physical` load model (SPEC §S4): Archimedes on the submerged volume
//! (Xia et al. 2014 body-volume law) plus quadratic drag on the wetted column;
//! the water gets the exact opposite of the whole load, handed to the water
//! at the legs, and the momentum of water put back out of a body goes to other
//! water, not to the body (issue 13: no double count). All three transfers to
//! the water (the load's reaction, the DFSPH contact impulse, the projected
//! water's momentum) go through [`hand_back`], onto the same particles with the
//! same cap.

use super::{hand_back, Loads, WaterSide};
use crate::agents::{body, AgentModel, Agents};
use glam::{DVec3, Vec3};

/// The load on body `i` [N], its upward part [N] and the reaction [N] that the
/// water still has to get, from the depth [m] and flow [m/s] sensed this step
/// (`f_c`: what the contact forces already put on the water [N]; the water gets
/// `−target` in all, so the reaction is `−(target + f_c)`; it is handed over in
/// [`hand_back_reaction`], once the step is known).
pub(super) fn body_load(
    agents: &Agents,
    i: usize,
    depth: f64,
    flow: DVec3,
    v_body: DVec3,
    f_c: DVec3,
    w: &WaterSide,
    model: &AgentModel,
) -> (DVec3, f64, DVec3) {
    let lift = body::buoyancy(agents.height[i], agents.mass[i], depth, w.rho0 as f64) * (w.g as f64 / body::G);
    let drag = body::drag(agents.radius[i], agents.height[i], depth, flow, v_body, w.rho0 as f64, model.body.drag_coefficient);
    let target = drag + DVec3::Z * lift;
    (target, lift, -(target + f_c))
}

/// Give the water round body `i`'s legs (`loads.water[i]`) the load's reaction
/// `loads.reaction[i]` over the step `dt` [s], as a velocity change of at most
/// `cap` [m/s] per particle ([`hand_back`]); what it cannot take the body
/// keeps, so momentum stays exact. Before, the reaction was an acceleration
/// spread, uncapped, over the touching particles and the ring: spray touching
/// a wading body's wall took its share of a 1 kN drag like the river did.
pub(super) fn hand_back_reaction(i: usize, dt: f32, mass: f32, vel: &mut [Vec3], loads: &mut Loads, cap: f64) {
    let r = std::mem::take(&mut loads.reaction[i]);
    hand_over(i, r * dt as f64, dt, mass, vel, loads, cap);
}

/// Hand the impulse `p` [N s] to the water round body `i`'s legs
/// ([`hand_back`], at most `cap` [m/s] per particle); the body keeps what the
/// water cannot take, as a force over `dt` [s] on top of its load.
fn hand_over(i: usize, p: DVec3, dt: f32, mass: f32, vel: &mut [Vec3], loads: &mut Loads, cap: f64) {
    let rest = hand_back(vel, &loads.water[i], p, mass, cap);
    loads.force[i] += rest / dt as f64;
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
    hand_over(i, -jimp, dt, mass, vel, loads, cap);
}
