//! Hazard detection (SPEC §S7, the paper's §P4.3): flow statistics per map
//! cell and the two detectors, as pure functions of water particles.
//!
//! Per cell (a column of `cell × cell` [m] over the domain's x–y), from the water
//! column of [`column`] (spray left out): depth (the cell's water volume per unit
//! area), the depth-averaged velocity, the water surface `bed + depth`, and from
//! central differences of the depth-averaged velocity over the cell grid its
//! horizontal divergence `∂u/∂x + ∂v/∂y` and vertical vorticity `∂v/∂x − ∂u/∂y`.
//! The paper's eq. 15 takes the full 3D SPH divergence; in (nearly)
//! incompressible water that is the solver's compressibility error, not the
//! water disappearing (issue 13). By continuity of the depth-averaged flow,
//! `∇_h·(D u) = −∂D/∂t − q_drain`: where the depth varies slowly, the
//! divergence of the depth-averaged velocity `∇_h·u` (what is computed) is what
//! the water going down a drain makes.
//!
//! - **Whirlpool**: (a) the cell's flow trends downward (`v_z < 0`), (b) its
//!   horizontal divergence lies in `[divergence_low, divergence_high]`, (c) it
//!   lies within `detection_radius` of a water "disappearance point" that the
//!   water turns round: the given sinks/drains and every local minimum of the
//!   divergence below `divergence_low` (up to [`MAX_POINTS`], strongest first; not
//!   within `detection_radius` of a level drop: water converging at the foot of a
//!   fall reappears below it), each kept only if the mean tangential velocity
//!   of the water round it, the depth-weighted mean of `u · t̂` over the wet
//!   cells within `detection_radius` (`t̂` the anticlockwise tangent about the
//!   point; for a vortex this is the circulation per unit length of circle,
//!   `Γ(r)/(2π r)`, averaged over the disc), is at least `swirl_speed`. This is the rotation criterion SPEC §S7 lacks: a drain
//!   without spin, a fall or a bend converge without turning round a point.
//! - **Sudden water-level change**: (a) the downward speed exceeds `fall_limit`
//!   (eq. 16, `v·(0, 0, −1) > FallLimit`), (b) along the flow the surface falls by
//!   more than `drop_limit` over the cell's 3 × 3 neighbourhood: the highest
//!   surface of the cell and its upstream neighbours above the lowest of the
//!   cell and its downstream neighbours (wet cells; up/downstream by the cell's
//!   flow direction). A wave crest moving over still water is not a fall.
//!
//! A cell flagged as a level drop is not also flagged as a whirlpool; within
//! `detection_radius` of a given drain no cell is a level drop: the water falling
//! toward it is the whirlpool's funnel, not a fall of the bed. Only wet cells
//! take part (at least half a layer of water: a few particles are not a column).
//!
//! `hazard` depends on `grid` only; `sim` runs it on its own schedule.

pub mod column;

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

/// Most disappearance points found from the flow per refresh (given drains come on top).
pub const MAX_POINTS: usize = 8;

crate::declare_params! {
    /// Detector thresholds and the map cell (`[hazard]`, SPEC §S7 names).
    pub struct HazardParams in "hazard" {
        /// Map cell edge of the hazard fields
        cell: f32 = 1.0, unit "m", gt 0.0;
        /// DivergenceL: lower end of the whirlpool warning interval (below divergence_high)
        divergence_low: f32 = -4.0, unit "1/s";
        /// DivergenceH: upper end of the whirlpool warning interval (of the depth-averaged flow)
        divergence_high: f32 = -0.1, unit "1/s";
        /// DetectionR: a disappearance point must lie this close
        detection_radius: f32 = 2.0, unit "m", gt 0.0;
        // over the disc of DetectionR
        /// Rotation criterion: least mean tangential speed of the water round a disappearance point
        swirl_speed: f32 = 0.15, unit "m/s", ge 0.0;
        /// FallLimit: downward speed that signals a fall
        fall_limit: f32 = 0.5, unit "m/s", ge 0.0;
        /// DropLimit: fall of the surface along the flow that signals a drop
        drop_limit: f32 = 0.3, unit "m", ge 0.0;
        /// How often the hazard fields are refreshed in a run
        interval: f32 = 1.0, unit "s", gt 0.0;
    }
}

impl HazardParams {
    /// Check every value (declared bounds, then the window's order); errors name
    /// the field under `hazard.`.
    pub fn validate(&self) -> crate::error::Result<()> {
        self.check()?;
        if self.divergence_low >= self.divergence_high {
            return Err(crate::error::FloodcrowdError::invalid(
                "hazard.divergence_low",
                self.divergence_low,
                format!("a value below hazard.divergence_high = {} [1/s]", self.divergence_high),
            ));
        }
        Ok(())
    }
}

/// The fields on a `nx × ny` grid of cells from `origin` (row-major, x fastest).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct HazardField {
    /// Simulated time of the refresh that computed these fields [s].
    pub time: f64,
    /// South-west corner of cell (0, 0) [m].
    pub origin: Vec2,
    /// Cell edge [m].
    pub cell: f32,
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Water particles per cell (spray left out).
    pub count: Vec<u32>,
    /// Water depth [m] (the cell's water volume per unit area; 0 when dry).
    pub depth: Vec<f32>,
    /// Depth-averaged water velocity [m/s].
    pub velocity: Vec<Vec3>,
    /// Water surface height, bed + depth [m] (NaN when dry).
    pub surface: Vec<f32>,
    /// Horizontal divergence of the depth-averaged velocity [1/s].
    pub divergence: Vec<f32>,
    /// Vertical vorticity of the depth-averaged velocity [1/s].
    pub vorticity: Vec<f32>,
    /// Whirlpool flag.
    pub whirlpool: Vec<bool>,
    /// Sudden water-level change flag.
    pub drop: Vec<bool>,
    /// The disappearance points the whirlpool test used (given drains, then the
    /// local convergence minima beyond the band), (x, y) [m].
    pub points: Vec<Vec2>,
    /// Mean tangential speed of the water round each point [m/s] (positive
    /// anticlockwise seen from above); a point is a whirlpool centre when
    /// `|swirl| ≥ swirl_speed`.
    pub swirl: Vec<f32>,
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

    /// No flag in the cells along the open sides of the grid (`open`: west,
    /// east, south, north): water leaving the scene there is not a hazard of it.
    pub fn clear_open_edges(&mut self, open: [bool; 4]) {
        let (nx, ny) = (self.nx, self.ny);
        for c in 0..nx * ny {
            let (i, j) = (c % nx, c / nx);
            if (i == 0 && open[0]) || (i + 1 == nx && open[1]) || (j == 0 && open[2]) || (j + 1 == ny && open[3]) {
                self.drop[c] = false;
                self.whirlpool[c] = false;
                self.whirlpool_point[c] = u32::MAX;
            }
        }
    }

    /// The flagged cell (`flags[c]`) nearest to `p` whose centre lies within
    /// `r` [m] of it (the lowest index among equals), looking only at the cells
    /// of the window round `p`.
    pub fn nearest_flagged(&self, flags: &[bool], p: Vec2, r: f32) -> Option<usize> {
        let (nx, ny) = (self.nx as i64, self.ny as i64);
        let q = (p - self.origin) / self.cell;
        let reach = (r / self.cell).ceil() as i64 + 1;
        let (i0, i1) = ((q.x.floor() as i64 - reach).max(0), (q.x.floor() as i64 + reach).min(nx - 1));
        let (j0, j1) = ((q.y.floor() as i64 - reach).max(0), (q.y.floor() as i64 + reach).min(ny - 1));
        let mut best: Option<(usize, f32)> = None;
        for j in j0..=j1 {
            for i in i0..=i1 {
                let c = (j * nx + i) as usize;
                if !flags[c] {
                    continue;
                }
                let d2 = (self.center(c) - p).length_squared();
                if d2 <= r * r && best.is_none_or(|(_, b)| d2 < b) {
                    best = Some((c, d2));
                }
            }
        }
        best.map(|(c, _)| c)
    }

    /// Compute the fields and flags for particles `pos`, `vel` [m, m/s] of spacing
    /// `spacing` [m], counting those with `keep[k]` (not spray, see
    /// [`column::water_mask`]), over the box `[lo, hi]` (x–y), with the given
    /// disappearance points `sinks` (x, y) [m] and the bed height `bed(x, y)` [m].
    #[allow(clippy::too_many_arguments)]
    pub fn compute(
        pos: &[Vec3],
        vel: &[Vec3],
        keep: &[bool],
        spacing: f32,
        lo: Vec2,
        hi: Vec2,
        sinks: &[Vec2],
        bed: &dyn Fn(Vec2) -> f32,
        p: &HazardParams,
    ) -> HazardField {
        let cell = p.cell;
        let nx = (((hi.x - lo.x) / cell).ceil() as usize).max(1);
        let ny = (((hi.y - lo.y) / cell).ceil() as usize).max(1);
        let mut f = HazardField { origin: lo, cell, nx, ny, ..Default::default() };
        let nc = nx * ny;
        let (depth, velocity, count) = column::cell_columns(pos, vel, keep, spacing, lo, cell, nx, ny);
        f.surface = (0..nc).map(|c| if count[c] > 0 { bed(f.center(c)) + depth[c] } else { f32::NAN }).collect();
        (f.depth, f.velocity, f.count) = (depth, velocity, count);
        // a cell takes part in the detectors only when its water covers it: at least
        // half a layer (a few particles are not a water column)
        let wet: Vec<bool> = f.depth.iter().map(|&x| x >= 0.5 * spacing).collect();
        f.detect(&wet, sinks, p)
    }

    /// The detectors over fields already on the grid (`origin`, `cell`, `nx`,
    /// `ny`, `count`, `depth`, `velocity` and `surface` set): divergence,
    /// vorticity, the level-drop and whirlpool flags; only the `wet` cells take
    /// part. The particles' columns ([`HazardField::compute`]) and the
    /// shallow-water grid (`sim`) both end here.
    pub fn detect(mut self, wet: &[bool], sinks: &[Vec2], p: &HazardParams) -> HazardField {
        let (nx, ny, cell) = (self.nx, self.ny, self.cell);
        let nc = nx * ny;
        let f = &mut self;
        // central differences of the depth-averaged velocity over wet neighbours
        // (one-sided at the water's edge, 0 with none)
        let uh = |c: usize| f.velocity[c].truncate();
        let diff = |c: usize, di: i64, dj: i64| -> Vec2 {
            let (i, j) = ((c % nx) as i64, (c / nx) as i64);
            let at = |a: i64, b: i64| {
                (a >= 0 && b >= 0 && a < nx as i64 && b < ny as i64 && wet[b as usize * nx + a as usize])
                    .then(|| b as usize * nx + a as usize)
            };
            match (at(i + di, j + dj), at(i - di, j - dj)) {
                (Some(a), Some(b)) => (uh(a) - uh(b)) / (2.0 * cell),
                (Some(a), None) => (uh(a) - uh(c)) / cell,
                (None, Some(b)) => (uh(c) - uh(b)) / cell,
                (None, None) => Vec2::ZERO,
            }
        };
        let (mut div, mut vort) = (vec![0.0f32; nc], vec![0.0f32; nc]);
        for c in 0..nc {
            if wet[c] {
                let (dx, dy) = (diff(c, 1, 0), diff(c, 0, 1));
                div[c] = dx.x + dy.y;
                vort[c] = dx.y - dy.x;
            }
        }
        (f.divergence, f.vorticity) = (div, vort);
        let neighbours = |c: usize| {
            let (i, j) = ((c % nx) as i64, (c / nx) as i64);
            (-1..=1i64)
                .flat_map(move |dj| (-1..=1i64).map(move |di| (i + di, j + dj)))
                .filter(|&(a, b)| a >= 0 && b >= 0 && a < nx as i64 && b < ny as i64)
                .map(|(a, b)| b as usize * nx + a as usize)
        };
        let drop: Vec<bool> = (0..nc)
            .map(|c| {
                if !wet[c] || -f.velocity[c].z <= p.fall_limit {
                    return false;
                }
                let dir = uh(c).normalize_or_zero();
                let (mut up, mut down) = (f.surface[c], f.surface[c]);
                for k in neighbours(c) {
                    let s = f.surface[k];
                    if k == c || !wet[k] || !s.is_finite() {
                        continue;
                    }
                    let along = (f.center(k) - f.center(c)).dot(dir);
                    if along < -1e-6 {
                        up = up.max(s);
                    } else if along > 1e-6 {
                        down = down.min(s);
                    }
                }
                up - down > p.drop_limit
            })
            .collect();
        // disappearance points: the given sinks, and the local minima of the
        // divergence beyond the band, except within DetectionR of a level drop
        let drops: Vec<Vec2> = (0..nc).filter(|&c| drop[c]).map(|c| f.center(c)).collect();
        let rd2 = p.detection_radius * p.detection_radius;
        let by_drop = |c: usize| drops.iter().any(|d| (*d - f.center(c)).length_squared() <= rd2);
        let mut minima: Vec<usize> = (0..nc)
            .filter(|&c| wet[c] && f.divergence[c] < p.divergence_low && !by_drop(c))
            .filter(|&c| {
                neighbours(c)
                    .all(|k| k == c || !wet[k] || f.divergence[k] > f.divergence[c] || (f.divergence[k] == f.divergence[c] && k > c))
            })
            .collect();
        minima.sort_by(|&a, &b| f.divergence[a].total_cmp(&f.divergence[b]));
        minima.truncate(MAX_POINTS);
        let mut points: Vec<Vec2> = sinks.to_vec();
        points.extend(minima.iter().map(|&c| f.center(c)));
        // the rotation criterion: the mean tangential speed round each point
        f.swirl = points
            .iter()
            .map(|&x| {
                let (mut s, mut w) = (0.0f32, 0.0f32);
                for c in (0..nc).filter(|&c| wet[c]) {
                    let r = f.center(c) - x;
                    let l = r.length();
                    if l > 0.25 * cell && l <= p.detection_radius {
                        let t = Vec2::new(-r.y, r.x) / l;
                        s += f.depth[c] * uh(c).dot(t);
                        w += f.depth[c];
                    }
                }
                if w > 0.0 {
                    s / w
                } else {
                    0.0
                }
            })
            .collect();
        let turning: Vec<usize> = (0..points.len()).filter(|&k| f.swirl[k].abs() >= p.swirl_speed).collect();
        f.detection_radius = p.detection_radius;
        f.whirlpool_point = (0..nc)
            .map(|c| {
                let x = f.center(c);
                let ok = wet[c] && f.velocity[c].z < 0.0 && (p.divergence_low..=p.divergence_high).contains(&f.divergence[c]);
                if !ok {
                    return u32::MAX;
                }
                turning
                    .iter()
                    .filter(|&&k| (points[k] - x).length_squared() <= rd2)
                    .min_by(|&&a, &&b| (points[a] - x).length_squared().total_cmp(&(points[b] - x).length_squared()))
                    .map_or(u32::MAX, |&k| k as u32)
            })
            .collect();
        // a level drop is not (also) a whirlpool; near a given drain no cell is a level drop
        let near_drain: Vec<bool> = (0..nc).map(|c| sinks.iter().any(|s| (*s - f.center(c)).length_squared() <= rd2)).collect();
        let mut drop = drop;
        for c in 0..nc {
            if near_drain[c] {
                drop[c] = false;
            } else if drop[c] {
                f.whirlpool_point[c] = u32::MAX;
            }
        }
        f.whirlpool = f.whirlpool_point.iter().map(|&k| k != u32::MAX).collect();
        f.drop = drop;
        f.points = points;
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lattice of water, spacing `d`, over `[0, lx] × [0, ly]`, surface at `top(x)`
    /// above a bed at `bed(x)`, with velocity `v(p)`.
    fn lattice(
        d: f32,
        lx: f32,
        ly: f32,
        bed: impl Fn(f32) -> f32,
        top: impl Fn(f32) -> f32,
        v: impl Fn(Vec3) -> Vec3,
    ) -> (Vec<Vec3>, Vec<Vec3>) {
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

    fn fields(pos: &[Vec3], vel: &[Vec3], d: f32, hi: Vec2, sinks: &[Vec2], bed: &dyn Fn(Vec2) -> f32, p: &HazardParams) -> HazardField {
        HazardField::compute(pos, vel, &vec![true; pos.len()], d, Vec2::ZERO, hi, sinks, bed, p)
    }

    /// A drain's depth-averaged flow: Rankine vortex (core radius rc, circulation
    /// Γ) with radial inflow into the core, where the water goes down the drain
    /// (v_r = −k r, horizontal divergence −2k, v_z = −w); outside, v_r = −k rc²/r
    /// (divergence-free) and v_z = 0. With Γ = 0 the same drain does not turn.
    fn drain(gamma: f32) -> (Vec<Vec3>, Vec<Vec3>, Vec2, f32, HazardParams, f32) {
        let (d, l, rc, k, w) = (0.15f32, 12.0f32, 1.5f32, 1.0f32, 0.4f32);
        let c = Vec2::splat(l / 2.0);
        let field = |p: Vec3| {
            let q = p.truncate() - c;
            let r = q.length().max(1e-6);
            let (er, et) = (q / r, Vec2::new(-q.y, q.x) / r);
            let (vt, vr, vz) = if r < rc {
                (gamma * r / (std::f32::consts::TAU * rc * rc), -k * r, -w)
            } else {
                (gamma / (std::f32::consts::TAU * r), -k * rc * rc / r, 0.0)
            };
            (et * vt + er * vr).extend(vz)
        };
        let (pos, vel) = lattice(d, l, l, |_| 0.0, |_| 0.9, field);
        let p =
            HazardParams { cell: 0.5, divergence_low: -4.0 * k, divergence_high: -0.5 * k, detection_radius: 2.0, ..Default::default() };
        (pos, vel, c, rc, p, d)
    }

    #[test]
    fn a_turning_drain_is_flagged_at_its_core_only_and_a_drain_without_spin_not_at_all() {
        let (pos, vel, c, rc, p, d) = drain(8.0);
        let f = fields(&pos, &vel, d, Vec2::splat(12.0), &[c], &|_| 0.0, &p);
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
        eprintln!(
            "whirlpool: {hits}/{core} core cells flagged, {false_pos} false positives of {} cells; swirl {:?} m/s",
            f.nx * f.ny,
            f.swirl
        );
        assert!(hits as f32 >= 0.8 * core as f32, "{hits}/{core}");
        assert_eq!(false_pos, 0);
        assert!(f.drop.iter().all(|&x| !x), "no level drop here");
        // the depth is the water's volume per area (0.9 m on average; a 0.5 m cell
        // holds 3 or 4 columns of the 0.15 m lattice), the surface bed + depth
        let mean = f.depth.iter().sum::<f32>() / f.depth.len() as f32;
        assert!((mean - 0.9).abs() < 0.01, "{mean}");
        assert!((0..f.nx * f.ny).all(|k| (f.surface[k] - f.depth[k]).abs() < 1e-6));
        let k = f.cell_of(c + Vec2::splat(0.25)).unwrap();
        // the vorticity of the core is 2Ω = Γ/(π rc²)
        let omega = 8.0 / (std::f32::consts::PI * rc * rc);
        assert!((f.vorticity[k] - omega).abs() < 0.1 * omega, "{} vs {omega}", f.vorticity[k]);
        // the whirlpool area is the disc of DetectionR round the sink, and every flagged cell lies in it
        assert_eq!((f.points[0], f.detection_radius), (c, p.detection_radius));
        assert!((0..f.nx * f.ny).all(|k| f.whirlpool[k] == (f.whirlpool_point[k] != u32::MAX)));
        assert!((0..f.nx * f.ny)
            .filter(|&k| f.whirlpool[k])
            .all(|k| (f.center(k) - f.points[f.whirlpool_point[k] as usize]).length() <= p.detection_radius));
        // the same drain without spin converges as much, but nothing turns round it
        let (pos, vel, c, _, p, d) = drain(0.0);
        let f = fields(&pos, &vel, d, Vec2::splat(12.0), &[c], &|_| 0.0, &p);
        eprintln!("no spin: swirl {:?} m/s, min divergence {}", f.swirl, f.divergence.iter().cloned().fold(f32::INFINITY, f32::min));
        assert_eq!(f.whirlpool.iter().filter(|&&x| x).count(), 0);
    }

    /// Uniform flow at 1 m/s over a bed that steps down 0.6 m at x = 6 m; the water
    /// falls over the step (v_z = −2 m/s in 0.5 m after it).
    #[test]
    fn flow_over_a_step_drop_is_flagged_at_the_step_only_and_uniform_flow_not_at_all() {
        let d = 0.1f32;
        let step = 6.0f32;
        let bed = |x: f32| if x < step { 0.0 } else { -0.6 };
        let top = |x: f32| {
            if x < step {
                0.8
            } else if x < step + 0.5 {
                0.8 - 1.2 * (x - step)
            } else {
                0.2
            }
        };
        let v = |p: Vec3| Vec3::new(1.0, 0.0, if p.x >= step && p.x < step + 0.5 { -2.0 } else { 0.0 });
        let (pos, vel) = lattice(d, 12.0, 3.0, bed, top, v);
        let p = HazardParams { cell: 0.5, ..Default::default() };
        let bedv = |x: Vec2| bed(x.x);
        let f = fields(&pos, &vel, d, Vec2::new(12.0, 3.0), &[], &bedv, &p);
        let flagged: Vec<f32> = (0..f.nx * f.ny).filter(|&c| f.drop[c]).map(|c| f.center(c).x).collect();
        eprintln!(
            "drop flagged in {} cells, x in {:?}",
            flagged.len(),
            flagged.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)))
        );
        assert!(flagged.len() >= f.ny, "the step row is flagged");
        assert!(flagged.iter().all(|&x| (step..step + 0.5).contains(&x)), "only at the step");
        assert!(f.whirlpool.iter().all(|&x| !x));
        eprintln!(
            "disappearance points {:?}, strongest convergence {}",
            f.points,
            f.divergence.iter().cloned().fold(f32::INFINITY, f32::min)
        );
        assert!(f.points.is_empty(), "the fall is not a drain: {:?}", f.points);
        // uniform flow: no alarm
        let (pos, vel) = lattice(d, 12.0, 3.0, |_| 0.0, |_| 0.8, |_| Vec3::new(1.0, 0.0, 0.0));
        let f = fields(&pos, &vel, d, Vec2::new(12.0, 3.0), &[], &|_| 0.0, &p);
        assert!(f.drop.iter().all(|&x| !x) && f.whirlpool.iter().all(|&x| !x));
    }
}
