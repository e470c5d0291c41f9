//! Operational layer (SPEC §S5.5, §S7): this step's desired directions.
//! Writes, per agent: `density`, `jammed`, `heading`, `reacting`,
//! `whirlpool_seen`, `drop_seen` (and replans agents a jam releases).

use crate::agents::crowd::AgentIndex;
use crate::agents::walking_speed::walking_speed;
use crate::sim::World;
use glam::DVec2;
use rayon::prelude::*;

impl World {
    /// Warnings and pre-movement (issue 16): the agents that set off in this
    /// step of `dt` [s]: their departure time comes, or the water at their feet
    /// (≥ `wet_depth`, the flood itself as a cue) sets them off now, or their
    /// household does; with `perception.follow_radius` > 0 also a neighbour
    /// within it who set off (issue 33: those who did not act on a warning
    /// go when they see others go; one hop per step, so the cue spreads).
    pub(in crate::sim) fn set_off(&mut self, dt: f64) -> Vec<usize> {
        let wet = self.crowd.agent_model.body.wet_depth;
        let a = &mut self.crowd.agents;
        let mut out = Vec::new();
        for i in 0..a.len() {
            if !a.state[i].is_upright() || a.departure[i] <= 0.0 {
                continue;
            }
            if self.clock.time < a.departure[i] && a.depth[i] >= wet {
                a.departure[i] = self.clock.time;
            }
            if a.departure[i] <= self.clock.time && self.clock.time - dt < a.departure[i] {
                out.push(i);
            }
        }
        // a household sets off together: when one member has set off (the water
        // at its feet: a household's departures are otherwise the same), the
        // others still waiting go with it
        let households = self.households();
        let a = &mut self.crowd.agents;
        for members in &households.members {
            if members.iter().any(|&j| a.state[j].is_upright() && a.departure[j] <= self.clock.time) {
                for &j in members {
                    if a.state[j].is_upright() && a.departure[j] > self.clock.time {
                        a.departure[j] = self.clock.time;
                        out.push(j);
                    }
                }
            }
        }
        let follow = self.crowd.agent_model.perception.follow_radius;
        if follow > 0.0 && !out.is_empty() {
            let a = &mut self.crowd.agents;
            let r2 = follow * follow;
            let leaving: Vec<DVec2> = out.iter().map(|&i| a.pos[i].truncate()).collect();
            for j in 0..a.len() {
                if a.state[j].is_upright() && a.departure[j] > self.clock.time {
                    let p = a.pos[j].truncate();
                    if leaving.iter().any(|q| (*q - p).length_squared() <= r2) {
                        a.departure[j] = self.clock.time;
                        out.push(j);
                    }
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Operational layer (SPEC §S5.5, §S7): desired directions after the density
    /// slowdown, the local scan and the hazard strategies.
    pub(in crate::sim) fn operational(&mut self, _dt: f64, index: &AgentIndex) -> Vec<DVec2> {
        use crate::agents::behaviour::{crowd_density, density_factor, drop_escape, local_scan, whirlpool_avoid};
        let n = self.crowd.agents.len();
        let m = self.crowd.agent_model.clone();
        let dens = crowd_density(&self.crowd.agents, index, m.density.density_radius);
        let mut replan = Vec::new();
        for i in 0..n {
            let was = self.crowd.agents.jammed[i];
            self.crowd.agents.density[i] = dens[i];
            // the paper's density stop (SPEC §S5.5); the csm stops people by their spacing
            self.crowd.agents.jammed[i] = !m.is_csm() && self.crowd.agents.state[i].is_upright() && dens[i] >= m.density.density_stop;
            if was && !self.crowd.agents.jammed[i] {
                replan.push(i); // the density fell below the threshold again: re-plan and resume
            }
        }
        if !self.crowd.meshes.is_empty() {
            for i in replan {
                self.replan(i);
            }
        }
        // before its departure an agent stands (issue 16): no direction to walk, none to explore
        let now = self.clock.time;
        let a = &self.crowd.agents;
        let desired: Vec<(DVec2, usize)> =
            (0..n).into_par_iter().map(|i| if now < a.departure[i] { (DVec2::ZERO, a.next[i]) } else { a.desired(i, &m) }).collect();
        let mut dirs = Vec::with_capacity(n);
        for (i, (e, next)) in desired.into_iter().enumerate() {
            self.crowd.agents.next[i] = next;
            dirs.push(e);
        }
        // the csm's walkers aim at the furthest waypoint in reach (csm::look_ahead)
        if m.is_csm() && !self.crowd.walls.is_empty() {
            let (a, walls) = (&self.crowd.agents, &self.crowd.walls);
            dirs.par_iter_mut().enumerate().for_each(|(i, d)| {
                if *d != DVec2::ZERO && a.goal[i].is_some() {
                    if let Some(e) = crate::agents::csm::look_ahead(a, i, walls, 3) {
                        *d = e;
                    }
                }
            });
        }
        // agents that seek safety but know no zone explore: along their heading,
        // turning away from walls, drifting a little once per target interval
        let period = m.perception.target_interval;
        let new_interval = (self.clock.time / period).floor() != ((self.clock.time + _dt) / period).floor();
        for i in 0..n {
            if dirs[i] == DVec2::ZERO
                && self.crowd.agents.seek_safety[i]
                && self.crowd.agents.target[i].is_none()
                && self.crowd.agents.state[i].is_upright()
                && self.clock.time >= self.crowd.agents.departure[i]
            {
                let u = if new_interval {
                    crate::agents::crowd::hash_uniform(self.exec.seed, self.crowd.agents.id[i], self.clock.step_count, 7)
                } else {
                    0.5
                };
                let e = crate::agents::behaviour::explore(
                    self.crowd.agents.pos[i].truncate(),
                    self.crowd.agents.heading[i],
                    &self.crowd.walls,
                    u,
                    0.5,
                );
                self.crowd.agents.heading[i] = e;
                dirs[i] = e;
            }
        }
        // hazard strategies (perceived within the reaction distance)
        if let Some(hz) = &self.hazard.field {
            let reach = m.hazard_response.reaction_distance as f32;
            let r2 = reach * reach;
            for i in 0..n {
                self.crowd.agents.reacting[i] = 0;
                if !self.crowd.agents.state[i].is_upright() {
                    continue;
                }
                let x = self.crowd.agents.pos[i].truncate();
                let xf = glam::Vec2::new(x.x as f32, x.y as f32);
                // the nearest flagged cell within the reaction distance
                let nearest = |flags: &[bool]| hz.nearest_flagged(flags, xf, reach);
                if m.hazard_response.drop_strategy {
                    // a level drop perceived now, or remembered for `hazard_memory` while
                    // within the reaction distance of it: the fall of the bed stays when
                    // the water over it thins and the flags go (level_drop: the flags
                    // vanished at t = 8 s and the agents walked on over the fall)
                    if let Some(k) = nearest(&hz.drop) {
                        self.crowd.agents.drop_seen[i] = Some((hz.center(k).as_dvec2(), self.clock.time));
                    }
                    let remembered = self.crowd.agents.drop_seen[i].filter(|&(c, seen)| {
                        self.clock.time - seen <= m.hazard_response.hazard_memory && (c - x).length_squared() <= r2 as f64
                    });
                    if let Some((c, _)) = remembered {
                        let u = self.crowd.agents.flow[i].truncate().try_normalize().unwrap_or(DVec2::X);
                        let side = u.perp();
                        let speed_at = |p: DVec2| {
                            hz.cell_of(glam::Vec2::new(p.x as f32, p.y as f32)).map_or(0.0, |k| hz.velocity[k].truncate().length())
                        };
                        let slow = if speed_at(x + side * 2.0) <= speed_at(x - side * 2.0) { side } else { -side };
                        dirs[i] = drop_escape(x, c, self.crowd.agents.flow[i], slow);
                        self.crowd.agents.reacting[i] = 2;
                        continue;
                    }
                }
                if m.hazard_response.whirlpool_strategy {
                    // a whirlpool perceived now (the area of the nearest flagged cell), or remembered
                    if let Some(k) = nearest(&hz.whirlpool) {
                        let centre = hz.points[hz.whirlpool_point[k] as usize];
                        self.crowd.agents.whirlpool_seen[i] = Some((centre.as_dvec2(), hz.detection_radius as f64, self.clock.time));
                    }
                    if let Some((centre, radius, seen)) = self.crowd.agents.whirlpool_seen[i] {
                        if self.clock.time - seen <= m.hazard_response.hazard_memory {
                            // escape inside the area, walk round it outside
                            let e = whirlpool_avoid(x, centre, radius, self.crowd.agents.flow[i], dirs[i]);
                            if e != dirs[i] {
                                dirs[i] = e;
                                self.crowd.agents.reacting[i] = 1;
                            }
                        }
                    }
                }
            }
        }
        // the paper's local scan and density slowdown, or the collision-free speed model
        let csm = m.is_csm();
        if !csm && m.density.scan_angle > 0.0 {
            let scanned: Vec<DVec2> = (0..n)
                .into_par_iter()
                .map(|i| {
                    if self.crowd.agents.state[i].is_upright() {
                        local_scan(&self.crowd.agents, i, dirs[i], index, &self.crowd.walls, &m)
                    } else {
                        dirs[i]
                    }
                })
                .collect();
            dirs = scanned;
        }
        // warnings and pre-movement (issue 16): before its departure an agent stands
        for i in 0..n {
            if self.clock.time < self.crowd.agents.departure[i] {
                dirs[i] = DVec2::ZERO;
            }
        }
        // stairs and slopes (issue 30): the share of the free speed the ground leaves
        let ground: Vec<f64> = (0..n).into_par_iter().map(|i| self.ground_factor(i, dirs[i], &m)).collect();
        if csm {
            // the csm's optimal speed is capped by the walking speed the ground leaves
            let a = &self.crowd.agents;
            let v_walk: Vec<f64> = (0..n)
                .into_par_iter()
                .map(|i| walking_speed(a.speed[i], a.age[i], a.depth[i], a.flow[i].truncate().length()) * ground[i])
                .collect();
            // each redoes its local scan once per reaction time, at its own phase of it
            let every = ((m.operational.reaction_time / _dt).round() as u64).max(1);
            let rescan: Vec<bool> = (0..n)
                .map(|i| (self.clock.step_count + (a.id[i] as u64).wrapping_mul(2_654_435_761) % every).is_multiple_of(every))
                .collect();
            let out = crate::agents::csm::csm_directions(a, index, &self.crowd.walls, &m, &dirs, &v_walk, &rescan);
            for (i, (d, t)) in out.into_iter().enumerate() {
                dirs[i] = d;
                self.crowd.agents.scan_turn[i] = t;
            }
        }
        for i in 0..n {
            dirs[i] *= ground[i];
            if !csm {
                dirs[i] *= density_factor(self.crowd.agents.density[i], &m);
            }
            let exploring = self.crowd.agents.seek_safety[i] && self.crowd.agents.target[i].is_none();
            let v = self.crowd.agents.vel[i].truncate();
            if !exploring && v.length() > 0.1 {
                self.crowd.agents.heading[i] = v.normalize();
            } else if !exploring && dirs[i] != DVec2::ZERO {
                self.crowd.agents.heading[i] = dirs[i].normalize();
            }
        }
        self.household_pace(&mut dirs);
        dirs
    }

    /// The share of agent `i`'s free speed that the ground leaves it walking
    /// along `dir` (issue 30, [`crate::agents::terrain_speed`]): a flight of
    /// stairs under it, else the terrain's slope along `dir` (Tobler, at least the
    /// stair shares on steep ground, over ±0.25 m)
    /// when the scene has terrain and `slope_speed = "tobler"`, else 1.
    fn ground_factor(&self, i: usize, dir: DVec2, m: &crate::agents::AgentModel) -> f64 {
        let Some(e) = dir.try_normalize() else { return 1.0 };
        let x = self.crowd.agents.pos[i].truncate();
        if let Some(st) = self.crowd.stairs.iter().find(|s| s.contains(x)) {
            return st.factor(e);
        }
        if m.operational.slope_speed != "tobler" || self.solids.terrain.is_none() {
            return 1.0;
        }
        const DS: f64 = 0.25;
        let z = |p: DVec2| self.solids.ground_height(p.x as f32, p.y as f32) as f64;
        crate::agents::terrain_speed::slope_factor((z(x + e * DS) - z(x - e * DS)) / (2.0 * DS))
    }

    /// Households walk together (issue 16): a member walking faster than its
    /// household's slowest walking member is held to that pace (its direction
    /// shortened, as the density slowdown does), and one that is more than
    /// `routing.household_gap` further along its path than the member furthest
    /// behind waits for it. Only the members walking now count: one knocked
    /// over, jammed, still waiting or safe is not waited for.
    fn household_pace(&self, dirs: &mut [DVec2]) {
        let gap = self.crowd.agent_model.routing.household_gap;
        let a = &self.crowd.agents;
        // the way left along the path [m] (straight to the goal without a path)
        let left = |i: usize| -> f64 {
            let x = a.pos[i].truncate();
            let (path, next) = (&a.path[i], a.next[i]);
            if next < path.len() {
                let mut l = (path[next] - x).length();
                for w in path[next..].windows(2) {
                    l += (w[1] - w[0]).length();
                }
                l
            } else {
                a.goal[i].map_or(0.0, |g| (g - x).length())
            }
        };
        let speed = |i: usize, e: DVec2| walking_speed(a.speed[i], a.age[i], a.depth[i], a.flow[i].truncate().length()) * e.length();
        for members in &self.households().members {
            // (member, desired speed [m/s], way left [m]) of those walking
            let walking: Vec<(usize, f64, f64)> = members
                .iter()
                .copied()
                .filter(|&j| a.state[j].is_upright() && a.state[j].is_active() && dirs[j] != DVec2::ZERO)
                .map(|j| (j, speed(j, dirs[j]), left(j)))
                .collect();
            if walking.len() < 2 {
                continue;
            }
            let slowest = walking.iter().map(|w| w.1).fold(f64::INFINITY, f64::min);
            let behind = walking.iter().map(|w| w.2).fold(0.0, f64::max);
            for &(j, s, l) in &walking {
                if s > slowest && s > 0.0 {
                    dirs[j] *= slowest / s;
                }
                if gap > 0.0 && behind - l > gap {
                    dirs[j] = DVec2::ZERO;
                }
            }
        }
    }
}
