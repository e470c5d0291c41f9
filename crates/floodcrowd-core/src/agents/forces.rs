//! Crowd pressure and traction between agents and from walls, and the
//! position correction that keeps bodies apart (SPEC §S4, Helbing et al. 2000).

use super::index::AgentIndex;
use super::model::AgentModel;
use super::state::{AgentState, Agents};
use super::walls::Walls;
use crate::nav::closest_on_segment;
use glam::{DVec2, DVec3};
use rayon::prelude::*;

/// Crowd pressure and traction between agents and from walls (Helbing, Farkas &
/// Vicsek 2000, with the anisotropy of Helbing & Johansson 2009), per active agent [N]:
/// `f_ij = [A e^{−g/B} w(φ) + k max(0, −g)] n + κ max(0, −g) (Δv·t) t`, where
/// `g = d_ij − (R_i + R_j)` is the gap between bodies; walls likewise with `g = d − R_i`.
/// The compression (`k`) and sliding friction (`κ`, the "traction" that carries an
/// agent along with the bodies it touches) terms are equal and opposite. The
/// friction coefficient `κ max(0, −g)` is capped at `m_red / (2 dt)` (reduced mass
/// of the pair, wall: the agent's mass) so that an explicit step of `dt` [s] can only
/// damp the sliding velocity, never reverse it (Helbing's κ is stiff at dt = 0.01 s).
/// Only active agents are bodies in the crowd: people who reached safety step
/// aside (they would otherwise pile up at a safe zone's edge and block it).
pub fn crowd_forces(agents: &Agents, index: &AgentIndex, walls: &Walls, model: &AgentModel, dirs: &[DVec2], dt: f64, out: &mut Vec<DVec3>) {
    let n = agents.len();
    out.clear();
    out.resize(n, DVec3::ZERO);
    let r_max = agents.radius.iter().cloned().fold(0.0, f64::max);
    // the collision-free speed model keeps people apart by their speed and
    // direction (`csm`): of the forces only the bodies' contacts act
    let (a_s, b_s, k_b, kappa, lam) = (
        if model.is_csm() { 0.0 } else { model.social.repulsion_strength },
        model.social.repulsion_range,
        model.social.body_stiffness,
        model.social.body_friction,
        model.social.anisotropy,
    );
    let cutoff = model.social.interaction_cutoff;
    // (touching bodies only: those within two radii, and a centimetre for the
    // index's single-precision distances)
    let reach = if a_s == 0.0 { 2.0 * r_max + 0.01 } else { 2.0 * r_max + cutoff };
    out.par_iter_mut().enumerate().for_each(|(i, f)| {
        if !agents.state[i].is_active() {
            return;
        }
        let xi = agents.pos[i].truncate();
        let vi = agents.vel[i].truncate();
        let ri = agents.radius[i];
        let e = dirs[i];
        let mut acc = DVec2::ZERO;
        index.near_agent(i, xi, reach, |j, _| {
            let dvec = -agents.offset(xi, j); // x_i − x_j (the nearest image in a periodic crowd)
            let d = dvec.length();
            let gap = d - (ri + agents.radius[j]);
            if gap > cutoff || d <= 1e-12 {
                return;
            }
            let overlap = (-gap).max(0.0);
            if a_s == 0.0 && overlap == 0.0 {
                return; // the csm: only touching bodies push
            }
            let nrm = dvec / d;
            let cos_phi = -nrm.dot(e);
            let w = if e == DVec2::ZERO { 1.0 } else { lam + (1.0 - lam) * 0.5 * (1.0 + cos_phi) };
            acc += nrm * (a_s * (-gap / b_s).exp() * w + k_b * overlap);
            if overlap > 0.0 {
                let t = nrm.perp();
                let dv = (agents.vel[j].truncate() - vi).dot(t);
                let (mi, mj) = (agents.mass[i], agents.mass[j]);
                let c = (kappa * overlap).min(0.5 * mi * mj / (mi + mj) / dt);
                acc += t * (c * dv);
            }
        });
        walls.near(xi, |a, b| {
            let c = closest_on_segment(a, b, xi);
            let dvec = xi - c;
            let d = dvec.length();
            let gap = d - ri;
            if gap > cutoff || d <= 1e-12 {
                return;
            }
            let overlap = (-gap).max(0.0);
            if a_s == 0.0 && overlap == 0.0 {
                return;
            }
            let nrm = dvec / d;
            acc += nrm * (a_s * (-gap / b_s).exp() + k_b * overlap);
            if overlap > 0.0 {
                let t = nrm.perp();
                let c = (kappa * overlap).min(0.5 * agents.mass[i] / dt);
                acc -= t * (c * vi.dot(t));
            }
        });
        *f = DVec3::new(acc.x, acc.y, 0.0);
    });
}

/// Keep bodies from interpenetrating beyond `max_overlap · R` (SPEC §S8: "no
/// agent–agent collisions"): every pair overlapping more than that is pushed
/// apart along the line of centres, each by half the excess (equal and opposite
/// displacements, velocities untouched), in `passes` Jacobi passes. Returns the
/// largest overlap found before correcting, as a fraction of the smaller radius.
///
/// `with_safe`: whether the safe agents are bodies too (separated among
/// themselves): on the SPH scenes they stand in the open, in the water; on a
/// shallow-water flood (one-way) a person who reached a shelter is inside it,
/// counted by its capacity, no longer a body on the street.
pub fn separate_bodies(agents: &mut Agents, max_overlap: f64, passes: usize, with_safe: bool) -> f64 {
    let r_max = agents.radius.iter().cloned().fold(0.0, f64::max);
    let reach = 2.0 * r_max * 1.01;
    let mut worst: f64 = 0.0;
    for pass in 0..passes {
        // bodies: the active agents, and the safe ones among themselves (they stand
        // aside from the active ones, but two bodies in water must not merge: the
        // water between them is squeezed. Measured: with the largest-wall-share
        // density of `coupling::add_density` alone, level_drop still blew up at
        // t = 12.2 s with safe agents overlapping in the flow)
        let index = AgentIndex::bare(agents, reach, |s| s.is_active() || (with_safe && s == AgentState::Safe));
        if index.active.len() < 2 {
            return 0.0;
        }
        let (pos, radius, state) = (&agents.pos, &agents.radius, &agents.state);
        let crowd = &*agents;
        let moves: Vec<(DVec2, f64)> = index
            .active
            .par_iter()
            .map(|&i| {
                let xi = pos[i].truncate();
                let (mut m, mut w) = (DVec2::ZERO, 0.0f64);
                index.near(xi, reach, i, |j, _| {
                    if (state[i] == AgentState::Safe) != (state[j] == AgentState::Safe) {
                        return;
                    }
                    let dvec = -crowd.offset(xi, j);
                    let d = dvec.length();
                    let rmin = radius[i].min(radius[j]);
                    let ov = radius[i] + radius[j] - d;
                    w = w.max(ov / rmin);
                    let excess = ov - max_overlap * rmin;
                    if excess > 0.0 {
                        let nrm = if d > 1e-12 { dvec / d } else { DVec2::new(if i < j { -1.0 } else { 1.0 }, 0.0) };
                        m += nrm * (0.5 * excess);
                    }
                });
                (m, w)
            })
            .collect();
        if pass == 0 {
            worst = moves.iter().map(|m| m.1).fold(0.0, f64::max);
        }
        let mut any = false;
        for (k, &i) in index.active.iter().enumerate() {
            let m = moves[k].0;
            if m != DVec2::ZERO {
                agents.pos[i].x += m.x;
                agents.pos[i].y += m.y;
                any = true;
            }
        }
        if !any {
            break;
        }
    }
    worst
}

/// Keep bodies out of the walls (issue 30: "no body through a wall"): an
/// active agent closer to a wall than `(1 − max_overlap) R` is put back at
/// that distance along the wall's normal (twice, for a corner of two walls),
/// velocity untouched. The overlap correction between bodies ([`separate_bodies`])
/// does not see the walls and pushed a person pressed against a corner 5 cm
/// into it (RiMEA test 6). Returns how many agents were moved.
pub fn keep_off_walls(agents: &mut Agents, walls: &Walls, max_overlap: f64) -> usize {
    if walls.is_empty() {
        return 0;
    }
    let moved: Vec<(usize, DVec2)> = (0..agents.len())
        .into_par_iter()
        .filter_map(|i| {
            if !agents.state[i].is_active() {
                return None;
            }
            let keep = (1.0 - max_overlap) * agents.radius[i];
            let x0 = agents.pos[i].truncate();
            let mut x = x0;
            for _ in 0..2 {
                let before = x;
                walls.near(x, |a, b| {
                    let c = closest_on_segment(a, b, x);
                    let d = (x - c).length();
                    if d < keep && d > 1e-9 {
                        x = c + (x - c) / d * keep;
                    }
                });
                if x == before {
                    break; // clear of every wall near: no second pass
                }
            }
            (x != x0).then_some((i, x))
        })
        .collect();
    for &(i, x) in &moved {
        agents.pos[i].x = x.x;
        agents.pos[i].y = x.y;
    }
    moved.len()
}
