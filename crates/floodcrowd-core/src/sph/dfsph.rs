//! Divergence-free SPH after Bender & Koschier 2015 ("Divergence-free smoothed
//! particle hydrodynamics", SCA) and 2017 ("Divergence-free SPH for
//! incompressible and viscous fluids", IEEE TVCG 23(3), Algorithm 1), in the
//! relative-density form of SPlisHSPlasH (Koschier et al. 2019, §4.4).
//!
//! Notation: `V = m / ρ0` is a particle's rest volume, `ρ̃ = ρ / ρ0` the
//! relative density, `g_ij = V ∇W(x_i − x_j)` the volume-weighted gradient of
//! the cubic spline (the same kernel for density and gradient, so that the
//! density change the solvers predict is the change of the density measured).
//! Static boundary samples (Akinci 2012) enter with `V_b = Ψ_b / ρ0`, the
//! people's bodies as continuum walls ([`MovingWalls`]).
//!
//! - relative density `ρ̃_i = Σ_j V W_ij + Σ_b V_b W_ib + Φ_i`;
//! - its rate `Dρ̃_i/Dt = Σ_j g_ij·(v_i − v_j) + G^b_i·v_i − w_i`, with
//!   `G^b_i = Σ_b V_b ∇W_ib + ∇Φ_i` and `w_i` the walls' own motion;
//! - the pressure velocity change for a field κ [m²/s²]
//!   `Δv_i = −dt (Σ_j g_ij (κ_i + κ_j) + κ_i G^b_i)` (pressure mirrored onto
//!   the walls), which is the momentum-conserving `−dt ∇p/ρ` with `κ = p ρ0/ρ²`;
//! - the DFSPH factor `α_i = 1 / (|Σ_j g_ij + G^b_i|² + Σ_j |g_ij|²)`, so that
//!   `κ_i = e_i α_i / dt²` (density error `e_i`) or `κ_i = ė_i α_i / dt`
//!   (divergence `ė_i`) cancels particle i's own error.
//!
//! Both solvers are Jacobi iterations of that update, projected onto `κ ≥ 0`
//! (pressure never pulls: a free surface may expand, never compress), warm
//! started from the last step's κ (density: the full κ, divergence: half of it,
//! as the divergence changes faster), and stop when the mean compression is
//! below the tolerance (at least `min_iterations`, at most `max_iterations`).
//! Particles with fewer than 20 neighbours (SPlisHSPlasH's rule in 3D: too few
//! for a reliable divergence) take no part in the divergence solve.
//!
//! Every per-particle loop runs over the fixed chunks of [`Neighbors`], each
//! particle's sum in a fixed order, and reductions add per-chunk partial sums in
//! chunk order: results do not depend on the thread count.

use crate::sph::boundary::Boundary;
use crate::sph::kernel::{CubicSpline, Kernel};
use crate::sph::neighbors::{Neighbors, CHUNK};
use crate::sph::params::WaterParams;
use glam::Vec3;
use rayon::prelude::*;

/// The largest predicted compression (relative) a particle's density solve
/// corrects in one iteration: beyond it the particle is decompressed over
/// several iterations and steps. Two particles almost on top of each other (a body walking through
/// a film thinner than a particle put one on the surface beside another) read
/// 30 % compressed where the cubic spline's gradient between them vanishes, and
/// one step's correction shot the particle into the body at 29.7 m/s, 57 m/s
/// the step after (whirlpool control, seed 3, t = 18.8 s, measured).
const MAX_COMPRESSION: f32 = 0.05;

/// The smallest denominator of a particle's DFSPH factor `α = 1 / (|Σ g|² + Σ |g|²)`,
/// as a share of the sum `Σ |g|²` over a full neighbourhood (a particle inside
/// the rest lattice). A spray particle in a crease of the bank, its boundary
/// gradients cancelling and its few fluid neighbours at the edge of the
/// kernel, had a denominator near zero and so a huge `α`: one density solve
/// shot it at 347 m/s (river crossing, d = 0.1 m, 10 people, a 0.02 s step
/// cap, t = 2.85 s, measured, issue 34). A particle that needs no more
/// correction than an interior one never hits the floor. At a tenth the same
/// run went through but its fastest particle reached 22.6 m/s; at 0.3 9.85 m/s
/// (bound 12.2), with only the 100-people river crossing's golden run changed.
const ALPHA_DENOM_FLOOR: f32 = 0.3;

/// Fewest neighbours (fluid and boundary, self excluded) for a particle to take
/// part in the divergence solve (SPlisHSPlasH uses 20 in 3D).
pub const MIN_DIVERGENCE_NEIGHBOURS: u32 = 20;

/// What moving walls (the people's bodies, `sim::coupling`) add to each water
/// particle: their share of its relative density `phi` [-], the gradient of that
/// share `grad` [1/m] (pointing into the walls), and `vdot = Σ v_wall · ∇Φ`
/// over the walls it touches [1/s]. All zero for particles touching none.
#[derive(Debug, Default, Clone)]
pub struct MovingWalls {
    /// Relative-density share Φ_i [-].
    pub phi: Vec<f32>,
    /// ∇Φ_i [1/m].
    pub grad: Vec<Vec3>,
    /// Σ v_wall · ∇Φ [1/s].
    pub vdot: Vec<f32>,
    /// Which wall the share is from (the caller's index; `u32::MAX`: none).
    pub wall: Vec<u32>,
}

impl MovingWalls {
    /// Zeroed fields for `n` particles.
    pub fn reset(&mut self, n: usize) {
        self.phi.clear();
        self.phi.resize(n, 0.0);
        self.grad.clear();
        self.grad.resize(n, Vec3::ZERO);
        self.vdot.clear();
        self.vdot.resize(n, 0.0);
        self.wall.clear();
        self.wall.resize(n, u32::MAX);
    }
}

/// Per-step state of the DFSPH solvers (scratch kept between steps).
#[derive(Debug, Default)]
pub struct Dfsph {
    /// `g_ij = V ∇W_ij`, per chunk, aligned with the chunk's fluid list.
    g: Vec<Vec<Vec3>>,
    /// `G^b_i`: static boundary and moving-wall gradient per particle [1/m].
    gb: Vec<Vec3>,
    /// Walls' own motion term `w_i` [1/s].
    wall_v: Vec<f32>,
    /// Relative density ρ̃ [-].
    rho_rel: Vec<f32>,
    /// DFSPH factor α [m²].
    alpha: Vec<f32>,
    /// Neighbour count (fluid + boundary, self excluded).
    count: Vec<u32>,
    err: Vec<f32>,
    delta: Vec<f32>,
    /// Iterations of the last (divergence, density) solves.
    pub iterations: (u32, u32),
    /// Mean compression at the end of the last (divergence · dt, density) solves [-].
    pub residuals: (f32, f32),
    /// Iterations summed over the run (divergence, density) and the solves counted.
    pub totals: (u64, u64, u64),
    /// What the solves did over the run (issue 31: the cap was reached silently).
    pub record: SolveRecord,
    /// The step of the last divergence solve [s] (its κ scales as 1 / dt).
    last_div_dt: f32,
    /// Did this step's divergence solve stop at the cap above its tolerance?
    div_capped_now: bool,
}

/// What the DFSPH solves did over a run (issue 31), for the run's summary.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SolveRecord {
    /// Most iterations one solve took (divergence, density).
    pub max_iterations: (u32, u32),
    /// Solves that stopped at `max_iterations` with their error still above the tolerance (divergence, density).
    pub capped: (u64, u64),
    /// Steps with either solve so stopped.
    pub capped_steps: u64,
    /// Largest mean compression a density solve ended with [-] (relative to ρ0).
    pub density_error_max: f32,
}

/// What of [`Dfsph`] outlives a step (the rest is scratch), for a checkpoint.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DfsphState {
    iterations: (u32, u32),
    residuals: (f32, f32),
    totals: (u64, u64, u64),
    record: SolveRecord,
    last_div_dt: f32,
}

impl Dfsph {
    /// The state that outlives a step.
    pub fn state(&self) -> DfsphState {
        DfsphState {
            iterations: self.iterations,
            residuals: self.residuals,
            totals: self.totals,
            record: self.record,
            last_div_dt: self.last_div_dt,
        }
    }

    /// Restore what [`Dfsph::state`] returned.
    pub fn set_state(&mut self, s: DfsphState) {
        self.iterations = s.iterations;
        self.residuals = s.residuals;
        self.totals = s.totals;
        self.record = s.record;
        self.last_div_dt = s.last_div_dt;
    }
    /// Coefficient of the force limit of the step, `dt ≤ FORCE_DT √(h / max|a|)`
    /// over the non-pressure accelerations (gravity at least): a particle moves
    /// at most `h / 200` under them in a step, where WCSPH's 0.25 allows `h / 32`.
    /// It was 0.05, set when a fixed-step column blew up on landing (the CFL
    /// limit, not this one, governs an impact). At 0.1 the dam break (d = a/20
    /// and a/40) gives the same fronts (RMS 0.111 and 0.242 against 0.120 and
    /// 0.242) in half the steps, and the river crossing with 100 people at
    /// d = 0.2 m steps at 9.8 ms instead of 7.7 (measured, issue 12).
    pub const FORCE_DT: f32 = 0.1;

    /// Stage 2: relative densities, gradients and DFSPH factors for the current
    /// positions. Writes the densities `ρ = ρ0 ρ̃` [kg/m³] into `rho`.
    pub fn prepare(
        &mut self,
        nb: &Neighbors,
        pos: &[Vec3],
        bnd: &Boundary,
        params: &WaterParams,
        walls: Option<&MovingWalls>,
        rho: &mut [f32],
    ) {
        let n = pos.len();
        let h = params.h();
        let rho0 = params.rest_density;
        let vol = params.particle_mass() / rho0;
        let w = CubicSpline::new(h);
        let chunks = nb.chunks();
        self.g.resize_with(chunks.len(), Vec::new);
        for v in [&mut self.rho_rel, &mut self.alpha, &mut self.wall_v, &mut self.err, &mut self.delta] {
            v.resize(n, 0.0);
        }
        self.gb.resize(n, Vec3::ZERO);
        self.count.resize(n, 0);
        let inv_rho0 = 1.0 / rho0;
        let floor = ALPHA_DENOM_FLOOR * lattice_grad_squares(&w, params.spacing, h, vol);
        self.g
            .par_iter_mut()
            .zip(chunks.par_iter())
            .zip(self.gb.par_chunks_mut(CHUNK))
            .zip(self.rho_rel.par_chunks_mut(CHUNK))
            .zip(self.alpha.par_chunks_mut(CHUNK))
            .zip(self.wall_v.par_chunks_mut(CHUNK))
            .zip(self.count.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(c, ((((((g, ch), gb), rr), al), wv), cnt))| {
                g.clear();
                g.reserve(ch.fluid_pairs());
                for k in 0..ch.len() {
                    let i = c * CHUNK + k;
                    let xi = pos[i];
                    let mut s = 0.0f32;
                    let mut gsum = Vec3::ZERO;
                    let mut g2 = 0.0f32;
                    let fl = ch.fluid_of(k);
                    for &j in fl {
                        let d = xi - pos[j as usize];
                        let r = d.length();
                        s += w.w(r);
                        let gij = w.grad(d, r) * vol;
                        gsum += gij;
                        g2 += gij.length_squared();
                        g.push(gij);
                    }
                    let bl = ch.bnd_of(k);
                    let mut sb = 0.0f32;
                    let mut gbi = Vec3::ZERO;
                    for &b in bl {
                        let b = b as usize;
                        let d = xi - bnd.pos[b];
                        let r = d.length();
                        let vb = bnd.psi[b] * inv_rho0;
                        sb += vb * w.w(r);
                        gbi += w.grad(d, r) * vb;
                    }
                    let (mut phi, mut wv_i) = (0.0, 0.0);
                    if let Some(mw) = walls {
                        phi = mw.phi[i];
                        gbi += mw.grad[i];
                        wv_i = mw.vdot[i];
                    }
                    rr[k] = vol * s + sb + phi;
                    gb[k] = gbi;
                    wv[k] = wv_i;
                    let total = gsum + gbi;
                    let denom = total.length_squared() + g2;
                    al[k] = 1.0 / denom.max(floor);
                    cnt[k] = (fl.len() as u32).saturating_sub(1) + bl.len() as u32;
                }
            });
        rho.par_iter_mut().zip(self.rho_rel.par_iter()).for_each(|(r, &rr)| *r = rr * rho0);
    }

    /// `Dρ̃_i/Dt` for the current velocities, written into `err` (per chunk).
    fn rate(&mut self, nb: &Neighbors, vel: &[Vec3]) {
        let (g, gb, wv) = (&self.g, &self.gb, &self.wall_v);
        self.err.par_chunks_mut(CHUNK).zip(nb.chunks().par_iter()).enumerate().for_each(|(c, (e, ch))| {
            let gc = &g[c];
            for (k, slot) in e.iter_mut().enumerate() {
                let i = c * CHUNK + k;
                let vi = vel[i];
                let start = ch.fluid_start(k);
                let mut s = 0.0f32;
                for (m, &j) in ch.fluid_of(k).iter().enumerate() {
                    s += gc[start + m].dot(vi - vel[j as usize]);
                }
                *slot = s + gb[i].dot(vi) - wv[i];
            }
        });
    }

    /// `v_i −= dt (Σ_j g_ij (δ_i + δ_j) + δ_i G^b_i)` for the increments in
    /// `delta`. Particles whose velocity is prescribed (`kind > 0`: inlet
    /// buffers) press on their neighbours with their κ but keep their velocity.
    fn apply(&self, nb: &Neighbors, vel: &mut [Vec3], kind: &[u8], dt: f32) {
        let (g, gb, delta) = (&self.g, &self.gb, &self.delta);
        vel.par_chunks_mut(CHUNK).zip(nb.chunks().par_iter()).enumerate().for_each(|(c, (v, ch))| {
            let gc = &g[c];
            for (k, vk) in v.iter_mut().enumerate() {
                let i = c * CHUNK + k;
                if kind.get(i).is_some_and(|&k| k > 0) {
                    continue;
                }
                let di = delta[i];
                let start = ch.fluid_start(k);
                let mut a = gb[i] * di;
                for (m, &j) in ch.fluid_of(k).iter().enumerate() {
                    a += gc[start + m] * (di + delta[j as usize]);
                }
                *vk -= a * dt;
            }
        });
    }

    /// One projected Jacobi solve. `density`: the constant-density solver
    /// (error `ρ̃ + dt Dρ̃/Dt − 1`, update `e α / dt²`), else the divergence-free
    /// solver (error `Dρ̃/Dt`, update `e α / dt`, measured as `dt · e`).
    /// Returns (iterations, final mean compression).
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &mut self,
        nb: &Neighbors,
        vel: &mut [Vec3],
        kappa: &mut [f32],
        kind: &[u8],
        dt: f32,
        tol: f32,
        min_it: u32,
        max_it: u32,
        density: bool,
        warm: f32,
    ) -> (u32, f32) {
        let n = vel.len();
        if n == 0 {
            return (0, 0.0);
        }
        let eligible = |count: u32| density || count >= MIN_DIVERGENCE_NEIGHBOURS;
        // warm start: apply the (scaled) last κ as the first increment
        for i in 0..n {
            let k0 = if eligible(self.count[i]) { (kappa[i] * warm).max(0.0) } else { 0.0 };
            kappa[i] = k0;
            self.delta[i] = k0;
        }
        if self.delta.iter().any(|&d| d != 0.0) {
            self.apply(nb, vel, kind, dt);
        }
        let scale = if density { 1.0 / (dt * dt) } else { 1.0 / dt };
        let mut it = 0u32;
        let mut mean;
        loop {
            self.rate(nb, vel);
            // error per particle; the mean compression by chunk partial sums, in chunk order
            let (rr, cnt) = (&self.rho_rel, &self.count);
            let partial: Vec<f64> = self
                .err
                .par_chunks_mut(CHUNK)
                .enumerate()
                .map(|(c, e)| {
                    let mut s = 0.0f64;
                    for (k, x) in e.iter_mut().enumerate() {
                        let i = c * CHUNK + k;
                        *x = if density {
                            rr[i] + dt * *x - 1.0
                        } else if eligible(cnt[i]) {
                            *x
                        } else {
                            0.0
                        };
                        s += x.max(0.0) as f64;
                    }
                    s
                })
                .collect();
            mean = (partial.iter().sum::<f64>() / n as f64) as f32;
            if !density {
                mean *= dt;
            }
            if (it >= min_it && mean <= tol) || it >= max_it {
                break;
            }
            let (err, alpha) = (&self.err, &self.alpha);
            // the density solve corrects at most MAX_COMPRESSION per iteration
            // (the mean above still counts the whole error)
            let cap = if density { MAX_COMPRESSION } else { f32::INFINITY };
            kappa.par_iter_mut().zip(self.delta.par_iter_mut()).enumerate().for_each(|(i, (k, d))| {
                *d = err[i].clamp(0.0, cap) * alpha[i] * scale;
                *k += *d;
            });
            self.apply(nb, vel, kind, dt);
            it += 1;
        }
        (it, mean)
    }

    /// Divergence-free solver (Bender & Koschier 2017, Alg. 2): make the velocity
    /// field divergence-free; `kappa_v` is its κ, warm start and result.
    pub fn divergence_solve(&mut self, nb: &Neighbors, params: &WaterParams, vel: &mut [Vec3], kappa_v: &mut [f32], kind: &[u8], dt: f32) {
        // warm start with the same velocity change as last time: κ_v dt is what carries over
        let warm = if self.last_div_dt > 0.0 { 0.5 * self.last_div_dt / dt } else { 0.0 };
        self.last_div_dt = dt;
        let r =
            self.solve(nb, vel, kappa_v, kind, dt, params.divergence_tolerance, params.min_iterations, params.max_iterations, false, warm);
        self.iterations.0 = r.0;
        self.residuals.0 = r.1;
        self.totals.0 += r.0 as u64;
        self.record.max_iterations.0 = self.record.max_iterations.0.max(r.0);
        self.div_capped_now = r.0 >= params.max_iterations && r.1 > params.divergence_tolerance;
        self.record.capped.0 += self.div_capped_now as u64;
    }

    /// Constant-density solver (Alg. 3): correct the predicted velocities so that
    /// the density after the step is ρ0; `kappa` is its κ, warm start and result.
    pub fn density_solve(&mut self, nb: &Neighbors, params: &WaterParams, vel: &mut [Vec3], kappa: &mut [f32], kind: &[u8], dt: f32) {
        let r = self.solve(nb, vel, kappa, kind, dt, params.density_tolerance, params.min_iterations, params.max_iterations, true, 0.5);
        self.iterations.1 = r.0;
        self.residuals.1 = r.1;
        self.totals.1 += r.0 as u64;
        self.totals.2 += 1;
        let capped = r.0 >= params.max_iterations && r.1 > params.density_tolerance;
        let rec = &mut self.record;
        rec.max_iterations.1 = rec.max_iterations.1.max(r.0);
        rec.capped.1 += capped as u64;
        rec.capped_steps += (capped || self.div_capped_now) as u64;
        rec.density_error_max = rec.density_error_max.max(r.1);
        self.div_capped_now = false;
    }

    /// Pressures [Pa]: the pressure whose gradient made this step's velocity
    /// change, from both solvers, `p = s (κ + κ_v dt_v / dt) ρ² / ρ0` with
    /// `s` = [`WaterParams::pressure_report_scale`] (`dt_v`: the divergence
    /// solve's step).
    pub fn pressures(params: &WaterParams, rho: &[f32], kappa: &[f32], kappa_v: &[f32], dt_v: f32, dt: f32, p: &mut [f32]) {
        let s = params.pressure_report_scale() / params.rest_density;
        let r = dt_v / dt;
        p.par_iter_mut().enumerate().for_each(|(i, p)| *p = s * (kappa[i] + r * kappa_v[i]) * rho[i] * rho[i]);
    }

    /// The CFL step of DFSPH [s]: `dt = min(cfl · h / max|v|, max_dt)` (the
    /// flow speed, not a sound speed, limits it), for speeds `vmax` [m/s].
    pub fn cfl_dt(params: &WaterParams, vmax: f32) -> f32 {
        use crate::sph::params::TimeStepMode;
        match params.time_step_mode() {
            TimeStepMode::Fixed { dt } => dt,
            TimeStepMode::Adaptive { cfl, max_dt, .. } => {
                let v = vmax.max(1e-6);
                (cfl * params.h() / v).min(max_dt)
            }
        }
    }
}

/// `Σ_j |vol ∇W(x_j)|²` over the neighbours of a particle inside the rest
/// lattice of `spacing` [m] (support `h` [m]): the second term of a full
/// neighbourhood's DFSPH denominator (its first, `|Σ_j vol ∇W|²`, is zero there).
fn lattice_grad_squares(w: &CubicSpline, spacing: f32, h: f32, vol: f32) -> f32 {
    let n = (h / spacing).ceil() as i32;
    let mut s = 0.0f32;
    for i in -n..=n {
        for j in -n..=n {
            for k in -n..=n {
                let d = Vec3::new(i as f32, j as f32, k as f32) * spacing;
                let r = d.length();
                if r > 0.0 && r < h {
                    s += (w.grad(d, r) * vol).length_squared();
                }
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{permute, CellGrid};
    use rand::{RngExt, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;

    /// A lone particle midway between two parallel walls of boundary samples
    /// (their gradients cancel, no fluid neighbour: a denominator of about 0)
    /// gets the factor of the floor, not a huge one; a particle inside a block
    /// of water keeps its own, the floor far below its denominator.
    #[test]
    fn the_factor_of_a_particle_whose_gradients_cancel_is_bounded() {
        let params: WaterParams = serde_json::from_value(serde_json::json!({"spacing": 0.02, "solver": "dfsph"})).unwrap();
        let (d, h) = (params.spacing, params.h());
        let bs: Vec<Vec3> = (-8..=8)
            .flat_map(|i| (-8..=8).flat_map(move |j| [-0.6f32, 0.6].map(|z| Vec3::new(i as f32 * 0.7 * d, j as f32 * 0.7 * d, z * h))))
            .collect();
        let bnd = Boundary::from_samples_with::<CubicSpline>(bs, h, 1000.0);
        let block: Vec<Vec3> =
            (0..7).flat_map(|i| (0..7).flat_map(move |j| (0..7).map(move |k| Vec3::new(i as f32, j as f32, k as f32) * d))).collect();
        let lone = Vec3::ZERO;
        let mut raw = vec![lone];
        raw.extend(block.iter().map(|p| *p + Vec3::new(10.0, 0.0, 0.0)));
        let mut grid = CellGrid::new(h);
        grid.build(&raw);
        let mut pos = Vec::new();
        permute(grid.permutation(), &raw, &mut pos);
        let mut nb = Neighbors::default();
        nb.build(&grid, &pos, &bnd, h);
        let mut s = Dfsph::default();
        let mut rho = vec![0.0; pos.len()];
        s.prepare(&nb, &pos, &bnd, &params, None, &mut rho);
        let w = CubicSpline::new(h);
        let floor = ALPHA_DENOM_FLOOR * lattice_grad_squares(&w, d, h, params.particle_mass() / params.rest_density);
        let i = pos.iter().position(|p| *p == lone).unwrap();
        assert!(s.rho_rel[i] > 0.1, "the walls give it density: {}", s.rho_rel[i]);
        assert!((s.alpha[i] * floor - 1.0).abs() < 1e-5, "alpha {} against the floor's {}", s.alpha[i], 1.0 / floor);
        // the middle of the block: its own factor, well above the floor's denominator
        let mid = pos.iter().position(|p| *p == Vec3::new(10.0 + 3.0 * d, 3.0 * d, 3.0 * d)).unwrap();
        assert!(s.alpha[mid] * floor < 0.5, "alpha {} against the floor's {}", s.alpha[mid], 1.0 / floor);
    }

    /// The rate the solvers predict, `Dρ̃/Dt`, equals the finite-difference change
    /// of the relative density they measure when every particle moves by `v ε`
    /// (fluid pairs and static boundary samples alike).
    #[test]
    fn predicted_density_rate_is_the_derivative_of_the_density() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let params: WaterParams = serde_json::from_value(serde_json::json!({"spacing": 0.02, "solver": "dfsph"})).unwrap();
        let (d, h) = (params.spacing, params.h());
        let mut raw = Vec::new();
        for i in 0..10 {
            for j in 0..10 {
                for k in 0..6 {
                    let jitter = Vec3::new(rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2)) * d;
                    raw.push(Vec3::new(i as f32 + 0.5, j as f32 + 0.5, k as f32 + 0.8) * d + jitter);
                }
            }
        }
        let bs: Vec<Vec3> = (0..15).flat_map(|i| (0..15).map(move |j| Vec3::new(i as f32, j as f32, 0.0) * 0.7 * d)).collect();
        let bnd = Boundary::from_samples_with::<CubicSpline>(bs, h, 1000.0);
        let mut grid = CellGrid::new(h);
        grid.build(&raw);
        let mut pos = Vec::new();
        permute(grid.permutation(), &raw, &mut pos);
        let vel: Vec<Vec3> = (0..pos.len())
            .map(|_| Vec3::new(rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1)))
            .collect();
        let mut nb = Neighbors::default();
        nb.build(&grid, &pos, &bnd, h);
        let mut s = Dfsph::default();
        let mut rho = vec![0.0; pos.len()];
        s.prepare(&nb, &pos, &bnd, &params, None, &mut rho);
        s.rate(&nb, &vel);
        let rate = s.err.clone();
        let eps = 1e-3f32; // displacements below 2e-4 m = h / 200: linear, above f32 rounding
                           // central differences: the second-order terms cancel
        let shifted = |e: f32| {
            let moved: Vec<Vec3> = pos.iter().zip(&vel).map(|(x, v)| *x + *v * e).collect();
            let mut nb2 = Neighbors::default();
            nb2.build(&grid, &moved, &bnd, h);
            let mut rho2 = vec![0.0; pos.len()];
            let mut s2 = Dfsph::default();
            s2.prepare(&nb2, &moved, &bnd, &params, None, &mut rho2);
            s2.rho_rel
        };
        let (fwd, back) = (shifted(eps), shifted(-eps));
        let mut worst = 0.0f32;
        for i in 0..pos.len() {
            let fd = (fwd[i] - back[i]) / (2.0 * eps);
            worst = worst.max((fd - rate[i]).abs() / rate[i].abs().max(0.1));
        }
        assert!(worst < 0.02, "worst relative mismatch {worst}");
    }
}
