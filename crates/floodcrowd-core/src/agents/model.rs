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

/// The model parameters shared by all agents of a world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AgentModel {
    /// Hydrodynamic load model.
    pub buoyancy: BuoyancyModel,
    /// Drag coefficient C_d of an upright body [-] (a circular cylinder at
    /// Re ~ 1e5: about 1.1–1.2; Xia's incipient formulas fold it into α).
    pub drag_coefficient: f64,
    /// ν_b of the `paper` model [m²/s].
    pub paper_coefficient: f64,
    /// Relaxation time τ of the active force [s] (Helbing & Molnár 1995: 0.5 s).
    pub tau: f64,
    /// Friction coefficient μ between feet (or a fallen body) and the ground [-]:
    /// the active force is capped at `μ (m g − buoyancy)`, and a fallen body slides
    /// against `μ N`.
    pub ground_friction: f64,
    /// Social repulsion strength A [N] (Helbing, Farkas & Vicsek 2000: 2000 N).
    pub repulsion_strength: f64,
    /// Social repulsion range B [m] (Helbing et al. 2000: 0.08 m).
    pub repulsion_range: f64,
    /// Body compression stiffness k [kg/s²] (Helbing et al. 2000: 1.2e5).
    pub body_stiffness: f64,
    /// Sliding friction κ of touching bodies ("crowd traction") [kg/(m s)] (Helbing et al. 2000: 2.4e5).
    pub body_friction: f64,
    /// Weight of interactions behind an agent, λ of the anisotropic social force [-]
    /// (1 = isotropic, as Helbing et al. 2000 and JuPedSim's SocialForceModel;
    /// Helbing & Johansson 2009 fit about 0.3 to video data).
    pub anisotropy: f64,
    /// Largest overlap of two bodies, as a fraction of the smaller radius, that a
    /// position correction after each step allows [-].
    pub max_overlap: f64,
    /// Interactions are cut off beyond this gap between bodies [m].
    pub interaction_cutoff: f64,
    /// Bound η of the casual force (eq. 12) [N]: uniform in the disc `|f| < η`.
    pub casual_force: f64,
    /// Velocity decay λ per second when no force acts (§P3.1) [-], `0 < λ < 1`.
    pub decay: f64,
    /// An agent walks into water (wading) at this depth [m], and out of it below
    /// half of it; shallower water rates HR 0 (a film on the ground is no hazard).
    pub wet_depth: f64,
    /// Reaction time τ [s] over which an agent's sensed depth and flow are
    /// filtered (first-order, `x += (1 − e^(−dt/τ)) (x_sensed − x)`) before the
    /// Xia verdict, the hazard rating and their maxima use them; 0 = unfiltered.
    /// 0.5 s: a person's reaction to a push (Helbing & Molnár's relaxation time
    /// is the same 0.5 s), and long against the SPH noise (0.01–0.05 s) but short
    /// against the change of a flood (seconds).
    pub sensing_time: f64,
    /// A fallen or swept agent gets up after the flow has been below its Xia
    /// thresholds for this long [s].
    pub recovery_time: f64,
    /// A waypoint counts as reached within this distance [m].
    pub waypoint_tolerance: f64,
    /// The goal counts as reached within this distance [m].
    pub goal_tolerance: f64,
    /// An agent pushed this far off its path [m] plans a new one from where it is.
    pub replan_distance: f64,
    /// Path method for following (`min_rotation`, `funnel`, `midpoint`).
    pub path_method: String,
    /// Time step of a world without water [s] (with water, agents take the water's step).
    pub dt: f64,
    /// Land use for the debris factor of the hazard rating (`urban`, `woodland`, `pasture`).
    pub land_use: String,
    /// Sight range for safe zones and hazards [m] (SPEC §S5.4).
    pub sight_range: f64,
    /// Field of view, centred on the heading [degrees].
    pub field_of_view: f64,
    /// Rays cast over the field of view.
    pub rays: usize,
    /// Eye height as a fraction of body height [-] (rays stopped by terrain above the eye line).
    pub eye_height: f64,
    /// Agents this close share the safe zones they know [m] (scenario 5); 0 = no sharing.
    pub communication_radius: f64,
    /// How often agents look around and choose a target [s] (strategic layer).
    pub target_interval: f64,
    /// Crowd density at which the active force starts to drop [persons/m²].
    pub density_slow: f64,
    /// ρ_stop: crowd density at which the active force stops [persons/m²] (SPEC
    /// §S5.5). It must lie below the densest packing of the scenario's bodies,
    /// `1/(2√3 R²)` (hexagonal; 4.62/m² for R = 0.25 m), or it can never act: the
    /// default 4.0/m² is 87 % of that for 0.25 m bodies; the world refuses a
    /// value the mean body cannot reach.
    pub density_stop: f64,
    /// Radius of the crowd-density kernel [m].
    pub density_radius: f64,
    /// Local scan (Fig. 6): half-angle of the scanned directions [degrees]; 0 = off.
    pub scan_angle: f64,
    /// Local scan: look-ahead distance along each direction [m].
    pub scan_distance: f64,
    /// React to a perceived whirlpool (SPEC §S7 strategy).
    pub whirlpool_strategy: bool,
    /// React to a perceived sudden water-level change (SPEC §S7 strategies).
    pub drop_strategy: bool,
    /// Hazards closer than this trigger the strategies [m].
    pub reaction_distance: f64,
    /// How long an agent keeps avoiding a whirlpool or a level drop it no longer
    /// perceives [s] (the detector's flags flicker from refresh to refresh, and a
    /// fall's flags go when the water over it thins; people remember).
    pub hazard_memory: f64,
    /// α of eq. 14: path cost per person/m² in a polygon [-].
    pub route_alpha: f64,
    /// β of eq. 14: path cost per m/s of (wet-weighted) water speed in a polygon [s/m].
    pub route_beta: f64,
    /// Route around the flood: polygons too deep and fast are impassable, and a
    /// path that comes to cross one is replanned (SPEC §S5.5). Off: fixed routes.
    pub hazard_routing: bool,
}

impl Default for AgentModel {
    fn default() -> Self {
        AgentModel {
            buoyancy: BuoyancyModel::Physical,
            drag_coefficient: 1.1,
            paper_coefficient: 3.5e-5,
            tau: 0.5,
            ground_friction: 0.5,
            repulsion_strength: 2000.0,
            repulsion_range: 0.08,
            body_stiffness: 1.2e5,
            body_friction: 2.4e5,
            anisotropy: 1.0,
            max_overlap: 0.05,
            interaction_cutoff: 0.6,
            casual_force: 5.0,
            decay: 0.2,
            wet_depth: 0.05,
            sensing_time: 0.5,
            recovery_time: 3.0,
            waypoint_tolerance: 0.4,
            goal_tolerance: 0.5,
            replan_distance: 0.5,
            path_method: "min_rotation".into(),
            dt: 0.01,
            land_use: "urban".into(),
            sight_range: 20.0,
            field_of_view: 180.0,
            rays: 31,
            eye_height: 0.94,
            communication_radius: 0.0,
            target_interval: 1.0,
            density_slow: 2.5,
            density_stop: 4.0,
            density_radius: 1.0,
            scan_angle: 60.0,
            scan_distance: 1.2,
            whirlpool_strategy: true,
            drop_strategy: true,
            reaction_distance: 6.0,
            hazard_memory: 10.0,
            route_alpha: 0.2,
            route_beta: 0.5,
            hazard_routing: true,
        }
    }
}

impl AgentModel {
    /// Check every value; errors name the field under `agent_model.`.
    pub fn validate(&self) -> Result<()> {
        let pos = |name: &str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(FloodcrowdError::invalid(format!("agent_model.{name}"), v, "a finite number > 0"))
            }
        };
        let nonneg = |name: &str, v: f64| -> Result<()> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(FloodcrowdError::invalid(format!("agent_model.{name}"), v, "a finite number >= 0"))
            }
        };
        pos("drag_coefficient", self.drag_coefficient)?;
        nonneg("paper_coefficient", self.paper_coefficient)?;
        pos("tau", self.tau)?;
        nonneg("ground_friction", self.ground_friction)?;
        nonneg("repulsion_strength", self.repulsion_strength)?;
        pos("repulsion_range", self.repulsion_range)?;
        nonneg("body_stiffness", self.body_stiffness)?;
        nonneg("body_friction", self.body_friction)?;
        nonneg("interaction_cutoff", self.interaction_cutoff)?;
        if !(0.0..=1.0).contains(&self.max_overlap) {
            return Err(FloodcrowdError::invalid("agent_model.max_overlap", self.max_overlap, "a fraction of the radius in [0, 1]"));
        }
        nonneg("casual_force", self.casual_force)?;
        nonneg("wet_depth", self.wet_depth)?;
        nonneg("sensing_time", self.sensing_time)?;
        nonneg("recovery_time", self.recovery_time)?;
        pos("waypoint_tolerance", self.waypoint_tolerance)?;
        pos("goal_tolerance", self.goal_tolerance)?;
        pos("replan_distance", self.replan_distance)?;
        pos("dt", self.dt)?;
        pos("sight_range", self.sight_range)?;
        pos("field_of_view", self.field_of_view)?;
        pos("eye_height", self.eye_height)?;
        nonneg("communication_radius", self.communication_radius)?;
        pos("target_interval", self.target_interval)?;
        pos("density_radius", self.density_radius)?;
        nonneg("scan_angle", self.scan_angle)?;
        pos("scan_distance", self.scan_distance)?;
        nonneg("reaction_distance", self.reaction_distance)?;
        nonneg("hazard_memory", self.hazard_memory)?;
        nonneg("route_alpha", self.route_alpha)?;
        nonneg("route_beta", self.route_beta)?;
        if self.rays < 1 {
            return Err(FloodcrowdError::invalid("agent_model.rays", self.rays, "at least 1"));
        }
        if !(self.density_slow > 0.0 && self.density_stop > self.density_slow) {
            return Err(FloodcrowdError::invalid(
                "agent_model.density_stop",
                self.density_stop,
                format!("a density above density_slow = {}", self.density_slow),
            ));
        }
        if !(0.0..=1.0).contains(&self.anisotropy) {
            return Err(FloodcrowdError::invalid("agent_model.anisotropy", self.anisotropy, "a number in [0, 1]"));
        }
        if !(self.decay > 0.0 && self.decay < 1.0) {
            return Err(FloodcrowdError::invalid("agent_model.decay", self.decay, "a number strictly between 0 and 1"));
        }
        if self.path_method.parse::<crate::nav::smoothing::Method>().is_err() {
            return Err(FloodcrowdError::invalid(
                "agent_model.path_method",
                &self.path_method,
                "\"min_rotation\", \"funnel\" or \"midpoint\"",
            ));
        }
        self.land_use()?;
        Ok(())
    }

    /// The land use for the debris factor.
    pub fn land_use(&self) -> Result<super::stability::fd2320::LandUse> {
        use super::stability::fd2320::LandUse;
        match self.land_use.as_str() {
            "urban" => Ok(LandUse::Urban),
            "woodland" => Ok(LandUse::Woodland),
            "pasture" => Ok(LandUse::Pasture),
            other => Err(FloodcrowdError::invalid("agent_model.land_use", other, "\"urban\", \"woodland\" or \"pasture\"")),
        }
    }
}
