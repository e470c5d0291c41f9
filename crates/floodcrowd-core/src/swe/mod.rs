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
pub mod params;
pub mod reconstruct;
pub mod riemann;
pub mod sources;

pub use boundary::{Boundaries, Hydrograph, SideBc};
pub use params::SweParams;

use rayon::prelude::*;
use reconstruct::slope;
use riemann::{face_flux, FaceFlux, Side};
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
}

/// Scratch arrays of the step, kept between steps (no allocation per step).
#[derive(Debug, Clone, Default)]
struct Work {
    prim: Vec<[f64; 4]>,
    faces: Vec<Faces>,
    xf: Vec<FaceFlux>,
    yf: Vec<FaceFlux>,
    d1: Vec<[f64; 3]>,
    d2: Vec<[f64; 3]>,
    saved: Vec<[f64; 3]>,
}

/// Face states of one cell (west, east, south, north), with the centre's.
#[derive(Debug, Clone, Copy, Default)]
struct Faces {
    // [h, z, u, v] at each face
    w: [f64; 4],
    e: [f64; 4],
    s: [f64; 4],
    n: [f64; 4],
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

    /// Water volume on the grid [m³].
    pub fn volume(&self) -> f64 {
        self.h.iter().sum::<f64>() * self.cell * self.cell
    }

    /// Depth [m] and velocity (u, v) [m/s] at (x, y) [m], bilinear between cell
    /// centres (blocked and dry cells count as dry and still).
    pub fn sample(&self, x: f64, y: f64) -> (f64, f64, f64) {
        let fx = ((x - self.origin[0]) / self.cell - 0.5).clamp(0.0, (self.nx - 1) as f64);
        let fy = ((y - self.origin[1]) / self.cell - 0.5).clamp(0.0, (self.ny - 1) as f64);
        let (i0, j0) = (fx.floor() as usize, fy.floor() as usize);
        let (i1, j1) = ((i0 + 1).min(self.nx - 1), (j0 + 1).min(self.ny - 1));
        let (tx, ty) = (fx - i0 as f64, fy - j0 as f64);
        let mut out = (0.0, 0.0, 0.0);
        for (i, j, w) in [(i0, j0, (1.0 - tx) * (1.0 - ty)), (i1, j0, tx * (1.0 - ty)), (i0, j1, (1.0 - tx) * ty), (i1, j1, tx * ty)] {
            let k = j * self.nx + i;
            if !self.blocked[k] && self.h[k] > self.params.dry_depth {
                out.0 += w * self.h[k];
                out.1 += w * self.hu[k] / self.h[k];
                out.2 += w * self.hv[k] / self.h[k];
            }
        }
        out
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
        let mut work = std::mem::take(&mut self.work);
        let n = self.h.len();
        work.saved.resize(n, [0.0; 3]);
        {
            let (h, hu, hv) = (&self.h, &self.hu, &self.hv);
            work.saved.par_iter_mut().enumerate().for_each(|(k, s)| *s = [h[k], hu[k], hv[k]]);
        }
        let (i1, o1) = self.rhs(t, &mut work, false);
        self.apply(&work.d1, dt);
        if self.params.second_order {
            // Heun: U¹ = U + dt L(U); U = (U + U¹ + dt L(U¹)) / 2
            let (i2, o2) = self.rhs(t + dt, &mut work, true);
            let (saved, d2) = (&work.saved, &work.d2);
            let (h, hu, hv) = (&mut self.h, &mut self.hu, &mut self.hv);
            h.par_iter_mut().zip(hu.par_iter_mut()).zip(hv.par_iter_mut()).enumerate().for_each(|(k, ((a, b), c))| {
                *a = 0.5 * (saved[k][0] + *a + dt * d2[k][0]);
                *b = 0.5 * (saved[k][1] + *b + dt * d2[k][1]);
                *c = 0.5 * (saved[k][2] + *c + dt * d2[k][2]);
            });
            self.budget.boundary_in += 0.5 * dt * (i1 + i2);
            self.budget.boundary_out += 0.5 * dt * (o1 + o2);
        } else {
            self.budget.boundary_in += dt * i1;
            self.budget.boundary_out += dt * o1;
        }
        self.work = work;
        self.clip();
        sources::manning(self, dt);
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

    fn apply(&mut self, d: &[[f64; 3]], dt: f64) {
        let (h, hu, hv) = (&mut self.h, &mut self.hu, &mut self.hv);
        h.par_iter_mut().zip(hu.par_iter_mut()).zip(hv.par_iter_mut()).enumerate().for_each(|(k, ((a, b), c))| {
            *a += dt * d[k][0];
            *b += dt * d[k][1];
            *c += dt * d[k][2];
        });
    }

    /// Round-off negative depths to zero (counted), dry cells still.
    fn clip(&mut self) {
        let dry = self.params.dry_depth;
        let mut added = 0.0;
        for k in 0..self.h.len() {
            if self.h[k] < 0.0 {
                added -= self.h[k];
                self.h[k] = 0.0;
            }
            if self.h[k] <= dry {
                self.hu[k] = 0.0;
                self.hv[k] = 0.0;
            }
        }
        self.budget.clipped += added * self.cell * self.cell;
    }

    /// The face states of every cell: first order, or MUSCL with minmod slopes
    /// of h, η = h + z, u and v (the face bed is η − h, Audusse et al. 2004).
    fn faces(&self, work: &mut Work) {
        let (nx, ny) = (self.nx, self.ny);
        let dry = self.params.dry_depth;
        work.prim.resize(nx * ny, [0.0; 4]);
        work.prim.par_iter_mut().enumerate().for_each(|(k, p)| {
            let h = self.h[k];
            let (u, v) = if h > dry { (self.hu[k] / h, self.hv[k] / h) } else { (0.0, 0.0) };
            *p = [h, h + self.bed[k], u, v];
        });
        let prim = &work.prim;
        let second = self.params.second_order;
        work.faces.resize(nx * ny, Faces::default());
        let blocked = &self.blocked;
        work.faces.par_chunks_mut(nx).enumerate().for_each(|(j, row)| {
            for (i, out) in row.iter_mut().enumerate() {
                let k = j * nx + i;
                let p = prim[k];
                // neighbours that are water cells (not a building, not beyond the edge)
                let w = (i > 0 && !blocked[k - 1]).then(|| prim[k - 1]);
                let e = (i + 1 < nx && !blocked[k + 1]).then(|| prim[k + 1]);
                let s = (j > 0 && !blocked[k - nx]).then(|| prim[k - nx]);
                let n = (j + 1 < ny && !blocked[k + nx]).then(|| prim[k + nx]);
                let dry = |q: Option<[f64; 4]>| q.is_none_or(|q| q[0] <= 0.0);
                if p[0] <= 0.0 && dry(w) && dry(e) && dry(s) && dry(n) {
                    // dry among dry: no flux can cross any of its faces
                    let f = [0.0, p[1], 0.0, 0.0];
                    *out = Faces { w: f, e: f, s: f, n: f };
                    continue;
                }
                let mut sx = [0.0; 4];
                let mut sy = [0.0; 4];
                if second {
                    for c in 0..4 {
                        sx[c] = slope(w.map(|q| q[c]), p[c], e.map(|q| q[c]));
                        sy[c] = slope(s.map(|q| q[c]), p[c], n.map(|q| q[c]));
                    }
                }
                // [h, z, u, v] at a face: h and η extrapolated, z = η − h
                let face = |d: &[f64; 4], sign: f64| {
                    let h = (p[0] + sign * 0.5 * d[0]).max(0.0);
                    let eta = p[1] + sign * 0.5 * d[1];
                    [h, eta - h, p[2] + sign * 0.5 * d[2], p[3] + sign * 0.5 * d[3]]
                };
                *out = Faces { w: face(&sx, -1.0), e: face(&sx, 1.0), s: face(&sy, -1.0), n: face(&sy, 1.0) };
            }
        });
    }

    /// The right-hand side L(U) at time `t` [s] into `work.d1` (or `d2` when
    /// `second_stage`); returns the volume rates in and out through the
    /// domain's edge [m³/s].
    fn rhs(&self, t: f64, work: &mut Work, second_stage: bool) -> (f64, f64) {
        let (nx, ny) = (self.nx, self.ny);
        let g = self.params.gravity;
        self.faces(work);
        let f = &work.faces;
        let open = |i: usize, j: usize| !self.blocked[j * nx + i];
        let b = &self.boundaries;
        let [qw, qe, qs, qn] = self.inflow_unit_discharge(t);
        const NONE: FaceFlux = FaceFlux { left: [0.0; 3], right: [0.0; 3] };
        // face flux in the face frame (normal along +x or +y) between the cells
        // below/left (`a`) and above/right (`bb`) of it; None: no cell there
        let flux = |a: Option<[f64; 4]>, bb: Option<[f64; 4]>, lo: (&SideBc, f64), hi: (&SideBc, f64), normal_x: bool| -> FaceFlux {
            // [h, z, u, v] → Side in the frame of this face
            let side = |s: [f64; 4]| {
                if normal_x {
                    Side { h: s[0], z: s[1], un: s[2], ut: s[3] }
                } else {
                    Side { h: s[0], z: s[1], un: s[3], ut: s[2] }
                }
            };
            match (a, bb) {
                (Some(l), Some(r)) => face_flux(side(l), side(r), g),
                (Some(l), None) => {
                    let s = side(l);
                    if let SideBc::Inflow { .. } = hi.0 {
                        return boundary::inflow_flux(hi.1, s.h, -1.0, g);
                    }
                    let (h, z, un, ut) = boundary::ghost(hi.0, s.h, s.z, s.un, s.ut, t);
                    face_flux(s, Side { h, z, un, ut }, g)
                }
                (None, Some(r)) => {
                    let s = side(r);
                    if let SideBc::Inflow { .. } = lo.0 {
                        return boundary::inflow_flux(lo.1, s.h, 1.0, g);
                    }
                    let (h, z, un, ut) = boundary::ghost(lo.0, s.h, s.z, -s.un, s.ut, t);
                    face_flux(Side { h, z, un: -un, ut }, s, g)
                }
                (None, None) => NONE,
            }
        };
        let wall = SideBc::Wall;
        // x faces: (nx + 1) per row; face i lies west of cell i
        work.xf.resize((nx + 1) * ny, NONE);
        work.xf.par_chunks_mut(nx + 1).enumerate().for_each(|(j, row)| {
            for (i, out) in row.iter_mut().enumerate() {
                let a = (i > 0 && open(i - 1, j)).then(|| f[j * nx + i - 1].e);
                let c = (i < nx && open(i, j)).then(|| f[j * nx + i].w);
                let lo = if i == 0 { (&b.west, qw) } else { (&wall, 0.0) };
                let hi = if i == nx { (&b.east, qe) } else { (&wall, 0.0) };
                *out = flux(a, c, lo, hi, true);
            }
        });
        // y faces: ny + 1 rows of nx; face row j lies south of cell row j
        work.yf.resize(nx * (ny + 1), NONE);
        work.yf.par_chunks_mut(nx).enumerate().for_each(|(j, row)| {
            for (i, out) in row.iter_mut().enumerate() {
                let a = (j > 0 && open(i, j - 1)).then(|| f[(j - 1) * nx + i].n);
                let c = (j < ny && open(i, j)).then(|| f[j * nx + i].s);
                let lo = if j == 0 { (&b.south, qs) } else { (&wall, 0.0) };
                let hi = if j == ny { (&b.north, qn) } else { (&wall, 0.0) };
                *out = flux(a, c, lo, hi, false);
            }
        });
        let inv = self.cell.recip();
        let second = self.params.second_order;
        let (xf, yf) = (&work.xf, &work.yf);
        let d = if second_stage { &mut work.d2 } else { &mut work.d1 };
        d.resize(nx * ny, [0.0; 3]);
        d.par_chunks_mut(nx).enumerate().for_each(|(j, row)| {
            for (i, out) in row.iter_mut().enumerate() {
                let k = j * nx + i;
                if self.blocked[k] {
                    *out = [0.0; 3];
                    continue;
                }
                let west = xf[j * (nx + 1) + i].right;
                let east = xf[j * (nx + 1) + i + 1].left;
                let south = yf[j * nx + i].right;
                let north = yf[(j + 1) * nx + i].left;
                // x faces carry (mass, x-mom, y-mom), y faces (mass, y-mom, x-mom)
                let mut r = [
                    -(east[0] - west[0]) * inv - (north[0] - south[0]) * inv,
                    -(east[1] - west[1]) * inv - (north[2] - south[2]) * inv,
                    -(east[2] - west[2]) * inv - (north[1] - south[1]) * inv,
                ];
                if second {
                    // the centred bed source of the second-order scheme (Audusse et al. 2004, eq. 3.11)
                    let c = &f[k];
                    r[1] += 0.5 * g * (c.w[0] + c.e[0]) * (c.w[1] - c.e[1]) * inv;
                    r[2] += 0.5 * g * (c.s[0] + c.n[0]) * (c.s[1] - c.n[1]) * inv;
                }
                *out = r;
            }
        });
        // volume rates through the domain's edge [m³/s]
        let (mut inflow, mut outflow) = (0.0, 0.0);
        let mut edge = |m: f64| {
            if m > 0.0 {
                inflow += m * self.cell;
            } else {
                outflow -= m * self.cell;
            }
        };
        for j in 0..ny {
            edge(xf[j * (nx + 1)].right[0]);
            edge(-xf[j * (nx + 1) + nx].left[0]);
        }
        for i in 0..nx {
            edge(yf[i].right[0]);
            edge(-yf[ny * nx + i].left[0]);
        }
        (inflow, outflow)
    }
}
