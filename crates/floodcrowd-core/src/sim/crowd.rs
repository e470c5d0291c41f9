//! The people's step (SPEC §S5–§S6), shared by every water model: replanning
//! of agents pushed off their legs, the strategic, exit-choice and operational
//! layers, crowd and wall forces, the water's loads, integration, body
//! separation, states and events.

use super::{coupling, World};
use crate::agents::crowd::{crowd_forces, separate_bodies, step_agents, update_states, AgentIndex, StepInputs};
use glam::DVec3;
use rayon::prelude::*;

impl World {
    /// The agents' step over `dt` [s]: desired directions, crowd and
    /// wall forces, the water's loads (already sensed, in `loads`), integration,
    /// states and events, replanning of agents that got up.
    pub(super) fn agent_step(&mut self, dt: f64, loads: Option<coupling::Loads>) {
        // one route filter per hazard interval, shared by every plan in it
        if self.clock.time >= self.crowd.next_route - 1e-9 || self.crowd.route.is_none() {
            if !self.crowd.meshes.is_empty() {
                self.crowd.route = Some(self.crowd.meshes.iter().map(|mesh| self.route_filter(mesh)).collect());
            }
            self.crowd.next_route = self.clock.time + self.hazard.params.interval as f64;
        }
        if self.crowd.agents.is_empty() {
            return;
        }
        let n = self.crowd.agents.len();
        // tactical layer (SPEC §S11.5): replan agents pushed off their legs
        if !self.crowd.meshes.is_empty() {
            // at most once per target interval each, so that sidestepping in a crowd does not replan every step;
            // not while a hazard strategy steers (it took the agent off its leg on purpose: in the whirlpool
            // 26 replans against 2, each a path back over the drain; the agent replans once it lets go)
            let (tol, every) = (self.crowd.agent_model.routing.replan_distance, self.crowd.agent_model.perception.target_interval);
            let now = self.clock.time;
            let a = &self.crowd.agents;
            let off: Vec<usize> = (0..n)
                .into_par_iter()
                .filter(|&i| a.reacting[i] == 0 && now - a.last_offpath_plan[i] >= every && a.off_path(i, tol))
                .collect();
            for i in off {
                self.replan(i);
                self.crowd.agents.last_offpath_plan[i] = now;
            }
        }
        // one neighbour index of the active agents serves every query of this step before integration
        let m = &self.crowd.agent_model;
        let r_max = self.crowd.agents.radius.iter().cloned().fold(0.0, f64::max);
        let reach = (2.0 * r_max + m.social.interaction_cutoff.max(m.operational.interaction_range))
            .max(m.perception.communication_radius)
            .max(m.density.density_radius)
            .max(m.density.scan_distance + 2.0 * r_max);
        let index = AgentIndex::build(&self.crowd.agents, reach);
        let set_off = self.set_off(dt);
        self.strategic(dt, &index, &set_off);
        self.choose_exits(dt);
        let dirs = self.operational(dt, &index);
        let model = &self.crowd.agent_model;
        crowd_forces(&self.crowd.agents, &index, &self.crowd.walls, model, &dirs, dt, &mut self.crowd.crowd_buf);
        self.crowd.agents.crowd_force.clone_from(&self.crowd.crowd_buf);
        let lift = match loads {
            Some(l) => {
                crate::agents::crowd::sense_filter(&mut self.crowd.agents, model, dt);
                self.crowd.agents.water_force = l.force;
                l.lift
            }
            None => {
                self.crowd.agents.water_force.iter_mut().for_each(|f| *f = DVec3::ZERO);
                vec![0.0; n]
            }
        };
        let solids = &self.solids;
        let ground = |x: f64, y: f64| solids.ground_height(x as f32, y as f32) as f64;
        let inp = StepInputs {
            model,
            ground: &ground,
            gravity: self.water.params.gravity.length() as f64,
            seed: self.exec.seed,
            step: self.clock.step_count,
            time: self.clock.time,
            dt,
        };
        step_agents(&mut self.crowd.agents, &dirs, &lift, &inp);
        // safe people are bodies in the open on the SPH scenes, indoors in a shelter on the shallow water
        let in_the_open = !self.safe_people_are_indoors();
        self.crowd.last_overlap = separate_bodies(&mut self.crowd.agents, model.social.max_overlap, 4, in_the_open);
        crate::agents::forces::keep_off_walls(&mut self.crowd.agents, &self.crowd.walls, model.social.max_overlap);
        // a periodic crowd (issue 30) walks on across its periodic sides
        for i in self.crowd.agents.wrap_periodic() {
            let p = self.crowd.agents.pos[i];
            self.crowd.agents.pos[i].z = ground(p.x, p.y);
        }
        let b = solids.domain.bounds;
        // out of the domain, or carried (not walking) to an outlet buffer: out of the
        // simulated reach (on its feet: exited; carried: carried away, not
        // evacuated). "To" is within a body radius and a kernel of the buffer:
        // the buffer's velocity is imposed and the body may not push its water (a
        // swept body reaching the level-drop outlet at 2.6 m/s squeezed it against
        // the bed and blew the run up, t = 12.8 s, session 14)
        let outlets = &self.sources.outlets;
        let reach = self.crowd.agents.radius.iter().cloned().fold(0.0, f64::max) as f32 + self.water.params.h();
        let leaves = |p: DVec3, st: crate::agents::AgentState| -> Option<&'static str> {
            let (x, y) = (p.x as f32, p.y as f32);
            if x < b.min.x || x > b.max.x || y < b.min.y || y > b.max.y {
                return Some(if st.is_upright() { "left the domain" } else { "carried out of the domain by the water" });
            }
            let in_outlet = outlets
                .iter()
                .any(|(o, _, _)| x >= o.min.x - reach && x <= o.max.x + reach && y >= o.min.y - reach && y <= o.max.y + reach);
            (in_outlet && !st.is_upright()).then_some("carried out of the reach through an outlet")
        };
        let recovered = update_states(
            &mut self.crowd.agents,
            model,
            self.crowd.land,
            self.clock.time + dt,
            dt,
            &leaves,
            &mut self.crowd.safe_zones,
            &mut self.crowd.events,
        );
        if !self.crowd.meshes.is_empty() {
            for i in recovered {
                self.replan(i);
            }
        }
    }
}
