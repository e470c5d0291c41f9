//! Where water comes from and where it goes (SPEC §S3): initial blocks filled on
//! a lattice, inflow emitters (a rectangular patch emitting layers of particles
//! at a set velocity, or at a set volume rate), and outflow sinks (boxes that
//! remove and count the particles entering them).

use crate::error::{FloodcrowdError, Result};
use crate::geom::{Aabb, Solids};
use glam::Vec3;
use serde::{Deserialize, Serialize};

/// A box of water present at the start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockConfig {
    /// Lower corner [m].
    pub min: Vec3,
    /// Upper corner [m].
    pub max: Vec3,
    /// Initial velocity [m/s]. Default 0.
    #[serde(default)]
    pub velocity: Vec3,
    /// Solid-body rotation about a vertical axis through `spin_center`, added to
    /// `velocity` [rad/s, counter-clockwise seen from above]. Default 0.
    #[serde(default)]
    pub spin: f32,
    /// The axis of `spin`, (x, y) [m].
    #[serde(default)]
    pub spin_center: [f32; 2],
}

impl BlockConfig {
    /// Initial velocity of the particle at `p` [m/s]: `velocity + spin ẑ × (p − c)`.
    pub fn velocity_at(&self, p: Vec3) -> Vec3 {
        let r = p.truncate() - glam::Vec2::from(self.spin_center);
        self.velocity + Vec3::new(-r.y, r.x, 0.0) * self.spin
    }
}

/// Lattice points `min + (i + ½) d` inside the block that keep one spacing of
/// clearance from every solid. A single layer of Akinci samples already counts
/// as a full rest density at the wall, so fluid placed closer than about one
/// spacing would start over-compressed and be kicked off the wall; with the
/// clearance a block drawn flush with a wall starts 1.5 d from it, as
/// SPlisHSPlasH's scenes do.
pub fn fill_block(block: &BlockConfig, spacing: f32, solids: &Solids) -> Vec<Vec3> {
    let size = block.max - block.min;
    let n = (size / spacing).floor();
    let (nx, ny, nz) = (n.x as usize, n.y as usize, n.z as usize);
    let mut out = Vec::with_capacity(nx * ny * nz);
    for iz in 0..nz {
        for iy in 0..ny {
            for ix in 0..nx {
                let p = block.min + (Vec3::new(ix as f32, iy as f32, iz as f32) + 0.5) * spacing;
                if !solids.is_near(p, spacing) {
                    out.push(p);
                }
            }
        }
    }
    out
}

/// An inflow patch (SPEC §S3): a `width × height` rectangle centred at
/// `center`, facing `direction`, emitting particles at `speed` [m/s] along it,
/// or at `rate` [m³/s] (then `speed = rate / (width · height)`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmitterConfig {
    /// Centre of the patch [m].
    pub center: Vec3,
    /// Direction of the emitted flow (normalised on use).
    pub direction: Vec3,
    /// Extent along the horizontal tangent [m].
    pub width: f32,
    /// Extent along the second tangent (vertical for a horizontal direction) [m].
    pub height: f32,
    /// Emission speed [m/s]; give this or `rate`.
    #[serde(default)]
    pub speed: Option<f32>,
    /// Volume rate [m³/s]; give this or `speed`.
    #[serde(default)]
    pub rate: Option<f32>,
    /// Emission starts at this time [s]. Default 0.
    #[serde(default)]
    pub start: f32,
    /// Emission stops at this time [s]. Default: never.
    #[serde(default)]
    pub stop: Option<f32>,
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
    /// Check the configuration and lay out the emission slots.
    pub fn new(config: EmitterConfig, index: usize, spacing: f32, solids: &Solids) -> Result<Self> {
        let f = |name: &str| format!("water.emitters[{index}].{name}");
        let dir = config.direction.normalize_or_zero();
        if !config.direction.is_finite() || dir == Vec3::ZERO {
            return Err(FloodcrowdError::invalid(f("direction"), config.direction, "a non-zero vector"));
        }
        for (name, v) in [("width", config.width), ("height", config.height)] {
            if !(v.is_finite() && v >= spacing) {
                return Err(FloodcrowdError::invalid(f(name), v, format!("at least one particle spacing ({spacing} m)")));
            }
        }
        let area = config.width * config.height;
        let speed = match (config.speed, config.rate) {
            (Some(s), None) => s,
            (None, Some(q)) => q / area,
            _ => return Err(FloodcrowdError::invalid(f("speed"), "speed/rate", "exactly one of `speed` [m/s] or `rate` [m³/s]")),
        };
        if !(speed.is_finite() && speed > 0.0) {
            return Err(FloodcrowdError::invalid(f("speed"), speed, "a positive emission speed [m/s]"));
        }
        if !solids.domain.bounds.contains(config.center) {
            return Err(FloodcrowdError::Geometry {
                field: f("center"),
                reason: format!("the emitter centre {} lies outside the domain", config.center),
            });
        }
        let t1 = if dir.z.abs() < 0.99 { Vec3::Z.cross(dir).normalize() } else { Vec3::X };
        let t2 = dir.cross(t1).normalize();
        let (nw, nh) = ((config.width / spacing).floor() as usize, (config.height / spacing).floor() as usize);
        let mut slots = Vec::with_capacity(nw * nh);
        for j in 0..nh {
            for i in 0..nw {
                let u = (i as f32 + 0.5) * spacing - 0.5 * nw as f32 * spacing;
                let v = (j as f32 + 0.5) * spacing - 0.5 * nh as f32 * spacing;
                let p = config.center + t1 * u + t2 * v;
                if solids.domain.bounds.contains(p) && !solids.is_inside(p) && p.z >= solids.ground_height(p.x, p.y) + 0.5 * spacing {
                    slots.push(p);
                }
            }
        }
        if slots.is_empty() {
            return Err(FloodcrowdError::Geometry {
                field: f("center"),
                reason: "every emission slot of this patch lies inside a solid or outside the domain".into(),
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

/// An outflow box: particles entering it are removed and counted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SinkConfig {
    /// Lower corner [m].
    pub min: Vec3,
    /// Upper corner [m].
    pub max: Vec3,
}

impl SinkConfig {
    /// The sink's box.
    pub fn aabb(&self) -> Aabb {
        Aabb::new(self.min, self.max)
    }
}
