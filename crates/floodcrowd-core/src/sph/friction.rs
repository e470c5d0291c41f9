//! Bed friction of the SPH water as the shallow water has it (issue 35).
//!
//! The SPH bed (Akinci samples) is free slip unless `boundary_viscosity` is
//! given, and no wall viscosity stands for a town's rough streets: a window of
//! SPH in a flood that runs on Manning's law ran 37 % faster than the flood
//! (measured, docs/windows.md). So each column of water over the bed loses
//! momentum at the rate the depth-averaged equations give it, Manning's
//! `τ_b / ρ = g n² |ū| ū / h^{1/3}`, spread over the column's depth:
//!
//! - the plan is cut into square columns of side `h` (the support radius);
//! - a column's depth is from the bed under its centre to its highest
//!   particle plus half a spacing, its velocity `ū` the mean horizontal
//!   velocity of its particles (equal masses);
//! - a column whose lowest particle is more than a support radius above the
//!   bed (spray, a falling jet) touches no bed and keeps its momentum;
//! - every free particle of a column (not a buffer's) takes the same change
//!   `Δv = −ū (1 − 1/f)`, `f = 1 + dt g n² |ū| / h^{4/3}`: the semi-implicit
//!   factor of the shallow water (`swe::sources::clip_and_friction`), so the
//!   column's mean velocity is divided by `f` and friction never reverses it.
//!
//! The velocity profile stays as the water makes it: the force is spread
//! evenly over the depth, not concentrated in a boundary layer (there is no
//! log-law wall here), which keeps the depth-averaged balance the flood's
//! (uniform flow on a slope at Manning's normal depth and speed, tested in
//! `tests/integration/swe_window.rs`).

use glam::{Vec2, Vec3};
use rayon::prelude::*;

/// One column's sums.
#[derive(Clone, Copy, Default)]
struct Column {
    n: u32,
    u: Vec2,
    z_lo: f32,
    z_hi: f32,
}

/// The accelerations [m/s²] that apply the bed friction of Manning's `n`
/// [s/m^(1/3)] over the next step `dt` [s], added to `acc` for the free
/// particles (`kind == 0`) of `pos`/`vel` in the plan rectangle `lo`–`hi` [m];
/// `bed(x, y)` is the bed's height [m], `h` the support radius and `spacing`
/// the particle spacing [m], `g` gravity's magnitude [m/s²]. The columns are
/// summed in particle order (deterministic whatever the thread count).
#[allow(clippy::too_many_arguments)]
pub fn add_bed_friction(
    pos: &[Vec3],
    vel: &[Vec3],
    kind: &[u8],
    (lo, hi): (Vec2, Vec2),
    bed: &(dyn Fn(f32, f32) -> f32 + Sync),
    (n, g): (f32, f32),
    (h, spacing): (f32, f32),
    dt: f32,
    acc: &mut [Vec3],
) {
    if n <= 0.0 || dt <= 0.0 || pos.is_empty() {
        return;
    }
    let nx = (((hi.x - lo.x) / h).ceil() as usize).max(1);
    let ny = (((hi.y - lo.y) / h).ceil() as usize).max(1);
    let at = |p: Vec3| {
        let i = (((p.x - lo.x) / h).floor().max(0.0) as usize).min(nx - 1);
        let j = (((p.y - lo.y) / h).floor().max(0.0) as usize).min(ny - 1);
        j * nx + i
    };
    let mut cols = vec![Column { z_lo: f32::INFINITY, z_hi: f32::NEG_INFINITY, ..Column::default() }; nx * ny];
    for (p, v) in pos.iter().zip(vel) {
        let c = &mut cols[at(*p)];
        c.n += 1;
        c.u += v.truncate();
        c.z_lo = c.z_lo.min(p.z);
        c.z_hi = c.z_hi.max(p.z);
    }
    // each column's change of velocity over the step
    let k = g * n * n;
    let dv: Vec<Vec2> = cols
        .par_iter()
        .enumerate()
        .map(|(c_id, c)| {
            if c.n == 0 {
                return Vec2::ZERO;
            }
            let (i, j) = (c_id % nx, c_id / nx);
            let z_bed = bed(lo.x + (i as f32 + 0.5) * h, lo.y + (j as f32 + 0.5) * h);
            if c.z_lo > z_bed + h {
                return Vec2::ZERO;
            }
            let depth = (c.z_hi + 0.5 * spacing - z_bed).max(spacing);
            let u = c.u / c.n as f32;
            let f = 1.0 + dt * k * u.length() / (depth * depth.cbrt());
            -u * (1.0 - 1.0 / f)
        })
        .collect();
    let inv_dt = 1.0 / dt;
    acc.par_iter_mut().zip(pos.par_iter()).zip(kind.par_iter()).for_each(|((a, p), &kd)| {
        if kd == 0 {
            *a += (dv[at(*p)] * inv_dt).extend(0.0);
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A block of water 0.4 m deep at 1 m/s on a flat bed, lattice d = 0.1.
    fn block(u: f32) -> (Vec<Vec3>, Vec<Vec3>) {
        let mut pos = Vec::new();
        for i in 0..20 {
            for j in 0..20 {
                for k in 0..4 {
                    pos.push(Vec3::new(0.05 + 0.1 * i as f32, 0.05 + 0.1 * j as f32, 0.05 + 0.1 * k as f32));
                }
            }
        }
        let vel = vec![Vec3::new(u, 0.0, 0.0); pos.len()];
        (pos, vel)
    }

    #[test]
    fn a_uniform_layer_loses_momentum_at_mannings_rate_and_never_reverses() {
        let (pos, vel) = block(1.0);
        let kind = vec![0u8; pos.len()];
        let rect = (Vec2::ZERO, Vec2::new(2.0, 2.0));
        let (n, g, dt) = (0.03f32, 9.81f32, 0.01f32);
        let mut acc = vec![Vec3::ZERO; pos.len()];
        add_bed_friction(&pos, &vel, &kind, rect, &|_, _| 0.0, (n, g), (0.2, 0.1), dt, &mut acc);
        // depth 0.35 + 0.05 = 0.4 m: the shallow water's −g n² u² / h^{4/3}, to first order in dt
        let want = -g * n * n / 0.4f32.powf(4.0 / 3.0);
        for a in &acc {
            assert!((a.x / want - 1.0).abs() < 0.01 && a.y == 0.0 && a.z == 0.0, "{a} against {want}");
        }
        // an enormous step only stops the flow, it never turns it round
        let mut acc = vec![Vec3::ZERO; pos.len()];
        add_bed_friction(&pos, &vel, &kind, rect, &|_, _| 0.0, (n, g), (0.2, 0.1), 1.0e6, &mut acc);
        assert!(acc.iter().all(|a| (1.0 + a.x * 1.0e6) > -1e-3 && 1.0 + a.x * 1.0e6 < 1e-3 + 1.0));
    }

    #[test]
    fn buffers_and_water_off_the_bed_keep_their_momentum() {
        let (mut pos, vel) = block(1.0);
        let mut kind = vec![0u8; pos.len()];
        kind[0] = 1;
        // lift the columns of the half y > 1 m: a layer flying 1 m above the bed
        for p in pos.iter_mut().filter(|p| p.y > 1.0) {
            p.z += 1.0;
        }
        let mut acc = vec![Vec3::ZERO; pos.len()];
        add_bed_friction(&pos, &vel, &kind, (Vec2::ZERO, Vec2::new(2.0, 2.0)), &|_, _| 0.0, (0.03, 9.81), (0.2, 0.1), 0.01, &mut acc);
        assert_eq!(acc[0], Vec3::ZERO, "a buffer particle is driven, not rubbed");
        for (p, a) in pos.iter().zip(&acc).skip(1) {
            assert_eq!(p.y > 1.0, *a == Vec3::ZERO, "{p} {a}");
        }
    }
}
