//! The shallow-water side of a world (`[water] model = "swe"`, issue 16): the
//! grid built from the scene, the step, what each person senses of the flood
//! and the hazard fields from the grid. The coupling is one-way: people feel
//! the flood (depth, flow, loads), the flood does not feel them.
//!
//! - **Grid**: square cells of `swe.cell` (default: the terrain's node
//!   spacing) over the domain's footprint from its south-west corner; the bed
//!   is the ground at each cell centre; a cell that building footprints cover
//!   by at least half ([`BLOCKED_COVER`]) is blocked (a wall on its faces). Water at the start:
//!   still water up to `swe.level`, and each `[[water.blocks]]` box fills the
//!   cells under it up to its top with its velocity (so the SPH scenes run on
//!   the shallow water unchanged).
//! - **Time**: the people step at `agent_model.dt`; before each of their steps
//!   the flood is advanced by its own CFL steps until it is at or past the end
//!   of that step (so the flood leads the people by less than one of its
//!   steps, and its step is never cut short by theirs).
//! - **Sensing**: depth and depth-averaged velocity at the body's axis,
//!   bilinear between cell centres ([`ShallowWater::sample`]); they go through
//!   the same reaction-time filter as the SPH sensing. The load is the
//!   `physical` one (Archimedes with the Xia body law plus quadratic drag)
//!   whichever `agent_model.buoyancy`: the paper's eq. 11 needs particles.
//! - **Hazard fields**: on the flood's own grid, refreshed every
//!   `hazard.interval`: depth, velocity, surface `bed + h`, and as the
//!   vertical velocity of the depth-averaged column the kinematic
//!   `w = u · ∇(b + h/2)` (the mean of the bed's `u·∇b` and the surface's
//!   `u·∇(b + h)` in steady flow), so the level-drop test (`−w > fall_limit`)
//!   and the whirlpool's downward trend read a fall of the bed or a funnel of
//!   the surface; a cell takes part when `h ≥ agent_model.wet_depth`.

use super::{Flood, WaterModel};
use crate::agents::body;
use crate::error::{BlowUpKind, FloodcrowdError, Result};
use crate::geom::Solids;
use crate::hazard::HazardField;
use crate::sim::step::{self, stage, Stage};
use crate::sim::{coupling, World, WorldConfig};
use crate::swe::{ShallowWater, SideBc};
use glam::{DVec2, DVec3, Vec2, Vec3};
use rayon::prelude::*;

/// Memory per shallow-water cell [bytes] for the estimate before a world is
/// built (state, bed, Runge–Kutta stages, primitives, hazard fields: about 250).
pub const BYTES_PER_CELL: f64 = 250.0;

/// The share of a cell that building footprints must cover to block it.
pub const BLOCKED_COVER: f64 = 0.5;

/// The flood's grid for `config` (None when its water is SPH).
pub(in crate::sim) fn build(config: &WorldConfig, solids: &Solids) -> Result<Option<ShallowWater>> {
    let Some(sc) = &config.swe else { return Ok(None) };
    let b = solids.domain.bounds;
    let cell = match (sc.params.cell, &config.terrain) {
        (Some(c), _) => c,
        (None, Some(t)) => t.cell as f64,
        (None, None) => return Err(FloodcrowdError::invalid("swe.cell", "none", "a cell edge > 0 [m] (flat ground has no raster)")),
    };
    let (lx, ly) = ((b.max.x - b.min.x) as f64, (b.max.y - b.min.y) as f64);
    let nx = ((lx / cell) - 1e-9).ceil().max(1.0) as usize;
    let ny = ((ly / cell) - 1e-9).ceil().max(1.0) as usize;
    let bytes = (nx * ny) as f64 * BYTES_PER_CELL;
    if bytes > config.max_memory_bytes as f64 {
        return Err(FloodcrowdError::TooLarge {
            reason: format!(
                "{nx} × {ny} shallow-water cells of {cell} m would need about {:.1} GiB, above the limit of {:.1} GiB; use a larger swe.cell",
                bytes / 2f64.powi(30),
                config.max_memory_bytes as f64 / 2f64.powi(30)
            ),
        });
    }
    let origin = [b.min.x as f64, b.min.y as f64];
    let centre = |i: usize, j: usize| Vec2::new((origin[0] + (i as f64 + 0.5) * cell) as f32, (origin[1] + (j as f64 + 0.5) * cell) as f32);
    let bed: Vec<f64> = (0..nx * ny)
        .into_par_iter()
        .map(|k| {
            let c = centre(k % nx, k / nx);
            solids.ground_height(c.x, c.y) as f64
        })
        .collect();
    let mut w = ShallowWater::new(sc.params.clone(), nx, ny, cell, origin, bed)?;
    w.boundaries = sc.boundaries.clone();
    w.rain = sc.rain.clone();
    // buildings: a cell is blocked when footprints cover at least half of it
    // (issue 31: by the centre, 3 m gaps opened or closed with the grid's
    // alignment); a footprint counts where its top is above the cell's bed, and
    // overlapping footprints count twice (GIS footprints tile, they do not overlap)
    let index = |x: f32, y: f32| {
        let i = (((x as f64 - origin[0]) / cell).floor().max(0.0) as usize).min(nx - 1);
        let j = (((y as f64 - origin[1]) / cell).floor().max(0.0) as usize).min(ny - 1);
        (i, j)
    };
    let mut covered = vec![0.0f64; nx * ny];
    for p in &solids.prisms {
        let (lo, hi) = p.footprint.bounds();
        let ((i0, j0), (i1, j1)) = (index(lo.x, lo.y), index(hi.x, hi.y));
        for j in j0..=j1 {
            for i in i0..=i1 {
                let k = j * nx + i;
                if p.z_max as f64 > w.bed[k] {
                    let c0 = DVec2::new(origin[0] + i as f64 * cell, origin[1] + j as f64 * cell);
                    covered[k] += p.footprint.area_in_rect(c0, c0 + DVec2::splat(cell));
                }
            }
        }
    }
    for (b, a) in w.blocked.iter_mut().zip(&covered) {
        *b |= *a >= BLOCKED_COVER * cell * cell;
    }
    if let Some(level) = sc.params.level {
        w.fill_to_level(level);
    }
    for blk in &config.blocks {
        for j in 0..ny {
            for i in 0..nx {
                let (c, k) = (centre(i, j), j * nx + i);
                if w.blocked[k] || c.x < blk.min.x || c.x > blk.max.x || c.y < blk.min.y || c.y > blk.max.y {
                    continue;
                }
                let depth = blk.max.z as f64 - w.bed[k];
                if depth > w.h[k] {
                    let u = blk.velocity_at(c.extend(0.5 * (blk.min.z + blk.max.z)));
                    w.h[k] = depth;
                    w.hu[k] = depth * u.x as f64;
                    w.hv[k] = depth * u.y as f64;
                }
            }
        }
    }
    Ok(Some(w))
}

/// Frames of a flood read from a file, on the flood grid (`[water] model = "file"`).
#[derive(Debug, Clone)]
pub struct FloodSeries {
    /// Frame times [s] on the scenario's clock, increasing.
    pub times: Vec<f64>,
    /// Depth [m], `[(T, ny, nx)]` row-major.
    pub depth: Vec<f32>,
    /// Velocity x [m/s], `[(T, ny, nx)]`.
    pub u: Vec<f32>,
    /// Velocity y [m/s], `[(T, ny, nx)]`.
    pub v: Vec<f32>,
    cells: usize,
}

impl FloodSeries {
    /// Frames for a grid of `cells` cells: times finite and increasing, depths
    /// finite and ≥ 0, velocities finite, every array `times.len() · cells` long.
    pub fn new(times: Vec<f64>, depth: Vec<f32>, u: Vec<f32>, v: Vec<f32>, cells: usize) -> Result<Self> {
        let n = times.len() * cells;
        if times.is_empty() || depth.len() != n || u.len() != n || v.len() != n {
            return Err(FloodcrowdError::invalid(
                "flood series",
                format!("{} times, {} / {} / {} values", times.len(), depth.len(), u.len(), v.len()),
                format!("at least one frame and {cells} cells per frame in depth, u and v"),
            ));
        }
        if times.iter().any(|t| !t.is_finite()) || times.windows(2).any(|w| w[1] <= w[0]) {
            return Err(FloodcrowdError::invalid("flood series times", format!("{times:?}"), "finite times [s] in increasing order"));
        }
        if let Some(k) = depth.iter().position(|d| !d.is_finite() || *d < 0.0) {
            return Err(FloodcrowdError::invalid(
                "flood series depth",
                format!("{} at frame {} cell {}", depth[k], k / cells, k % cells),
                "finite depths ≥ 0 [m]",
            ));
        }
        if let Some(k) = u.iter().zip(&v).position(|(a, b)| !a.is_finite() || !b.is_finite()) {
            return Err(FloodcrowdError::invalid(
                "flood series velocity",
                format!("({}, {}) at frame {} cell {}", u[k], v[k], k / cells, k % cells),
                "finite velocities [m/s]",
            ));
        }
        Ok(Self { times, depth, u, v, cells })
    }

    /// Memory held [bytes].
    pub fn bytes(&self) -> usize {
        3 * 4 * self.depth.len() + 8 * self.times.len()
    }

    /// Set `w`'s state to the flood at time `t` [s]: depth and velocity linear
    /// between the frames around `t`, the first frame before them, the last
    /// after; blocked cells dry.
    pub fn fill(&self, w: &mut ShallowWater, t: f64) {
        let n = self.cells;
        let last = self.times.len() - 1;
        let k = self.times.partition_point(|&ti| ti <= t);
        let (k0, k1, a) = if k == 0 {
            (0, 0, 0.0)
        } else if k > last {
            (last, last, 0.0)
        } else {
            let (t0, t1) = (self.times[k - 1], self.times[k]);
            (k - 1, k, (t - t0) / (t1 - t0))
        };
        let lerp = |q: &[f32], c: usize| (1.0 - a) * q[k0 * n + c] as f64 + a * q[k1 * n + c] as f64;
        let blocked = &w.blocked;
        w.h.par_iter_mut().zip(w.hu.par_iter_mut()).zip(w.hv.par_iter_mut()).enumerate().for_each(|(c, ((h, hu), hv))| {
            (*h, *hu, *hv) = if blocked[c] {
                (0.0, 0.0, 0.0)
            } else {
                let d = lerp(&self.depth, c);
                (d, d * lerp(&self.u, c), d * lerp(&self.v, c))
            };
        });
        w.time = t;
    }
}

impl World {
    /// Give a `[water] model = "file"` world its flood: frames on its grid
    /// (`ny · nx` cells each). Replaces any earlier series and sets the grid to
    /// the flood at the current time.
    pub fn set_flood_series(&mut self, series: FloodSeries) -> Result<()> {
        let WaterModel::Shallow(f) = &mut self.water.model else {
            return Err(FloodcrowdError::invalid("water.model", "not \"file\"", "a world whose flood is read from a file"));
        };
        let Some(w) = Some(&mut f.grid).filter(|_| f.external) else {
            return Err(FloodcrowdError::invalid("water.model", "not \"file\"", "a world whose flood is read from a file"));
        };
        if series.cells != w.nx * w.ny {
            return Err(FloodcrowdError::invalid(
                "flood series",
                format!("{} cells per frame", series.cells),
                format!("the grid's {} × {} = {} cells", w.nx, w.ny, w.nx * w.ny),
            ));
        }
        if series.bytes() as u64 > self.exec.max_memory_bytes {
            return Err(FloodcrowdError::TooLarge {
                reason: format!(
                    "the flood's {} frames need {:.1} GiB, above the limit of {:.1} GiB; use fewer frames or a larger cell",
                    series.times.len(),
                    series.bytes() as f64 / 2f64.powi(30),
                    self.exec.max_memory_bytes as f64 / 2f64.powi(30)
                ),
            });
        }
        series.fill(w, self.clock.time);
        f.series = Some(series);
        Ok(())
    }

    /// The flood to (at least) the end of the people's step (a file flood:
    /// its frame at that time first); its largest speed for the step's record.
    fn advance_flood(&mut self, dt: f32) -> Result<f32> {
        let t_end = self.clock.time + dt as f64;
        let WaterModel::Shallow(f) = &mut self.water.model else { unreachable!("the shallow-water stages run on a shallow-water world") };
        let Flood { grid: swe, series, external, .. } = &mut **f;
        if *external {
            let Some(series) = series else {
                return Err(FloodcrowdError::invalid(
                    "water.model",
                    "\"file\" without its frames",
                    "World.set_flood_series(...) before the first step (the Python side reads [file])",
                ));
            };
            series.fill(swe, t_end);
        }
        while swe.time < t_end - 1e-9 {
            let step = swe.step(swe.params.max_dt);
            if step.is_nan() || step <= 0.0 || swe.h.iter().any(|h| !h.is_finite()) {
                let k = swe.h.iter().position(|h| !h.is_finite()).unwrap_or(0);
                let (i, j) = (k % swe.nx, k / swe.nx);
                let c = Vec3::new(
                    (swe.origin[0] + (i as f64 + 0.5) * swe.cell) as f32,
                    (swe.origin[1] + (j as f64 + 0.5) * swe.cell) as f32,
                    swe.bed[k] as f32,
                );
                return Err(FloodcrowdError::BlowUp {
                    kind: BlowUpKind::NonFinite,
                    step: self.clock.step_count,
                    time: swe.time,
                    particle: k as u32,
                    position: c,
                    velocity: Vec3::ZERO,
                    detail: format!("shallow-water cell ({i}, {j}) has a non-finite depth (step {step:.3e} s)"),
                });
            }
        }
        Ok(swe.max_speed() as f32)
    }

    /// Depth and flow at every body from the grid, and the loads they give
    /// (buoyancy, drag; SPEC §S4 `physical`).
    fn swe_loads(&mut self) -> coupling::Loads {
        let w = self.shallow().expect("a shallow-water world");
        let a = &self.crowd.agents;
        let (rho, g, cd) = (self.water.params.rest_density as f64, w.params.gravity, self.crowd.agent_model.body.drag_coefficient);
        let per: Vec<(f64, DVec3, DVec3, f64)> = (0..a.len())
            .into_par_iter()
            .map(|i| {
                if !a.state[i].is_active() {
                    return (a.sensed_depth[i], a.sensed_flow[i], DVec3::ZERO, 0.0);
                }
                let p = a.pos[i];
                let (d, u, v) = w.sample(p.x, p.y);
                let flow = DVec3::new(u, v, 0.0);
                let lift = body::buoyancy(a.height[i], a.mass[i], d, rho) * (g / body::G);
                let drag = body::drag(a.radius[i], a.height[i], d, flow, a.vel[i], rho, cd);
                (d, flow, drag + DVec3::Z * lift, lift)
            })
            .collect();
        let mut loads = coupling::Loads {
            force: Vec::with_capacity(per.len()),
            lift: Vec::with_capacity(per.len()),
            reaction: Vec::new(),
            water: Vec::new(),
        };
        for (i, (d, flow, f, lift)) in per.into_iter().enumerate() {
            self.crowd.agents.sensed_depth[i] = d;
            self.crowd.agents.sensed_flow[i] = flow;
            loads.force.push(f);
            loads.lift.push(lift);
        }
        // those in a window of 3D water feel it, not the flood (issue 35)
        if let WaterModel::Shallow(flood) = &self.water.model {
            for win in &flood.windows {
                win.apply_loads(&mut self.crowd.agents, &mut loads);
            }
        }
        loads
    }

    /// The hazard fields from the grid, every `hazard.interval` (module docs).
    fn swe_hazard(&mut self) {
        if self.clock.time < self.hazard.next - 1e-9 {
            return;
        }
        let w = self.shallow().expect("a shallow-water world");
        let hz = swe_fields(w, self.crowd.agent_model.body.wet_depth);
        // the wet cells are those `swe_fields` gave a water column
        let wet: Vec<bool> = hz.count.iter().map(|&c| c > 0).collect();
        let mut hz = hz.detect(&wet, &[], &self.hazard.params);
        // water leaving through an outflow or level side is not a hazard of the scene
        let b = &w.boundaries;
        hz.clear_open_edges([&b.west, &b.east, &b.south, &b.north].map(|bc| !matches!(bc, SideBc::Wall)));
        self.publish_hazard(hz);
        // the buildings people shelter in, read at their walls (issue 33), a
        // cell's 0.75 out so that the samples lie in the open cells round them
        if self.crowd.safe_zones.iter().any(|z| z.building.is_some()) {
            let WaterModel::Shallow(flood) = &self.water.model else { return };
            let g = &flood.grid;
            let sample = |x: f64, y: f64| {
                let (d, u, v) = g.sample(x, y);
                (d, u.hypot(v))
            };
            let solids = &self.solids;
            let ground = |x: f64, y: f64| solids.ground_height(x as f32, y as f32) as f64;
            let (crowd, time) = (&mut self.crowd, self.clock.time);
            let (off, wet) = (0.75 * g.cell, crowd.agent_model.body.wet_depth);
            crate::agents::verdicts::fail_buildings(
                &mut crowd.agents,
                &mut crowd.safe_zones,
                time,
                off,
                wet,
                sample,
                ground,
                &mut crowd.events,
            );
        }
    }
}

/// The shallow-water step (issue 16; module docs): the flood leads, the
/// people follow at their own step with what they sense of it.
pub(in crate::sim) const SWE: &[Stage] = &[
    stage("swe", |w, cx| {
        cx.vmax = Some(w.advance_flood(cx.dt)?);
        Ok(())
    }),
    stage("windows", super::window::step_windows),
    stage("hazard", |w, _| {
        w.swe_hazard();
        Ok(())
    }),
    stage("coupling", |w, cx| {
        cx.loads = (!w.crowd.agents.is_empty()).then(|| w.swe_loads());
        Ok(())
    }),
    stage("agents", step::agents),
];

/// The grid's depth, velocity (with the kinematic vertical velocity of the
/// module docs) and surface as hazard fields (detectors not yet run); cells
/// shallower than `wet` [m] are dry (surface NaN, count 0).
pub fn swe_fields(w: &ShallowWater, wet: f64) -> HazardField {
    let (nx, ny) = (w.nx, w.ny);
    let dry = w.params.dry_depth;
    let vel = |k: usize| if w.h[k] > dry && !w.blocked[k] { (w.hu[k] / w.h[k], w.hv[k] / w.h[k]) } else { (0.0, 0.0) };
    // b + h/2 differenced over open neighbours (one-sided at walls and edges)
    let mid = |k: usize| w.bed[k] + 0.5 * w.h[k];
    let grad = |i: usize, j: usize| -> (f64, f64) {
        let ok = |a: usize, b: usize| !w.blocked[b * nx + a] && w.h[b * nx + a] > dry;
        let k = j * nx + i;
        let d = |a: Option<usize>, b: Option<usize>, pa: &dyn Fn(usize) -> usize| match (a, b) {
            (Some(a), Some(b)) => (mid(pa(a)) - mid(pa(b))) / (2.0 * w.cell),
            (Some(a), None) => (mid(pa(a)) - mid(k)) / w.cell,
            (None, Some(b)) => (mid(k) - mid(pa(b))) / w.cell,
            (None, None) => 0.0,
        };
        let xp = (i + 1 < nx && ok(i + 1, j)).then_some(i + 1);
        let xm = (i > 0 && ok(i - 1, j)).then(|| i - 1);
        let yp = (j + 1 < ny && ok(i, j + 1)).then_some(j + 1);
        let ym = (j > 0 && ok(i, j - 1)).then(|| j - 1);
        (d(xp, xm, &|a| j * nx + a), d(yp, ym, &|b| b * nx + i))
    };
    let cols: Vec<(f32, Vec3, f32, u32)> = (0..nx * ny)
        .into_par_iter()
        .map(|k| {
            let h = if w.blocked[k] { 0.0 } else { w.h[k] };
            if h < wet || h <= dry {
                return (h as f32, Vec3::ZERO, f32::NAN, 0);
            }
            let (u, v) = vel(k);
            let (gx, gy) = grad(k % nx, k / nx);
            ((h) as f32, Vec3::new(u as f32, v as f32, (u * gx + v * gy) as f32), (w.bed[k] + h) as f32, 1)
        })
        .collect();
    HazardField {
        origin: Vec2::new(w.origin[0] as f32, w.origin[1] as f32),
        cell: w.cell as f32,
        nx,
        ny,
        count: cols.iter().map(|c| c.3).collect(),
        depth: cols.iter().map(|c| c.0).collect(),
        velocity: cols.iter().map(|c| c.1).collect(),
        surface: cols.iter().map(|c| c.2).collect(),
        ..Default::default()
    }
}

/// What changes in a shallow-water grid as it runs (the grid itself, bed and
/// sides, comes from the configuration): what a checkpoint keeps of it.
#[derive(serde::Serialize, serde::Deserialize)]
pub(in crate::sim) struct FloodState {
    h: Vec<f64>,
    hu: Vec<f64>,
    hv: Vec<f64>,
    time: f64,
    steps: u64,
    last_dt: f64,
    budget: crate::swe::SweBudget,
}

impl FloodState {
    pub(in crate::sim) fn of(w: &ShallowWater) -> Self {
        FloodState {
            h: w.h.clone(),
            hu: w.hu.clone(),
            hv: w.hv.clone(),
            time: w.time,
            steps: w.steps,
            last_dt: w.last_dt,
            budget: w.budget,
        }
    }

    pub(in crate::sim) fn restore(self, w: &mut ShallowWater) {
        (w.h, w.hu, w.hv) = (self.h, self.hu, self.hv);
        (w.time, w.steps, w.last_dt, w.budget) = (self.time, self.steps, self.last_dt, self.budget);
    }
}
