//! The world's configuration: what the Python scenario loader resolves a
//! scenario file into and hands to the core as JSON.

use crate::agents::{AgentModel, AgentSpec, SafeZone};
use crate::error::{FloodcrowdError, Result};
use crate::geom::{Domain, Heightfield};
use crate::sph::sources::{BlockConfig, EmitterConfig, InletConfig, OutletConfig, SinkConfig};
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

/// A walkable area: an outer ring and holes, (x, y) [m].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NavigationConfig {
    /// Outer ring.
    pub outer: Vec<[f64; 2]>,
    /// Holes (obstacles, buildings).
    #[serde(default)]
    pub holes: Vec<Vec<[f64; 2]>>,
}

/// The shallow-water flood of a world (`[water] model = "swe"`, issue 16):
/// the solver's parameters, the four sides and the rain. The grid covers the
/// domain's footprint; its bed is the terrain at the cell centres, the
/// buildings are blocked cells, the water at the start is `params.level` and
/// the world's water blocks.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweConfig {
    /// Solver parameters (`[swe]`).
    #[serde(default)]
    pub params: crate::swe::SweParams,
    /// West, east, south and north sides.
    #[serde(default)]
    pub boundaries: crate::swe::Boundaries,
    /// Rainfall [mm/h] over time [s].
    #[serde(default)]
    pub rain: crate::swe::Hydrograph,
    /// The flood is read, not computed (`[water] model = "file"`): the grid's
    /// state is set from the frames given to [`super::World::set_flood_series`]
    /// and the solver does not run (sides and rain must be left as walls and none).
    #[serde(default)]
    pub external: bool,
}

impl SweConfig {
    fn validate(&self, c: &WorldConfig) -> Result<()> {
        self.params.check()?;
        for (name, v) in
            [("emitters", c.emitters.len()), ("sinks", c.sinks.len()), ("inlets", c.inlets.len()), ("outlets", c.outlets.len())]
        {
            if v > 0 {
                return Err(FloodcrowdError::invalid(
                    format!("water.{name}"),
                    format!("{v} given"),
                    "none with water.model = \"swe\": the shallow-water flood enters and leaves through the [swe] sides \
                     (inflow, level, outflow) and the rain",
                ));
            }
        }
        if self.params.cell.is_none() && c.terrain.is_none() {
            return Err(FloodcrowdError::invalid(
                "swe.cell",
                "none",
                "a cell edge > 0 [m]: on flat ground there is no terrain raster to take it from",
            ));
        }
        let b = &self.boundaries;
        if self.external && (*b != crate::swe::Boundaries::default() || !self.rain.0.is_empty()) {
            return Err(FloodcrowdError::invalid(
                "swe",
                "sides or rain given",
                "none with water.model = \"file\": the flood comes from the file",
            ));
        }
        for (side, bc) in [("west", &b.west), ("east", &b.east), ("south", &b.south), ("north", &b.north)] {
            let (what, h, positive) = match bc {
                crate::swe::SideBc::Inflow { discharge } => ("discharge", discharge, true),
                crate::swe::SideBc::Level { level } => ("level", level, false),
                _ => continue,
            };
            check_series(&format!("swe.{side}.{what}"), h, positive)?;
        }
        check_series("swe.rain", &self.rain, true)
    }
}

/// A time series: times finite and increasing, values finite (and ≥ 0 where `positive`).
fn check_series(field: &str, h: &crate::swe::Hydrograph, positive: bool) -> Result<()> {
    if h.0.iter().any(|(t, v)| !t.is_finite() || !v.is_finite() || (positive && *v < 0.0)) {
        return Err(FloodcrowdError::invalid(
            field,
            format!("{:?}", h.0),
            if positive { "[time [s], value ≥ 0] pairs of finite numbers" } else { "[time [s], value] pairs of finite numbers" },
        ));
    }
    if h.0.windows(2).any(|w| w[1].0 <= w[0].0) {
        return Err(FloodcrowdError::invalid(field, format!("{:?}", h.0), "pairs in increasing time"));
    }
    Ok(())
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
    /// Open-boundary inflow buffers (imposed depth and velocity).
    #[serde(default)]
    pub inlets: Vec<InletConfig>,
    /// Open-boundary outflow buffers (imposed velocity).
    #[serde(default)]
    pub outlets: Vec<OutletConfig>,
    /// People (SPEC §S4), one entry per agent (the Python loader expands groups).
    #[serde(default)]
    pub agents: Vec<AgentSpec>,
    /// Parameters shared by all agents.
    #[serde(default)]
    pub agent_model: AgentModel,
    /// Hazard detection thresholds and schedule (SPEC §S7).
    #[serde(default)]
    pub hazard: crate::hazard::HazardParams,
    /// Safe zones: an upright agent stepping into one with room left is safe.
    #[serde(default)]
    pub safe_zones: Vec<SafeZone>,
    /// The walkable area for the agents' navigation mesh; by default the
    /// domain's footprint minus the building footprints.
    #[serde(default)]
    pub navigation: Option<NavigationConfig>,
    /// Flights of stairs (issue 30): slower walking on them, and dearer routes over them.
    #[serde(default)]
    pub stairs: Vec<crate::agents::terrain_speed::StairsConfig>,
    /// The shallow-water flood (`[water] model = "swe"`); without it the water is SPH.
    #[serde(default)]
    pub swe: Option<SweConfig>,
    /// Windows of 3D SPH inside the shallow-water flood (`[[windows]]`, issue 35).
    #[serde(default)]
    pub windows: Vec<super::water::window::WindowConfig>,
    /// Seed of the run's random streams (the casual force).
    #[serde(default)]
    pub seed: u64,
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
        // each source as declared (bounds, finite numbers); the rules between
        // fields and against the scene are the sources' own (`sph::sources`)
        for (i, b) in self.blocks.iter().enumerate() {
            b.check_at(&format!("water.blocks[{i}]"))?;
        }
        for (i, e) in self.emitters.iter().enumerate() {
            e.check_at(&format!("water.emitters[{i}]"))?;
            e.validate(i, &self.domain, self.water.spacing)?;
        }
        for (i, c) in self.inlets.iter().enumerate() {
            c.check_at(&format!("water.inlets[{i}]"))?;
        }
        for (i, o) in self.outlets.iter().enumerate() {
            o.check_at(&format!("water.outlets[{i}]"))?;
        }
        for (i, s) in self.sinks.iter().enumerate() {
            s.check_at(&format!("water.sinks[{i}]"))?;
        }
        if !self.domain.bounds.is_valid() {
            return Err(FloodcrowdError::invalid(
                "domain",
                format!("min {} max {}", self.domain.bounds.min, self.domain.bounds.max),
                "finite corners with max > min on every axis",
            ));
        }
        for (i, st) in self.stairs.iter().enumerate() {
            if let Err((field, expected)) = crate::agents::terrain_speed::Stairs::new(st) {
                return Err(FloodcrowdError::invalid(format!("stairs[{i}].{field}"), "", expected));
            }
        }
        if self.domain.periodic.iter().any(|&p| p) {
            // a periodic crowd walks on open, dry ground (issue 30): water and flood
            // files have their own open boundaries
            let wet = !self.blocks.is_empty() || !self.emitters.is_empty() || !self.inlets.is_empty();
            if wet || self.swe.is_some() || self.terrain.is_some() {
                return Err(FloodcrowdError::invalid(
                    "domain.periodic",
                    format!("{:?}", self.domain.periodic),
                    "periodic sides only in a crowd-only scenario (no water, no terrain)",
                ));
            }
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
                return Err(FloodcrowdError::invalid(
                    format!("water.blocks[{i}]"),
                    format!("min {} max {}", b.min, b.max),
                    "a box with positive size",
                ));
            }
            let inter = bb.min.max(self.domain.bounds.min).cmplt(bb.max.min(self.domain.bounds.max)).all();
            if !inter {
                return Err(FloodcrowdError::Geometry {
                    field: format!("water.blocks[{i}]"),
                    reason: "the block lies outside the domain".into(),
                });
            }
            if !b.velocity.is_finite() {
                return Err(FloodcrowdError::invalid(format!("water.blocks[{i}].velocity"), b.velocity, "finite numbers [m/s]"));
            }
        }
        self.agent_model.validate()?;
        self.hazard.validate()?;
        if let Some(s) = &self.swe {
            s.validate(self)?;
        }
        for (i, win) in self.windows.iter().enumerate() {
            if self.swe.is_none() {
                return Err(FloodcrowdError::invalid(
                    format!("windows[{i}]"),
                    "a window in an SPH scene",
                    "windows only in a flood on a grid ([water] model = \"swe\" or \"file\"): the SPH scene is 3D everywhere",
                ));
            }
            win.validate(i, &self.domain, win.support(&self.water))?;
        }
        for (i, z) in self.safe_zones.iter().enumerate() {
            if let Some(b) = &z.building {
                // the failure is read from the shallow water at the walls (issue 33)
                if self.swe.is_none() && (b.collapse_dv.is_some() || b.floor_height.is_some()) {
                    return Err(FloodcrowdError::invalid(
                        format!("safe_zones[{i}].building"),
                        "a collapse criterion or a refuge floor",
                        "a building that can fail only in a flood on a grid ([water] model = \"swe\" or \"file\")",
                    ));
                }
                let finite = |v: f64| v.is_finite() && v >= 0.0;
                if b.footprint.len() < 3
                    || b.footprint.iter().any(|p| !(p[0].is_finite() && p[1].is_finite()))
                    || !b.collapse_dv.is_none_or(|v| finite(v) && v > 0.0)
                    || !finite(b.collapse_speed)
                    || !b.floor_height.is_none_or(finite)
                {
                    return Err(FloodcrowdError::invalid(
                        format!("safe_zones[{i}].building"),
                        format!("{b:?}"),
                        "a footprint of at least 3 finite points, collapse_dv > 0 [m²/s], collapse_speed >= 0 [m/s], floor_height >= 0 [m]",
                    ));
                }
            }
            if z.polygon.len() < 3 || z.polygon.iter().any(|p| !(p[0].is_finite() && p[1].is_finite())) {
                return Err(FloodcrowdError::invalid(
                    format!("safe_zones[{i}].polygon"),
                    format!("{:?}", z.polygon),
                    "at least 3 finite (x, y) points [m]",
                ));
            }
        }
        for (i, a) in self.agents.iter().enumerate() {
            for (b, v) in crate::agents::state::BODY.iter().zip([a.radius, a.height, a.mass, a.speed, a.age]) {
                if !(v.is_finite() && v > b.lo && v <= b.hi) {
                    return Err(FloodcrowdError::invalid(
                        format!("agents[{i}].{}", b.name),
                        v,
                        format!("a number in ({}, {}] [{}]", b.lo, b.hi, b.unit),
                    ));
                }
            }
            if !(a.position[0].is_finite() && a.position[1].is_finite()) {
                return Err(FloodcrowdError::invalid(format!("agents[{i}].position"), format!("{:?}", a.position), "finite (x, y) [m]"));
            }
            if !(a.departure.is_finite() && a.departure >= 0.0) {
                return Err(FloodcrowdError::invalid(format!("agents[{i}].departure"), a.departure, "a time ≥ 0 [s]"));
            }
            if let Some(g) = a.goal {
                if !(g[0].is_finite() && g[1].is_finite()) {
                    return Err(FloodcrowdError::invalid(format!("agents[{i}].goal"), format!("{g:?}"), "finite (x, y) [m]"));
                }
            }
        }
        if self.inlets.len() > 200 {
            // a particle's buffer membership is a u8 (0 = free water)
            return Err(FloodcrowdError::invalid("water.inlets", self.inlets.len(), "at most 200 inlets"));
        }
        for (i, o) in self.outlets.iter().enumerate() {
            o.validate(i, &self.domain, self.water.h())?;
        }
        for (i, s) in self.sinks.iter().enumerate() {
            if !s.aabb().is_valid() {
                return Err(FloodcrowdError::invalid(
                    format!("water.sinks[{i}]"),
                    format!("min {} max {}", s.min, s.max),
                    "a box with positive size",
                ));
            }
        }
        Ok(())
    }
}
