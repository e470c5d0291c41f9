//! A window of 3D SPH inside a shallow-water flood (issue 35, one-way): a
//! plan rectangle of the town run in SPH while the town runs in shallow
//! water, its open sides driven by the flood.
//!
//! The window is a world of its own ([`World`] with particles), built from
//! the town's scene when it opens and stepped after the flood at every step
//! of the town, on the town's threads. The boundary treatment is that of the
//! one-way SWE→SPH couplings of coastal engineering (Altomare et al. 2015,
//! Verbrugghe et al. 2019: the SPH domain's open sides take the depth and
//! velocity of the depth-averaged model at those sides over time):
//!
//! - **Box**: the rectangle `min`–`max`, from below its lowest ground to
//!   `height` above its highest; the bed is the town's terrain (or floor),
//!   the buildings the town's prisms that reach into the rectangle.
//! - **Seams**: each side is cut into segments of about one flood cell
//!   (ends on the particle lattice; where two seamed sides meet, the corner
//!   is left free of buffers). When the window opens, a segment whose
//!   flood flows in across it (normal speed above `min_flow`, at least 1.5
//!   spacings deep) becomes an inlet buffer (`sph::sources::Inlet`), one
//!   whose flood flows out an outlet buffer; a side with neither is a wall
//!   (a closed face), the open parts of a side with seams let water leave.
//!   Each seam samples the flood along its segment (every half cell): the
//!   mean depth gives an inlet's level (ground + depth), the mean normal
//!   velocity its speed and an outlet's. The flood leads the window by less
//!   than one of its steps (`water::shallow`), so the window's sub-steps take
//!   the seam values linear in time between the last step's end and the
//!   flood's time. A flow that turns round at a seam holds its buffer still
//!   (its type is fixed when the window opens).
//! - **Start**: the lattice of spacing `spacing` over the rectangle filled
//!   up to the flood's surface (bilinear depth over the ground at each
//!   column) with the flood's depth-averaged velocity, then `spin_up` [s] of
//!   the window's water alone with its seams held at the flood's state of
//!   that moment. The window's clock then runs `opened` behind the town's.
//! - **Bed friction**: the window's water takes Manning's bed friction of
//!   `bed_manning` (default the flood's n) on each column (`sph::friction`),
//!   so that it keeps the flood's momentum balance; the SPH bed alone is
//!   free slip and ran 37 % faster than the flood in the town (measured).
//! - **Balance** ([`WindowBalance`]): the volumes [m³] that entered and left
//!   by the seams, in the SPH (particles through the buffers) and in the
//!   flood (`∫ h u·n dl dt` over the same segments), from the end of the
//!   spin-up; the seam's check compares their rates.

mod bodies;

pub(in crate::sim) use bodies::move_mirrored;
pub use bodies::BodyLoad;

use super::super::step::StepContext;
use super::super::World;
use super::WaterModel;
use crate::agents::AgentModel;
use crate::error::{FloodcrowdError, Result};
use crate::geom::{Face, Solids};
use crate::sim::config::{PrismConfig, WorldConfig};
use crate::sph::sources::{axis_lattice, BlockConfig, InletConfig, OutletConfig};
use crate::swe::ShallowWater;
use glam::{Vec2, Vec3};

crate::declare_params! {
    /// A window of 3D SPH in a shallow-water flood (issue 35; module docs of
    /// `sim::water::window`). `[[windows]]`, declared once.
    pub struct WindowConfig in "windows" as list {
        /// South-west corner (x, y) of the window's plan rectangle
        min: [f32; 2] = [0.0, 0.0], unit "m", required true;
        /// North-east corner (x, y) of the window's plan rectangle
        max: [f32; 2] = [0.0, 0.0], unit "m", required true;
        /// Particle spacing d of the window's SPH water (DFSPH, the other [water] parameters as given)
        spacing: f32 = 0.1, unit "m", gt 0.0;
        /// Time at which the window opens: its water is made from the flood's state then
        open: f32 = 0.0, unit "s", ge 0.0;
        /// The window's water alone from the flood's state at opening, its seams held there, before it follows the flood
        spin_up: f32 = 2.0, unit "s", ge 0.0;
        /// Top of the window's box above its highest ground
        height: f32 = 3.0, unit "m", gt 0.0;
        /// Slowest flow across a side segment at opening that makes it an inlet or an outlet
        min_flow: f32 = 0.05, unit "m/s", ge 0.0;
        /// Manning's n of the window's bed (`sph::friction`); default the flood's, so that the window's water runs as the flood's
        bed_manning: Option<f32> = None, unit "s/m^(1/3)", ge 0.0, le 1.0;
    }
}

impl WindowConfig {
    /// The rules between fields and against the town's `domain` (plan) and
    /// its flood cell [m]; errors name `windows[index]`.
    pub fn validate(&self, index: usize, domain: &crate::geom::Domain, spacing_h: f32) -> Result<()> {
        let f = |name: &str| format!("windows[{index}].{name}");
        self.check_at(&format!("windows[{index}]"))?;
        let b = domain.bounds;
        let (lo, hi) = (Vec2::from(self.min), Vec2::from(self.max));
        let size = hi - lo;
        // at least four support radii across, so that two buffers and water between them fit
        let least = 4.0 * spacing_h;
        if !(size.x >= least && size.y >= least) {
            return Err(FloodcrowdError::invalid(
                f("max"),
                format!("min {:?} max {:?}", self.min, self.max),
                format!("a rectangle at least {least:.2} m (four support radii of its spacing) on each side, max > min"),
            ));
        }
        if lo.x < b.min.x || lo.y < b.min.y || hi.x > b.max.x || hi.y > b.max.y {
            return Err(FloodcrowdError::invalid(
                f("min"),
                format!("min {:?} max {:?}", self.min, self.max),
                format!("a rectangle inside the domain's plan ({}, {})–({}, {}) [m]", b.min.x, b.min.y, b.max.x, b.max.y),
            ));
        }
        Ok(())
    }

    /// The support radius of the window's water for the `water` parameters of the town.
    pub fn support(&self, water: &crate::sph::WaterParams) -> f32 {
        crate::sph::WaterParams { spacing: self.spacing, ..water.clone() }.h()
    }
}

/// What a seam does.
#[derive(Debug, Clone, Copy, PartialEq)]
enum SeamKind {
    /// The window's inlet of this index.
    Inlet(usize),
    /// The window's outlet of this index.
    Outlet(usize),
}

/// A segment of a window's side that is an inlet or an outlet.
#[derive(Debug, Clone)]
struct Seam {
    face: Face,
    /// The segment's ends along the side [m] (y for x faces, x for y faces).
    a: f32,
    b: f32,
    /// The buffer's ends along the side [m] (a y side's stop short of the corners).
    ba: f32,
    bb: f32,
    kind: SeamKind,
    /// The window's lattice columns across the buffer.
    cols: usize,
}

/// The water that crossed a window's seams since its spin-up ended, in the
/// SPH and in the flood, and its own volume, at the end of each town step.
#[derive(Debug, Clone, Default)]
pub struct WindowBalance {
    /// Town time [s].
    pub time: Vec<f64>,
    /// Entered by the inlets in the SPH [m³].
    pub sph_in: Vec<f64>,
    /// Left by the outlets and the open parts of the sides in the SPH [m³].
    pub sph_out: Vec<f64>,
    /// The part of `sph_out` that left by the open parts of the sides and the top, not through an outlet [m³].
    pub sph_open: Vec<f64>,
    /// The flood's inflow across the inlet seams, `∫ h u·n dl dt` [m³].
    pub swe_in: Vec<f64>,
    /// The flood's outflow across the outlet seams [m³].
    pub swe_out: Vec<f64>,
    /// The window's water [m³] (particles × d³).
    pub volume: Vec<f64>,
}

/// A window and, once open, its SPH world.
pub struct Window {
    /// Its place in `[[windows]]`.
    pub index: usize,
    /// The configuration.
    pub config: WindowConfig,
    /// The window's world (None until it opens).
    pub world: Option<Box<World>>,
    /// Town time at which the window's clock was 0 (the end of its spin-up) [s].
    pub opened: f64,
    seams: Vec<Seam>,
    /// Seam values (speed [m/s], level [m]) at `last_time`, and at the flood's time.
    last: Vec<(f32, f32)>,
    last_time: f64,
    base: (f64, f64, f64),
    /// The seams' balance (module docs).
    pub balance: WindowBalance,
    /// Per town person: a body in the window's water at the last step.
    pub inside: Vec<bool>,
    /// Per town person: what the window's water gave them at the last step.
    pub loads: Vec<Option<BodyLoad>>,
}

/// Points every half cell along a seam, and the unit normal into the window.
fn seam_points(face: Face, a: f32, b: f32, lo: Vec2, hi: Vec2, cell: f32) -> (Vec<Vec2>, Vec2) {
    let n = (((b - a) / (0.5 * cell)).ceil().max(1.0)) as usize;
    let along = |t: f32| match face {
        Face::XMin => Vec2::new(lo.x, t),
        Face::XMax => Vec2::new(hi.x, t),
        Face::YMin => Vec2::new(t, lo.y),
        _ => Vec2::new(t, hi.y),
    };
    ((0..n).map(|k| along(a + (k as f32 + 0.5) * (b - a) / n as f32)).collect(), inward(face))
}

/// The unit normal of a window's side `face`, into the window.
fn inward(face: Face) -> Vec2 {
    match face {
        Face::XMin => Vec2::X,
        Face::XMax => Vec2::NEG_X,
        Face::YMin => Vec2::Y,
        _ => Vec2::NEG_Y,
    }
}

/// The flood across a seam: mean depth [m], mean level (ground + depth) [m]
/// and mean velocity into the window [m/s] at the points, and the flux into
/// the window per unit time `∫ h u·n dl` [m³/s].
fn seam_flow(grid: &ShallowWater, solids: &Solids, pts: &[Vec2], inward: Vec2, len: f32) -> (f32, f32, f32, f64) {
    let (mut h, mut level, mut un, mut q) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for p in pts {
        let (d, u, v) = grid.sample(p.x as f64, p.y as f64);
        let n = u * inward.x as f64 + v * inward.y as f64;
        h += d;
        level += solids.ground_height(p.x, p.y) as f64 + d;
        un += n;
        q += d * n;
    }
    let m = pts.len().max(1) as f64;
    ((h / m) as f32, (level / m) as f32, (un / m) as f32, q / m * len as f64)
}

impl Window {
    /// A window that opens at `config.open`.
    pub fn new(index: usize, config: WindowConfig) -> Self {
        Window {
            index,
            inside: Vec::new(),
            loads: Vec::new(),
            config,
            world: None,
            opened: f64::NAN,
            seams: Vec::new(),
            last: Vec::new(),
            last_time: 0.0,
            base: (0.0, 0.0, 0.0),
            balance: WindowBalance::default(),
        }
    }

    fn rect(&self) -> (Vec2, Vec2) {
        (Vec2::from(self.config.min), Vec2::from(self.config.max))
    }

    /// Open the window at town time `now` [s] from the flood `grid` (module docs).
    fn open(&mut self, town: &TownView, grid: &ShallowWater, now: f64) -> Result<()> {
        let c = &self.config;
        let d = c.spacing;
        let (lo, hi) = self.rect();
        let params = crate::sph::WaterParams {
            spacing: d,
            solver: crate::sph::params::SolverKind::Dfsph,
            bed_manning: c.bed_manning.unwrap_or(grid.params.manning as f32),
            ..town.water.clone()
        };
        let h = params.h();
        let solids = town.solids;
        // the ground's range over the rectangle
        let (mut g_lo, mut g_hi) = (f32::INFINITY, f32::NEG_INFINITY);
        let (nx, ny) = (((hi.x - lo.x) / d).ceil() as usize + 1, ((hi.y - lo.y) / d).ceil() as usize + 1);
        for j in 0..ny {
            for i in 0..nx {
                let g = solids.ground_height((lo.x + i as f32 * d).min(hi.x), (lo.y + j as f32 * d).min(hi.y));
                (g_lo, g_hi) = (g_lo.min(g), g_hi.max(g));
            }
        }
        let z_min = if solids.terrain.is_some() { g_lo - 2.0 * h } else { solids.domain.bounds.min.z };
        let z_max = g_hi + c.height;
        // the seams: each side in segments of about a flood cell, ends on the lattice
        let cell = grid.cell as f32;
        let thick = h + d;
        let (mut inlets, mut outlets, mut seams) = (Vec::new(), Vec::new(), Vec::new());
        let mut sides = Vec::new();
        for face in [Face::XMin, Face::XMax, Face::YMin, Face::YMax] {
            let (s0, s1) = if matches!(face, Face::XMin | Face::XMax) { (lo.y, hi.y) } else { (lo.x, hi.x) };
            let n = ((s1 - s0) / cell).round().max(1.0) as usize;
            let cut = |k: usize| if k == n { s1 } else { s0 + ((k as f32 * (s1 - s0) / n as f32) / d).round() * d };
            // the segments not inside a building, and the side's flow into the window
            let mut segs = Vec::new();
            let (mut q, mut wet) = (0.0f64, 0.0f64);
            for k in 0..n {
                let (a, b) = (cut(k), cut(k + 1));
                let (pts, inward) = seam_points(face, a, b, lo, hi, cell);
                let open = pts.iter().any(|p| !solids.is_inside(Vec3::new(p.x, p.y, solids.ground_height(p.x, p.y) + 0.5 * h)));
                if b - a < d || !open {
                    continue;
                }
                let (depth, _, _, qk) = seam_flow(grid, solids, &pts, inward, b - a);
                q += qk;
                wet += depth as f64 * (b - a) as f64;
                segs.push((a, b));
            }
            // the side is an inlet or an outlet as a whole, by its mean flow
            // (depth-weighted) at opening; its segments still dry then fill as
            // the flood comes (a rising flood left dry segments out, measured)
            let un = if wet > 0.0 { (q / wet) as f32 } else { 0.0 };
            if un.abs() >= c.min_flow.max(1e-6) {
                sides.push((face, un, segs));
            }
        }
        let seamed = |f: Face| sides.iter().any(|s| s.0 == f);
        for (face, un, segs) in &sides {
            let (face, un) = (*face, *un);
            // where two seamed sides meet, neither's buffer takes the corner: a
            // buffer's depth is left free at each end (over a corner two buffers
            // doubled its water, and the water one released ran into the other's:
            // the town's window blew up there, 47 m/s at t = 69 s, measured); the
            // seam still carries the flood's discharge over its whole segment
            // (`seam_values`), and what reaches a corner leaves by its open faces
            let (lo_end, hi_end) = match face {
                Face::XMin | Face::XMax => {
                    (lo.y + if seamed(Face::YMin) { thick } else { 0.0 }, hi.y - if seamed(Face::YMax) { thick } else { 0.0 })
                }
                _ => (lo.x + if seamed(Face::XMin) { thick } else { 0.0 }, hi.x - if seamed(Face::XMax) { thick } else { 0.0 }),
            };
            for &(a, b) in segs {
                let (ba, bb) = (a.max(lo_end), b.min(hi_end));
                if bb - ba < d {
                    continue;
                }
                let (bmin, bmax) = match face {
                    Face::XMin => (Vec3::new(lo.x, ba, z_min), Vec3::new(lo.x + thick, bb, z_max)),
                    Face::XMax => (Vec3::new(hi.x - thick, ba, z_min), Vec3::new(hi.x, bb, z_max)),
                    Face::YMin => (Vec3::new(ba, lo.y, z_min), Vec3::new(bb, lo.y + thick, z_max)),
                    _ => (Vec3::new(ba, hi.y - thick, z_min), Vec3::new(bb, hi.y, z_max)),
                };
                let v = inward(face).extend(0.0) * un.abs();
                let kind = if un > 0.0 {
                    // laid deep enough to hold water; `open` lays it on the window's
                    // lattice at the flood's level, and it fills at the first step
                    inlets.push(InletConfig { min: bmin, max: bmax, velocity: v, surface: z_max - d, start: f32::MIN_POSITIVE });
                    SeamKind::Inlet(inlets.len() - 1)
                } else {
                    outlets.push(OutletConfig { min: bmin, max: bmax, velocity: -v });
                    SeamKind::Outlet(outlets.len() - 1)
                };
                seams.push(Seam { face, a, b, ba, bb, kind, cols: 0 });
            }
        }
        let mut closed = vec![Face::ZMin];
        for face in [Face::XMin, Face::XMax, Face::YMin, Face::YMax] {
            if !seams.iter().any(|s| s.face == face) {
                closed.push(face);
            }
        }
        let buildings = solids
            .prisms
            .iter()
            .filter(|p| {
                let (a, b) = p.footprint.bounds();
                a.x < hi.x && b.x > lo.x && a.y < hi.y && b.y > lo.y
            })
            .map(|p| PrismConfig { polygon: p.footprint.vertices.iter().map(|v| [v.x, v.y]).collect(), z_min: p.z_min, z_max: p.z_max })
            .collect();
        let config = WorldConfig {
            domain: crate::geom::Domain {
                bounds: crate::geom::Aabb::new(lo.extend(z_min), hi.extend(z_max)),
                closed,
                periodic: [false, false],
            },
            terrain: solids.terrain.clone(),
            buildings,
            water: params.clone(),
            blocks: Vec::new(),
            emitters: Vec::new(),
            sinks: Vec::new(),
            inlets,
            outlets,
            agents: Vec::new(),
            agent_model: town.agent_model.clone(),
            hazard: Default::default(),
            safe_zones: Vec::new(),
            navigation: None,
            stairs: Vec::new(),
            swe: None,
            windows: Vec::new(),
            seed: town.seed,
            threads: town.threads,
            max_memory_bytes: town.max_memory_bytes,
        };
        let mut world = World::new(config)?;
        world.exec.pool = town.pool.clone();
        // one lattice for the whole window: the flood's water and every seam's buffer
        let clearance = params.rest_distance();
        let span = BlockConfig { min: lo.extend(z_min), max: hi.extend(z_max), velocity: Vec3::ZERO, spin: 0.0, spin_center: [0.0; 2] };
        let xs = axis_lattice(&span, 0, d, clearance, &world.solids);
        let ys = axis_lattice(&span, 1, d, clearance, &world.solids);
        for s in &mut seams {
            let line = if matches!(s.face, Face::XMin | Face::XMax) { &ys } else { &xs };
            let across: Vec<f32> = line.iter().copied().filter(|&t| t >= s.ba && t < s.bb).collect();
            s.cols = across.len();
            if let SeamKind::Inlet(k) = s.kind {
                let World { sources, solids, .. } = &mut world;
                sources.inlets[k].set_across(across, d, clearance, solids);
            }
        }
        fill_from_flood(&mut world, grid, &xs, &ys);
        self.seams = seams;
        self.last = self.seam_values(grid, solids).0;
        self.drive(&mut world, &self.last);
        world.spin_up(c.spin_up as f64)?;
        self.opened = now;
        self.last_time = now;
        self.base = (Self::sph_in(&world), Self::sph_out(&world), world.budget.removed_open as f64 * (d as f64).powi(3));
        self.world = Some(Box::new(world));
        Ok(())
    }

    /// Each seam's (speed into or out of the window [m/s], level [m]) in the
    /// flood now. The speed carries the flood's discharge across the segment
    /// through the SPH's cross-section there (its lattice columns × layers ×
    /// d²): next to a wall the SPH holds no water within its rest distance, and
    /// the flood's speed alone carried 7 % less through a 3 m channel (measured).
    /// Also each seam's flood flux into the window `∫ h u·n dl` [m³/s] (the balance's).
    fn seam_values(&self, grid: &ShallowWater, solids: &Solids) -> (Vec<(f32, f32)>, Vec<f64>) {
        let (lo, hi) = self.rect();
        let d = self.config.spacing;
        self.seams
            .iter()
            .map(|s| {
                let (pts, inward) = seam_points(s.face, s.a, s.b, lo, hi, grid.cell as f32);
                let (depth, level, un, q) = seam_flow(grid, solids, &pts, inward, s.b - s.a);
                let layers = (depth / d).round().max(1.0);
                let r = if s.cols > 0 { ((s.b - s.a) * depth / (s.cols as f32 * layers * d * d)).clamp(0.5, 2.0) } else { 1.0 };
                let un = un * r;
                match s.kind {
                    SeamKind::Inlet(_) => ((un, level), q),
                    SeamKind::Outlet(_) => ((-un, level), q),
                }
            })
            .unzip()
    }

    fn sph_in(w: &World) -> f64 {
        w.sources.inlets.iter().map(|i| i.volume_in(w.water.params.spacing)).sum()
    }

    /// The water that left sideways: by the outlets and the open parts of the sides (and the top) [m³].
    fn sph_out(w: &World) -> f64 {
        (w.budget.removed_by_outlet.iter().sum::<u64>() + w.budget.removed_open) as f64 * (w.water.params.spacing as f64).powi(3)
    }

    /// Set the seams to `vals` (inlets: speed and level; outlets: speed).
    fn drive(&self, w: &mut World, vals: &[(f32, f32)]) {
        let d = w.water.params.spacing;
        let clearance = w.water.params.rest_distance();
        for (s, &(speed, level)) in self.seams.iter().zip(vals) {
            match s.kind {
                SeamKind::Inlet(k) => w.sources.inlets[k].drive(speed, level, d, clearance, &w.solids),
                SeamKind::Outlet(k) => w.sources.outlets[k].0.velocity = -inward(s.face).extend(0.0) * speed.max(0.0),
            }
        }
    }

    /// Follow the flood to town time `t_end` [s]: the seams from the flood, the
    /// window's water stepped there, the balance row added.
    fn follow(&mut self, grid: &ShallowWater, solids: &Solids, t_end: f64, dt: f64) -> Result<()> {
        let (next, flux) = self.seam_values(grid, solids);
        let Some(mut world) = self.world.take() else { return Ok(()) };
        let (t0, t1) = (self.last_time, grid.time.max(t_end));
        let lerp = |t: f64| -> Vec<(f32, f32)> {
            let a = if t1 > t0 { ((t - t0) / (t1 - t0)).clamp(0.0, 1.0) as f32 } else { 1.0 };
            self.last.iter().zip(&next).map(|(p, q)| (p.0 + a * (q.0 - p.0), p.1 + a * (q.1 - p.1))).collect()
        };
        let r = (|| {
            // a remainder below a tenth of the last step is left for the next town
            // step (a step of 1e-8 s in the density solve threw water at 2,000 m/s)
            while self.opened + world.clock.time < t_end - (0.1 * world.clock.last_dt as f64).max(1e-9) {
                let t = self.opened + world.clock.time;
                self.drive(&mut world, &lerp(t));
                world.step_inner(Some((t_end - t) as f32))?;
            }
            Ok(())
        })();
        let end = lerp(t_end);
        self.world = Some(world);
        r?;
        self.last = end;
        self.last_time = t_end;
        // the balance row: the flood's flux over the seams this step
        let (mut q_in, mut q_out) = (0.0, 0.0);
        for (s, q) in self.seams.iter().zip(&flux) {
            let q = q * dt;
            match s.kind {
                SeamKind::Inlet(_) => q_in += q,
                SeamKind::Outlet(_) => q_out -= q,
            }
        }
        let w = self.world.as_deref().expect("put back above");
        let v = (w.water.params.spacing as f64).powi(3);
        let bal = &mut self.balance;
        let (prev_in, prev_out) = (bal.swe_in.last().copied().unwrap_or(0.0), bal.swe_out.last().copied().unwrap_or(0.0));
        bal.time.push(t_end);
        bal.swe_in.push(prev_in + q_in);
        bal.swe_out.push(prev_out + q_out);
        bal.sph_in.push(Self::sph_in(w) - self.base.0);
        bal.sph_out.push(Self::sph_out(w) - self.base.1);
        bal.sph_open.push(w.budget.removed_open as f64 * v - self.base.2);
        bal.volume.push(w.water.particles.len() as f64 * v);
        Ok(())
    }
}

impl Window {
    /// The seams: (side `x-`, `x+`, `y-` or `y+`, the segment's ends along it [m], `inlet` or `outlet`).
    pub fn seams(&self) -> Vec<(&'static str, f32, f32, &'static str)> {
        self.seams
            .iter()
            .map(|s| {
                let side = match s.face {
                    Face::XMin => "x-",
                    Face::XMax => "x+",
                    Face::YMin => "y-",
                    _ => "y+",
                };
                (side, s.a, s.b, if matches!(s.kind, SeamKind::Inlet(_)) { "inlet" } else { "outlet" })
            })
            .collect()
    }

    /// The window's water on square cells of `cell` [m] from its south-west
    /// corner: (nx, ny, depth [m], depth-averaged horizontal speed [m/s]),
    /// row-major (`hazard::column`, spray left out); None before it opens.
    pub fn columns(&self, cell: f32) -> Option<(usize, usize, Vec<f32>, Vec<f32>)> {
        let w = self.world.as_deref()?;
        let (lo, hi) = self.rect();
        let (nx, ny) = (((hi.x - lo.x) / cell).floor().max(1.0) as usize, ((hi.y - lo.y) / cell).floor().max(1.0) as usize);
        let (d, s) = w.map_depth_speed(cell, nx, ny);
        Some((nx, ny, d, s))
    }
}

/// What a window takes from the town to build its world.
struct TownView<'a> {
    solids: &'a Solids,
    agent_model: &'a AgentModel,
    water: &'a crate::sph::WaterParams,
    pool: std::sync::Arc<rayon::ThreadPool>,
    seed: u64,
    threads: usize,
    max_memory_bytes: u64,
}

/// The window's lattice (`xs` × `ys`) filled up to the flood's surface
/// with its depth-averaged velocity (module docs), around the inlets' buffers.
fn fill_from_flood(w: &mut World, grid: &ShallowWater, xs: &[f32], ys: &[f32]) {
    let d = w.water.params.spacing;
    let clearance = w.water.params.rest_distance();
    let rho = w.water.params.rest_density;
    let z_min = w.solids.domain.bounds.min.z;
    let buffers: Vec<crate::geom::Aabb> = w.sources.inlets.iter().map(|i| crate::geom::Aabb::new(i.config.min, i.config.max)).collect();
    let mut added = 0u64;
    for &y in ys {
        for &x in xs {
            let (depth, u, v) = grid.sample(x as f64, y as f64);
            if depth < 0.5 * d as f64 {
                continue;
            }
            let top = w.solids.ground_height(x, y) + depth as f32;
            let vel = Vec3::new(u as f32, v as f32, 0.0);
            for z in crate::sph::sources::column_heights(&w.solids, x, y, z_min, top, d, clearance) {
                let p = Vec3::new(x, y, z);
                if !w.solids.domain.bounds.contains(p) || w.solids.is_near_sideways(p, clearance) || buffers.iter().any(|b| b.contains(p)) {
                    continue;
                }
                let id = w.water.next_id;
                w.water.particles.push(p, vel, id, rho);
                w.water.next_id += 1;
                added += 1;
            }
        }
    }
    w.budget.initial += added;
}

/// The windows stage of the shallow-water step: each window opens when its
/// time comes and follows the flood to the end of the people's step.
pub(in crate::sim) fn step_windows(w: &mut World, cx: &mut StepContext) -> Result<()> {
    let WaterModel::Shallow(flood) = &mut w.water.model else { return Ok(()) };
    if flood.windows.is_empty() {
        return Ok(());
    }
    let t_end = w.clock.time + cx.dt as f64;
    let town = TownView {
        solids: &w.solids,
        agent_model: &w.crowd.agent_model,
        water: &w.water.params,
        pool: w.exec.pool.clone(),
        seed: w.exec.seed,
        threads: w.exec.threads,
        max_memory_bytes: w.exec.max_memory_bytes,
    };
    let mut events = Vec::new();
    for win in &mut flood.windows {
        if win.world.is_none() {
            if t_end < win.config.open as f64 - 1e-9 {
                continue;
            }
            win.open(&town, &flood.grid, w.clock.time)?;
        }
        win.sync_bodies(&w.crowd.agents, w.clock.time, &mut events);
        win.follow(&flood.grid, town.solids, t_end, cx.dt as f64)?;
        win.collect_loads();
    }
    w.crowd.events.append(&mut events);
    Ok(())
}
