//! The people as structure-of-arrays (SPEC §S4, §S6): their specs, states,
//! events and the path each follows.

use super::model::AgentModel;
use crate::nav::smoothing::Method;
use crate::nav::{closest_on_segment, find_corridor, NavMesh, QueryFilter};
use glam::{DVec2, DVec3};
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

/// When an agent takes a refuge (an upper floor of a building, issue 33)
/// instead of a shelter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum RefugeUse {
    /// Only when no shelter it knows can be reached (the route is cut, or all are full).
    #[default]
    Fallback,
    /// By plan: the nearest of the shelters it knows and the refuges.
    Plan,
    /// Never.
    Never,
}

impl RefugeUse {
    fn is_default(&self) -> bool {
        *self == RefugeUse::Fallback
    }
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
    /// When the agent sets off [s]: its warning time plus its pre-movement
    /// delay (issue 16); before it, it stands where it is unless the water
    /// reaches it first.
    #[serde(default)]
    pub departure: f64,
    /// The household it belongs to (issue 16): its members set off together,
    /// go for one target and walk at the pace of the slowest; `None`: on its own.
    #[serde(default)]
    pub household: Option<u32>,
    /// A fixed walking direction (x, y) for an agent with no goal (issue 30:
    /// the fundamental diagram's walkers in a periodic corridor); `None`: it
    /// walks to its goal, or stands.
    #[serde(default)]
    pub direction: Option<[f64; 2]>,
    /// Exits (x, y) [m] to choose among by the expected time to leave through
    /// each (walking plus waiting, issue 30); the goal is the one chosen (at
    /// the start: the nearest by path). Empty: the goal is fixed.
    #[serde(default)]
    pub exits: Vec<[f64; 2]>,
    /// When it takes a refuge rather than a shelter (issue 33).
    #[serde(default, skip_serializing_if = "RefugeUse::is_default")]
    pub refuge: RefugeUse,
}

impl AgentSpec {
    /// An agent at `position` (x, y) [m] with the declared body defaults
    /// ([`BODY`]), no goal, in group 0.
    pub fn at(position: [f64; 2]) -> Self {
        AgentSpec {
            position,
            goal: None,
            radius: default_radius(),
            height: default_height(),
            mass: default_mass(),
            speed: default_speed(),
            age: default_age(),
            group: 0,
            arrival: Arrival::Safe,
            seek_safety: false,
            known_zones: vec![],
            departure: 0.0,
            household: None,
            direction: None,
            exits: vec![],
            refuge: RefugeUse::Fallback,
        }
    }
}

/// One per-agent body value, declared once (issue 14): the core's defaults and
/// range checks, the Python groups' defaults and bounds (`body_schema()` in the
/// bindings) and the docs come from [`BODY`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyValue {
    /// The key in `[[agents]]` and in the core's agent spec.
    pub name: &'static str,
    /// Default.
    pub default: f64,
    /// Valid values lie in `(lo, hi]`.
    pub lo: f64,
    /// See `lo`.
    pub hi: f64,
    /// Unit.
    pub unit: &'static str,
    /// One-line doc.
    pub doc: &'static str,
}

/// The body values of an agent (Helbing et al. 2000's body radius; an adult of
/// Xia et al. 2014's mean height and mass; Weidmann's free walking speed).
pub const BODY: [BodyValue; 5] = [
    BodyValue { name: "radius", default: 0.25, lo: 0.0, hi: 2.0, unit: "m", doc: "body radius R" },
    BodyValue { name: "height", default: 1.70, lo: 0.0, hi: 3.0, unit: "m", doc: "body height H" },
    BodyValue { name: "mass", default: 70.0, lo: 0.0, hi: 500.0, unit: "kg", doc: "body mass" },
    BodyValue { name: "speed", default: 1.34, lo: 0.0, hi: 10.0, unit: "m/s", doc: "free walking speed v0 on dry ground" },
    BodyValue { name: "age", default: 35.0, lo: 0.0, hi: 130.0, unit: "years", doc: "age (walking speed in water, Bernardini 2020)" },
];

/// The declared value `name` of [`BODY`].
pub fn body_value(name: &str) -> BodyValue {
    *BODY.iter().find(|b| b.name == name).expect("a declared body value")
}

fn default_radius() -> f64 {
    body_value("radius").default
}
fn default_height() -> f64 {
    body_value("height").default
}
fn default_mass() -> f64 {
    body_value("mass").default
}
fn default_speed() -> f64 {
    body_value("speed").default
}
fn default_age() -> f64 {
    body_value("age").default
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
    /// Left the simulation on its feet (an exit goal, or over the domain's edge): evacuated.
    Exited = 5,
    /// Carried out of the simulated area while not on its feet (toppled or swept,
    /// through an outlet buffer or over the domain's edge): gone, not evacuated.
    CarriedAway = 6,
    /// Lost where it sheltered: the building of its safe zone failed in the
    /// flood (issue 33); the event's cause says how.
    Casualty = 7,
}

impl AgentState {
    /// Every state, in code order (the codes of the bindings and the run directory).
    pub const ALL: [AgentState; 8] = [
        AgentState::Walking,
        AgentState::Wading,
        AgentState::Unstable,
        AgentState::Swept,
        AgentState::Safe,
        AgentState::Exited,
        AgentState::CarriedAway,
        AgentState::Casualty,
    ];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            AgentState::Walking => "walking",
            AgentState::Wading => "wading",
            AgentState::Unstable => "unstable",
            AgentState::Swept => "swept",
            AgentState::Safe => "safe",
            AgentState::Exited => "exited",
            AgentState::CarriedAway => "carried_away",
            AgentState::Casualty => "casualty",
        }
    }
    /// Still moving about in the world (not safe, not gone).
    pub fn is_active(self) -> bool {
        !matches!(self, AgentState::Safe | AgentState::Exited | AgentState::CarriedAway | AgentState::Casualty)
    }
    /// Out of the simulated world (exited or carried away): no body, no trajectory.
    pub fn is_gone(self) -> bool {
        matches!(self, AgentState::Exited | AgentState::CarriedAway)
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

/// `Agents::household` of an agent on its own.
pub const NO_HOUSEHOLD: u32 = u32::MAX;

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
    /// The safe zone the agent is safe in (None until it reaches one).
    pub shelter: Vec<Option<u32>>,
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
    /// When it sets off [s] (warning plus pre-movement, issue 16); the water
    /// at its feet (≥ `wet_depth`) sets it off earlier.
    pub departure: Vec<f64>,
    /// When each takes a refuge rather than a shelter (issue 33).
    pub refuge_use: Vec<RefugeUse>,
    /// Its household (issue 16), [`NO_HOUSEHOLD`] when on its own.
    pub household: Vec<u32>,
    /// The navigation mesh (the world's index) its current path was planned on.
    pub path_mesh: Vec<u32>,
    /// Whether its current path reaches its goal (not a partial path towards it).
    pub path_complete: Vec<bool>,
    /// The last whirlpool it perceived: (spiral centre (x, y) [m], radius of the
    /// area [m], time it was last perceived [s]).
    pub whirlpool_seen: Vec<Option<(DVec2, f64, f64)>>,
    /// The last level drop it perceived: (nearest flagged cell's centre (x, y)
    /// [m], time it was last perceived [s]).
    pub drop_seen: Vec<Option<(DVec2, f64)>>,
    /// A fixed desired direction (unit, x–y) for an agent with no goal, or none
    /// (issue 30: the walkers of a periodic corridor walk on for ever).
    #[serde(default)]
    pub direction: Vec<Option<DVec2>>,
    /// The exits each agent chooses among (issue 30; empty: a fixed goal).
    #[serde(default)]
    pub exits: Vec<Vec<DVec2>>,
    /// The turn [rad] the csm's local scan chose at the agent's last reaction (0: none).
    #[serde(default)]
    pub scan_turn: Vec<f64>,
    /// Period of the crowd along x and y [m] (0: not periodic; issue 30,
    /// `[domain] periodic`): distances between agents take the nearest image.
    #[serde(default)]
    pub period: [f64; 2],
    /// Lower corner of the periodic box (x, y) [m]: positions wrap into
    /// `[origin, origin + period)` along each periodic axis.
    #[serde(default)]
    pub period_origin: [f64; 2],
}

impl Agents {
    /// `x_j − p` (x, y) [m], the nearest periodic image of agent `j` when the
    /// crowd is periodic.
    #[inline]
    pub fn offset(&self, p: DVec2, j: usize) -> DVec2 {
        let mut d = self.pos[j].truncate() - p;
        for (k, &l) in self.period.iter().enumerate() {
            if l > 0.0 {
                d[k] -= l * (d[k] / l).round();
            }
        }
        d
    }

    /// Put the active agents back into the periodic box (`period`); returns
    /// the agents moved, whose ground height the caller sets.
    pub fn wrap_periodic(&mut self) -> Vec<usize> {
        let mut out = Vec::new();
        if self.period == [0.0, 0.0] {
            return out;
        }
        for i in 0..self.len() {
            if !self.state[i].is_active() {
                continue;
            }
            let mut moved = false;
            for k in 0..2 {
                let (l, o) = (self.period[k], self.period_origin[k]);
                if l > 0.0 {
                    let v = self.pos[i][k];
                    let w = o + (v - o).rem_euclid(l);
                    if w != v {
                        self.pos[i][k] = w;
                        moved = true;
                    }
                }
            }
            if moved {
                out.push(i);
            }
        }
        out
    }

    /// The members of each household with two or more (ascending index), in
    /// the order of their lowest member.
    pub fn households(&self) -> Vec<Vec<usize>> {
        let mut by: std::collections::BTreeMap<u32, Vec<usize>> = std::collections::BTreeMap::new();
        for (i, &h) in self.household.iter().enumerate() {
            if h != NO_HOUSEHOLD {
                by.entry(h).or_default().push(i);
            }
        }
        let mut out: Vec<Vec<usize>> = by.into_values().filter(|m| m.len() > 1).collect();
        out.sort_by_key(|m| m[0]);
        out
    }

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
        self.shelter.push(None);
        let h = spec
            .goal
            .map(|g| DVec2::new(g[0] - spec.position[0], g[1] - spec.position[1]).try_normalize().unwrap_or(DVec2::X))
            .or_else(|| spec.direction.and_then(|d| DVec2::new(d[0], d[1]).try_normalize()))
            .unwrap_or(DVec2::X);
        self.heading.push(h);
        self.density.push(0.0);
        self.jammed.push(false);
        self.replans.push(0);
        self.last_offpath_plan.push(f64::NEG_INFINITY);
        self.reacting.push(0);
        self.departure.push(spec.departure);
        self.refuge_use.push(spec.refuge);
        self.household.push(spec.household.unwrap_or(NO_HOUSEHOLD));
        self.path_mesh.push(0);
        self.path_complete.push(false);
        self.whirlpool_seen.push(None);
        self.drop_seen.push(None);
        self.direction.push(spec.direction.and_then(|d| DVec2::new(d[0], d[1]).try_normalize()));
        self.exits.push(spec.exits.iter().map(|e| DVec2::new(e[0], e[1])).collect());
        self.scan_turn.push(0.0);
    }

    /// (Re)plan agent `i`'s path to its goal on `mesh`; an agent without a goal,
    /// or whose start is off the mesh, keeps an empty path (and walks straight at its goal).
    ///
    /// On an eroded mesh the clearance is built in: the path is smoothed with
    /// portals shrunk only by what the body's radius exceeds the mesh's.
    /// Returns whether a path was found.
    pub fn plan(&mut self, i: usize, mesh: &NavMesh, filter: &QueryFilter, method: Method) -> bool {
        if !self.path[i].is_empty() {
            self.replans[i] += 1;
        }
        self.path[i].clear();
        self.next[i] = 0;
        self.path_complete[i] = false;
        let Some(g) = self.goal[i] else { return true };
        let s = self.pos[i].truncate();
        let found = match find_corridor(mesh, s, g, filter) {
            // standing in an impassable polygon: it may still leave it
            Err(crate::nav::astar::PathError::StartImpassable) => mesh.start_polygon(s).and_then(|p| {
                let mut f = filter.clone();
                f.passable[p] = true;
                find_corridor(mesh, s, g, &f).ok()
            }),
            r => r.ok(),
        };
        match found {
            Some(c) => {
                self.path_complete[i] = !c.partial;
                let pts = mesh.path(method, &c, self.radius[i]);
                self.path[i] = pts;
                self.next[i] = 1.min(self.path[i].len().saturating_sub(1));
                true
            }
            None => false,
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

    /// Unit direction agent `i` wants to walk in (zero when it has nowhere to
    /// go), and the index of the waypoint it walks to (the waypoints it has
    /// passed counted off; the caller keeps it in `next`).
    pub fn desired(&self, i: usize, model: &AgentModel) -> (DVec2, usize) {
        let x = self.pos[i].truncate();
        let Some(goal) = self.goal[i] else { return (self.direction.get(i).copied().flatten().unwrap_or(DVec2::ZERO), self.next[i]) };
        let path = &self.path[i];
        let mut k = self.next[i];
        // a waypoint is passed when the agent is near it, or beyond the line
        // through it across the next leg and beyond the line across the leg
        // to it (pushed past it by the crowd). Both lines: from 5 m short of a
        // wide turn (a leg on into a side passage bending back under the leg
        // to it) the first alone passed the turn, and the walker made for the
        // goal beyond the walls and back through the door it had come by
        // (RiMEA test 10 on the mitred mesh, measured)
        let beyond =
            |k: usize| (x - path[k]).dot(path[k + 1] - path[k]) > 0.0 && (k == 0 || (x - path[k]).dot(path[k] - path[k - 1]) > 0.0);
        while k + 1 < path.len() && ((path[k] - x).length() < model.routing.waypoint_tolerance || beyond(k)) {
            k += 1;
        }
        let target = if path.is_empty() { goal } else { path[k] };
        ((target - x).try_normalize().unwrap_or(DVec2::ZERO), k)
    }
}
