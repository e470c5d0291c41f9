//! The world and its step (SPEC §S11). `World` owns every data set (water
//! particles, boundary samples, emitters, sinks, solids, agents and their
//! navigation mesh) and runs one step as an ordered list of named, timed
//! stages ([`step`]: the list is data, one per water model). It is the only
//! module that sees water and people together ([`coupling`]).
//!
//! Files by concept: `build` (the world from its configuration), `step` (the
//! stage runner), `water` (which water runs: the SPH stages in
//! `water/sph.rs`, the shallow-water side and its stages in
//! `water/shallow.rs`), `crowd` (the people's step), `sources` (inlets, outlets, sinks,
//! emitters, open boundaries and the spin-up), `outputs` (flood map, water
//! audit), `behaviour` (the people's strategic, tactical and operational
//! layers), `coupling` (water ↔ bodies), `checkpoint`, `config`, `timers`.
//!
//! Time stepping: agents take the water's (CFL-limited) step, so water and
//! bodies advance together and the coupling is exactly momentum-conserving; a
//! world without water steps at `agent_model.dt`.

mod behaviour;
mod build;
pub mod checkpoint;
mod config;
pub mod coupling;
mod crowd;
mod outputs;
mod sources;
mod step;
mod timers;
pub mod water;

pub use build::body_class_radius;

pub use config::{NavigationConfig, PrismConfig, SweConfig, WorldConfig};
pub use timers::StageTimers;
pub use water::shallow::swe_fields as swe_hazard_fields;
pub use water::shallow::FloodSeries;

use crate::agents::stability::fd2320::LandUse;
use crate::agents::{AgentModel, Agents, Event, SafeZone, Walls};
use crate::error::{BlowUpKind, FloodcrowdError, Result};
use crate::geom::{Aabb, Solids};
use crate::grid::CellGrid;
use crate::nav::smoothing::Method;
use crate::nav::NavMesh;
use crate::sph::dfsph::{Dfsph, MovingWalls};
use crate::sph::neighbors::Neighbors;
use crate::sph::particles::Scratch;
use crate::sph::sources::{Emitter, Inlet, OutletConfig};
use crate::sph::{Boundary, WaterParams, WaterParticles};
use behaviour::RouteFilter;
use glam::{DVec3, Vec3};

/// The water budget (SPEC §S3: "the water budget must balance").
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct WaterBudget {
    /// Particles created at the start.
    pub initial: u64,
    /// Particles emitted by all emitters.
    pub emitted: u64,
    /// Particles removed by each sink, in scenario order.
    pub removed_by_sink: Vec<u64>,
    /// Particles that left through an open face of the domain.
    pub removed_open: u64,
    /// Particles removed by each outlet, in scenario order.
    pub removed_by_outlet: Vec<u64>,
    /// Particles removed where the people were put back after a spin-up.
    pub removed_by_bodies: u64,
}

impl WaterBudget {
    /// All removed particles.
    pub fn removed(&self) -> u64 {
        self.removed_by_sink.iter().sum::<u64>() + self.removed_open + self.removed_by_outlet.iter().sum::<u64>() + self.removed_by_bodies
    }
}

/// The world's clock (issue 32: the state grouped by concept).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Clock {
    /// Simulated time [s].
    pub time: f64,
    /// Steps taken.
    pub step_count: u64,
    /// Last time step [s].
    pub last_dt: f32,
    /// Largest water speed at the last step [m/s] (particles or the flood grid).
    pub last_max_speed: f32,
}

/// The households of two or more members (issue 16): each one's members
/// (ascending index), and each agent's household (an index into `members`,
/// `u32::MAX` when on its own).
#[derive(Debug, Default)]
pub(crate) struct Households {
    pub(crate) members: Vec<Vec<usize>>,
    pub(crate) of: Vec<u32>,
}

/// A scene that can be stepped. Its state is private and grouped by concept
/// (issue 32): the scene (`solids`), the `clock`, the `water` (its model and,
/// for SPH, the particles and what steps them), the `sources` (emitters,
/// inlets, outlets, sinks and the spin-up), the `coupling` between water and
/// bodies, the `crowd`, the `hazard` fields, the water `budget`, the stage
/// `timers` and how the world runs (`exec`). Read it through the accessors
/// below; change it through the step, the builder and the setters.
pub struct World {
    solids: Solids,
    clock: Clock,
    water: WaterState,
    sources: Sources,
    coupling: CouplingState,
    crowd: Crowd,
    hazard: HazardState,
    budget: WaterBudget,
    timers: StageTimers,
    exec: Exec,
}

/// The water: its model and, for SPH, the particles and what steps them.
pub(in crate::sim) struct WaterState {
    /// Water parameters as resolved.
    pub(in crate::sim) params: WaterParams,
    /// Which water this world has, and the shallow-water flood when it is one (`sim::water`).
    pub(in crate::sim) model: water::WaterModel,
    /// Water particle state (cell-sorted).
    pub(in crate::sim) particles: WaterParticles,
    /// Boundary samples.
    pub(in crate::sim) boundary: Boundary,
    pub(in crate::sim) grid: CellGrid,
    pub(in crate::sim) neighbors: Neighbors,
    pub(in crate::sim) scratch: Scratch,
    /// The DFSPH solvers' state (used when `params.solver` is `dfsph`).
    pub(in crate::sim) dfsph: Dfsph,
    /// Per particle, removed at this step (sinks, outlets, open faces).
    pub(in crate::sim) remove: Vec<bool>,
    pub(in crate::sim) leave: Vec<u32>,
    pub(in crate::sim) next_id: u32,
}

/// Where water comes from and goes to, and the spin-up (`sim::sources`).
pub(in crate::sim) struct Sources {
    pub(in crate::sim) emitters: Vec<Emitter>,
    pub(in crate::sim) inlets: Vec<Inlet>,
    pub(in crate::sim) outlets: Vec<(OutletConfig, usize, f32)>,
    pub(in crate::sim) sinks: Vec<Aabb>,
    /// True while [`World::spin_up`] runs (emitters run as at t = 0).
    pub(in crate::sim) spinning: bool,
    /// The water of the initial fill that stood where people stand, taken out
    /// when the world was built: a spin-up (the water alone) runs with it put
    /// back, or the hole the bodies left collapses (a 1 m flume at d = 0.07 m
    /// blew up at step 17 of its spin-up, 55 m/s at the bed where the person
    /// was to stand, measured); dropped at the first step with people.
    pub(in crate::sim) held: Vec<coupling::HeldParticle>,
}

/// The two-way coupling's tables and per-step state (`sim::coupling`).
pub(in crate::sim) struct CouplingState {
    pub(in crate::sim) tables: coupling::WallTables,
    pub(in crate::sim) dfsph_tables: coupling::WallTables,
    pub(in crate::sim) moving_walls: MovingWalls,
    pub(in crate::sim) touches: Vec<Vec<coupling::Touch>>,
    /// Per water particle, the largest body wall share of this step (zero between uses).
    pub(in crate::sim) wall_share: Vec<f32>,
    /// Water particles put back out of bodies at the last step.
    pub(in crate::sim) last_projected: usize,
}

/// The people and what they walk on (`sim::crowd`, `sim::behaviour`).
pub(in crate::sim) struct Crowd {
    /// The people.
    pub(in crate::sim) agents: Agents,
    /// Parameters shared by all agents.
    pub(in crate::sim) agent_model: AgentModel,
    /// The agents' navigation meshes (built when there are agents; issue 15):
    /// `meshes[0]` is the walkable area itself, the others the area eroded by
    /// each body radius class ([`NavMesh::radius`]).
    pub(in crate::sim) meshes: Vec<NavMesh>,
    /// The mesh each agent plans on (an index into `meshes`).
    pub(in crate::sim) agent_mesh: Vec<u32>,
    /// Every change of agent state so far.
    pub(in crate::sim) events: Vec<Event>,
    /// Safe zones and their occupants.
    pub(in crate::sim) safe_zones: Vec<SafeZone>,
    /// Flights of stairs (issue 30).
    pub(in crate::sim) stairs: Vec<crate::agents::terrain_speed::Stairs>,
    /// The households of two or more (issue 16), made on first use.
    pub(in crate::sim) households: std::sync::OnceLock<std::sync::Arc<Households>>,
    pub(in crate::sim) walls: Walls,
    pub(in crate::sim) method: Method,
    pub(in crate::sim) land: LandUse,
    pub(in crate::sim) crowd_buf: Vec<DVec3>,
    /// The routing filter of this hazard interval, and when the next is due [s].
    pub(in crate::sim) route: Option<Vec<RouteFilter>>,
    pub(in crate::sim) next_route: f64,
    /// Largest body overlap before the position correction of the last step [fraction of R].
    pub(in crate::sim) last_overlap: f64,
    /// A window's copy of the town's people (issue 35): the bodies move as
    /// the town moves them, and the loads the water gives them are summed
    /// (force · dt [N s], lift · dt [N s]) over `mirror_time` [s] for the town.
    pub(in crate::sim) mirror: Option<Mirror>,
}

/// The loads on a window's copies of the town's people, summed over its steps.
#[derive(Default)]
pub(in crate::sim) struct Mirror {
    pub(in crate::sim) force: Vec<DVec3>,
    pub(in crate::sim) lift: Vec<f64>,
    pub(in crate::sim) time: f64,
}

/// The hazard fields (SPEC §S7) and their schedule.
pub(in crate::sim) struct HazardState {
    /// The latest fields, refreshed every `params.interval`.
    pub(in crate::sim) field: Option<crate::hazard::HazardField>,
    /// Thresholds and schedule.
    pub(in crate::sim) params: crate::hazard::HazardParams,
    /// When the next refresh is due [s].
    pub(in crate::sim) next: f64,
}

/// How the world runs: its threads, seed, limits and configuration hash.
pub(in crate::sim) struct Exec {
    pub(in crate::sim) pool: std::sync::Arc<rayon::ThreadPool>,
    pub(in crate::sim) threads: usize,
    pub(in crate::sim) seed: u64,
    /// Hash of the configuration this world was built from (checkpoints check it).
    pub(in crate::sim) config_hash: u64,
    pub(in crate::sim) max_memory_bytes: u64,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("particles", &self.water.particles.len())
            .field("boundary", &self.water.boundary.len())
            .field("time", &self.clock.time)
            .field("step", &self.clock.step_count)
            .finish()
    }
}

impl World {
    /// Worker threads this world steps with.
    pub fn threads(&self) -> usize {
        self.exec.threads
    }

    /// Water parameters as resolved.
    pub fn params(&self) -> &WaterParams {
        &self.water.params
    }

    /// Domain, terrain and buildings.
    pub fn solids(&self) -> &Solids {
        &self.solids
    }

    /// The world's clock: time, steps, the last step and its largest speed.
    pub fn clock(&self) -> &Clock {
        &self.clock
    }

    /// Water particle state (cell-sorted; empty for the shallow water).
    pub fn particles(&self) -> &WaterParticles {
        &self.water.particles
    }

    /// The particles to change in place (a test's initial state); the step
    /// re-sorts them, so an index is valid until the next step.
    pub fn particles_mut(&mut self) -> &mut WaterParticles {
        &mut self.water.particles
    }

    /// Boundary samples.
    pub fn boundary(&self) -> &Boundary {
        &self.water.boundary
    }

    /// The DFSPH solvers' state (used when the solver is `dfsph`).
    pub fn dfsph(&self) -> &Dfsph {
        &self.water.dfsph
    }

    /// The water budget.
    pub fn budget(&self) -> &WaterBudget {
        &self.budget
    }

    /// Accumulated wall time per stage.
    pub fn timers(&self) -> &StageTimers {
        &self.timers
    }

    /// The people.
    pub fn agents(&self) -> &Agents {
        &self.crowd.agents
    }

    /// The people to change in place (a test's or an application's set-up:
    /// positions, states); the step reads them as they are.
    pub fn agents_mut(&mut self) -> &mut Agents {
        &mut self.crowd.agents
    }

    /// Parameters shared by all agents.
    pub fn agent_model(&self) -> &AgentModel {
        &self.crowd.agent_model
    }

    /// The agents' navigation meshes: `meshes()[0]` is the walkable area, the
    /// others the area eroded by each body radius class.
    pub fn meshes(&self) -> &[NavMesh] {
        &self.crowd.meshes
    }

    /// The mesh each agent plans on (an index into [`World::meshes`]).
    pub fn agent_mesh(&self) -> &[u32] {
        &self.crowd.agent_mesh
    }

    /// Every change of agent state so far.
    pub fn events(&self) -> &[Event] {
        &self.crowd.events
    }

    /// Safe zones and their occupants.
    pub fn safe_zones(&self) -> &[SafeZone] {
        &self.crowd.safe_zones
    }

    /// The latest hazard fields (SPEC §S7), refreshed every `hazard.interval` (None before the first).
    pub fn hazard(&self) -> Option<&crate::hazard::HazardField> {
        self.hazard.field.as_ref()
    }

    /// Water particles put back out of bodies at the last step.
    pub fn last_projected(&self) -> usize {
        self.coupling.last_projected
    }

    /// Largest body overlap before the position correction of the last step [fraction of R].
    pub fn last_overlap(&self) -> f64 {
        self.crowd.last_overlap
    }

    /// Mean fluid neighbours per particle at the last step.
    pub fn mean_neighbors(&self) -> f32 {
        self.water.neighbors.mean_fluid_neighbors()
    }

    /// One step; returns the step taken [s]. `max_dt` caps an adaptive step
    /// (used to land on output times); a fixed step ignores it.
    pub fn step(&mut self, max_dt: Option<f32>) -> Result<f32> {
        let pool = self.exec.pool.clone();
        pool.install(|| self.step_inner(max_dt))
    }

    /// Step until `time >= t_end` [s] or `max_steps` steps were taken. An
    /// adaptive step is shortened to land exactly on `t_end`. Returns the steps taken.
    pub fn advance_to(&mut self, t_end: f64, max_steps: Option<u64>) -> Result<u64> {
        let pool = self.exec.pool.clone();
        pool.install(|| {
            let mut n = 0u64;
            while self.clock.time < t_end - 1e-9 && max_steps.is_none_or(|m| n < m) {
                let remaining = (t_end - self.clock.time) as f32;
                self.step_inner(Some(remaining))?;
                n += 1;
            }
            Ok(n)
        })
    }

    fn blow_up(&self, kind: BlowUpKind, i: usize, detail: String) -> FloodcrowdError {
        FloodcrowdError::BlowUp {
            kind,
            step: self.clock.step_count,
            time: self.clock.time,
            particle: self.water.particles.id[i],
            position: self.water.particles.pos[i],
            velocity: self.water.particles.vel[i],
            detail,
        }
    }
}

/// Fewest fluid neighbours (self excluded) of a particle that is part of the
/// water; fewer make it "spray" in the water-quality audit (a particle inside a
/// lattice has 26 at h = 2 d, one on a flat free surface 17, a lone drop 0).
pub const SPRAY_NEIGHBOURS: usize = 5;

/// New water is never placed closer than this many spacings to existing water.
pub const PLACE_APART: f32 = 0.9;

/// Memory per water particle [bytes] for the estimate before a world is built
/// (state, neighbour lists, scratch, measured on the river scenes: about 200).
pub const BYTES_PER_PARTICLE: f64 = 200.0;

/// The water particles that blocks `(min, max)` [m] hold at `spacing` [m], and
/// the memory they need [bytes]: the one estimate (the world refuses a scene
/// above its limit; `floodcrowd check` compares it with the memory available).
pub fn estimated_memory(blocks: impl Iterator<Item = (Vec3, Vec3)>, spacing: f32) -> (f64, f64) {
    let n: f64 = blocks.map(|(lo, hi)| ((hi - lo) / spacing).floor().max(Vec3::ZERO).element_product() as f64).sum();
    (n, n * BYTES_PER_PARTICLE)
}

impl World {
    /// The households of two or more (made once: the agents' households do not change).
    pub(crate) fn households(&self) -> std::sync::Arc<Households> {
        self.crowd
            .households
            .get_or_init(|| {
                let members = self.crowd.agents.households();
                let mut of = vec![u32::MAX; self.crowd.agents.len()];
                for (h, m) in members.iter().enumerate() {
                    m.iter().for_each(|&j| of[j] = h as u32);
                }
                std::sync::Arc::new(Households { members, of })
            })
            .clone()
    }
}

/// The mesh agent `i` can plan on from where it stands: its class mesh when
/// it stands on it (or within its radius of it), the walkable area itself
/// otherwise (a body squeezed into a gap narrower than itself).
pub(crate) fn usable_mesh(meshes: &[NavMesh], agent_mesh: &[u32], agents: &Agents, i: usize) -> usize {
    let k = agent_mesh[i] as usize;
    let m = &meshes[k];
    if k == 0 || m.snapped(agents.pos[i].truncate()).is_some() {
        k
    } else {
        0
    }
}

fn argmax(v: &[Vec3]) -> usize {
    v.iter()
        .enumerate()
        .fold((0, -1.0f32), |(bi, bv), (i, x)| {
            let l = if x.is_finite() { x.length_squared() } else { f32::INFINITY };
            if l > bv {
                (i, l)
            } else {
                (bi, bv)
            }
        })
        .0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agents::crowd::AgentSpec;
    use crate::nav::QueryFilter;

    #[test]
    fn a_child_is_routed_round_water_an_adult_may_cross() {
        // REFERENCES §1.1: at 0.4 m the adult (1.71 m, 68.7 kg) topples from 1.63 m/s,
        // the child (1.21 m, 22 kg) from 0.96 m/s; polygon 0 holds 0.4 m at 1.2 m/s,
        // polygon 1 a 3 cm film at 3 m/s (below wet_depth), polygon 2 0.4 m at 2 m/s
        let mut a = Agents::default();
        let spec = |h: f64, m: f64| AgentSpec { height: h, mass: m, ..AgentSpec::at([0.0, 0.0]) };
        a.push(&spec(1.71, 68.7), 0.0);
        a.push(&spec(1.21, 22.0), 0.0);
        let f = RouteFilter {
            base: QueryFilter::uniform(3),
            water: vec![vec![(0.1, 0.2), (0.4, 1.2)], vec![(0.03, 3.0)], vec![(0.4, 2.0)]],
            wet_depth: 0.05,
            closed: Default::default(),
            comps: Default::default(),
        };
        assert_eq!(f.for_agent(&a, 0, None).passable, vec![true, true, false]);
        assert_eq!(f.for_agent(&a, 1, None).passable, vec![false, true, false]);
        // the polygon the child stands in stays open: it may leave it
        assert_eq!(f.for_agent(&a, 1, Some(0)).passable, vec![true, true, false]);
    }
}
