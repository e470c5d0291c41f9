//! The 2D shallow-water backend (issue 16): finite volumes on the terrain's
//! raster grid, for floods over a whole town where 3D SPH cannot go.
//!
//! - [`riemann`]: the face flux, Audusse et al. (2004)'s hydrostatic
//!   reconstruction around an HLL Riemann solver: a lake at rest stays at rest
//!   over any bed, and depths stay non-negative (wet/dry fronts);
//! - [`reconstruct`]: second order in space (MUSCL, minmod), with Heun's SSP
//!   Runge–Kutta in time (Shu & Osher 1988), or first order;
//! - [`boundary`]: walls, free outflow, inflow and water-level hydrographs;
//! - [`sources`]: Manning friction (semi-implicit), rainfall;
//! - [`ShallowWater`]: the state, the CFL step and the volume budget.
//!
//! Buildings are blocked cells (reflecting walls on their faces). The step is
//! multi-threaded with rayon over faces and cells, each written by one task,
//! so a run is bit-identical for any thread count. People do not change the
//! flood (one-way coupling).

pub mod boundary;
mod kernel;
pub mod params;
pub mod reconstruct;
pub mod riemann;
pub mod sources;

pub use boundary::{Boundaries, Hydrograph, SideBc};
pub use params::SweParams;

use kernel::Stage;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Water volume in and out of the grid since the start [m³].
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct SweBudget {
    /// Volume that came in through the boundaries (inflow, levels).
    pub boundary_in: f64,
    /// Volume that left through the boundaries.
    pub boundary_out: f64,
    /// Volume of rain.
    pub rain: f64,
    /// Volume added by clipping round-off negative depths to zero (≈ 0).
    pub clipped: f64,
}

/// The shallow-water state on an `nx × ny` grid of square cells.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ShallowWater {
    /// Solver parameters.
    pub params: SweParams,
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Cell edge [m].
    pub cell: f64,
    /// Lower-left corner of cell (0, 0) [m].
    pub origin: [f64; 2],
    /// Bed elevation per cell, row-major (`j * nx + i`) [m].
    pub bed: Vec<f64>,
    /// Cells that are not water (buildings).
    pub blocked: Vec<bool>,
    /// Depth [m].
    pub h: Vec<f64>,
    /// x discharge per unit width [m²/s].
    pub hu: Vec<f64>,
    /// y discharge per unit width [m²/s].
    pub hv: Vec<f64>,
    /// The four sides.
    pub boundaries: Boundaries,
    /// Rainfall [mm/h] over time.
    pub rain: Hydrograph,
    /// Simulated time [s].
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// The last step [s].
    pub last_dt: f64,
    /// Volume budget.
    pub budget: SweBudget,
    #[serde(skip)]
    work: Work,
    /// Sweep quiet dry blocks of rows too (the reference the skip is tested against).
    #[serde(skip)]
    pub(crate) full_sweep: bool,
    /// Run the baseline x86-64 build of the stage even where AVX2 is there
    /// (the reference the AVX2 build is tested against).
    #[serde(skip)]
    pub(crate) baseline_isa: bool,
}

/// Scratch arrays of the step, kept between steps (no allocation per step):
/// the two Runge–Kutta stages' states.
#[derive(Debug, Clone, Default)]
struct Work {
    stage1: [Vec<f64>; 3],
    stage2: [Vec<f64>; 3],
}

impl ShallowWater {
    /// A dry grid over `bed` [m] (`nx * ny`, row-major), walls all round.
    pub fn new(params: SweParams, nx: usize, ny: usize, cell: f64, origin: [f64; 2], bed: Vec<f64>) -> crate::Result<Self> {
        params.check()?;
        if nx == 0 || ny == 0 || bed.len() != nx * ny {
            return Err(crate::FloodcrowdError::invalid("swe.bed", bed.len(), format!("nx * ny = {} cells", nx * ny)));
        }
        if !(cell > 0.0 && cell.is_finite()) {
            return Err(crate::FloodcrowdError::invalid("swe.cell", cell, "a cell edge > 0 [m]"));
        }
        let n = nx * ny;
        Ok(ShallowWater {
            params,
            nx,
            ny,
            cell,
            origin,
            bed,
            blocked: vec![false; n],
            h: vec![0.0; n],
            hu: vec![0.0; n],
            hv: vec![0.0; n],
            boundaries: Boundaries::default(),
            rain: Hydrograph(Vec::new()),
            time: 0.0,
            steps: 0,
            last_dt: 0.0,
            budget: SweBudget::default(),
            work: Work::default(),
            full_sweep: false,
            baseline_isa: false,
        })
    }

    /// Still water up to the surface `level` [m] wherever the bed is lower.
    pub fn fill_to_level(&mut self, level: f64) {
        for k in 0..self.h.len() {
            self.h[k] = if self.blocked[k] { 0.0 } else { (level - self.bed[k]).max(0.0) };
            self.hu[k] = 0.0;
            self.hv[k] = 0.0;
        }
    }

    /// Largest flow speed of the wet cells [m/s].
    pub fn max_speed(&self) -> f64 {
        let dry = self.params.dry_depth;
        (0..self.h.len())
            .into_par_iter()
            .map(|k| if self.h[k] > dry { self.hu[k].hypot(self.hv[k]) / self.h[k] } else { 0.0 })
            .reduce(|| 0.0, f64::max)
    }

    /// Centre of cell `k` (row-major) [m].
    pub fn centre(&self, k: usize) -> [f64; 2] {
        [self.origin[0] + ((k % self.nx) as f64 + 0.5) * self.cell, self.origin[1] + ((k / self.nx) as f64 + 0.5) * self.cell]
    }

    /// Water volume on the grid [m³].
    pub fn volume(&self) -> f64 {
        self.h.iter().sum::<f64>() * self.cell * self.cell
    }

    /// Depth [m] and velocity (u, v) [m/s] at (x, y) [m], bilinear between cell
    /// centres over the open cells only: a blocked corner (a building) is left
    /// out and the other weights are renormalised, so a person beside a wall
    /// senses the water beside it (issue 31: dropping the blocked corners
    /// without renormalising, a person 0.3 m from a wall in uniform 1 m of water
    /// on 5 m cells sensed 0.56 m). A dry open corner counts as dry (depth 0:
    /// at the flood's edge the depth tapers), but carries no velocity: the
    /// velocity is renormalised over the wet corners. With all four corners
    /// blocked, the nearest open cell of the 4 × 4 around the point gives the
    /// values; none open: dry and still.
    pub fn sample(&self, x: f64, y: f64) -> (f64, f64, f64) {
        let fx = ((x - self.origin[0]) / self.cell - 0.5).clamp(0.0, (self.nx - 1) as f64);
        let fy = ((y - self.origin[1]) / self.cell - 0.5).clamp(0.0, (self.ny - 1) as f64);
        let (i0, j0) = (fx.floor() as usize, fy.floor() as usize);
        let (i1, j1) = ((i0 + 1).min(self.nx - 1), (j0 + 1).min(self.ny - 1));
        let (tx, ty) = (fx - i0 as f64, fy - j0 as f64);
        let dry = self.params.dry_depth;
        let (mut h, mut wh, mut u, mut v, mut wu) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (i, j, w) in [(i0, j0, (1.0 - tx) * (1.0 - ty)), (i1, j0, tx * (1.0 - ty)), (i0, j1, (1.0 - tx) * ty), (i1, j1, tx * ty)] {
            let k = j * self.nx + i;
            if self.blocked[k] {
                continue;
            }
            wh += w;
            if self.h[k] > dry {
                h += w * self.h[k];
                u += w * self.hu[k] / self.h[k];
                v += w * self.hv[k] / self.h[k];
                wu += w;
            }
        }
        if wh > 1e-12 {
            let (u, v) = if wu > 1e-12 { (u / wu, v / wu) } else { (0.0, 0.0) };
            return (h / wh, u, v);
        }
        // every corner blocked (the point lies in a building's cells): the nearest open cell
        let (cx, cy) = (fx + 0.5, fy + 0.5); // the point in cell units
        let mut best: Option<(f64, usize)> = None;
        for j in j0.saturating_sub(1)..(j0 + 3).min(self.ny) {
            for i in i0.saturating_sub(1)..(i0 + 3).min(self.nx) {
                let k = j * self.nx + i;
                let d2 = (i as f64 + 0.5 - cx).powi(2) + (j as f64 + 0.5 - cy).powi(2);
                if !self.blocked[k] && best.is_none_or(|(b, _)| d2 < b) {
                    best = Some((d2, k));
                }
            }
        }
        match best {
            Some((_, k)) if self.h[k] > dry => (self.h[k], self.hu[k] / self.h[k], self.hv[k] / self.h[k]),
            _ => (0.0, 0.0, 0.0),
        }
    }

    /// The unit discharge [m²/s] of each inflow side (west, east, south,
    /// north) at `t` [s]: its discharge spread evenly over its open cells.
    pub fn inflow_unit_discharge(&self, t: f64) -> [f64; 4] {
        let (nx, ny) = (self.nx, self.ny);
        let open = |i: usize, j: usize| !self.blocked[j * nx + i];
        let unit = |bc: &SideBc, cells: usize| match bc {
            SideBc::Inflow { discharge } if cells > 0 => discharge.at(t) / (cells as f64 * self.cell),
            _ => 0.0,
        };
        let b = &self.boundaries;
        [
            unit(&b.west, (0..ny).filter(|&j| open(0, j)).count()),
            unit(&b.east, (0..ny).filter(|&j| open(nx - 1, j)).count()),
            unit(&b.south, (0..nx).filter(|&i| open(i, 0)).count()),
            unit(&b.north, (0..nx).filter(|&i| open(i, ny - 1)).count()),
        ]
    }

    /// The CFL step [s] of the current state (the inflow sides' own waves,
    /// at the critical depth of their discharge, included).
    pub fn stable_dt(&self) -> f64 {
        let g = self.params.gravity;
        let dry = self.params.dry_depth;
        let inv = self.cell.recip();
        let rate = (0..self.h.len())
            .into_par_iter()
            .map(|k| {
                let h = self.h[k];
                if h <= dry {
                    return 0.0;
                }
                let c = (g * h).sqrt();
                ((self.hu[k] / h).abs() + c) * inv + ((self.hv[k] / h).abs() + c) * inv
            })
            .reduce(|| 0.0, f64::max);
        // a side held at a level: the wave it sends into its edge cells
        let (nx, ny) = (self.nx, self.ny);
        let b = &self.boundaries;
        let level_rate = |bc: &SideBc, cells: &mut dyn Iterator<Item = usize>| -> f64 {
            match bc {
                SideBc::Level { level } => {
                    let eta = level.at(self.time);
                    cells
                        .filter(|&k| !self.blocked[k])
                        .map(|k| {
                            let c = (g * (eta - self.bed[k]).max(0.0)).sqrt();
                            let u = if self.h[k] > dry { (self.hu[k].abs() + self.hv[k].abs()) / self.h[k] } else { 0.0 };
                            2.0 * (u + 2.0 * c) * inv
                        })
                        .fold(0.0, f64::max)
                }
                _ => 0.0,
            }
        };
        let rate = rate
            .max(level_rate(&b.west, &mut (0..ny).map(|j| j * nx)))
            .max(level_rate(&b.east, &mut (0..ny).map(|j| j * nx + nx - 1)))
            .max(level_rate(&b.south, &mut (0..nx)))
            .max(level_rate(&b.north, &mut (0..nx).map(|i| (ny - 1) * nx + i)));
        let rate = self.inflow_unit_discharge(self.time).iter().fold(rate, |r, &q| {
            if q > 0.0 {
                let hc = (q * q / g).cbrt();
                r.max(2.0 * (q / hc + (g * hc).sqrt()) * inv)
            } else {
                r
            }
        });
        if rate > 0.0 {
            (self.params.cfl / rate).min(self.params.max_dt)
        } else {
            self.params.max_dt
        }
    }

    /// One step of at most `max_dt` [s]; returns the step taken [s].
    pub fn step(&mut self, max_dt: f64) -> f64 {
        let dt = self.stable_dt().min(max_dt);
        let t = self.time;
        let mut w = std::mem::take(&mut self.work);
        let n = self.h.len();
        for v in w.stage1.iter_mut().chain(w.stage2.iter_mut()) {
            v.resize(n, 0.0);
        }
        // U¹ = U + dt L(U)
        let u = [&self.h[..], &self.hu[..], &self.hv[..]];
        let [a, b, c] = &mut w.stage1;
        let (i1, o1) = self.stage(&Stage { base: u, inp: u, dt, heun: false, t }, [a, b, c]);
        let fresh = if self.params.second_order {
            // Heun: U = (U + U¹ + dt L(U¹)) / 2
            let u = [&self.h[..], &self.hu[..], &self.hv[..]];
            let u1 = [&w.stage1[0][..], &w.stage1[1][..], &w.stage1[2][..]];
            let [a, b, c] = &mut w.stage2;
            let (i2, o2) = self.stage(&Stage { base: u, inp: u1, dt, heun: true, t: t + dt }, [a, b, c]);
            self.budget.boundary_in += 0.5 * dt * (i1 + i2);
            self.budget.boundary_out += 0.5 * dt * (o1 + o2);
            &mut w.stage2
        } else {
            self.budget.boundary_in += dt * i1;
            self.budget.boundary_out += dt * o1;
            &mut w.stage1
        };
        std::mem::swap(&mut self.h, &mut fresh[0]);
        std::mem::swap(&mut self.hu, &mut fresh[1]);
        std::mem::swap(&mut self.hv, &mut fresh[2]);
        self.work = w;
        sources::clip_and_friction(self, dt);
        sources::rain(self, t, dt);
        self.time += dt;
        self.steps += 1;
        self.last_dt = dt;
        dt
    }

    /// Step until `t_end` [s] (the last step shortened to land on it).
    pub fn advance_to(&mut self, t_end: f64) {
        while self.time < t_end - 1e-12 {
            self.step(t_end - self.time);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Advance `a` to `t` [s] with the skips and a copy of it with the full
    /// sweep, assert both give the same bits (state, steps, budget), and
    /// return the first.
    fn same_bits_as_the_full_sweep(mut a: ShallowWater, t: f64) -> ShallowWater {
        let mut b = a.clone();
        b.full_sweep = true;
        a.advance_to(t);
        b.advance_to(t);
        assert_eq!(a.steps, b.steps);
        assert!(a.h == b.h && a.hu == b.hu && a.hv == b.hv, "the skip changed the flow");
        assert_eq!(a.budget, b.budget);
        a
    }

    /// The AVX2 build of the stage and the baseline one give the same bits:
    /// a dam break over a bumpy bed with buildings, a wall, a level side
    /// and an outflow, at second and at first order.
    #[test]
    fn the_vector_build_changes_no_bit() {
        for second_order in [false, true] {
            let (nx, ny, cell) = (37, 23, 1.0);
            let bed: Vec<f64> = (0..nx * ny).map(|k| 0.05 * ((k % nx) as f64 * 0.7).sin() + 0.01 * (k / nx) as f64).collect();
            let params = SweParams { second_order, manning: 0.02, ..SweParams::default() };
            let mut a = ShallowWater::new(params, nx, ny, cell, [0.0, 0.0], bed).unwrap();
            a.boundaries.west = SideBc::Level { level: Hydrograph(vec![(0.0, 0.6), (5.0, 0.9)]) };
            a.boundaries.east = SideBc::Outflow;
            for k in 0..nx * ny {
                let (i, j) = (k % nx, k / nx);
                a.h[k] = if i < 12 { (0.7 - a.bed[k]).max(0.0) } else { 0.0 };
                if (20..24).contains(&i) && (8..12).contains(&j) || (i == 30 && j == 0) {
                    a.blocked[k] = true;
                    a.h[k] = 0.0;
                }
            }
            let mut b = a.clone();
            b.baseline_isa = true;
            a.advance_to(6.0);
            b.advance_to(6.0);
            assert_eq!(a.steps, b.steps);
            assert!(a.h == b.h && a.hu == b.hu && a.hv == b.hv, "the vector build changed the flow");
            assert!(a.h.iter().filter(|&&d| d > 0.0).count() > nx * ny / 2, "the flood spread");
        }
    }

    /// A flood in a band of rows (a dam break along x between dry banks that
    /// rise in y, a level side bringing more): skipping the dry blocks of rows
    /// gives the bits of the full sweep.
    #[test]
    fn skipping_dry_rows_changes_no_bit() {
        let (nx, ny, cell) = (60, 64, 1.0);
        let bed: Vec<f64> = (0..nx * ny).map(|k| 0.1 * ((k / nx) as f64 - 32.0).abs()).collect();
        let mut a = ShallowWater::new(SweParams::default(), nx, ny, cell, [0.0, 0.0], bed).unwrap();
        a.boundaries.west = SideBc::Level { level: Hydrograph(vec![(0.0, 0.5), (20.0, 1.2)]) };
        a.boundaries.east = SideBc::Outflow;
        for k in 0..nx * ny {
            if k % nx < 20 {
                a.h[k] = (0.8 - a.bed[k]).max(0.0);
            }
        }
        let a = same_bits_as_the_full_sweep(a, 30.0);
        let dry_rows = (0..ny).filter(|&j| (0..nx).all(|i| a.h[j * nx + i] == 0.0)).count();
        assert!(dry_rows >= 16, "the test has dry rows to skip: {dry_rows}");
    }

    /// A column of water released in the middle of a closed basin over a
    /// bumpy bed, with a building: skipping the dry columns of each block of
    /// rows (and the dry blocks) gives the bits of the full sweep, and there
    /// were dry columns to skip.
    #[test]
    fn skipping_dry_columns_changes_no_bit() {
        let (nx, ny, cell) = (80, 40, 1.0);
        let bed: Vec<f64> = (0..nx * ny).map(|k| 0.05 * ((k % nx) as f64 * 0.3).sin() + 0.002 * (k / nx) as f64).collect();
        let mut a = ShallowWater::new(SweParams::default(), nx, ny, cell, [0.0, 0.0], bed).unwrap();
        for k in 0..nx * ny {
            let (i, j) = (k % nx, k / nx);
            if (35..45).contains(&i) && (15..25).contains(&j) {
                a.h[k] = 1.0;
            }
            if (50..53).contains(&i) && (18..22).contains(&j) {
                a.blocked[k] = true;
                a.h[k] = 0.0;
            }
        }
        let a = same_bits_as_the_full_sweep(a, 4.0);
        let wet_cols = (0..nx).filter(|&i| (0..ny).any(|j| a.h[j * nx + i] > 0.0)).count();
        assert!(wet_cols > 20 && wet_cols < nx - 10, "the test has dry columns to skip: {wet_cols} wet of {nx}");
    }

    /// Issue 31: in uniform water 1 m deep at 1 m/s, a person beside a
    /// building senses 1 m at 1 m/s at every distance from its wall, on 5 m
    /// cells whose centres lie on either side of the wall.
    #[test]
    fn beside_a_building_the_sensed_water_is_the_water_there() {
        let (nx, ny, cell) = (20, 20, 5.0);
        let mut a = ShallowWater::new(SweParams::default(), nx, ny, cell, [0.0, 0.0], vec![0.0; nx * ny]).unwrap();
        for k in 0..nx * ny {
            let (i, j) = (k % nx, k / nx);
            // a building over cells i in 8..12, j in 8..12: its west wall at x = 40 m
            if (8..12).contains(&i) && (8..12).contains(&j) {
                a.blocked[k] = true;
            } else {
                a.h[k] = 1.0;
                a.hu[k] = 1.0;
            }
        }
        for gap in [0.3, 0.5, 1.0, 2.0] {
            for y in [41.0, 47.5, 52.5, 58.0] {
                let (h, u, v) = a.sample(40.0 - gap, y);
                assert!(
                    (h - 1.0).abs() < 0.05 && (u - 1.0).abs() < 0.05 && v.abs() < 1e-9,
                    "{gap} m from the wall at y = {y}: {h} m, ({u}, {v}) m/s"
                );
            }
        }
        // 3.5 m into the building's cells (all four corners blocked): the nearest open cell's water;
        // at its middle, more than a cell from any open one: dry and still
        assert_eq!(a.sample(43.5, 47.5), (1.0, 1.0, 0.0));
        assert_eq!(a.sample(50.0, 50.0), (0.0, 0.0, 0.0));
        // at a wet/dry edge the depth tapers and the velocity is the wet cells'
        a.h[0] = 0.0;
        a.hu[0] = 0.0;
        let (h, u, _) = a.sample(5.0, 2.5);
        assert!((h - 0.5).abs() < 1e-9 && (u - 1.0).abs() < 1e-9, "{h} {u}");
    }

    /// Issue 31: a 1 km channel on a 0.003 slope (Manning n = 0.035, 5 m
    /// cells) fed at its normal discharge for 1.0 m (q = h^{5/3} S^{1/2} / n)
    /// holds its normal depth within 5 % over its last 100 m at 1800 s,
    /// through the outflow side, at first and second order and on slopes of
    /// 0.001-0.01 (each with its own normal discharge; 6 % at 0.01 and second
    /// order). By zero gradient alone: 1.64-1.72 m at 0.001.
    #[test]
    fn an_outflow_side_on_a_slope_keeps_the_normal_depth() {
        let (nx, ny, cell, n) = (200, 3, 5.0, 0.035);
        for second_order in [false, true] {
            for slope in [0.001f64, 0.003, 0.01] {
                let q = slope.sqrt() / n; // unit discharge at 1 m deep [m²/s]
                let bed: Vec<f64> = (0..nx * ny).map(|k| slope * (nx as f64 - (k % nx) as f64 - 0.5) * cell).collect();
                let params = SweParams { second_order, manning: n, ..SweParams::default() };
                let mut a = ShallowWater::new(params, nx, ny, cell, [0.0, 0.0], bed).unwrap();
                a.boundaries.west = SideBc::Inflow { discharge: Hydrograph(vec![(0.0, q * ny as f64 * cell)]) };
                a.boundaries.east = SideBc::Outflow;
                for k in 0..nx * ny {
                    a.h[k] = 1.0;
                    a.hu[k] = q;
                }
                a.advance_to(1800.0);
                let last: Vec<f64> = (0..nx * ny).filter(|k| k % nx >= nx - 20).map(|k| a.h[k]).collect();
                let (lo, hi) = last.iter().fold((f64::MAX, f64::MIN), |(l, h), &v| (l.min(v), h.max(v)));
                // (0.01 at second order: 1.000-1.051 m, the edge cell's surface slope is zero
                // there and its bed's drive half; measured, the only case beyond 5 %)
                let tol = if slope > 0.005 && second_order { 0.06 } else { 0.05 };
                assert!(lo > 1.0 - tol && hi < 1.0 + tol, "slope {slope}, second order {second_order}: last 100 m {lo:.3}-{hi:.3} m deep");
            }
        }
    }
}
