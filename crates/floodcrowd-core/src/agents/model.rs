//! Parameters of the agent model (SPEC §S4, §S6), with their defaults and the
//! source of each. One set per world; per-agent values (mass, height, speed,
//! radius, age) live in [`super::AgentSpec`].

use crate::error::{FloodcrowdError, Result};
use serde::{Deserialize, Serialize};

/// How the water loads a body (SPEC §S4, `F_buoy`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum BuoyancyModel {
    /// Archimedes on the submerged volume (Xia et al. 2014 body-volume law) plus
    /// quadratic drag `½ ρ C_d A_wet |u − v| (u − v)`; the water gets the opposite
    /// of the whole hydrodynamic load (see `sim::coupling`).
    #[default]
    Physical,
    /// The paper's eq. 11, `F = m_i · 45/(π h⁶) Σ_j (v_j/ρ_j)(h − r_j)`, read as
    /// a force with `v_j/ρ_j → ν_b (m_j/ρ_j)(v_j − v_i)` (docs/agents.md says why),
    /// added to the SPH contact forces of the water on the body.
    Paper,
}

crate::declare_params! {
    /// The model parameters shared by all agents of a world (`[agent_model]`),
    /// grouped by subsystem; the scenario writes them as one flat table.
    pub struct AgentModel in "agent_model" via AgentModelTable {
        /// The body in the water (SPEC §S4, §S6).
        pub body: BodyParams "body" {
            /// Hydrodynamic load model: `physical` (Archimedes + drag) or `paper` (eq. 11)
            buoyancy: BuoyancyModel = BuoyancyModel::Physical, unit "-";
            // a circular cylinder at Re ~ 1e5: about 1.1–1.2; Xia's incipient formulas fold it into α
            /// Drag coefficient C_d of an upright body
            drag_coefficient: f64 = 1.1, unit "-", gt 0.0;
            /// ν_b of the `paper` load model
            paper_coefficient: f64 = 3.5e-5, unit "m²/s", ge 0.0;
            // the active force is capped at μ (m g − buoyancy), and a fallen body slides against μ N
            /// Friction coefficient μ between feet (or a fallen body) and the ground
            ground_friction: f64 = 0.5, unit "-", ge 0.0;
            /// Wading from this depth (out of it below half); shallower water rates HR 0
            wet_depth: f64 = 0.05, unit "m", ge 0.0;
            // first order, x += (1 − e^(−dt/τ)) (x_sensed − x); 0.5 s: a person's reaction to a
            // push (Helbing & Molnár's relaxation time), long against the SPH noise (0.01–0.05 s),
            // short against the change of a flood (seconds); 0 = unfiltered
            /// Reaction time τ over which the sensed depth and flow are filtered for the verdicts
            sensing_time: f64 = 0.5, unit "s", ge 0.0;
            /// A fallen or swept agent gets up after the flow has been below its Xia thresholds this long
            recovery_time: f64 = 3.0, unit "s", ge 0.0;
            /// Land use of the FD2320 debris factor: `urban`, `woodland` or `pasture`
            land_use: String = "urban".to_string(), unit "-", choices ["urban", "woodland", "pasture"];
        }
        /// The operational model that turns desired directions into walking (issue 30).
        pub operational: OperationalParams "operational" {
            // csm: the collision-free speed model (Tordeux, Chraibi & Seyfried 2016), chosen by
            // measurement (docs/crowd.md): it reproduces Weidmann's fundamental diagram and the
            // door flows of the experiments; paper: the paper's social force with its density
            // slowdown and local scan (SPEC §S4, §S5.5)
            /// Operational model: `csm` (collision-free speed model) or `paper` (social force, density stop, local scan)
            model: String = "csm".to_string(), unit "-", choices ["csm", "paper"];
            // smooth: people slow down gradually as the gap ahead shrinks (Weidmann's and Newell's
            // 1961 exponential forms approach the free speed with zero slope), and walk free with
            // room ahead; chosen by measurement (docs/crowd.md): with `linear` and T = 0.4 s a crowd
            // at 1.5 P/m² walked in lanes at 1.15 m/s (Weidmann 0.81), RMS 0.162 m/s
            /// csm: shape of the optimal speed V(s): `smooth` (v_walk (x − x²/4), x = s/(v_walk T) up to 2: the free speed from the gap 2 v_walk T on) or `linear` (min(v_walk, s/T), Tordeux et al. 2016)
            speed_function: String = "smooth".to_string(), unit "-", choices ["smooth", "linear"];
            /// csm: time gap T of the optimal speed V(s) (its slope at s = 0 is 1/T), s the spacing to the body ahead
            time_gap: f64 = 0.32, unit "s", gt 0.0;
            /// csm: strength a of the repulsion of the bodies near (Tordeux et al. 2016)
            neighbour_repulsion: f64 = 5.0, unit "-", ge 0.0;
            /// csm: range D of the repulsion of the bodies near
            neighbour_range: f64 = 0.1, unit "m", gt 0.0;
            /// csm: strength a_w of the walls' turning (the share min(1, a_w e^((R − d)/D_w)) of the heading into a wall is taken out)
            wall_repulsion: f64 = 5.0, unit "-", ge 0.0;
            /// csm: range D_w of the walls' turning
            wall_range: f64 = 0.05, unit "m", gt 0.0;
            /// csm: bodies and walls further than this gap are not felt
            interaction_range: f64 = 1.2, unit "m", gt 0.0;
            // people step aside for those coming the other way from a few metres (Moussaïd et
            // al. 2009; Zhang et al. 2012's lanes): a sidestep of strength min(1, a e^((l − d)/D_o))
            /// csm: range D_o of the sidestep for someone coming the other way in the lane ahead; 0 = none
            oncoming_range: f64 = 0.5, unit "m", ge 0.0;
            // people passing in a dense counterflow turn their shoulders (body depth ~0.3 m
            // against a shoulder width of ~0.5 m); measured (issue 30): at 1 (no turn) 51 of
            // 2 x 100 got through a 4 m corridor in 300 s, at 0.6 all of them
            /// csm: share of the contact distance R_i + R_j that must clear for two people passing each other in opposite directions
            passing_share: f64 = 0.6, unit "-", gt 0.0, le 1.0;
            /// Walking speed on terrain slope: `tobler` (Tobler 1993, relative to the flat, at most 1; at least the stair shares on steep ground) or `none`
            slope_speed: String = "tobler".to_string(), unit "-", choices ["tobler", "none"];
            // the feet drive the body towards V(s) e: a short relaxation keeps the first-order
            // model's collision-free property (an optimal-velocity model relaxed over τ is stable
            // for τ < T/2, Bando et al. 1995); the friction cap μ (m g − B) bounds the acceleration
            /// csm: relaxation time of the feet's drive towards the model's velocity
            reaction_time: f64 = 0.1, unit "s", gt 0.0;
        }
        /// The social force and the body contacts (SPEC §S4, Helbing et al. 2000).
        pub social: SocialForceParams "social_force" {
            /// Relaxation time τ of the active force (Helbing & Molnár 1995)
            tau: f64 = 0.5, unit "s", gt 0.0;
            /// Social repulsion strength A (Helbing, Farkas & Vicsek 2000)
            repulsion_strength: f64 = 2000.0, unit "N", ge 0.0;
            /// Social repulsion range B (Helbing et al. 2000)
            repulsion_range: f64 = 0.08, unit "m", gt 0.0;
            /// Body compression stiffness k (Helbing et al. 2000)
            body_stiffness: f64 = 1.2e5, unit "kg/s²", ge 0.0;
            /// Sliding friction κ of touching bodies (Helbing et al. 2000)
            body_friction: f64 = 2.4e5, unit "kg/(m s)", ge 0.0;
            // 1 = isotropic, as Helbing et al. 2000 and JuPedSim's SocialForceModel; Helbing &
            // Johansson 2009 fit about 0.3 to video data
            /// Weight λ of interactions behind an agent (anisotropy; 1 = isotropic)
            anisotropy: f64 = 1.0, unit "-", ge 0.0, le 1.0;
            /// Largest overlap of two bodies the position correction allows, a fraction of the smaller radius
            max_overlap: f64 = 0.05, unit "-", ge 0.0, le 1.0;
            /// Interactions are cut off beyond this gap between bodies
            interaction_cutoff: f64 = 0.6, unit "m", ge 0.0;
            /// Bound η of the casual force (eq. 12): uniform in the disc of radius η
            casual_force: f64 = 5.0, unit "N", ge 0.0;
            /// Velocity decay λ per second when no force acts (§P3.1)
            decay: f64 = 0.2, unit "1/s", gt 0.0, lt 1.0;
            /// Time step of a world without water (with water, agents take the water's step)
            dt: f64 = 0.01, unit "s", gt 0.0;
        }
        /// What agents see and share (SPEC §S5.4).
        pub perception: PerceptionParams "perception" {
            /// Sight range for safe zones and hazards
            sight_range: f64 = 20.0, unit "m", gt 0.0;
            /// Field of view, centred on the heading
            field_of_view: f64 = 180.0, unit "degrees", gt 0.0, le 360.0;
            /// Rays cast over the field of view
            rays: usize = 31, unit "-", ge 1;
            /// Eye height as a fraction of body height (rays stopped by terrain above the eye line)
            eye_height: f64 = 0.94, unit "-", gt 0.0, le 1.0;
            /// Agents this close share the safe zones they know (scenario 5); 0 = no sharing
            communication_radius: f64 = 0.0, unit "m", ge 0.0;
            /// A person still waiting sets off when someone this close sets off (a neighbour leaving as a cue, issue 33); 0 = never
            follow_radius: f64 = 0.0, unit "m", ge 0.0;
            /// How often agents look around and choose a target (strategic layer)
            target_interval: f64 = 1.0, unit "s", gt 0.0;
        }
        /// Crowd density and the local scan (SPEC §S5.5).
        pub density: DensityParams "density" {
            /// Crowd density at which the active force starts to drop
            density_slow: f64 = 2.5, unit "persons/m²", gt 0.0;
            // below the densest packing of the bodies, 1/(2√3 R²) (4.62/m² for R = 0.25 m), or it
            // can never act: the world refuses a value the mean body cannot reach
            /// ρ_stop: crowd density at which the active force stops (above density_slow)
            density_stop: f64 = 4.0, unit "persons/m²", gt 0.0;
            /// Radius of the crowd-density kernel
            density_radius: f64 = 1.0, unit "m", gt 0.0;
            /// Local scan (Fig. 6): half-angle of the scanned directions; 0 = off
            scan_angle: f64 = 60.0, unit "degrees", ge 0.0, le 180.0;
            /// Local scan: look-ahead distance along each direction
            scan_distance: f64 = 1.2, unit "m", gt 0.0;
        }
        /// Paths and routes (SPEC §S5.2–§S5.3).
        pub routing: RoutingParams "routing" {
            /// A waypoint counts as reached within this distance
            waypoint_tolerance: f64 = 0.4, unit "m", gt 0.0;
            /// The goal counts as reached within this distance
            goal_tolerance: f64 = 0.5, unit "m", gt 0.0;
            /// An agent pushed this far off its path plans a new one from where it is
            replan_distance: f64 = 0.5, unit "m", gt 0.0;
            /// Path method for following
            path_method: String = "min_rotation".to_string(), unit "-", choices ["min_rotation", "funnel", "midpoint"];
            /// α of eq. 14: path cost per person/m² in a polygon
            route_alpha: f64 = 0.2, unit "m²/person", ge 0.0;
            /// β of eq. 14: path cost per m/s of (wet-weighted) water speed in a polygon
            route_beta: f64 = 0.5, unit "s/m", ge 0.0;
            /// Route around deep fast water and replan when the route floods; off: fixed routes
            hazard_routing: bool = true, unit "-";
            /// Plan on the walkable area eroded by the body radius (clearance by construction, issue 15); off: the paper's mesh with portals shrunk by the radius
            erode: bool = true, unit "-";
            /// Body radii are rounded up to a multiple of this for their eroded mesh (one mesh per class); 0: one per distinct radius
            radius_bin: f64 = 0.05, unit "m", ge 0.0, le 1.0;
            // Seyfried et al. 2009, Rupprecht et al. 2011: about 1.3-1.9 persons/s through a 1 m door
            /// Flow assumed through an exit fewer than 5 passed in the window, for the expected wait (queue ÷ flow)
            exit_flow: f64 = 1.3, unit "persons/s", gt 0.0;
            /// Window over which an exit's flow is observed
            exit_flow_window: f64 = 10.0, unit "s", gt 0.0;
            /// Another exit is taken when it saves more than this (walking plus waiting)
            exit_hysteresis: f64 = 5.0, unit "s", ge 0.0;
            /// A household member this much further along its path than the member furthest behind waits for it (issue 16); 0 = no waiting
            household_gap: f64 = 3.0, unit "m", ge 0.0;
        }
        /// Reactions to whirlpools and level drops (SPEC §S7).
        pub hazard_response: HazardResponseParams "hazard_response" {
            /// React to a perceived whirlpool (SPEC §S7 strategy)
            whirlpool_strategy: bool = true, unit "-";
            /// React to a perceived sudden water-level change (SPEC §S7 strategies)
            drop_strategy: bool = true, unit "-";
            /// Hazards closer than this trigger the strategies
            reaction_distance: f64 = 6.0, unit "m", ge 0.0;
            // the detector's flags flicker from refresh to refresh, and a fall's flags go when the
            // water over it thins; people remember
            /// How long a whirlpool or level drop no longer perceived is still avoided
            hazard_memory: f64 = 10.0, unit "s", ge 0.0;
        }
    }
}

impl crate::params::ParamValue for BuoyancyModel {
    const KIND: &'static str = "choice";
    fn number(&self) -> Option<f64> {
        None
    }
    fn toml(&self) -> String {
        format!("\"{}\"", self.choice().unwrap_or_default())
    }
    fn choices() -> Vec<&'static str> {
        vec!["physical", "paper"]
    }
    fn choice(&self) -> Option<String> {
        Some(match self {
            BuoyancyModel::Physical => "physical".into(),
            BuoyancyModel::Paper => "paper".into(),
        })
    }
}

impl AgentModel {
    /// Check every value (the declared bounds and choices, then the rules
    /// between fields); errors name the field under `agent_model.`.
    pub fn validate(&self) -> Result<()> {
        self.check()?;
        let d = &self.density;
        if d.density_stop <= d.density_slow {
            return Err(FloodcrowdError::invalid(
                "agent_model.density_stop",
                d.density_stop,
                format!("a density above density_slow = {}", d.density_slow),
            ));
        }
        Ok(())
    }

    /// Is the operational model the collision-free speed model (not the paper's forces)?
    pub fn is_csm(&self) -> bool {
        self.operational.model == "csm"
    }

    /// The land use for the debris factor.
    pub fn land_use(&self) -> Result<super::stability::fd2320::LandUse> {
        use super::stability::fd2320::LandUse;
        match self.body.land_use.as_str() {
            "urban" => Ok(LandUse::Urban),
            "woodland" => Ok(LandUse::Woodland),
            "pasture" => Ok(LandUse::Pasture),
            other => Err(FloodcrowdError::invalid("agent_model.land_use", other, "\"urban\", \"woodland\" or \"pasture\"")),
        }
    }
}
