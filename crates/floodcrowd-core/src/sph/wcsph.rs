//! The stages of one WCSPH step after the paper (§P3.2, eq. 2–10) and SPEC §S3.
//! `sim::World::step` calls them in order and times each:
//! [`Neighbors::build`] → [`density`] → [`pressure`] → [`forces`] →
//! [`choose_dt`] → [`integrate`] → [`resolve_solids`].
//!
//! Per-particle work is split into fixed chunks of [`CHUNK`] particles that
//! rayon processes in parallel; each particle's sums run in a fixed order, so
//! results do not depend on the thread count.

use crate::geom::Solids;
use crate::grid::{CellGrid, Rows};
use crate::sph::boundary::Boundary;
use crate::sph::eos::{EquationOfState, IdealGas, Tait};
use crate::sph::kernel::{Kernel, Poly6, Spiky, Viscosity};
use crate::sph::params::{EosKind, SolverKind, TimeStepMode, WaterParams};
use glam::Vec3;
use rayon::prelude::*;

/// Particles per parallel work item.
pub const CHUNK: usize = 256;

/// Neighbour lists of one chunk in compressed rows: the fluid neighbours of its
/// particle `k` are `fluid[fluid_off[k]..fluid_off[k + 1]]` (itself included).
#[derive(Debug, Default, Clone)]
pub struct NeighborChunk {
    fluid: Vec<u32>,
    fluid_off: Vec<u32>,
    bnd: Vec<u32>,
    bnd_off: Vec<u32>,
}

impl NeighborChunk {
    #[inline]
    fn fluid_of(&self, k: usize) -> &[u32] {
        &self.fluid[self.fluid_off[k] as usize..self.fluid_off[k + 1] as usize]
    }
    #[inline]
    fn bnd_of(&self, k: usize) -> &[u32] {
        &self.bnd[self.bnd_off[k] as usize..self.bnd_off[k + 1] as usize]
    }
}

/// Fluid–fluid and fluid–boundary neighbour lists (pairs closer than `h`).
#[derive(Debug, Default)]
pub struct Neighbors {
    chunks: Vec<NeighborChunk>,
    rows_f: Vec<Rows>,
    rows_b: Vec<Rows>,
}

impl Neighbors {
    /// Find all neighbours of the (cell-sorted) particles `pos` indexed by `grid`.
    pub fn build(&mut self, grid: &CellGrid, pos: &[Vec3], bnd: &Boundary, h: f32) {
        grid.rows_for_cells(grid, &mut self.rows_f);
        grid.rows_for_cells(&bnd.grid, &mut self.rows_b);
        let n = pos.len();
        self.chunks.resize_with(n.div_ceil(CHUNK), Default::default);
        let h2 = h * h;
        let (rows_f, rows_b, bpos) = (&self.rows_f, &self.rows_b, &bnd.pos);
        self.chunks.par_iter_mut().enumerate().for_each(|(c, ch)| {
            ch.fluid.clear();
            ch.bnd.clear();
            ch.fluid_off.clear();
            ch.bnd_off.clear();
            ch.fluid_off.push(0);
            ch.bnd_off.push(0);
            for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                let xi = pos[i];
                let cell = grid.particle_cell(i);
                for &(a, b) in &rows_f[cell] {
                    for j in a..b {
                        if (pos[j as usize] - xi).length_squared() < h2 {
                            ch.fluid.push(j);
                        }
                    }
                }
                for &(a, b) in &rows_b[cell] {
                    for j in a..b {
                        if (bpos[j as usize] - xi).length_squared() < h2 {
                            ch.bnd.push(j);
                        }
                    }
                }
                ch.fluid_off.push(ch.fluid.len() as u32);
                ch.bnd_off.push(ch.bnd.len() as u32);
            }
        });
    }

    /// Visit the fluid and boundary neighbour lists of every particle, in parallel.
    pub fn for_each(&self, f: impl Fn(usize, &[u32], &[u32]) + Sync) {
        self.chunks.par_iter().enumerate().for_each(|(c, ch)| {
            for k in 0..ch.fluid_off.len() - 1 {
                f(c * CHUNK + k, ch.fluid_of(k), ch.bnd_of(k));
            }
        });
    }

    /// Mean number of fluid neighbours per particle (self included).
    pub fn mean_fluid_neighbors(&self) -> f32 {
        let (s, n) = self.chunks.iter().fold((0usize, 0usize), |(s, n), c| (s + c.fluid.len(), n + c.fluid_off.len() - 1));
        if n == 0 { 0.0 } else { s as f32 / n as f32 }
    }

    /// Fill `out[i]` for each particle from its neighbour lists, in parallel chunks.
    fn map_into<T: Send>(&self, out: &mut [T], f: impl Fn(usize, &[u32], &[u32]) -> T + Sync) {
        out.par_chunks_mut(CHUNK).zip(self.chunks.par_iter()).enumerate().for_each(|(c, (o, ch))| {
            for (k, slot) in o.iter_mut().enumerate() {
                *slot = f(c * CHUNK + k, ch.fluid_of(k), ch.bnd_of(k));
            }
        });
    }
}

/// Density, eq. (4)–(5) with Akinci boundary terms:
/// `ρ_i = m Σ_j W_poly6(x_i − x_j) + Σ_b Ψ_b W_poly6(x_i − x_b)`.
pub fn density(nb: &Neighbors, pos: &[Vec3], bnd: &Boundary, mass: f32, h: f32, rho: &mut [f32]) {
    let w = Poly6::new(h);
    nb.map_into(rho, |i, fl, bl| {
        let xi = pos[i];
        let mut s = 0.0f32;
        for &j in fl {
            s += w.w_r2((xi - pos[j as usize]).length_squared());
        }
        let mut sb = 0.0f32;
        for &b in bl {
            sb += bnd.psi[b as usize] * w.w_r2((xi - bnd.pos[b as usize]).length_squared());
        }
        mass * s + sb
    });
}

/// Pressure from the equation of state (eq. 6, or Tait), clamped at 0 when asked.
pub fn pressure(params: &WaterParams, rho: &[f32], p: &mut [f32]) {
    fn apply<E: EquationOfState>(e: E, clamp: bool, rho: &[f32], p: &mut [f32]) {
        p.par_iter_mut().zip(rho.par_iter()).for_each(|(p, &r)| {
            let v = e.pressure(r);
            *p = if clamp { v.max(0.0) } else { v };
        });
    }
    let clamp = params.clamp_negative_pressure;
    match params.eos {
        EosKind::IdealGas => apply(IdealGas { k: params.stiffness, rho0: params.rest_density }, clamp, rho, p),
        EosKind::Tait => apply(Tait::new(params.rest_density, params.sound_speed), clamp, rho, p),
    }
}

/// Accelerations `a_i = (f_i^p + f_i^v) / ρ_i + g`:
/// - pressure, eq. (7)–(8), Müller's symmetric form with the spiky kernel:
///   `f_i^p = −Σ_j m (p_i + p_j) / (2 ρ_j) ∇W_spiky`, and from boundary samples
///   (Akinci, pressure mirrored) `−Σ_b Ψ_b p_i / ρ_i ∇W_spiky`;
/// - viscosity, eq. (9)–(10): `f_i^v = μ Σ_j m (v_j − v_i) / ρ_j ∇²W_visc`, and
///   wall friction `μ_b Σ_b Ψ_b (0 − v_i) / ρ0 ∇²W_visc`.
///
/// Every fluid pair term is antisymmetric, so fluid–fluid forces conserve momentum.
#[allow(clippy::too_many_arguments)]
pub fn forces(
    nb: &Neighbors,
    params: &WaterParams,
    pos: &[Vec3],
    vel: &[Vec3],
    rho: &[f32],
    p: &[f32],
    bnd: &Boundary,
    acc: &mut [Vec3],
) {
    let h = params.h();
    let spiky = Spiky::new(h);
    let visc = Viscosity::new(h);
    let m = params.particle_mass();
    let mu = params.mu();
    let mu_b = params.boundary_viscosity;
    let rho0 = params.rest_density;
    let g = params.gravity;
    let standard = params.solver == SolverKind::Wcsph;
    nb.map_into(acc, |i, fl, bl| {
        let (xi, vi, pi, rhoi) = (pos[i], vel[i], p[i], rho[i]);
        let inv_rhoi = 1.0 / rhoi;
        let mut fp = Vec3::ZERO;
        let mut fv = Vec3::ZERO;
        for &j in fl {
            let j = j as usize;
            let d = xi - pos[j];
            let r2 = d.length_squared();
            if r2 <= 1e-24 {
                continue;
            }
            let r = r2.sqrt();
            let inv_rhoj = 1.0 / rho[j];
            // ∇W_spiky(d) = d/r · dW/dr
            let coef = if standard {
                m * (pi * inv_rhoi * inv_rhoi + p[j] * inv_rhoj * inv_rhoj) * rhoi
            } else {
                m * (pi + p[j]) * 0.5 * inv_rhoj
            };
            fp -= spiky.grad(d, r) * coef;
            fv += (vel[j] - vi) * (m * inv_rhoj * visc.laplacian(r));
        }
        let mut fb = Vec3::ZERO;
        let mut fbv = Vec3::ZERO;
        for &b in bl {
            let b = b as usize;
            let d = xi - bnd.pos[b];
            let r2 = d.length_squared();
            if r2 <= 1e-24 {
                continue;
            }
            let r = r2.sqrt();
            let psi = bnd.psi[b];
            fb -= spiky.grad(d, r) * (psi * pi * inv_rhoi);
            fbv -= vi * (psi / rho0 * visc.laplacian(r));
        }
        (fp + fb + fv * mu + fbv * mu_b) * inv_rhoi + g
    });
}

/// The next time step [s] and the largest speed [m/s] (SPEC §S3):
/// `dt = min(λ h / (c + max|v|), 0.25 √(h / max|a|), max_dt)`, or the fixed step.
pub fn choose_dt(params: &WaterParams, vel: &[Vec3], acc: &[Vec3]) -> (f32, f32) {
    let vmax2 = vel.par_iter().map(|v| v.length_squared()).reduce(|| 0.0, f32::max);
    let vmax = vmax2.sqrt();
    match params.time_step {
        TimeStepMode::Fixed { dt } => (dt, vmax),
        TimeStepMode::Adaptive { cfl, max_dt, .. } => {
            let h = params.h();
            let amax = acc.par_iter().map(|a| a.length_squared()).reduce(|| 0.0, f32::max).sqrt();
            let mut dt = cfl * h / (params.sound_speed() + vmax);
            if amax > 0.0 {
                dt = dt.min(0.25 * (h / amax).sqrt());
            }
            (dt.min(max_dt), vmax)
        }
    }
}

/// Symplectic Euler: `v += a dt`, then `x += v dt`.
pub fn integrate(pos: &mut [Vec3], vel: &mut [Vec3], acc: &[Vec3], dt: f32) {
    pos.par_iter_mut().zip(vel.par_iter_mut()).zip(acc.par_iter()).for_each(|((x, v), a)| {
        *v += *a * dt;
        *x += *v * dt;
    });
}

/// Move every particle that ended inside a solid back onto its surface (a hair
/// outside) and cancel the velocity into it. `eps` is how far outside [m]: half a
/// spacing puts it where the boundary samples hold it anyway. Returns the deepest penetration
/// found `(index, depth [m])`, lowest index first on ties.
pub fn resolve_solids(solids: &Solids, pos: &mut [Vec3], vel: &mut [Vec3], eps: f32) -> Option<(usize, f32)> {
    pos.par_iter_mut()
        .zip(vel.par_iter_mut())
        .enumerate()
        .filter_map(|(i, (x, v))| {
            let mut first_depth = None;
            // corners: a push out of one solid can land in another; three passes suffice
            for _ in 0..3 {
                let Some(c) = solids.contact(*x) else { break };
                first_depth.get_or_insert(c.depth);
                *x = c.surface + c.normal * eps;
                let vn = v.dot(c.normal);
                if vn < 0.0 {
                    *v -= c.normal * vn;
                }
            }
            first_depth.map(|d| (i, d))
        })
        .reduce_with(|a, b| if b.1 > a.1 || (b.1 == a.1 && b.0 < a.0) { b } else { a })
}
