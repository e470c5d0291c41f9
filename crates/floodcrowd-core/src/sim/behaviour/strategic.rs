//! Strategic layer (SPEC §S5.4): which safe zone to head for. Writes, per
//! agent: `known` (zones seen or heard of), `target`, `goal`, and a new `path`
//! (through the tactical layer's planner) when the target changes.

use crate::agents::crowd::AgentIndex;
use crate::sim::World;
use glam::DVec2;
use rayon::prelude::*;

impl World {
    /// Strategic layer (SPEC §S5.4), every `target_interval`: agents that seek
    /// safety look around, share what they know, and (re)choose a target by the
    /// paper's three rules; the tactical layer plans the path to it.
    pub(in crate::sim) fn strategic(&mut self, dt: f64, index: &AgentIndex) {
        use crate::agents::behaviour::{choose_target, look_around, share_knowledge, zone_point};
        if self.meshes.is_empty() {
            return;
        }
        let period = self.agent_model.perception.target_interval;
        let due = (self.time / period).floor() != ((self.time + dt) / period).floor() || self.step_count == 0;
        if !due {
            return;
        }
        let n = self.agents.len();
        // tactical: a path that now crosses an impassable polygon is replanned
        // (the route filters of this interval: eq. 14 costs, impassable polygons)
        if self.agent_model.routing.hazard_routing && self.hazard.is_some() {
            for i in 0..n {
                if !self.agents.state[i].is_upright() || self.agents.path[i].len() < 2 {
                    continue;
                }
                // on the area's own mesh: every path, planned on any mesh, lies in it
                let routes = self.route.as_ref().expect("the route filters are made at the start of the agent step");
                let mesh = &self.meshes[0];
                let fi = routes[0].for_agent(&self.agents, i, mesh.start_polygon(self.agents.pos[i].truncate()));
                let path = &self.agents.path[i];
                let k0 = self.agents.next[i].max(1);
                let blocked = (k0..path.len())
                    .any(|k| (0..=4).any(|s| mesh.locate(path[k - 1].lerp(path[k], s as f64 / 4.0)).is_some_and(|p| !fi.passable[p])));
                if blocked {
                    self.replan(i);
                }
            }
        }
        let m = &self.agent_model;
        let solids = &self.solids;
        let ground = |x: f64, y: f64| solids.ground_height(x as f32, y as f32) as f64;
        if self.safe_zones.is_empty() || !self.agents.seek_safety.iter().any(|&s| s) {
            return;
        }
        let look: Vec<usize> = (0..n).filter(|&i| self.agents.seek_safety[i] && self.agents.state[i].is_upright()).collect();
        let seen: Vec<u64> = look.par_iter().map(|&i| look_around(&self.agents, i, &self.safe_zones, &self.walls, &ground, m)).collect();
        for (k, &i) in look.iter().enumerate() {
            self.agents.known[i] |= seen[k];
        }
        share_knowledge(&mut self.agents, index, m.perception.communication_radius);
        let points: Vec<DVec2> = self.safe_zones.iter().map(zone_point).collect();
        // who heads where, kept up to date as targets change below
        let mut heading_to = vec![0u32; self.safe_zones.len()];
        for j in 0..n {
            if let (Some(t), true) = (self.agents.target[j], self.agents.state[j].is_active()) {
                heading_to[t] += 1;
            }
        }
        for &i in &look {
            // keep a target while it still qualifies (room left counting those heading
            // there, still reachable): re-choosing every interval makes crowds flip-flop
            let (mk, fi) = self.agent_route(i);
            let mesh = &self.meshes[mk];
            if let Some(k) = self.agents.target[i] {
                let others = heading_to[k] - 1;
                let room = self.safe_zones[k].occupants + others < self.safe_zones[k].capacity;
                // still reachable on the mesh its path was planned on (a body that had to
                // fall back to the area's own mesh keeps its target when back on its own)
                let pm = self.agents.path_mesh[i] as usize;
                let keep_f = if pm == mk {
                    None
                } else {
                    let routes = self.route.as_ref().expect("the route filters are made at the start of the agent step");
                    Some(routes[pm].for_agent(&self.agents, i, self.meshes[pm].start_polygon(self.agents.pos[i].truncate())))
                };
                let reachable = room
                    && matches!(crate::nav::find_corridor(&self.meshes[pm], self.agents.pos[i].truncate(), points[k], keep_f.as_ref().unwrap_or(&fi)), Ok(c) if !c.partial);
                if room && reachable {
                    continue;
                }
            }
            let t = choose_target(&self.agents, i, &self.safe_zones, &points, &heading_to, mesh, &fi);
            if t != self.agents.target[i] {
                if let Some(k) = self.agents.target[i] {
                    heading_to[k] -= 1;
                }
                if let Some(k) = t {
                    heading_to[k] += 1;
                }
                self.agents.target[i] = t;
                self.agents.goal[i] = t.map(|k| points[k]);
                self.replan(i);
            }
        }
    }
}
