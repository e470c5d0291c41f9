//! Where water comes from and where it goes (SPEC §S3): initial blocks filled on
//! a lattice, inflow emitters (a rectangular patch emitting layers of particles
//! at a set velocity, or at a set volume rate), and outflow sinks (boxes that
//! remove and count the particles entering them).

use crate::error::{FloodcrowdError, Result};
use crate::geom::{Aabb, Domain, Face, Solids};
use glam::Vec3;

crate::declare_params! {
    /// A box of water present at the start (`[[water.blocks]]`, declared once: issue 32).
    pub struct BlockConfig in "water.blocks" as list {
        /// Lower corner of the box
        min: Vec3 = Vec3::ZERO, unit "m", required true;
        /// Upper corner of the box
        max: Vec3 = Vec3::ZERO, unit "m", required true;
        /// Initial velocity of the water
        velocity: Vec3 = Vec3::ZERO, unit "m/s";
        /// Solid-body rotation about a vertical axis through `spin_center`, added to `velocity` (counter-clockwise seen from above)
        spin: f32 = 0.0, unit "rad/s";
        /// The axis of `spin`, (x, y)
        spin_center: [f32; 2] = [0.0, 0.0], unit "m";
    }
}

impl BlockConfig {
    /// Initial velocity of the particle at `p` [m/s]: `velocity + spin ẑ × (p − c)`.
    pub fn velocity_at(&self, p: Vec3) -> Vec3 {
        let r = p.truncate() - glam::Vec2::from(self.spin_center);
        self.velocity + Vec3::new(-r.y, r.x, 0.0) * self.spin
    }
}

/// Refuses points within `r` of points already placed (a hash grid of cell `r`):
/// blocks, inlets and emitters never put a particle on top of existing water.
#[derive(Debug, Default)]
pub struct Placer {
    r: f32,
    cells: std::collections::HashMap<(i32, i32, i32), Vec<Vec3>>,
}

impl Placer {
    /// An empty placer keeping points `r` [m] apart.
    pub fn new(r: f32) -> Self {
        Placer { r, cells: Default::default() }
    }

    fn key(&self, p: Vec3) -> (i32, i32, i32) {
        ((p.x / self.r).floor() as i32, (p.y / self.r).floor() as i32, (p.z / self.r).floor() as i32)
    }

    /// Is a placed point closer than `r` to `p`?
    pub fn is_taken(&self, p: Vec3) -> bool {
        let (i, j, k) = self.key(p);
        let r2 = self.r * self.r;
        for di in -1..=1 {
            for dj in -1..=1 {
                for dk in -1..=1 {
                    if let Some(v) = self.cells.get(&(i + di, j + dj, k + dk)) {
                        if v.iter().any(|q| (*q - p).length_squared() < r2) {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }

    /// Record `p` as placed.
    pub fn insert(&mut self, p: Vec3) {
        let k = self.key(p);
        self.cells.entry(k).or_default().push(p);
    }

    /// Place `p` unless it is taken; returns whether it was placed.
    pub fn place(&mut self, p: Vec3) -> bool {
        if self.is_taken(p) {
            return false;
        }
        self.insert(p);
        true
    }
}

/// The heights of one lattice column at (x, y) for water from `z_min` up to the
/// level `z_top` [m]: on a bed (the ground at or above `z_min − d/2`, over
/// terrain or a closed floor) the lowest particle sits at the Akinci rest
/// distance `clearance` from the bed (measured along the slope's normal) and the
/// column holds `round((z_top − bed) / d)` layers, so that its water volume is
/// the nominal one; a column over no bed is the plain lattice `z_min + (k + ½) d`.
pub fn column_heights(solids: &Solids, x: f32, y: f32, z_min: f32, z_top: f32, spacing: f32, clearance: f32) -> Vec<f32> {
    let bed = solids.ground_height(x, y);
    if solids.has_bed() && bed >= z_min - 0.5 * spacing {
        let n = ((z_top - bed) / spacing).round().max(0.0) as usize;
        let start = bed + clearance * solids.ground_secant(x, y, 0.5 * spacing);
        (0..n).map(|k| start + k as f32 * spacing).collect()
    } else {
        let n = ((z_top - z_min) / spacing).floor().max(0.0) as usize;
        (0..n).map(|k| z_min + (k as f32 + 0.5) * spacing).collect()
    }
}

/// The particles of a block: lattice columns at `min + (i + ½) d` over its
/// footprint ([`column_heights`]), without points inside a solid, within
/// `clearance` of one sideways or above, or taken in `placer`. A block resting on
/// the bed holds its nominal water volume (the part of the box above the
/// ground) within a layer's rounding per column, as SPlisHSPlasH's scenes place
/// fluid at the boundary's rest distance.
pub fn fill_block(block: &BlockConfig, spacing: f32, clearance: f32, solids: &Solids, placer: &mut Placer) -> Vec<Vec3> {
    let xs = axis_lattice(block, 0, spacing, clearance, solids);
    let ys = axis_lattice(block, 1, spacing, clearance, solids);
    let mut out = Vec::new();
    for &y in &ys {
        for &x in &xs {
            for z in column_heights(solids, x, y, block.min.z, block.max.z, spacing, clearance) {
                let p = Vec3::new(x, y, z);
                if solids.domain.bounds.contains(p) && !solids.is_near_sideways(p, clearance) && placer.place(p) {
                    out.push(p);
                }
            }
        }
    }
    out
}

/// The lattice coordinates of a block along horizontal `axis`: `min + (i + ½) d`,
/// or, where the block is flush with a closed domain face, starting at the rest
/// distance from that face with the block's `round(L / d)` columns (so a block
/// drawn against a wall keeps its volume; against walls on both sides only the
/// columns that fit between the two rest distances remain).
pub fn axis_lattice(block: &BlockConfig, axis: usize, d: f32, c: f32, solids: &Solids) -> Vec<f32> {
    use crate::geom::Face;
    let b = solids.domain.bounds;
    let (lo_face, hi_face) = if axis == 0 { (Face::XMin, Face::XMax) } else { (Face::YMin, Face::YMax) };
    let lo_wall = solids.domain.is_closed(lo_face) && block.min[axis] <= b.min[axis] + 0.5 * d;
    let hi_wall = solids.domain.is_closed(hi_face) && block.max[axis] >= b.max[axis] - 0.5 * d;
    let len = block.max[axis] - block.min[axis];
    let n = (len / d).round().max(0.0) as usize;
    match (lo_wall, hi_wall) {
        (true, false) => (0..n).map(|i| b.min[axis] + c + i as f32 * d).collect(),
        (false, true) => (0..n).map(|i| b.max[axis] - c - i as f32 * d).rev().collect(),
        (true, true) => {
            // wall to wall: the columns centred between the walls, so both walls
            // see the same gap (at least c). A lattice started at the low wall left
            // up to a spacing more at the high one, and a particle in that bed-wall
            // corner just past an inlet blew up (a 4.0 m flume at d = 0.08 m, 0.4 m
            // at 0.5 m/s: 62 m/s at t = 0.66 s, measured)
            let start = b.min[axis] + c;
            let end = b.max[axis] - c;
            let m = (((end - start) / d).floor().max(0.0) as usize + 1).min(n);
            let spare = (end - start - (m.max(1) - 1) as f32 * d).max(0.0);
            (0..m).map(|i| start + 0.5 * spare + i as f32 * d).collect()
        }
        (false, false) => (0..(len / d).floor().max(0.0) as usize).map(|i| block.min[axis] + (i as f32 + 0.5) * d).collect(),
    }
}

/// The nominal water volume of a block [m³]: the part of its box above the
/// ground (and inside the domain), integrated on the lattice columns.
pub fn block_nominal_volume(block: &BlockConfig, spacing: f32, solids: &Solids) -> f64 {
    let size = block.max - block.min;
    let (nx, ny) = ((size.x / spacing).floor() as usize, (size.y / spacing).floor() as usize);
    let mut v = 0.0f64;
    for iy in 0..ny {
        for ix in 0..nx {
            let x = block.min.x + (ix as f32 + 0.5) * spacing;
            let y = block.min.y + (iy as f32 + 0.5) * spacing;
            let bottom = if solids.has_bed() { solids.ground_height(x, y).max(block.min.z) } else { block.min.z };
            v += (block.max.z - bottom).max(0.0) as f64;
        }
    }
    v * (spacing as f64).powi(2)
}

crate::declare_params! {
    /// An inflow patch (SPEC §S3): a `width × height` rectangle centred at
    /// `center`, facing `direction`, emitting particles at `speed` [m/s] along it,
    /// or at `rate` [m³/s] (then `speed = rate / (width · height)`); exactly one
    /// of the two ([`EmitterConfig::validate`]). `[[water.emitters]]`, declared once (issue 32).
    pub struct EmitterConfig in "water.emitters" as list {
        /// Centre of the patch
        center: Vec3 = Vec3::ZERO, unit "m", required true;
        /// Direction of the emitted flow (normalised on use; non-zero)
        direction: Vec3 = Vec3::ZERO, unit "-", required true;
        /// Extent along the horizontal tangent (at least one particle spacing)
        width: f32 = 0.0, unit "m", gt 0.0, required true;
        /// Extent along the second tangent, vertical for a horizontal direction (at least one particle spacing)
        height: f32 = 0.0, unit "m", gt 0.0, required true;
        /// Emission speed; give this or `rate`
        speed: Option<f32> = None, unit "m/s", gt 0.0;
        /// Volume rate; give this or `speed`
        rate: Option<f32> = None, unit "m³/s", gt 0.0;
        /// Emission starts at this time
        start: f32 = 0.0, unit "s", ge 0.0;
        /// Emission stops at this time (left out: never)
        stop: Option<f32> = None, unit "s";
    }
}

impl EmitterConfig {
    /// The rules of one emitter that need no more than the `domain` and the
    /// particle `spacing` [m] (the declared bounds are `check_at`'s): a
    /// non-zero direction, a patch at least one spacing wide and high, exactly
    /// one of `speed` and `rate`, the centre inside the domain. Returns the
    /// emission speed [m/s]; errors name `water.emitters[index]`.
    pub fn validate(&self, index: usize, domain: &Domain, spacing: f32) -> Result<f32> {
        let f = |name: &str| format!("water.emitters[{index}].{name}");
        if !self.direction.is_finite() || self.direction.normalize_or_zero() == Vec3::ZERO {
            return Err(FloodcrowdError::invalid(f("direction"), self.direction, "a non-zero vector"));
        }
        for (name, v) in [("width", self.width), ("height", self.height)] {
            if !(v.is_finite() && v >= spacing) {
                return Err(FloodcrowdError::invalid(f(name), v, format!("at least one particle spacing ({spacing} m)")));
            }
        }
        let speed = match (self.speed, self.rate) {
            (Some(s), None) => s,
            (None, Some(q)) => q / (self.width * self.height),
            _ => return Err(FloodcrowdError::invalid(f("speed"), "speed/rate", "exactly one of `speed` [m/s] or `rate` [m³/s]")),
        };
        if !(speed.is_finite() && speed > 0.0) {
            return Err(FloodcrowdError::invalid(f("speed"), speed, "a positive emission speed [m/s]"));
        }
        if !domain.bounds.contains(self.center) {
            return Err(FloodcrowdError::Geometry {
                field: f("center"),
                reason: format!("the emitter centre {} lies outside the domain", self.center),
            });
        }
        Ok(speed)
    }
}

/// An emitter with its running state.
#[derive(Debug, Clone)]
pub struct Emitter {
    /// The configuration.
    pub config: EmitterConfig,
    dir: Vec3,
    speed: f32,
    slots: Vec<Vec3>,
    travelled: f32,
    /// Particles emitted so far.
    pub emitted: u64,
}

impl Emitter {
    /// The running state (distance travelled since the last row [m], particles
    /// emitted), for a checkpoint.
    pub fn state(&self) -> (f32, u64) {
        (self.travelled, self.emitted)
    }

    /// Restore what [`Emitter::state`] returned.
    pub fn set_state(&mut self, (travelled, emitted): (f32, u64)) {
        self.travelled = travelled;
        self.emitted = emitted;
    }

    /// Check the configuration and lay out the emission slots.
    pub fn new(config: EmitterConfig, index: usize, spacing: f32, clearance: f32, solids: &Solids) -> Result<Self> {
        let f = |name: &str| format!("water.emitters[{index}].{name}");
        let speed = config.validate(index, &solids.domain, spacing)?;
        let dir = config.direction.normalize_or_zero();
        let t1 = if dir.z.abs() < 0.99 { Vec3::Z.cross(dir).normalize() } else { Vec3::X };
        let t2 = dir.cross(t1).normalize();
        let (nw, nh) = ((config.width / spacing).floor() as usize, (config.height / spacing).floor() as usize);
        let mut slots = Vec::with_capacity(nw * nh);
        for j in 0..nh {
            for i in 0..nw {
                let u = (i as f32 + 0.5) * spacing - 0.5 * nw as f32 * spacing;
                let v = (j as f32 + 0.5) * spacing - 0.5 * nh as f32 * spacing;
                let p = config.center + t1 * u + t2 * v;
                // no slot closer to a solid than the boundary's rest distance (slopes included)
                let above = p.z >= solids.ground_height(p.x, p.y) + clearance * solids.ground_secant(p.x, p.y, 0.5 * spacing);
                if solids.domain.bounds.contains(p) && above && !solids.is_near_sideways(p, clearance) {
                    slots.push(p);
                }
            }
        }
        if 2 * slots.len() < nw * nh {
            return Err(FloodcrowdError::Geometry {
                field: f("center"),
                reason: format!(
                    "the patch lies mostly inside the terrain or a solid or outside the domain: {} of its {} emission slots are \
                     clear (at least half must be, {clearance:.3} m from every solid); move it up or make it smaller",
                    slots.len(),
                    nw * nh
                ),
            });
        }
        Ok(Emitter { config, dir, speed, slots, travelled: spacing, emitted: 0 })
    }

    /// Velocity of emitted particles [m/s].
    pub fn velocity(&self) -> Vec3 {
        self.dir * self.speed
    }

    /// Advance by `dt` from time `t` [s]; calls `emit(x, v)` for each new particle.
    pub fn step(&mut self, t: f64, dt: f32, spacing: f32, mut emit: impl FnMut(Vec3, Vec3)) {
        let active = t >= self.config.start as f64 && self.config.stop.is_none_or(|s| t < s as f64);
        if !active {
            return;
        }
        self.travelled += self.speed * dt;
        let v = self.velocity();
        while self.travelled >= spacing {
            self.travelled -= spacing;
            // the layer has already moved `travelled` beyond the patch
            for &s in &self.slots {
                emit(s + self.dir * self.travelled, v);
                self.emitted += 1;
            }
        }
    }
}

crate::declare_params! {
    /// An outflow box: particles entering it are removed and counted (`[[water.sinks]]`, declared once: issue 32).
    pub struct SinkConfig in "water.sinks" as list {
        /// Lower corner of the box
        min: Vec3 = Vec3::ZERO, unit "m", required true;
        /// Upper corner of the box
        max: Vec3 = Vec3::ZERO, unit "m", required true;
    }
}

impl SinkConfig {
    /// The sink's box.
    pub fn aabb(&self) -> Aabb {
        Aabb::new(self.min, self.max)
    }
}

/// The axis (0 = x, 1 = y) and sign of an open boundary's velocity [m/s], which
/// must be non-zero, horizontal and along x or y; errors name `field`.
fn horizontal_axis(v: Vec3, field: &str) -> Result<(usize, f32)> {
    let speed = v.length();
    if !(v.is_finite() && speed > 0.0) {
        return Err(FloodcrowdError::invalid(field, v, "a non-zero horizontal velocity along x or y [m/s]"));
    }
    let axis = if v.x.abs() >= 0.999 * speed {
        0
    } else if v.y.abs() >= 0.999 * speed {
        1
    } else {
        return Err(FloodcrowdError::invalid(field, v, "a velocity along x or y (e.g. [5, 0, 0]) [m/s]"));
    };
    Ok((axis, v[axis].signum()))
}

crate::declare_params! {
    /// An inflow buffer (SPEC §S3 open boundaries), in the kinematic form of the
    /// buffer zones of Federico et al. 2012 (Eur. J. Mech. B 34) and Tafuni et al.
    /// 2018 (CMAME 342): a box, at least one support radius thick along the flow,
    /// filled up to the imposed water level `surface` with particles that move at
    /// the imposed `velocity` whatever the water does to them (they press on the
    /// water like fluid, the water cannot push them). A particle that crosses the
    /// box's downstream face becomes ordinary water; each time the buffer has moved
    /// one spacing a new layer enters at its upstream face. The inflow is then
    /// exactly `U · A(D)` and the water leaving the buffer is a layer of the
    /// imposed depth and speed.
    ///
    /// `[[water.inlets]]`, declared once (issue 32).
    pub struct InletConfig in "water.inlets" as list {
        /// Lower corner of the buffer box (at least one support radius thick along the flow)
        min: Vec3 = Vec3::ZERO, unit "m", required true;
        /// Upper corner of the buffer box
        max: Vec3 = Vec3::ZERO, unit "m", required true;
        /// Imposed velocity, horizontal and along x or y
        velocity: Vec3 = Vec3::ZERO, unit "m/s", required true;
        /// Imposed water level (absolute height of the free surface)
        surface: f32 = 0.0, unit "m", required true;
        /// The inflow starts (the buffer fills) at this time
        start: f32 = 0.0, unit "s", ge 0.0;
    }
}

/// An inlet with its running state.
#[derive(Debug, Clone)]
pub struct Inlet {
    /// The configuration.
    pub config: InletConfig,
    axis: usize,
    sign: f32,
    speed: f32,
    /// Upstream and downstream face coordinates along `axis` [m].
    u0: f32,
    u1: f32,
    /// The lattice coordinates across the flow.
    across: Vec<f32>,
    /// The cross-section lattice (the axis coordinate is set on emission).
    slots: Vec<Vec3>,
    /// Where a layer enters, from the upstream face along the flow [m]: half a
    /// spacing, or the Akinci rest distance from a closed domain face just
    /// upstream (see [`Inlet::new`]).
    entry: f32,
    travelled: f32,
    /// Particles that entered the buffer so far (the initial fill included).
    pub emitted: u64,
    /// Whether the buffer has been filled (at `start`).
    pub filled: bool,
}

impl Inlet {
    /// The running state (distance travelled since the last row [m], particles
    /// that entered, filled), for a checkpoint.
    pub fn state(&self) -> (f32, u64, bool) {
        (self.travelled, self.emitted, self.filled)
    }

    /// Restore what [`Inlet::state`] returned.
    pub fn set_state(&mut self, (travelled, emitted, filled): (f32, u64, bool)) {
        self.travelled = travelled;
        self.emitted = emitted;
        self.filled = filled;
    }

    /// Check the configuration and lay out the cross-section.
    pub fn new(config: InletConfig, index: usize, spacing: f32, h: f32, clearance: f32, solids: &Solids) -> Result<Self> {
        let f = |name: &str| format!("water.inlets[{index}].{name}");
        let v = config.velocity;
        let (axis, sign) = horizontal_axis(v, &f("velocity"))?;
        let speed = v.length();
        let b = Aabb::new(config.min, config.max);
        if !b.is_valid() || !solids.domain.bounds.contains(0.5 * (config.min + config.max)) {
            return Err(FloodcrowdError::invalid(
                f("min"),
                format!("min {} max {}", config.min, config.max),
                "a box with positive size whose centre lies in the domain",
            ));
        }
        let thick = config.max[axis] - config.min[axis];
        if thick < h {
            return Err(FloodcrowdError::invalid(
                f("max"),
                thick,
                format!("a buffer at least one support radius ({h:.3} m) thick along the flow"),
            ));
        }
        if !(config.start.is_finite() && config.start >= 0.0) {
            return Err(FloodcrowdError::invalid(f("start"), config.start, "a time >= 0 [s]"));
        }
        if !config.surface.is_finite() {
            return Err(FloodcrowdError::invalid(f("surface"), config.surface, "a finite water level [m]"));
        }
        let (u0, u1) = if sign > 0.0 { (config.min[axis], config.max[axis]) } else { (config.max[axis], config.min[axis]) };
        // across the flow, the same lattice as a block's: flush with a closed side
        // wall at the rest distance (so the inlet's water meets the river's)
        let span = BlockConfig { min: config.min, max: config.max, velocity: Vec3::ZERO, spin: 0.0, spin_center: [0.0; 2] };
        let across = axis_lattice(&span, 1 - axis, spacing, clearance, solids);
        let slots = Self::lay_slots(&config, axis, u0, u1, &across, spacing, clearance, solids);
        if slots.is_empty() {
            return Err(FloodcrowdError::Geometry {
                field: f("surface"),
                reason: format!(
                    "the buffer holds no water: its level {} m is less than a spacing above the bed everywhere in it",
                    config.surface
                ),
            });
        }
        // A layer enters half a spacing from the upstream face, but never nearer
        // than the rest distance `clearance` to a closed domain face behind it:
        // at d = 0.2 m a layer 0.75 d from the river's closed x- face summed
        // ρ̃ = 1.41 with the face's samples, a compression no velocity change of
        // the buffer (its velocity is imposed) can undo, and the density solve
        // ran to its cap of 100 iterations in one step in ten (measured on
        // `scenarios/river.toml`).
        let b = solids.domain.bounds;
        let upstream_face = match (axis, sign > 0.0) {
            (0, true) => crate::geom::Face::XMin,
            (0, false) => crate::geom::Face::XMax,
            (_, true) => crate::geom::Face::YMin,
            (_, false) => crate::geom::Face::YMax,
        };
        let wall = if sign > 0.0 { b.min[axis] } else { b.max[axis] };
        let gap = sign * (u0 - wall);
        let entry = if solids.domain.is_closed(upstream_face) { (clearance - gap).max(0.5 * spacing) } else { 0.5 * spacing };
        Ok(Inlet { config, axis, sign, speed, u0, u1, across, slots, entry, travelled: entry, emitted: 0, filled: false })
    }

    /// The imposed velocity [m/s].
    pub fn velocity(&self) -> Vec3 {
        self.config.velocity
    }

    /// The cross-section lattice of a buffer: the columns at `across` (the
    /// coordinates across the flow), each up to the level `surface`.
    #[allow(clippy::too_many_arguments)]
    fn lay_slots(
        config: &InletConfig,
        axis: usize,
        u0: f32,
        u1: f32,
        across: &[f32],
        spacing: f32,
        clearance: f32,
        solids: &Solids,
    ) -> Vec<Vec3> {
        let mid = 0.5 * (u0 + u1);
        let mut slots = Vec::new();
        for &tc in across {
            let (x, y) = if axis == 0 { (mid, tc) } else { (tc, mid) };
            for z in column_heights(solids, x, y, config.min.z, config.surface, spacing, clearance) {
                let p = Vec3::new(x, y, z);
                if z < config.max.z && !solids.is_near_sideways(p, 0.99 * clearance) {
                    slots.push(p);
                }
            }
        }
        slots
    }

    /// Follow a flow that changes (a window's seam, issue 35): the imposed speed
    /// along the inlet's own direction becomes `speed` [m/s] (a flow that turned
    /// round holds the buffer still: `speed` below 0 is 0) and its level
    /// `surface` [m]; the layers that enter from then on have the new level's
    /// columns (those already in the buffer keep theirs and leave as water).
    pub fn drive(&mut self, speed: f32, surface: f32, spacing: f32, clearance: f32, solids: &Solids) {
        let speed = if speed.is_finite() { speed.max(0.0) } else { 0.0 };
        let mut v = Vec3::ZERO;
        v[self.axis] = self.sign * speed;
        self.config.velocity = v;
        self.speed = speed;
        if surface.is_finite() && (surface - self.config.surface).abs() > 0.25 * spacing {
            self.config.surface = surface;
            self.slots = Self::lay_slots(&self.config, self.axis, self.u0, self.u1, &self.across, spacing, clearance, solids);
        }
    }

    /// Lay the cross-section on the lattice coordinates `across` [m] (a window
    /// puts its seams' buffers on its own lattice, issue 35), before the buffer fills.
    pub fn set_across(&mut self, across: Vec<f32>, spacing: f32, clearance: f32, solids: &Solids) {
        self.across = across;
        self.slots = Self::lay_slots(&self.config, self.axis, self.u0, self.u1, &self.across, spacing, clearance, solids);
    }

    /// The water that entered the buffer so far [m³] at `spacing` [m] (a particle's volume is d³).
    pub fn volume_in(&self, spacing: f32) -> f64 {
        self.emitted as f64 * (spacing as f64).powi(3)
    }

    /// Has `p` left the buffer through its downstream face?
    pub fn is_past(&self, p: Vec3) -> bool {
        self.sign * (p[self.axis] - self.u1) > 0.0
    }

    fn layer(&self, offset: f32, emit: &mut impl FnMut(Vec3, Vec3)) -> u64 {
        let mut n = 0;
        for &s in &self.slots {
            let mut p = s;
            p[self.axis] = self.u0 + self.sign * offset;
            emit(p, self.config.velocity);
            n += 1;
        }
        n
    }

    /// The initial fill: layers at `entry + k d` from the upstream face through
    /// the buffer (`(k + ½) d` away from walls).
    pub fn fill(&mut self, spacing: f32, mut emit: impl FnMut(Vec3, Vec3)) {
        let len = (self.u1 - self.u0).abs();
        let n = ((len - self.entry) / spacing + 0.5).floor().max(0.0) as usize;
        for k in 0..n {
            self.emitted += self.layer(self.entry + k as f32 * spacing, &mut emit);
        }
        self.travelled = self.entry;
        self.filled = true;
    }

    /// Advance by `dt` [s] from time `t` [s]: the buffer fills at `start`, then a
    /// new layer enters whenever there is room for one.
    pub fn step(&mut self, t: f64, dt: f32, spacing: f32, mut emit: impl FnMut(Vec3, Vec3)) {
        if !self.filled {
            if t + dt as f64 >= self.config.start as f64 {
                self.fill(spacing, emit);
            }
            return;
        }
        self.travelled += self.speed * dt;
        // `travelled`: how far the newest layer is from the upstream face
        while self.travelled >= self.entry + spacing {
            self.travelled -= spacing;
            self.emitted += self.layer(self.travelled, &mut emit);
        }
    }
}

crate::declare_params! {
    /// An outflow buffer: water inside the box leaves at the imposed horizontal
    /// `velocity` (its vertical motion stays free) and is removed when it crosses
    /// the box's downstream face. With the inlet's speed imposed here too, the
    /// level at the outlet settles where the outflow `U · A(D)` equals the inflow:
    /// at the inlet's depth, for slow (subcritical) rivers as for fast ones, where a
    /// free outfall would draw the level down to the critical depth.
    ///
    /// `[[water.outlets]]`, declared once (issue 32).
    pub struct OutletConfig in "water.outlets" as list {
        /// Lower corner of the buffer box
        min: Vec3 = Vec3::ZERO, unit "m", required true;
        /// Upper corner of the buffer box
        max: Vec3 = Vec3::ZERO, unit "m", required true;
        /// Imposed horizontal velocity, along x or y (with the inlet's speed the level settles at the inlet's depth)
        velocity: Vec3 = Vec3::ZERO, unit "m/s", required true;
    }
}

impl OutletConfig {
    /// Check the configuration in its `domain` for support radius `h` [m];
    /// errors name `water.outlets[index]`. The water leaves through the box's
    /// downstream face: a closed domain face within `h` of it holds the water
    /// there, at the imposed speed, against a wall (the level-drop trial with
    /// x+ closed blew up at step 7), so that is refused.
    pub fn validate(&self, index: usize, domain: &Domain, h: f32) -> Result<(usize, f32)> {
        let f = |name: &str| format!("water.outlets[{index}].{name}");
        let (axis, sign) = horizontal_axis(self.velocity, &f("velocity"))?;
        if !Aabb::new(self.min, self.max).is_valid() {
            return Err(FloodcrowdError::invalid(f("min"), format!("min {} max {}", self.min, self.max), "a box with positive size"));
        }
        let b = domain.bounds;
        let (face, wall, closed, side) = match (axis, sign > 0.0) {
            (0, true) => (self.max.x, b.max.x, Face::XMax, "x+"),
            (0, false) => (self.min.x, b.min.x, Face::XMin, "x-"),
            (_, true) => (self.max.y, b.max.y, Face::YMax, "y+"),
            (_, false) => (self.min.y, b.min.y, Face::YMin, "y-"),
        };
        if domain.is_closed(closed) && (wall - face).abs() < h {
            return Err(FloodcrowdError::invalid(
                f("velocity"),
                format!("{} (downstream face at {face} m, against the closed domain face \"{side}\" at {wall} m)", self.velocity),
                format!("an outlet whose water can leave: open the face (take \"{side}\" out of domain.closed) or end the outlet more than h = {h} m before it"),
            ));
        }
        Ok((axis, sign))
    }

    /// Is `p` inside the buffer box?
    pub fn contains(&self, p: Vec3) -> bool {
        Aabb::new(self.min, self.max).contains(p)
    }

    /// Has `p` left the box through its downstream face (`axis`, `sign` from [`Self::validate`])?
    pub fn is_past(&self, p: Vec3, axis: usize, sign: f32) -> bool {
        let face = if sign > 0.0 { self.max[axis] } else { self.min[axis] };
        sign * (p[axis] - face) > 0.0
    }
}
