//! Hazard detection (SPEC §S7, the paper's §P4.3): flow statistics per map
//! cell and the two detectors, as pure functions of water particles.
//!
//! Per cell (a column of `cell × cell` [m] over the domain's x–y):
//! mean water velocity, water surface height (top particle + spacing/2),
//! divergence (eq. 15: the SPH estimate `∇·v_i = (1/ρ_i) Σ_j m (v_j − v_i)·∇W_ij`
//! with the spiky gradient, averaged over the cell's particles) and the mean
//! vertical velocity.
//!
//! - **Whirlpool**: (a) the cell's flow trends downward (`v_z < 0`), (b) its
//!   divergence lies in `[divergence_low, divergence_high]`, (c) a water
//!   "disappearance point" lies within `detection_radius`: a given sink/drain, or
//!   the cell of strongest convergence when that is below `divergence_low` and
//!   the cell is not within `detection_radius` of a level drop (water
//!   converging at the foot of a fall reappears below it).
//! - **Sudden water-level change**: (a) the downward speed exceeds `fall_limit`
//!   (eq. 16, `v·(0, 0, −1) > FallLimit`), (b) the water surface varies by more
//!   than `drop_limit` over the cell's 3 × 3 neighbourhood (wet cells).
//!
//! A cell flagged as a level drop is not also flagged as a whirlpool (falling
//! water converges and goes down too); within `detection_radius` of a given
//! drain no cell is a level drop: the water falling toward it is the
//! whirlpool's funnel, not a fall of the bed. Only wet cells take part (at least half a layer of particles: a few
//! splashed particles are not a water column).
//!
//! `hazard` depends on `grid` only; `sim` runs it on its own schedule.

use crate::grid::CellGrid;
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Detector thresholds and the map cell (SPEC §S7 names).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HazardParams {
    /// Map cell edge [m].
    pub cell: f32,
    /// DivergenceL: lower end of the whirlpool warning interval [1/s].
    pub divergence_low: f32,
    /// DivergenceH: upper end of the whirlpool warning interval [1/s].
    pub divergence_high: f32,
    /// DetectionR: a disappearance point must lie this close [m].
    pub detection_radius: f32,
    /// FallLimit: downward speed that signals a fall [m/s].
    pub fall_limit: f32,
    /// DropLimit: surface variation over the neighbourhood that signals a drop [m].
    pub drop_limit: f32,
    /// How often the fields are refreshed in a run [s].
    pub interval: f32,
}

impl Default for HazardParams {
    fn default() -> Self {
        HazardParams { cell: 1.0, divergence_low: -4.0, divergence_high: -0.3, detection_radius: 2.0, fall_limit: 0.5, drop_limit: 0.3, interval: 1.0 }
    }
}

/// The fields on a `nx × ny` grid of cells from `origin` (row-major, x fastest).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct HazardField {
    /// South-west corner of cell (0, 0) [m].
    pub origin: Vec2,
    /// Cell edge [m].
    pub cell: f32,
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Water particles per cell.
    pub count: Vec<u32>,
    /// Mean water velocity [m/s].
    pub velocity: Vec<Vec3>,
    /// Water surface height [m] (NaN when dry).
    pub surface: Vec<f32>,
    /// Mean SPH divergence [1/s].
    pub divergence: Vec<f32>,
    /// Whirlpool flag.
    pub whirlpool: Vec<bool>,
    /// Sudden water-level change flag.
    pub drop: Vec<bool>,
    /// The disappearance points the whirlpool test used (given drains, then the
    /// strongest convergence when beyond the band), (x, y) [m].
    pub points: Vec<Vec2>,
    /// DetectionR of the test [m]: the radius of every whirlpool area.
    pub detection_radius: f32,
    /// Per cell, the index in `points` of the centre of its whirlpool area
    /// (`u32::MAX` when the cell is not a whirlpool).
    pub whirlpool_point: Vec<u32>,
}

impl HazardField {
    /// Centre of cell `c` [m].
    pub fn center(&self, c: usize) -> Vec2 {
        self.origin + (Vec2::new((c % self.nx) as f32, (c / self.nx) as f32) + 0.5) * self.cell
    }

    /// The cell holding `p`, if inside the grid.
    pub fn cell_of(&self, p: Vec2) -> Option<usize> {
        let q = (p - self.origin) / self.cell;
        if q.x < 0.0 || q.y < 0.0 {
            return None;
        }
        let (i, j) = (q.x as usize, q.y as usize);
        (i < self.nx && j < self.ny).then_some(j * self.nx + i)
    }

    /// Compute the fields and flags for particles `pos`, `vel`, `rho` of mass
    /// `mass` [kg], support radius `h` and spacing `spacing` [m], over the box
    /// `[lo, hi]` (x–y), with the given disappearance points `sinks` (x, y) [m].
    #[allow(clippy::too_many_arguments)]
    pub fn compute(pos: &[Vec3], vel: &[Vec3], rho: &[f32], mass: f32, h: f32, spacing: f32, lo: Vec2, hi: Vec2, sinks: &[Vec2], p: &HazardParams) -> HazardField {
        let cell = p.cell;
        let nx = (((hi.x - lo.x) / cell).ceil() as usize).max(1);
        let ny = (((hi.y - lo.y) / cell).ceil() as usize).max(1);
        let mut f = HazardField { origin: lo, cell, nx, ny, ..Default::default() };
        let nc = nx * ny;
        let div = divergence(pos, vel, rho, mass, h);
        let mut count = vec![0u32; nc];
        let mut vsum = vec![Vec3::ZERO; nc];
        let mut dsum = vec![0.0f32; nc];
        let mut top = vec![f32::NEG_INFINITY; nc];
        for (k, x) in pos.iter().enumerate() {
            if let Some(c) = f.cell_of(x.truncate()) {
                count[c] += 1;
                vsum[c] += vel[k];
                dsum[c] += div[k];
                top[c] = top[c].max(x.z);
            }
        }
        f.velocity = (0..nc).map(|c| if count[c] > 0 { vsum[c] / count[c] as f32 } else { Vec3::ZERO }).collect();
        f.divergence = (0..nc).map(|c| if count[c] > 0 { dsum[c] / count[c] as f32 } else { 0.0 }).collect();
        f.surface = (0..nc).map(|c| if count[c] > 0 { top[c] + 0.5 * spacing } else { f32::NAN }).collect();
        f.count = count;
        // a cell takes part in the detectors only when its water covers it: at least
        // half a layer of particles (a few splashed particles are not a water column)
        let wet_min = (0.5 * (cell / spacing).powi(2)).max(1.0) as u32;
        let wet = |c: usize| f.count[c] >= wet_min;
        let drop: Vec<bool> = (0..nc)
            .map(|c| {
                if !wet(c) || -f.velocity[c].z <= p.fall_limit {
                    return false;
                }
                let (i, j) = ((c % nx) as i64, (c / nx) as i64);
                let (mut lo_s, mut hi_s) = (f32::INFINITY, f32::NEG_INFINITY);
                for dj in -1..=1 {
                    for di in -1..=1 {
                        let (a, b) = (i + di, j + dj);
                        if a < 0 || b < 0 || a >= nx as i64 || b >= ny as i64 {
                            continue;
                        }
                        let k = b as usize * nx + a as usize;
                        let s = f.surface[k];
                        if wet(k) && s.is_finite() {
                            lo_s = lo_s.min(s);
                            hi_s = hi_s.max(s);
                        }
                    }
                }
                hi_s - lo_s > p.drop_limit
            })
            .collect();
        // disappearance points: the given sinks, and the strongest convergence when it
        // is beyond the band, except within DetectionR of a level drop: water
        // converging at the foot of a fall reappears below it (a fall is not a drain)
        let drops: Vec<Vec2> = (0..nc).filter(|&c| drop[c]).map(|c| f.center(c)).collect();
        let rd2 = p.detection_radius * p.detection_radius;
        let by_drop = |c: usize| drops.iter().any(|d| (*d - f.center(c)).length_squared() <= rd2);
        let mut points: Vec<Vec2> = sinks.to_vec();
        if let Some(c) = (0..nc).filter(|&c| wet(c) && !by_drop(c)).min_by(|&a, &b| f.divergence[a].total_cmp(&f.divergence[b])) {
            if f.divergence[c] < p.divergence_low {
                points.push(f.center(c));
            }
        }
        let r2 = p.detection_radius * p.detection_radius;
        f.detection_radius = p.detection_radius;
        f.whirlpool = (0..nc)
            .map(|c| {
                wet(c)
                    && f.velocity[c].z < 0.0
                    && (p.divergence_low..=p.divergence_high).contains(&f.divergence[c])
                    && points.iter().any(|s| (*s - f.center(c)).length_squared() <= r2)
            })
            .collect();
        // water falling over a drop also converges and goes down: a cell that is a
        // level drop is not (also) called a whirlpool; near a given drain the water
        // falling toward it is the whirlpool's funnel, not a fall of the bed
        let near_drain: Vec<bool> = (0..nc).map(|c| sinks.iter().any(|s| (*s - f.center(c)).length_squared() <= r2)).collect();
        let mut drop = drop;
        for c in 0..nc {
            if near_drain[c] {
                drop[c] = false;
            } else if drop[c] {
                f.whirlpool[c] = false;
            }
        }
        f.drop = drop;
        // each whirlpool cell's area (SPEC §S7 pinned down): the disc of DetectionR
        // round its nearest disappearance point, the spiral centre
        f.whirlpool_point = (0..nc)
            .map(|c| {
                if !f.whirlpool[c] {
                    return u32::MAX;
                }
                let x = f.center(c);
                (0..points.len()).min_by(|&a, &b| (points[a] - x).length_squared().total_cmp(&(points[b] - x).length_squared())).map_or(u32::MAX, |k| k as u32)
            })
            .collect();
        f.points = points;
        f
    }
}

/// Eq. 15 per particle [1/s]: `(1/ρ_i) Σ_j m (v_j − v_i)·∇_i W_spiky(x_i − x_j)`.
pub fn divergence(pos: &[Vec3], vel: &[Vec3], rho: &[f32], mass: f32, h: f32) -> Vec<f32> {
    let mut grid = CellGrid::new(h);
    let perm = grid.build(pos).to_vec();
    let sorted: Vec<Vec3> = perm.iter().map(|&k| pos[k as usize]).collect();
    let grad_c = -45.0 / (std::f32::consts::PI * h.powi(6));
    let mut out = vec![0.0f32; pos.len()];
    out.par_iter_mut().enumerate().for_each(|(i, o)| {
        let (xi, vi) = (pos[i], vel[i]);
        let mut s = 0.0f32;
        grid.for_each_within(&sorted, xi, h, |k, d2| {
            let j = perm[k] as usize;
            if j == i || d2 <= 1e-12 {
                return;
            }
            let r = d2.sqrt();
            let t = h - r;
            let grad = (xi - pos[j]) * (grad_c * t * t / r);
            s += (vel[j] - vi).dot(grad);
        });
        *o = mass * s / rho[i];
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lattice of water, spacing `d`, over `[0, lx] × [0, ly]`, surface at `top(x)`
    /// above a bed at `bed(x)`, with velocity `v(p)`.
    fn lattice(d: f32, lx: f32, ly: f32, bed: impl Fn(f32) -> f32, top: impl Fn(f32) -> f32, v: impl Fn(Vec3) -> Vec3) -> (Vec<Vec3>, Vec<Vec3>) {
        let (mut pos, mut vel) = (Vec::new(), Vec::new());
        let mut x = 0.5 * d;
        while x < lx {
            let mut y = 0.5 * d;
            while y < ly {
                let mut z = bed(x) + 0.5 * d;
                while z < top(x) {
                    let p = Vec3::new(x, y, z);
                    pos.push(p);
                    vel.push(v(p));
                    z += d;
                }
                y += d;
            }
            x += d;
        }
        (pos, vel)
    }

    fn mass_rho(d: f32) -> (f32, f32) {
        (1000.0 * d * d * d, 1000.0)
    }

    #[test]
    fn divergence_of_a_linear_field_is_its_trace_inside_the_water() {
        let d = 0.1;
        let (pos, vel) = lattice(d, 2.0, 2.0, |_| 0.0, |_| 2.0, |p| Vec3::new(0.5 * p.x, -0.2 * p.y, 0.3 * p.z));
        let (m, r) = mass_rho(d);
        let div = divergence(&pos, &vel, &vec![r; pos.len()], m, 2.0 * d);
        // away from the block's faces the SPH estimate returns 0.5 - 0.2 + 0.3 = 0.6
        let inner: Vec<f32> = pos.iter().zip(&div).filter(|(p, _)| p.min_element() > 0.3 && p.max_element() < 1.7).map(|(_, d)| *d).collect();
        let mean = inner.iter().sum::<f32>() / inner.len() as f32;
        assert!((mean - 0.6).abs() < 0.03, "mean divergence {mean}");
    }

    /// Rankine vortex (core radius rc) with a central drain: inside the core the
    /// water converges (v_r = −k r, divergence −2k) and goes down (v_z = −w);
    /// outside, v_r = −k rc²/r (divergence-free) and v_z = 0.
    #[test]
    fn a_rankine_vortex_with_a_central_sink_is_flagged_at_its_core_only() {
        let (d, l, rc, k, w, gamma) = (0.15f32, 12.0f32, 1.5f32, 1.0f32, 0.4f32, 8.0f32);
        let c = Vec2::splat(l / 2.0);
        let field = |p: Vec3| {
            let q = p.truncate() - c;
            let r = q.length().max(1e-6);
            let (er, et) = (q / r, Vec2::new(-q.y, q.x) / r);
            let (vt, vr, vz) = if r < rc { (gamma * r / (std::f32::consts::TAU * rc * rc), -k * r, -w) } else { (gamma / (std::f32::consts::TAU * r), -k * rc * rc / r, 0.0) };
            (et * vt + er * vr).extend(vz)
        };
        let (pos, vel) = lattice(d, l, l, |_| 0.0, |_| 0.9, field);
        let (m, rho) = mass_rho(d);
        let p = HazardParams { cell: 0.5, divergence_low: -4.0 * k, divergence_high: -0.5 * k, detection_radius: 2.0, ..Default::default() };
        let f = HazardField::compute(&pos, &vel, &vec![rho; pos.len()], m, 2.0 * d, d, Vec2::ZERO, Vec2::splat(l), &[c], &p);
        let (mut core, mut hits, mut false_pos) = (0, 0, 0);
        for cell in 0..f.nx * f.ny {
            let r = (f.center(cell) - c).length();
            if r < 0.7 * rc {
                core += 1;
                hits += f.whirlpool[cell] as usize;
            } else if r > rc + 0.5 && f.whirlpool[cell] {
                false_pos += 1;
            }
        }
        eprintln!("whirlpool: {hits}/{core} core cells flagged, {false_pos} false positives of {} cells", f.nx * f.ny);
        assert!(hits as f32 >= 0.8 * core as f32, "{hits}/{core}");
        assert_eq!(false_pos, 0);
        assert!(f.drop.iter().all(|&x| !x), "no level drop here");
        // the whirlpool area is the disc of DetectionR round the sink, and every flagged cell lies in it
        assert_eq!((f.points[0], f.detection_radius), (c, p.detection_radius));
        assert!((0..f.nx * f.ny).all(|k| f.whirlpool[k] == (f.whirlpool_point[k] != u32::MAX)));
        assert!((0..f.nx * f.ny).filter(|&k| f.whirlpool[k]).all(|k| (f.center(k) - f.points[f.whirlpool_point[k] as usize]).length() <= p.detection_radius));
    }

    /// Uniform flow at 1 m/s over a bed that steps down 0.6 m at x = 6 m; the water
    /// falls over the step (v_z = −2 m/s in 0.5 m after it).
    #[test]
    fn flow_over_a_step_drop_is_flagged_at_the_step_only_and_uniform_flow_not_at_all() {
        let d = 0.1f32;
        let step = 6.0f32;
        let bed = |x: f32| if x < step { 0.0 } else { -0.6 };
        let top = |x: f32| if x < step { 0.8 } else if x < step + 0.5 { 0.8 - 1.2 * (x - step) } else { 0.2 };
        let v = |p: Vec3| Vec3::new(1.0, 0.0, if p.x >= step && p.x < step + 0.5 { -2.0 } else { 0.0 });
        let (pos, vel) = lattice(d, 12.0, 3.0, bed, top, v);
        let (m, rho) = mass_rho(d);
        let p = HazardParams { cell: 0.5, ..Default::default() };
        let f = HazardField::compute(&pos, &vel, &vec![rho; pos.len()], m, 2.0 * d, d, Vec2::ZERO, Vec2::new(12.0, 3.0), &[], &p);
        let flagged: Vec<f32> = (0..f.nx * f.ny).filter(|&c| f.drop[c]).map(|c| f.center(c).x).collect();
        eprintln!("drop flagged in {} cells, x in {:?}", flagged.len(), flagged.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x))));
        assert!(flagged.len() >= f.ny, "the step row is flagged");
        assert!(flagged.iter().all(|&x| (step..step + 0.5).contains(&x)), "only at the step");
        assert!(f.whirlpool.iter().all(|&x| !x));
        eprintln!("disappearance points {:?}, strongest convergence {}", f.points, f.divergence.iter().cloned().fold(f32::INFINITY, f32::min));
        assert!(f.points.is_empty(), "the fall is not a drain: {:?}", f.points);
        // uniform flow: no alarm
        let (pos, vel) = lattice(d, 12.0, 3.0, |_| 0.0, |_| 0.8, |_| Vec3::new(1.0, 0.0, 0.0));
        let f = HazardField::compute(&pos, &vel, &vec![rho; pos.len()], m, 2.0 * d, d, Vec2::ZERO, Vec2::new(12.0, 3.0), &[], &p);
        assert!(f.drop.iter().all(|&x| !x) && f.whirlpool.iter().all(|&x| !x));
    }
}
