//! The agents as structure-of-arrays state (SPEC §S4), their own forces (crowd
//! pressure and traction, walls, the active walking force, the casual force,
//! decay) and their states and events (SPEC §S6). The water's loads arrive from
//! `sim` as one force per agent together with the sensed depth and flow; this
//! module never sees a water particle.

use super::model::AgentModel;
use super::stability::fd2320::{hazard_rating, LandUse};
use super::stability::xia2014::{classify, Instability, XiaCoefficients};
use super::walking_speed::walking_speed;
use crate::grid::CellGrid;
use crate::nav::smoothing::{smooth, Method};
use crate::nav::{closest_on_segment, find_corridor, NavMesh, QueryFilter};
use glam::{DVec2, DVec3, Vec3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// What happens when an agent reaches its goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Arrival {
    /// The goal is a safe place: the agent stays there, state `safe`.
    #[default]
    Safe,
    /// The goal is an exit: the agent leaves the simulation, state `exited`.
    Exit,
}

/// One agent as the scenario gives it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentSpec {
    /// Start (x, y) [m]; z is the ground there.
    pub position: [f64; 2],
    /// Goal (x, y) [m], or none (the agent stands).
    #[serde(default)]
    pub goal: Option<[f64; 2]>,
    /// Body radius R [m].
    #[serde(default = "default_radius")]
    pub radius: f64,
    /// Height H [m].
    #[serde(default = "default_height")]
    pub height: f64,
    /// Mass [kg].
    #[serde(default = "default_mass")]
    pub mass: f64,
    /// Free walking speed v0 [m/s].
    #[serde(default = "default_speed")]
    pub speed: f64,
    /// Age [years] (for the walking speed in water).
    #[serde(default = "default_age")]
    pub age: f64,
    /// Group index (for outputs).
    #[serde(default)]
    pub group: u32,
    /// What the goal is.
    #[serde(default)]
    pub arrival: Arrival,
    /// Look for a safe zone by sight (SPEC §S5.4) instead of (or after) a fixed goal.
    #[serde(default)]
    pub seek_safety: bool,
    /// Safe zones this agent knows from the start (indices).
    #[serde(default)]
    pub known_zones: Vec<usize>,
}

fn default_radius() -> f64 {
    0.25
}
fn default_height() -> f64 {
    1.70
}
fn default_mass() -> f64 {
    70.0
}
fn default_speed() -> f64 {
    1.34
}
fn default_age() -> f64 {
    35.0
}

/// SPEC §S6 agent states.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u8)]
pub enum AgentState {
    /// On dry ground (water shallower than `wet_depth`).
    Walking = 0,
    /// In water, stable, slowed.
    Wading = 1,
    /// Knocked over (Xia toppling exceeded): no active force, carried by the water against ground friction.
    Unstable = 2,
    /// Swept (Xia sliding exceeded): carried by the flow, no footing.
    Swept = 3,
    /// Reached a safe goal.
    Safe = 4,
    /// Left the simulation (an exit goal, or the domain).
    Exited = 5,
}

impl AgentState {
    /// Every state, in code order (the codes of the bindings and the run directory).
    pub const ALL: [AgentState; 6] =
        [AgentState::Walking, AgentState::Wading, AgentState::Unstable, AgentState::Swept, AgentState::Safe, AgentState::Exited];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            AgentState::Walking => "walking",
            AgentState::Wading => "wading",
            AgentState::Unstable => "unstable",
            AgentState::Swept => "swept",
            AgentState::Safe => "safe",
            AgentState::Exited => "exited",
        }
    }
    /// Still moving about in the world (not safe, not exited).
    pub fn is_active(self) -> bool {
        !matches!(self, AgentState::Safe | AgentState::Exited)
    }
    /// On its feet and walking (active force applies).
    pub fn is_upright(self) -> bool {
        matches!(self, AgentState::Walking | AgentState::Wading)
    }
}

/// A change of state (SPEC §S6: time, agent, place, cause).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Simulated time [s].
    pub time: f64,
    /// Agent id.
    pub agent: u32,
    /// Where [m].
    pub position: [f64; 3],
    /// State before.
    pub from: AgentState,
    /// State after.
    pub to: AgentState,
    /// Why, in words with the numbers.
    pub cause: String,
    /// Water depth at the agent [m].
    pub depth: f64,
    /// Flow speed at the agent [m/s].
    pub flow_speed: f64,
}

/// The first loss of stability of an agent, against the Xia thresholds of its body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Instab {
    /// When [s].
    pub time: f64,
    /// Depth [m].
    pub depth: f64,
    /// Flow speed [m/s].
    pub speed: f64,
    /// Xia sliding threshold of this body at this depth [m/s].
    pub sliding: f64,
    /// Xia toppling threshold [m/s].
    pub toppling: f64,
}

/// All agents, structure of arrays. Index `i` is the same agent for the whole run.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Agents {
    /// Agent ids (= index).
    pub id: Vec<u32>,
    /// Foot point (x, y, z) [m].
    pub pos: Vec<DVec3>,
    /// Velocity [m/s] (horizontal; the ground carries the vertical).
    pub vel: Vec<DVec3>,
    /// Body radius R [m].
    pub radius: Vec<f64>,
    /// Height H [m].
    pub height: Vec<f64>,
    /// Mass [kg].
    pub mass: Vec<f64>,
    /// Free walking speed [m/s].
    pub speed: Vec<f64>,
    /// Age [years].
    pub age: Vec<f64>,
    /// Group index.
    pub group: Vec<u32>,
    /// Goal (x, y) [m].
    pub goal: Vec<Option<DVec2>>,
    /// What the goal is.
    pub arrival: Vec<Arrival>,
    /// State.
    pub state: Vec<AgentState>,
    /// Current path (x, y) [m] and the index of the next waypoint.
    pub path: Vec<Vec<DVec2>>,
    /// Next waypoint index into `path`.
    pub next: Vec<usize>,
    /// Water depth at the agent [m]: the sensed depth filtered over the
    /// reaction time (`AgentModel::sensing_time`); verdicts and ratings use it.
    pub depth: Vec<f64>,
    /// Depth-averaged water velocity at the agent [m/s], filtered like `depth`.
    pub flow: Vec<DVec3>,
    /// Depth sensed by `sim` in the last step [m] (instantaneous; the load uses it).
    pub sensed_depth: Vec<f64>,
    /// Flow sensed by `sim` in the last step [m/s] (instantaneous; the drag uses it).
    pub sensed_flow: Vec<DVec3>,
    /// Has the filter had its first sample (it starts from it)?
    pub sensed_once: Vec<bool>,
    /// Hazard rating HR at the agent [-].
    pub hazard: Vec<f64>,
    /// Largest HR met so far [-].
    pub max_hazard: Vec<f64>,
    /// Hydrodynamic force of the water on the body at the last step [N].
    pub water_force: Vec<DVec3>,
    /// Crowd and wall force at the last step [N].
    pub crowd_force: Vec<DVec3>,
    /// Time spent stable while fallen or swept [s] (for recovery).
    pub stable_for: Vec<f64>,
    /// First instability, if any.
    pub first_instability: Vec<Option<Instab>>,
    /// When the agent became safe or exited [s].
    pub arrival_time: Vec<Option<f64>>,
    /// Looks for safe zones by sight (SPEC §S5.4).
    pub seek_safety: Vec<bool>,
    /// Safe zones seen or heard of (bit k: zone k).
    pub known: Vec<u64>,
    /// The safe zone the agent is heading for.
    pub target: Vec<Option<usize>>,
    /// Current heading (unit, x–y), for the field of view.
    pub heading: Vec<DVec2>,
    /// Local crowd density [persons/m²] at the last step.
    pub density: Vec<f64>,
    /// Stopped by the crowd density (the active force is off).
    pub jammed: Vec<bool>,
    /// Replans so far.
    pub replans: Vec<u32>,
    /// When the agent last replanned because it was off its path [s].
    pub last_offpath_plan: Vec<f64>,
    /// The hazard it reacts to at the last step (0 none, 1 whirlpool, 2 level drop).
    pub reacting: Vec<u8>,
    /// The last whirlpool it perceived: (spiral centre (x, y) [m], radius of the
    /// area [m], time it was last perceived [s]).
    pub whirlpool_seen: Vec<Option<(DVec2, f64, f64)>>,
    /// The last level drop it perceived: (nearest flagged cell's centre (x, y)
    /// [m], time it was last perceived [s]).
    pub drop_seen: Vec<Option<(DVec2, f64)>>,
}

impl Agents {
    /// Number of agents.
    pub fn len(&self) -> usize {
        self.id.len()
    }
    /// True without agents.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Add an agent standing at `spec.position` on ground height `z` [m].
    pub fn push(&mut self, spec: &AgentSpec, z: f64) {
        self.id.push(self.id.len() as u32);
        self.pos.push(DVec3::new(spec.position[0], spec.position[1], z));
        self.vel.push(DVec3::ZERO);
        self.radius.push(spec.radius);
        self.height.push(spec.height);
        self.mass.push(spec.mass);
        self.speed.push(spec.speed);
        self.age.push(spec.age);
        self.group.push(spec.group);
        self.goal.push(spec.goal.map(|g| DVec2::new(g[0], g[1])));
        self.arrival.push(spec.arrival);
        self.state.push(AgentState::Walking);
        self.path.push(Vec::new());
        self.next.push(0);
        self.depth.push(0.0);
        self.flow.push(DVec3::ZERO);
        self.sensed_depth.push(0.0);
        self.sensed_flow.push(DVec3::ZERO);
        self.sensed_once.push(false);
        self.hazard.push(0.0);
        self.max_hazard.push(0.0);
        self.water_force.push(DVec3::ZERO);
        self.crowd_force.push(DVec3::ZERO);
        self.stable_for.push(0.0);
        self.first_instability.push(None);
        self.arrival_time.push(None);
        self.seek_safety.push(spec.seek_safety);
        self.known.push(spec.known_zones.iter().filter(|&&k| k < 64).fold(0u64, |m, &k| m | (1 << k)));
        self.target.push(None);
        let h = spec
            .goal
            .map(|g| DVec2::new(g[0] - spec.position[0], g[1] - spec.position[1]).try_normalize().unwrap_or(DVec2::X))
            .unwrap_or(DVec2::X);
        self.heading.push(h);
        self.density.push(0.0);
        self.jammed.push(false);
        self.replans.push(0);
        self.last_offpath_plan.push(f64::NEG_INFINITY);
        self.reacting.push(0);
        self.whirlpool_seen.push(None);
        self.drop_seen.push(None);
    }

    /// (Re)plan agent `i`'s path to its goal on `mesh`; an agent without a goal,
    /// or whose start is off the mesh, keeps an empty path (and walks straight at its goal).
    pub fn plan(&mut self, i: usize, mesh: &NavMesh, filter: &QueryFilter, method: Method) {
        if !self.path[i].is_empty() {
            self.replans[i] += 1;
        }
        self.path[i].clear();
        self.next[i] = 0;
        let Some(g) = self.goal[i] else { return };
        let s = self.pos[i].truncate();
        let found = match find_corridor(mesh, s, g, filter) {
            // standing in an impassable polygon: it may still leave it
            Err(crate::nav::astar::PathError::StartImpassable) => mesh.locate(s).and_then(|p| {
                let mut f = filter.clone();
                f.passable[p] = true;
                find_corridor(mesh, s, g, &f).ok()
            }),
            r => r.ok(),
        };
        if let Some(c) = found {
            let pts = smooth(method, &c, self.radius[i]);
            self.path[i] = pts;
            self.next[i] = 1.min(self.path[i].len().saturating_sub(1));
        }
    }

    /// Has agent `i` been pushed more than `tol` [m] off the leg it is walking
    /// (so that the straight line to its waypoint may cross a wall)?
    pub fn off_path(&self, i: usize, tol: f64) -> bool {
        let (path, k) = (&self.path[i], self.next[i]);
        if path.len() < 2 || k == 0 || !self.state[i].is_upright() {
            return false;
        }
        let x = self.pos[i].truncate();
        let (a, b) = (path[k - 1], path[k]);
        (closest_on_segment(a, b, x) - x).length() > tol
    }

    /// Unit direction agent `i` wants to walk in (zero when it has nowhere to go).
    pub fn desired_direction(&mut self, i: usize, model: &AgentModel) -> DVec2 {
        let x = self.pos[i].truncate();
        let Some(goal) = self.goal[i] else { return DVec2::ZERO };
        let path = &self.path[i];
        let mut k = self.next[i];
        // a waypoint is passed when the agent is near it, or beyond the line
        // through it across the next leg (pushed past it by the crowd)
        while k + 1 < path.len()
            && ((path[k] - x).length() < model.routing.waypoint_tolerance || (x - path[k]).dot(path[k + 1] - path[k]) > 0.0)
        {
            k += 1;
        }
        self.next[i] = k;
        let target = if path.is_empty() { goal } else { path[k] };
        (target - x).try_normalize().unwrap_or(DVec2::ZERO)
    }
}

/// A safe zone (SPEC §S5.4): a polygon that holds up to `capacity` people.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SafeZone {
    /// Footprint (x, y) [m], either orientation.
    pub polygon: Vec<[f64; 2]>,
    /// How many people it holds ("bearing capacity").
    pub capacity: u32,
    /// Name, for events and outputs.
    #[serde(default)]
    pub name: String,
    /// People in it now.
    #[serde(skip)]
    pub occupants: u32,
}

impl SafeZone {
    /// Is `p` inside the footprint (even–odd rule)?
    pub fn contains(&self, p: DVec2) -> bool {
        let v = &self.polygon;
        let mut inside = false;
        let mut j = v.len() - 1;
        for i in 0..v.len() {
            let (a, b) = (v[i], v[j]);
            if (a[1] > p.y) != (b[1] > p.y) && p.x < (b[0] - a[0]) * (p.y - a[1]) / (b[1] - a[1]) + a[0] {
                inside = !inside;
            }
            j = i;
        }
        inside
    }
}

/// Wall segments bucketed on a 2D grid, for agent–wall forces.
#[derive(Debug, Clone, Default)]
pub struct Walls {
    segs: Vec<(DVec2, DVec2)>,
    origin: DVec2,
    cell: f64,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Walls {
    /// Bucket `segs` on cells of `cell` [m] (at least the interaction range).
    pub fn new(segs: Vec<(DVec2, DVec2)>, cell: f64) -> Walls {
        if segs.is_empty() {
            return Walls { cell, nx: 1, ny: 1, start: vec![0, 0], ..Default::default() };
        }
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for (a, b) in &segs {
            lo = lo.min(a.min(*b));
            hi = hi.max(a.max(*b));
        }
        lo -= DVec2::splat(cell);
        hi += DVec2::splat(cell);
        let nx = (((hi.x - lo.x) / cell).ceil() as usize).clamp(1, 4096);
        let ny = (((hi.y - lo.y) / cell).ceil() as usize).clamp(1, 4096);
        let cell = ((hi.x - lo.x) / nx as f64).max((hi.y - lo.y) / ny as f64);
        let mut per: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
        for (s, (a, b)) in segs.iter().enumerate() {
            let (l, h) = (a.min(*b), a.max(*b));
            let (x0, y0) = (((l.x - lo.x) / cell) as usize, ((l.y - lo.y) / cell) as usize);
            let (x1, y1) = ((((h.x - lo.x) / cell) as usize).min(nx - 1), (((h.y - lo.y) / cell) as usize).min(ny - 1));
            for y in y0..=y1 {
                for x in x0..=x1 {
                    per[y * nx + x].push(s as u32);
                }
            }
        }
        let mut start = Vec::with_capacity(nx * ny + 1);
        let mut items = Vec::new();
        for c in per {
            start.push(items.len() as u32);
            items.extend(c);
        }
        start.push(items.len() as u32);
        Walls { segs, origin: lo, cell, nx, ny, start, items }
    }

    /// Cell edge [m].
    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    /// Visit the walls near `p` (in its cell and the 8 around it; a wall may come twice).
    pub fn near(&self, p: DVec2, mut f: impl FnMut(DVec2, DVec2)) {
        if self.segs.is_empty() {
            return;
        }
        let q = (p - self.origin) / self.cell;
        let (cx, cy) = (q.x.floor() as i64, q.y.floor() as i64);
        let mut seen = [u32::MAX; 64];
        let mut ns = 0;
        for y in (cy - 1).max(0)..=(cy + 1).min(self.ny as i64 - 1) {
            for x in (cx - 1).max(0)..=(cx + 1).min(self.nx as i64 - 1) {
                let c = y as usize * self.nx + x as usize;
                for &s in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
                    if seen[..ns].contains(&s) {
                        continue;
                    }
                    if ns < seen.len() {
                        seen[ns] = s;
                        ns += 1;
                    }
                    let (a, b) = self.segs[s as usize];
                    f(a, b);
                }
            }
        }
    }
}

/// The active agents on the cell grid (SPEC §S2's one grid, over the x–y
/// positions), for every neighbour query of one step.
pub struct AgentIndex {
    /// Active agent indices, in the order `flat` holds them.
    pub active: Vec<usize>,
    flat: Vec<Vec3>,
    sorted: Vec<Vec3>,
    perm: Vec<u32>,
    /// Where each agent sits in `active` (`u32::MAX` when inactive).
    slot: Vec<u32>,
    grid: CellGrid,
    /// Each active agent's neighbours within the cell size, found once per build
    /// (`lists[start[k]..start[k + 1]]` for the agent in slot `k`: agent index and
    /// squared distance [m²], in the order a grid query visits them), so that the
    /// step's several queries round an agent (density, local scan, forces) scan a
    /// short list instead of nine cells each.
    start: Vec<u32>,
    lists: Vec<(u32, f32)>,
}

impl AgentIndex {
    /// Index the active agents with cells of `radius` [m] (the largest query radius).
    pub fn build(agents: &Agents, radius: f64) -> AgentIndex {
        Self::build_of(agents, radius, |s| s.is_active())
    }

    /// Index the agents whose state passes `keep`.
    pub fn build_of(agents: &Agents, radius: f64, keep: impl Fn(AgentState) -> bool) -> AgentIndex {
        let active: Vec<usize> = (0..agents.len()).filter(|&i| keep(agents.state[i])).collect();
        let flat: Vec<Vec3> = active.iter().map(|&i| Vec3::new(agents.pos[i].x as f32, agents.pos[i].y as f32, 0.0)).collect();
        let mut grid = CellGrid::new(radius.max(1e-3) as f32);
        let perm = grid.build(&flat).to_vec();
        let sorted = perm.iter().map(|&k| flat[k as usize]).collect();
        let mut slot = vec![u32::MAX; agents.len()];
        for (k, &i) in active.iter().enumerate() {
            slot[i] = k as u32;
        }
        let mut index = AgentIndex { active, flat, sorted, perm, slot, grid, start: Vec::new(), lists: Vec::new() };
        index.build_lists();
        index
    }

    /// The neighbour lists of every active agent (in parallel, by chunks of slots).
    fn build_lists(&mut self) {
        const CHUNK: usize = 256;
        let r = self.grid.cell_size();
        // per chunk of slots: the list length of each agent, and the lists back to back
        type Chunk = (Vec<u32>, Vec<(u32, f32)>);
        let chunks: Vec<Chunk> = (0..self.active.len().div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let (mut counts, mut items) = (Vec::with_capacity(CHUNK), Vec::with_capacity(CHUNK * 16));
                for k in c * CHUNK..((c + 1) * CHUNK).min(self.active.len()) {
                    let before = items.len();
                    let q = self.flat[k];
                    let me = self.active[k];
                    self.grid.for_each_within(&self.sorted, q, r, |s, d2| {
                        let j = self.active[self.perm[s] as usize];
                        if j != me {
                            items.push((j as u32, d2));
                        }
                    });
                    counts.push((items.len() - before) as u32);
                }
                (counts, items)
            })
            .collect();
        self.start.clear();
        self.start.reserve(self.active.len() + 1);
        self.start.push(0);
        self.lists.clear();
        for (counts, items) in chunks {
            for c in counts {
                let last = *self.start.last().unwrap();
                self.start.push(last + c);
            }
            self.lists.extend(items);
        }
    }

    /// Visit every other active agent closer than `r` [m] (at most the cell size)
    /// to agent `i` standing at `p` (its position when the index was built), with
    /// its squared distance: the same agents, in the same order, as
    /// `near(p, r, i, f)`, from `i`'s list when `i` is indexed.
    pub fn near_agent(&self, i: usize, p: DVec2, r: f64, mut f: impl FnMut(usize, f64)) {
        let k = self.slot[i];
        if k == u32::MAX {
            return self.near(p, r, i, f);
        }
        let r = (r as f32).min(self.grid.cell_size());
        let r2 = r * r;
        let (a, b) = (self.start[k as usize] as usize, self.start[k as usize + 1] as usize);
        for &(j, d2) in &self.lists[a..b] {
            if d2 < r2 {
                f(j as usize, d2 as f64);
            }
        }
    }

    /// Visit every other active agent closer than `r` [m] (at most the cell size) to
    /// point `p` (x, y), with its squared distance; `skip` is left out.
    pub fn near(&self, p: DVec2, r: f64, skip: usize, mut f: impl FnMut(usize, f64)) {
        let q = Vec3::new(p.x as f32, p.y as f32, 0.0);
        let r = (r as f32).min(self.grid.cell_size());
        self.grid.for_each_within(&self.sorted, q, r, |s, d2| {
            let j = self.active[self.perm[s] as usize];
            if j != skip {
                f(j, d2 as f64);
            }
        });
    }

    /// Is agent `i` indexed (active)?
    pub fn has(&self, i: usize) -> bool {
        self.slot[i] != u32::MAX
    }

    /// Agent `i`'s indexed position (x, y).
    pub fn position(&self, i: usize) -> DVec2 {
        let v = self.flat[self.slot[i] as usize];
        DVec2::new(v.x as f64, v.y as f64)
    }
}

/// A counter-based uniform number in [0, 1) from (seed, agent, step, k): the
/// casual force does not depend on the order or the thread agents are stepped on.
pub fn hash_uniform(seed: u64, agent: u32, step: u64, k: u64) -> f64 {
    let mut z = seed
        ^ (agent as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ step.wrapping_mul(0xBF58_476D_1CE4_E5B9)
        ^ k.wrapping_mul(0x94D0_49BB_1331_11EB);
    // splitmix64 finaliser
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// Crowd pressure and traction between agents and from walls (Helbing, Farkas &
/// Vicsek 2000, with the anisotropy of Helbing & Johansson 2009), per active agent [N]:
/// `f_ij = [A e^{−g/B} w(φ) + k max(0, −g)] n + κ max(0, −g) (Δv·t) t`, where
/// `g = d_ij − (R_i + R_j)` is the gap between bodies; walls likewise with `g = d − R_i`.
/// The compression (`k`) and sliding friction (`κ`, the "traction" that carries an
/// agent along with the bodies it touches) terms are equal and opposite. The
/// friction coefficient `κ max(0, −g)` is capped at `m_red / (2 dt)` (reduced mass
/// of the pair, wall: the agent's mass) so that an explicit step of `dt` [s] can only
/// damp the sliding velocity, never reverse it (Helbing's κ is stiff at dt = 0.01 s).
/// Only active agents are bodies in the crowd: people who reached safety step
/// aside (they would otherwise pile up at a safe zone's edge and block it).
pub fn crowd_forces(agents: &Agents, index: &AgentIndex, walls: &Walls, model: &AgentModel, dirs: &[DVec2], dt: f64, out: &mut Vec<DVec3>) {
    let n = agents.len();
    out.clear();
    out.resize(n, DVec3::ZERO);
    let r_max = agents.radius.iter().cloned().fold(0.0, f64::max);
    let reach = 2.0 * r_max + model.social.interaction_cutoff;
    let (a_s, b_s, k_b, kappa, lam) = (
        model.social.repulsion_strength,
        model.social.repulsion_range,
        model.social.body_stiffness,
        model.social.body_friction,
        model.social.anisotropy,
    );
    let cutoff = model.social.interaction_cutoff;
    out.par_iter_mut().enumerate().for_each(|(i, f)| {
        if !agents.state[i].is_active() {
            return;
        }
        let xi = agents.pos[i].truncate();
        let vi = agents.vel[i].truncate();
        let ri = agents.radius[i];
        let e = dirs[i];
        let mut acc = DVec2::ZERO;
        index.near_agent(i, xi, reach, |j, _| {
            let xj = agents.pos[j].truncate();
            let dvec = xi - xj;
            let d = dvec.length();
            let gap = d - (ri + agents.radius[j]);
            if gap > cutoff || d <= 1e-12 {
                return;
            }
            let nrm = dvec / d;
            let cos_phi = -nrm.dot(e);
            let w = if e == DVec2::ZERO { 1.0 } else { lam + (1.0 - lam) * 0.5 * (1.0 + cos_phi) };
            let overlap = (-gap).max(0.0);
            acc += nrm * (a_s * (-gap / b_s).exp() * w + k_b * overlap);
            if overlap > 0.0 {
                let t = nrm.perp();
                let dv = (agents.vel[j].truncate() - vi).dot(t);
                let (mi, mj) = (agents.mass[i], agents.mass[j]);
                let c = (kappa * overlap).min(0.5 * mi * mj / (mi + mj) / dt);
                acc += t * (c * dv);
            }
        });
        walls.near(xi, |a, b| {
            let c = closest_on_segment(a, b, xi);
            let dvec = xi - c;
            let d = dvec.length();
            let gap = d - ri;
            if gap > cutoff || d <= 1e-12 {
                return;
            }
            let nrm = dvec / d;
            let overlap = (-gap).max(0.0);
            acc += nrm * (a_s * (-gap / b_s).exp() + k_b * overlap);
            if overlap > 0.0 {
                let t = nrm.perp();
                let c = (kappa * overlap).min(0.5 * agents.mass[i] / dt);
                acc -= t * (c * vi.dot(t));
            }
        });
        *f = DVec3::new(acc.x, acc.y, 0.0);
    });
}

/// Keep bodies from interpenetrating beyond `max_overlap · R` (SPEC §S8: "no
/// agent–agent collisions"): every pair overlapping more than that is pushed
/// apart along the line of centres, each by half the excess (equal and opposite
/// displacements, velocities untouched), in `passes` Jacobi passes. Returns the
/// largest overlap found before correcting, as a fraction of the smaller radius.
pub fn separate_bodies(agents: &mut Agents, max_overlap: f64, passes: usize) -> f64 {
    let r_max = agents.radius.iter().cloned().fold(0.0, f64::max);
    let reach = 2.0 * r_max * 1.01;
    let mut worst: f64 = 0.0;
    for pass in 0..passes {
        // bodies: the active agents, and the safe ones among themselves (they stand
        // aside from the active ones, but two bodies in water must not merge: the
        // water between them is squeezed. Measured: with the largest-wall-share
        // density of `coupling::add_density` alone, level_drop still blew up at
        // t = 12.2 s with safe agents overlapping in the flow)
        let index = AgentIndex::build_of(agents, reach, |s| s != AgentState::Exited);
        if index.active.len() < 2 {
            return 0.0;
        }
        let (pos, radius, state) = (&agents.pos, &agents.radius, &agents.state);
        let moves: Vec<(DVec2, f64)> = index
            .active
            .par_iter()
            .map(|&i| {
                let xi = pos[i].truncate();
                let (mut m, mut w) = (DVec2::ZERO, 0.0f64);
                index.near(xi, reach, i, |j, _| {
                    if (state[i] == AgentState::Safe) != (state[j] == AgentState::Safe) {
                        return;
                    }
                    let dvec = xi - pos[j].truncate();
                    let d = dvec.length();
                    let rmin = radius[i].min(radius[j]);
                    let ov = radius[i] + radius[j] - d;
                    w = w.max(ov / rmin);
                    let excess = ov - max_overlap * rmin;
                    if excess > 0.0 {
                        let nrm = if d > 1e-12 { dvec / d } else { DVec2::new(if i < j { -1.0 } else { 1.0 }, 0.0) };
                        m += nrm * (0.5 * excess);
                    }
                });
                (m, w)
            })
            .collect();
        if pass == 0 {
            worst = moves.iter().map(|m| m.1).fold(0.0, f64::max);
        }
        let mut any = false;
        for (k, &i) in index.active.iter().enumerate() {
            let m = moves[k].0;
            if m != DVec2::ZERO {
                agents.pos[i].x += m.x;
                agents.pos[i].y += m.y;
                any = true;
            }
        }
        if !any {
            break;
        }
    }
    worst
}

/// Everything [`step_agents`] needs besides the agents.
pub struct StepInputs<'a> {
    /// The model parameters.
    pub model: &'a AgentModel,
    /// Ground height at (x, y) [m].
    pub ground: &'a (dyn Fn(f64, f64) -> f64 + Sync),
    /// Gravity magnitude [m/s²] (for the normal force).
    pub gravity: f64,
    /// Run seed (casual force).
    pub seed: u64,
    /// Step number (casual force).
    pub step: u64,
    /// Simulated time at the start of the step [s].
    pub time: f64,
    /// Time step [s].
    pub dt: f64,
}

/// Integrate the agents over one step (SPEC §S4, eq. 13) with the water's loads
/// already in `agents.water_force`, the crowd forces in `agents.crowd_force` and
/// the desired directions `dirs`:
/// - upright agents add the force of their feet, `m (v_des − v)/τ − F_water,h`
///   with `v_des = v_walk(d, u) e_des` (Bernardini 2020 in water), capped at the
///   foot friction `μ (m g − B)`: the feet hold the body against the water's
///   horizontal load and drive it (without the load, the active force of SPEC
///   eq. 13); and the casual force (eq. 12);
/// - fallen agents slide against Coulomb friction `μ (m g − B)`; swept ones have no footing;
/// - with no resultant force at all, the velocity decays as `λ^dt` (§P3.1).
///
/// `buoyancy[i]` is the vertical (Archimedes) part of the water's load [N].
pub fn step_agents(agents: &mut Agents, dirs: &[DVec2], buoyancy: &[f64], inp: &StepInputs) {
    let m = inp.model;
    let dt = inp.dt;
    let n = agents.len();
    let decay = m.social.decay.powf(dt);
    let results: Vec<(DVec3, DVec3)> = (0..n)
        .into_par_iter()
        .map(|i| {
            let st = agents.state[i];
            let (x, v) = (agents.pos[i], agents.vel[i]);
            if !st.is_active() {
                return (x, DVec3::ZERO);
            }
            let mass = agents.mass[i];
            let normal = (mass * inp.gravity - buoyancy[i]).max(0.0);
            let mut f = agents.water_force[i] + agents.crowd_force[i];
            f.z = 0.0;
            let vh = DVec3::new(v.x, v.y, 0.0);
            if st.is_upright() && agents.jammed[i] {
                // stopped by the crowd density (SPEC §S5.5): no active force, carried by
                // the crowd traction only; the feet still hold against the water's load
                let mut fa = -DVec3::new(agents.water_force[i].x, agents.water_force[i].y, 0.0);
                let cap = m.body.ground_friction * normal;
                if fa.length() > cap {
                    fa *= cap / fa.length();
                }
                f += fa;
            } else if st.is_upright() {
                // the feet on the ground: their friction both holds the body against
                // the water's horizontal load and drives it, `F_feet = m (v_des − v)/τ −
                // F_water`, at most `μ (m g − B)` (a person braces against the current;
                // without this a person standing in a 1 m/s flow, 0.4 m deep, drifted
                // downstream at 0.8 m/s, the speed at which the drag equals m v / τ).
                // Standing: v_des = 0, the feet hold the body still.
                let e = dirs[i];
                let vdes = if e != DVec2::ZERO {
                    let flow = agents.flow[i];
                    let s = walking_speed(agents.speed[i], agents.age[i], agents.depth[i], flow.truncate().length());
                    // |e| < 1 when the crowd density slows the agent (SPEC §S5.5)
                    DVec3::new(e.x, e.y, 0.0) * s
                } else {
                    DVec3::ZERO
                };
                let fw = DVec3::new(agents.water_force[i].x, agents.water_force[i].y, 0.0);
                let mut fa = (vdes - vh) * (mass / m.social.tau) - fw;
                let cap = m.body.ground_friction * normal;
                if fa.length() > cap {
                    fa *= cap / fa.length();
                }
                f += fa;
                if m.social.casual_force > 0.0 {
                    let r = m.social.casual_force * hash_uniform(inp.seed, agents.id[i], inp.step, 0).sqrt();
                    let th = std::f64::consts::TAU * hash_uniform(inp.seed, agents.id[i], inp.step, 1);
                    f += DVec3::new(r * th.cos(), r * th.sin(), 0.0);
                }
            } else if st == AgentState::Unstable {
                // Coulomb friction of a fallen body, never reversing the motion within a step
                let fric = m.body.ground_friction * normal;
                let sp = (vh + f * (dt / mass)).length();
                if sp > 1e-12 {
                    let dir = (vh + f * (dt / mass)) / sp;
                    let fmax = sp * mass / dt;
                    f -= dir * fric.min(fmax);
                }
            }
            let v_new = if f.length_squared() < 1e-18 { vh * decay } else { vh + f * (dt / mass) };
            let mut x_new = x + v_new * dt;
            x_new.z = (inp.ground)(x_new.x, x_new.y);
            (x_new, v_new)
        })
        .collect();
    for (i, (x, v)) in results.into_iter().enumerate() {
        if agents.state[i].is_active() {
            agents.pos[i] = x;
            agents.vel[i] = v;
        }
    }
}

/// The agents' perception (issue 13): the depth and flow `sim` sensed this step
/// (`sensed_depth`, `sensed_flow`) filtered over the reaction time `τ =
/// model.sensing_time` into `depth` and `flow`, first-order,
/// `x += (1 − e^(−dt/τ)) (x_sensed − x)`, starting from the first sample.
pub fn sense_filter(agents: &mut Agents, model: &AgentModel, dt: f64) {
    let a = if model.body.sensing_time > 0.0 { 1.0 - (-dt / model.body.sensing_time).exp() } else { 1.0 };
    for i in 0..agents.len() {
        if !agents.state[i].is_active() {
            continue; // what a person felt when they left, or became safe, stays as it was
        }
        if !agents.sensed_once[i] {
            agents.sensed_once[i] = true;
            agents.depth[i] = agents.sensed_depth[i];
            agents.flow[i] = agents.sensed_flow[i];
        } else {
            let (dd, df) = (agents.sensed_depth[i] - agents.depth[i], agents.sensed_flow[i] - agents.flow[i]);
            agents.depth[i] += a * dd;
            agents.flow[i] += a * df;
        }
    }
}

/// Update hazard, stability and state of every active agent after a step
/// (SPEC §S6), appending an event for every change. Returns the indices of
/// agents that got up again (their paths are replanned by the caller).
#[allow(clippy::too_many_arguments)]
pub fn update_states(
    agents: &mut Agents,
    model: &AgentModel,
    land: LandUse,
    time: f64,
    dt: f64,
    leaves: &dyn Fn(DVec3, AgentState) -> Option<&'static str>,
    zones: &mut [SafeZone],
    events: &mut Vec<Event>,
) -> Vec<usize> {
    let xia = XiaCoefficients::default();
    let mut recovered = Vec::new();
    for i in 0..agents.len() {
        let st = agents.state[i];
        if !st.is_active() {
            continue;
        }
        let d = agents.depth[i];
        let u = agents.flow[i].truncate().length();
        let hr = if d >= model.body.wet_depth { hazard_rating(d, u, land) } else { 0.0 };
        agents.hazard[i] = hr;
        agents.max_hazard[i] = agents.max_hazard[i].max(hr);
        let mut change = |agents: &mut Agents, to: AgentState, cause: String| {
            let from = agents.state[i];
            if from != to {
                let p = agents.pos[i];
                events.push(Event { time, agent: agents.id[i], position: [p.x, p.y, p.z], from, to, cause, depth: d, flow_speed: u });
                agents.state[i] = to;
            }
        };
        if let Some(why) = leaves(agents.pos[i], st) {
            change(agents, AgentState::Exited, why.into());
            agents.arrival_time[i] = Some(time);
            continue;
        }
        // hysteresis: in water from wet_depth on, out of it only below half of it
        let wet = if st == AgentState::Walking { d >= model.body.wet_depth } else { d >= 0.5 * model.body.wet_depth };
        let inc = xia.incipient(agents.height[i], agents.mass[i], d);
        let verdict = if wet { classify(inc, u) } else { Instability::Stable };
        // the cause text is made only when the state changes (not per agent per step)
        let thresholds = || format!("at depth {d:.2} m (Xia U_c,s = {:.2}, U_c,t = {:.2} m/s)", inc.sliding, inc.toppling);
        match verdict {
            Instability::Sliding | Instability::Both if st != AgentState::Swept => {
                if agents.first_instability[i].is_none() {
                    agents.first_instability[i] = Some(Instab { time, depth: d, speed: u, sliding: inc.sliding, toppling: inc.toppling });
                }
                agents.stable_for[i] = 0.0;
                change(agents, AgentState::Swept, format!("sliding: flow {u:.2} m/s >= U_c,s {}", thresholds()));
                continue;
            }
            Instability::Toppling if st.is_upright() => {
                if agents.first_instability[i].is_none() {
                    agents.first_instability[i] = Some(Instab { time, depth: d, speed: u, sliding: inc.sliding, toppling: inc.toppling });
                }
                agents.stable_for[i] = 0.0;
                change(agents, AgentState::Unstable, format!("toppling: flow {u:.2} m/s >= U_c,t {}", thresholds()));
                continue;
            }
            _ => {}
        }
        if !st.is_upright() {
            if verdict == Instability::Stable {
                agents.stable_for[i] += dt;
                if agents.stable_for[i] >= model.body.recovery_time {
                    agents.stable_for[i] = 0.0;
                    let to = if wet { AgentState::Wading } else { AgentState::Walking };
                    change(
                        agents,
                        to,
                        format!("got up: flow {u:.2} m/s below both thresholds for {:.1} s {}", model.body.recovery_time, thresholds()),
                    );
                    recovered.push(i);
                }
            } else {
                agents.stable_for[i] = 0.0;
            }
            continue;
        }
        // upright: a safe zone with room, the goal, then wet/dry
        let here = agents.pos[i].truncate();
        if let Some(z) = zones.iter_mut().position(|z| z.occupants < z.capacity && z.contains(here)) {
            zones[z].occupants += 1;
            let what = if zones[z].name.is_empty() {
                format!("reached safe zone {z}")
            } else {
                format!("reached safe zone {z} ({})", zones[z].name)
            };
            change(agents, AgentState::Safe, what);
            agents.arrival_time[i] = Some(time);
            agents.vel[i] = DVec3::ZERO;
            continue;
        }
        if let Some(g) = agents.goal[i] {
            if (agents.pos[i].truncate() - g).length() <= model.routing.goal_tolerance {
                let (to, what) = match agents.arrival[i] {
                    super::crowd::Arrival::Safe => (AgentState::Safe, "reached its safe goal"),
                    super::crowd::Arrival::Exit => (AgentState::Exited, "left through its exit"),
                };
                change(agents, to, what.into());
                agents.arrival_time[i] = Some(time);
                agents.vel[i] = DVec3::ZERO;
                continue;
            }
        }
        if wet && st == AgentState::Walking {
            change(agents, AgentState::Wading, format!("entered water {d:.2} m deep flowing at {u:.2} m/s"));
        } else if !wet && st == AgentState::Wading {
            change(agents, AgentState::Walking, "left the water".into());
        }
    }
    recovered
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(x: f64, y: f64) -> AgentSpec {
        AgentSpec {
            position: [x, y],
            goal: None,
            radius: 0.25,
            height: 1.7,
            mass: 70.0,
            speed: 1.34,
            age: 35.0,
            group: 0,
            arrival: Arrival::Safe,
            seek_safety: false,
            known_zones: vec![],
        }
    }

    #[test]
    fn body_contact_forces_are_equal_and_opposite() {
        let mut a = Agents::default();
        a.push(&spec(0.0, 0.0), 0.0);
        a.push(&spec(0.45, 0.1), 0.0);
        a.vel[0] = DVec3::new(0.3, -0.2, 0.0);
        a.vel[1] = DVec3::new(-0.4, 0.5, 0.0);
        // isotropic, so the social term is symmetric too
        let mut model = AgentModel::default();
        model.social.anisotropy = 1.0;
        let mut out = Vec::new();
        let index = AgentIndex::build(&a, 1.1);
        crowd_forces(&a, &index, &Walls::default(), &model, &[DVec2::ZERO; 2], 0.01, &mut out);
        assert!(out[0].length() > 1000.0, "overlapping bodies push hard: {}", out[0]);
        assert!((out[0] + out[1]).length() < 1e-9 * out[0].length());
    }

    #[test]
    fn a_lone_walker_reaches_its_free_speed_and_decay_stops_an_idle_one() {
        let mut a = Agents::default();
        a.push(&spec(0.0, 0.0), 0.0);
        let mut model = AgentModel::default();
        model.social.casual_force = 0.0;
        let ground = |_: f64, _: f64| 0.0;
        for step in 0..500 {
            let inp = StepInputs { model: &model, ground: &ground, gravity: 9.81, seed: 1, step, time: 0.0, dt: 0.01 };
            step_agents(&mut a, &[DVec2::X], &[0.0], &inp);
        }
        assert!((a.vel[0].x - 1.34).abs() < 1e-3, "speed {}", a.vel[0].x);
        // with nothing acting (a swept agent in still, dry air), v decays as λ^t
        a.state[0] = AgentState::Swept;
        let v0 = a.vel[0].x;
        for step in 0..100 {
            let inp = StepInputs { model: &model, ground: &ground, gravity: 9.81, seed: 1, step, time: 0.0, dt: 0.01 };
            step_agents(&mut a, &[DVec2::ZERO], &[0.0], &inp);
        }
        assert!((a.vel[0].x / v0 - model.social.decay).abs() < 1e-9, "decayed to {}", a.vel[0].x / v0);
    }

    #[test]
    fn casual_force_stays_in_its_disc_and_is_reproducible() {
        let mut max: f64 = 0.0;
        for s in 0..2000u64 {
            let r = 5.0 * hash_uniform(7, 3, s, 0).sqrt();
            max = max.max(r);
            assert_eq!(hash_uniform(7, 3, s, 0), hash_uniform(7, 3, s, 0));
        }
        assert!(max < 5.0 && max > 4.9);
    }
}
