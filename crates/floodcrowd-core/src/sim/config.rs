//! The world's configuration: what the Python scenario loader resolves a
//! scenario file into and hands to the core as JSON.

use crate::error::{FloodcrowdError, Result};
use crate::geom::{Domain, Heightfield};
use crate::sph::sources::{BlockConfig, EmitterConfig, SinkConfig};
use crate::sph::WaterParams;
use serde::{Deserialize, Serialize};

/// A building or wall: a polygon footprint extruded vertically.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrismConfig {
    /// Footprint vertices (x, y) [m], either orientation.
    pub polygon: Vec<[f32; 2]>,
    /// Bottom [m].
    pub z_min: f32,
    /// Top [m].
    pub z_max: f32,
}

/// Everything needed to build a [`super::World`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldConfig {
    /// The domain box and which faces are walls.
    pub domain: Domain,
    /// Optional terrain.
    #[serde(default)]
    pub terrain: Option<Heightfield>,
    /// Buildings and walls.
    #[serde(default)]
    pub buildings: Vec<PrismConfig>,
    /// Water solver parameters.
    pub water: WaterParams,
    /// Initial water volumes.
    #[serde(default)]
    pub blocks: Vec<BlockConfig>,
    /// Inflow emitters.
    #[serde(default)]
    pub emitters: Vec<EmitterConfig>,
    /// Outflow sinks.
    #[serde(default)]
    pub sinks: Vec<SinkConfig>,
    /// Worker threads; 0 means one per core.
    #[serde(default)]
    pub threads: usize,
    /// Refuse scenes whose estimated memory exceeds this [bytes]. Default 16 GiB.
    #[serde(default = "default_max_memory")]
    pub max_memory_bytes: u64,
}

fn default_max_memory() -> u64 {
    16 << 30
}

impl WorldConfig {
    /// Check values and geometry; errors name the field.
    pub fn validate(&self) -> Result<()> {
        self.water.validate()?;
        if !self.domain.bounds.is_valid() {
            return Err(FloodcrowdError::invalid(
                "domain",
                format!("min {} max {}", self.domain.bounds.min, self.domain.bounds.max),
                "finite corners with max > min on every axis",
            ));
        }
        if let Some(t) = &self.terrain {
            t.validate().map_err(|reason| FloodcrowdError::Geometry { field: "terrain".into(), reason })?;
        }
        for (i, b) in self.buildings.iter().enumerate() {
            if !(b.z_min.is_finite() && b.z_max.is_finite() && b.z_max > b.z_min) {
                return Err(FloodcrowdError::invalid(format!("buildings[{i}].z_max"), b.z_max, "a finite height above z_min"));
            }
        }
        for (i, b) in self.blocks.iter().enumerate() {
            let bb = crate::geom::Aabb::new(b.min, b.max);
            if !bb.is_valid() {
                return Err(FloodcrowdError::invalid(format!("water.blocks[{i}]"), format!("min {} max {}", b.min, b.max), "a box with positive size"));
            }
            let inter = bb.min.max(self.domain.bounds.min).cmplt(bb.max.min(self.domain.bounds.max)).all();
            if !inter {
                return Err(FloodcrowdError::Geometry { field: format!("water.blocks[{i}]"), reason: "the block lies outside the domain".into() });
            }
            if !b.velocity.is_finite() {
                return Err(FloodcrowdError::invalid(format!("water.blocks[{i}].velocity"), b.velocity, "finite numbers [m/s]"));
            }
        }
        for (i, s) in self.sinks.iter().enumerate() {
            if !s.aabb().is_valid() {
                return Err(FloodcrowdError::invalid(format!("water.sinks[{i}]"), format!("min {} max {}", s.min, s.max), "a box with positive size"));
            }
        }
        Ok(())
    }
}
