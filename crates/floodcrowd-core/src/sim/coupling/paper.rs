//! The `paper` load model: the paper's eq. 11, `F = m_i · 45/(π h⁶) Σ_j
//! (v_j/ρ_j)(h − r_j)`, read as a force with `v_j/ρ_j → ν_b (m_j/ρ_j)(v_j − v_i)`
//! (docs/agents.md says why), added to the SPH contact forces of the water on
//! the body; the water gets each term's opposite.

use super::{Loads, Touch, WaterSide};
use crate::agents::{AgentModel, Agents};
use glam::{DVec3, Vec3};

/// The load on body `i` [N] (moving at `c_v` [m/s]) and its upward part [N];
/// pushes onto `out` the opposite accelerations [m/s²] on the touching water
/// (`f_c`: the force the contact terms put on the water [N]).
pub(super) fn body_load(
    agents: &Agents,
    i: usize,
    c_v: Vec3,
    f_c: DVec3,
    touches: &[Touch],
    w: &WaterSide,
    model: &AgentModel,
    out: &mut Vec<(u32, Vec3)>,
) -> (DVec3, f64) {
    let mut f_b = DVec3::ZERO;
    let lap_c = 45.0 / (std::f32::consts::PI * w.h.powi(6));
    for t in touches {
        let j = t.j as usize;
        let q = t.q.max(0.0);
        let k = agents.mass[i] as f32 * model.body.paper_coefficient as f32 * (w.mass / w.rho[j]) * lap_c * (w.h - q);
        let f = (w.vel[j] - c_v) * k;
        f_b += f.as_dvec3();
        out.push((t.j, -f / w.mass));
    }
    let total = f_b - f_c;
    (total, total.z.max(0.0))
}

/// DFSPH contact impulse `jimp` [N s] of body `i`'s wall share over `dt` [s]:
/// in the paper's model the body feels it.
pub(super) fn settle_contact(i: usize, jimp: DVec3, dt: f32, loads: &mut Loads) {
    loads.force[i] -= jimp / dt as f64;
    loads.lift[i] = loads.force[i].z.max(0.0);
}
