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
    /// Particles in this chunk.
    #[inline]
    pub fn len(&self) -> usize {
        self.fluid_off.len().saturating_sub(1)
    }
    /// True when the chunk holds no particle.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Offset of particle `k`'s fluid neighbours in the chunk's flat list.
    #[inline]
    pub fn fluid_start(&self, k: usize) -> usize {
        self.fluid_off[k] as usize
    }
    /// Length of the chunk's flat fluid-neighbour list.
    #[inline]
    pub fn fluid_pairs(&self) -> usize {
        self.fluid.len()
    }
    /// Fluid neighbours of the chunk's particle `k` (itself included), sorted indices.
    #[inline]
    pub fn fluid_of(&self, k: usize) -> &[u32] {
        &self.fluid[self.fluid_off[k] as usize..self.fluid_off[k + 1] as usize]
    }
    /// Boundary-sample neighbours of the chunk's particle `k`.
    #[inline]
    pub fn bnd_of(&self, k: usize) -> &[u32] {
        &self.bnd[self.bnd_off[k] as usize..self.bnd_off[k + 1] as usize]
    }
}

/// The candidate points of one cell's 27-cell neighbourhood, as flat arrays.
#[derive(Debug, Default)]
struct CandidateSet {
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
    idx: Vec<u32>,
}

impl CandidateSet {
    fn gather(&mut self, rows: &Rows, pos: &[Vec3]) {
        self.x.clear();
        self.y.clear();
        self.z.clear();
        self.idx.clear();
        for &(a, b) in rows {
            for j in a..b {
                let p = pos[j as usize];
                self.x.push(p.x);
                self.y.push(p.y);
                self.z.push(p.z);
                self.idx.push(j);
            }
        }
    }

    /// Append to `out` the candidates strictly closer than `sqrt(h2)` to `q`, in order.
    /// Two passes: a branch-free distance test the compiler vectorises, then a
    /// compaction of the hits.
    #[inline]
    fn select_within(&self, q: Vec3, h2: f32, hits: &mut Vec<u8>, out: &mut Vec<u32>) {
        let n = self.idx.len();
        hits.clear();
        hits.extend(self.x.iter().zip(&self.y).zip(&self.z).map(|((&x, &y), &z)| {
            let (dx, dy, dz) = (x - q.x, y - q.y, z - q.z);
            (dx * dx + dy * dy + dz * dz < h2) as u8
        }));
        out.reserve(n);
        let base = out.len();
        let mut m = 0usize;
        // SAFETY: `reserve(n)` leaves room for `n` more elements; `m <= k < n` at
        // every write, and `hits` and `idx` both have length `n`. Every slot below
        // `base + m` has been written when the length is set.
        unsafe {
            let dst = out.as_mut_ptr().add(base);
            for k in 0..n {
                *dst.add(m) = *self.idx.get_unchecked(k);
                m += *hits.get_unchecked(k) as usize;
            }
            out.set_len(base + m);
        }
    }
}

#[derive(Debug, Default)]
struct Candidates {
    fluid: CandidateSet,
    bnd: CandidateSet,
    hits: Vec<u8>,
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
        self.chunks.par_iter_mut().enumerate().for_each_init(Candidates::default, |cand, (c, ch)| {
            ch.fluid.clear();
            ch.bnd.clear();
            ch.fluid_off.clear();
            ch.bnd_off.clear();
            ch.fluid_off.push(0);
            ch.bnd_off.push(0);
            // Consecutive particles share a cell: gather that cell's candidates once
            // into flat coordinate arrays, then test each particle against them.
            let mut cached = usize::MAX;
            for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                let cell = grid.particle_cell(i);
                if cell != cached {
                    cand.fluid.gather(&rows_f[cell], pos);
                    cand.bnd.gather(&rows_b[cell], bpos);
                    cached = cell;
                }
                let xi = pos[i];
                cand.fluid.select_within(xi, h2, &mut cand.hits, &mut ch.fluid);
                cand.bnd.select_within(xi, h2, &mut cand.hits, &mut ch.bnd);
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

    /// The neighbour lists in their parallel chunks of [`CHUNK`] particles: chunk
    /// `c` holds particles `c · CHUNK ..`, and `fluid_of(k)` / `bnd_of(k)` of its
    /// particle `k` are the fluid (self included) and boundary neighbours.
    pub fn chunks(&self) -> &[NeighborChunk] {
        &self.chunks
    }

    /// Particles with fewer than `k` fluid neighbours (self excluded).
    pub fn count_below(&self, k: usize) -> usize {
        self.chunks.par_iter().map(|c| (0..c.len()).filter(|&i| c.fluid_of(i).len() < k + 1).count()).sum()
    }

    /// Fluid neighbours of (sorted) particle `i`, itself excluded.
    #[inline]
    pub fn fluid_count(&self, i: usize) -> usize {
        self.chunks.get(i / CHUNK).map_or(0, |c| if i % CHUNK < c.len() { c.fluid_of(i % CHUNK).len() - 1 } else { 0 })
    }

    /// Mean number of fluid neighbours per particle (self included).
    pub fn mean_fluid_neighbors(&self) -> f32 {
        let (s, n) = self.chunks.iter().fold((0usize, 0usize), |(s, n), c| (s + c.fluid.len(), n + c.fluid_off.len() - 1));
        if n == 0 {
            0.0
        } else {
            s as f32 / n as f32
        }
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
pub fn forces(nb: &Neighbors, params: &WaterParams, pos: &[Vec3], vel: &[Vec3], rho: &[f32], p: &[f32], bnd: &Boundary, acc: &mut [Vec3]) {
    let h = params.h();
    let m = params.particle_mass();
    let mu = params.mu();
    let mu_b = params.boundary_viscosity;
    let rho0 = params.rest_density;
    let g = params.gravity;
    let standard = params.solver == SolverKind::Wcsph;
    // constants of ∇W_spiky = grad_c (h − r)² d / r and ∇²W_visc = lap_c (h − r)
    let grad_c = -45.0 / (std::f32::consts::PI * h.powi(6));
    let lap_c = 45.0 / (std::f32::consts::PI * h.powi(6));
    let ps = params.pressure_force_scale();
    debug_assert_eq!(Spiky::new(h).dw_dr(0.5 * h), grad_c * 0.25 * h * h);
    debug_assert_eq!(Viscosity::new(h).laplacian(0.5 * h), lap_c * 0.5 * h);
    // per-particle factors, so the pair loop does no division
    let inv_rho: Vec<f32> = rho.par_iter().map(|&r| 1.0 / r).collect();
    // pressure term of j: p_j (paper) or p_j / ρ_j² (standard)
    let pq: Vec<f32> = p.par_iter().zip(inv_rho.par_iter()).map(|(&p, &ir)| if standard { p * ir * ir } else { p }).collect();
    nb.map_into(acc, |i, fl, bl| {
        let (xi, vi, pi) = (pos[i], vel[i], p[i]);
        let inv_rhoi = inv_rho[i];
        let pqi = pq[i];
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
            let t = h - r;
            let gs = grad_c * t * t / r;
            // paper: m (p_i + p_j) / (2 ρ_j); standard: m (p_i/ρ_i² + p_j/ρ_j²) ρ_i
            let coef = if standard { (pqi + pq[j]) * (1.0 / inv_rhoi) } else { 0.5 * (pi + pq[j]) * inv_rho[j] };
            fp -= d * (gs * coef);
            fv += (vel[j] - vi) * (inv_rho[j] * lap_c * t);
        }
        let mut sb = Vec3::ZERO;
        let mut sbv = 0.0f32;
        for &b in bl {
            let b = b as usize;
            let d = xi - bnd.pos[b];
            let r2 = d.length_squared();
            if r2 <= 1e-24 {
                continue;
            }
            let r = r2.sqrt();
            let t = h - r;
            let psi = bnd.psi[b];
            sb += d * (psi * grad_c * t * t / r);
            sbv += psi * lap_c * t;
        }
        // boundary: −Σ_b Ψ_b p_i/ρ_i ∇W (pressure mirrored), friction μ_b Σ_b Ψ_b (0 − v_i)/ρ0 ∇²W
        let fb = -sb * (pi * inv_rhoi);
        let fbv = -vi * (sbv / rho0);
        ((fp * ps + fv * mu) * m + fb * ps + fbv * mu_b) * inv_rhoi + g
    });
}

/// The next time step [s] and the largest speed [m/s] (SPEC §S3):
/// `dt = min(λ h / (c + max|v|), 0.25 √(h / max|a|), max_dt)`, or the fixed
/// step; for DFSPH `dt = min(λ h / max|v|, FORCE_DT √(h / max|a|), max_dt)`
/// ([`crate::sph::dfsph::Dfsph::cfl_dt`], [`crate::sph::dfsph::Dfsph::FORCE_DT`]):
/// the flow speed limits it, not a sound speed.
pub fn choose_dt(params: &WaterParams, vel: &[Vec3], acc: &[Vec3]) -> (f32, f32) {
    use crate::sph::dfsph::Dfsph;
    let vmax2 = vel.par_iter().map(|v| v.length_squared()).reduce(|| 0.0, f32::max);
    let vmax = vmax2.sqrt();
    match params.time_step_mode() {
        TimeStepMode::Fixed { dt } => (dt, vmax),
        TimeStepMode::Adaptive { cfl, max_dt, .. } => {
            let h = params.h();
            let amax = acc.par_iter().map(|a| a.length_squared()).reduce(|| 0.0, f32::max).sqrt();
            let (mut dt, force) = if params.solver == SolverKind::Dfsph {
                (Dfsph::cfl_dt(params, vmax), Dfsph::FORCE_DT)
            } else {
                (cfl * h / (params.sound_speed() + vmax), 0.25)
            };
            if amax > 0.0 {
                dt = dt.min(force * (h / amax).sqrt());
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{naive_neighbors, permute};
    use rand::{RngExt, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;

    #[test]
    fn neighbour_lists_equal_the_naive_search() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
        let h = 0.05f32;
        let raw: Vec<Vec3> =
            (0..3000).map(|_| Vec3::new(rng.random_range(0.0..0.5), rng.random_range(0.0..0.3), rng.random_range(0.0..0.2))).collect();
        let bsamples: Vec<Vec3> = (0..1500).map(|_| Vec3::new(rng.random_range(0.0..0.5), rng.random_range(0.0..0.3), 0.0)).collect();
        let bnd = Boundary::from_samples(bsamples, h, 1000.0);
        let mut grid = CellGrid::new(h);
        grid.build(&raw);
        let mut pos = Vec::new();
        permute(grid.permutation(), &raw, &mut pos);
        let mut nb = Neighbors::default();
        nb.build(&grid, &pos, &bnd, h);
        let seen = std::sync::atomic::AtomicUsize::new(0);
        nb.for_each(|i, fl, bl| {
            let mut f: Vec<usize> = fl.iter().map(|&j| j as usize).collect();
            f.sort_unstable();
            assert_eq!(f, naive_neighbors(&pos, pos[i], h), "fluid neighbours of {i}");
            let mut b: Vec<usize> = bl.iter().map(|&j| j as usize).collect();
            b.sort_unstable();
            assert_eq!(b, naive_neighbors(&bnd.pos, pos[i], h), "boundary neighbours of {i}");
            seen.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        });
        assert_eq!(seen.into_inner(), pos.len());
    }
}

#[cfg(test)]
mod force_tests {
    use super::*;
    use crate::grid::permute;
    use crate::sph::kernel::{Kernel, Spiky, Viscosity};
    use rand::{RngExt, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;

    /// The accelerations of `forces` equal a direct O(n²) evaluation of SPEC eq. 7–10
    /// with the Akinci boundary terms, for both pressure forms (the `wcsph` pressure
    /// terms scaled by `pressure_force_scale`).
    #[test]
    fn forces_equal_a_direct_evaluation() {
        for solver in ["paper", "wcsph"] {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
            let mut params: WaterParams = serde_json::from_value(serde_json::json!({
                "spacing": 0.02, "solver": solver, "boundary_viscosity": 0.3}))
            .unwrap();
            params.viscosity = Some(0.7);
            let h = params.h();
            let raw: Vec<Vec3> =
                (0..800).map(|_| Vec3::new(rng.random_range(0.0..0.2), rng.random_range(0.0..0.2), rng.random_range(0.0..0.1))).collect();
            let bnd = Boundary::from_samples(
                (0..400).map(|_| Vec3::new(rng.random_range(0.0..0.2), rng.random_range(0.0..0.2), 0.0)).collect(),
                h,
                1000.0,
            );
            let mut grid = CellGrid::new(h);
            grid.build(&raw);
            let mut pos = Vec::new();
            permute(grid.permutation(), &raw, &mut pos);
            let n = pos.len();
            let vel: Vec<Vec3> =
                (0..n).map(|_| Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0))).collect();
            let rho: Vec<f32> = (0..n).map(|_| rng.random_range(900.0..1100.0)).collect();
            let p: Vec<f32> = (0..n).map(|_| rng.random_range(0.0..5000.0)).collect();
            let mut nb = Neighbors::default();
            nb.build(&grid, &pos, &bnd, h);
            let mut acc = vec![Vec3::ZERO; n];
            forces(&nb, &params, &pos, &vel, &rho, &p, &bnd, &mut acc);
            let (spiky, visc, m, mu) = (Spiky::new(h), Viscosity::new(h), params.particle_mass(), params.mu());
            for i in 0..n {
                let (mut f, mut fpr) = (Vec3::ZERO, Vec3::ZERO);
                for j in 0..n {
                    let d = pos[i] - pos[j];
                    let r = d.length();
                    if j == i || r >= h {
                        continue;
                    }
                    let coef = if solver == "paper" {
                        m * (p[i] + p[j]) / (2.0 * rho[j])
                    } else {
                        m * rho[i] * (p[i] / (rho[i] * rho[i]) + p[j] / (rho[j] * rho[j]))
                    };
                    fpr -= spiky.grad(d, r) * coef;
                    f += (vel[j] - vel[i]) * (mu * m / rho[j] * visc.laplacian(r));
                }
                for b in 0..bnd.len() {
                    let d = pos[i] - bnd.pos[b];
                    let r = d.length();
                    if r >= h {
                        continue;
                    }
                    fpr -= spiky.grad(d, r) * (bnd.psi[b] * p[i] / rho[i]);
                    f -= vel[i] * (params.boundary_viscosity * bnd.psi[b] / 1000.0 * visc.laplacian(r));
                }
                let want = (f + fpr * params.pressure_force_scale()) / rho[i] + params.gravity;
                assert!((acc[i] - want).length() <= 1e-3 * want.length().max(1.0), "{solver}: particle {i}: {} vs {want}", acc[i]);
            }
        }
    }
}
