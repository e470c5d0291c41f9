//! Structure-of-arrays state of the water particles.

use crate::grid::permute_in_place;
use glam::Vec3;
use serde::{Deserialize, Serialize};

/// The water particles. Arrays are kept in cell order (re-sorted every step);
/// `id` is each particle's stable identity.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct WaterParticles {
    /// Positions [m].
    pub pos: Vec<Vec3>,
    /// Velocities [m/s].
    pub vel: Vec<Vec3>,
    /// Accelerations of the last force evaluation [m/s²].
    pub acc: Vec<Vec3>,
    /// Densities [kg/m³].
    pub rho: Vec<f32>,
    /// Pressures [Pa].
    pub p: Vec<f32>,
    /// Stable ids, unique over the run (emitted particles get new ones).
    pub id: Vec<u32>,
    /// DFSPH: the constant-density solver's pressure variable κ = p ρ0 / ρ² of
    /// the last step [m²/s²], its warm start (0 for the other solvers).
    pub kappa: Vec<f32>,
    /// DFSPH: the divergence-free solver's κ of the last step [m²/s²].
    pub kappa_v: Vec<f32>,
    /// 0 for free water, `1 + k` for a particle of inlet `k`'s buffer (moved at
    /// the imposed velocity).
    pub kind: Vec<u8>,
}

/// Scratch buffers for reordering.
#[derive(Debug, Default)]
pub struct Scratch {
    v3: Vec<Vec3>,
    f: Vec<f32>,
    u: Vec<u32>,
    b: Vec<u8>,
}

impl WaterParticles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Append one particle at rest density (pressure 0).
    pub fn push(&mut self, x: Vec3, v: Vec3, id: u32, rho0: f32) {
        self.pos.push(x);
        self.vel.push(v);
        self.acc.push(Vec3::ZERO);
        self.rho.push(rho0);
        self.p.push(0.0);
        self.id.push(id);
        self.kappa.push(0.0);
        self.kappa_v.push(0.0);
        self.kind.push(0);
    }

    /// Reorder every array by `perm` (`new[k] = old[perm[k]]`).
    pub fn reorder(&mut self, perm: &[u32], s: &mut Scratch) {
        permute_in_place(perm, &mut self.pos, &mut s.v3);
        permute_in_place(perm, &mut self.vel, &mut s.v3);
        permute_in_place(perm, &mut self.acc, &mut s.v3);
        permute_in_place(perm, &mut self.rho, &mut s.f);
        permute_in_place(perm, &mut self.p, &mut s.f);
        permute_in_place(perm, &mut self.id, &mut s.u);
        permute_in_place(perm, &mut self.kappa, &mut s.f);
        permute_in_place(perm, &mut self.kappa_v, &mut s.f);
        permute_in_place(perm, &mut self.kind, &mut s.b);
    }

    /// Remove the particles whose flag is set, keeping the order of the rest.
    pub fn remove_flagged(&mut self, remove: &[bool]) {
        fn keep<T: Copy>(v: &mut Vec<T>, remove: &[bool]) {
            let mut k = 0;
            v.retain(|_| {
                let r = remove[k];
                k += 1;
                !r
            });
        }
        keep(&mut self.pos, remove);
        keep(&mut self.vel, remove);
        keep(&mut self.acc, remove);
        keep(&mut self.rho, remove);
        keep(&mut self.p, remove);
        keep(&mut self.id, remove);
        keep(&mut self.kappa, remove);
        keep(&mut self.kappa_v, remove);
        keep(&mut self.kind, remove);
    }

    /// Total momentum Σ m v [kg·m/s], summed in f64.
    pub fn momentum(&self, mass: f32) -> [f64; 3] {
        let mut s = [0.0f64; 3];
        for v in &self.vel {
            s[0] += v.x as f64;
            s[1] += v.y as f64;
            s[2] += v.z as f64;
        }
        s.map(|x| x * mass as f64)
    }
}
