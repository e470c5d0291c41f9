//! The people in a window (issue 35; module docs of `sim::water::window`):
//! the town's people it holds are bodies in its water, moved as the town
//! moves them; the water's loads on them go back to the town.

use super::super::super::step::StepContext;
use super::super::super::World;
use super::Window;
use crate::agents::{AgentState, Agents, Event};
use crate::error::Result;
use crate::sim::coupling::Loads;
use crate::sim::Mirror;
use glam::DVec3;

/// What a window's water gave a town person over the last town step: the
/// mean force [N] and its Archimedes part [N], the depth [m] and flow [m/s]
/// sensed at the step's end.
#[derive(Debug, Clone, Copy)]
pub struct BodyLoad {
    /// Mean force of the water on the body [N].
    pub force: DVec3,
    /// Its upward (Archimedes) part [N].
    pub lift: f64,
    /// Depth sensed [m].
    pub depth: f64,
    /// Flow sensed [m/s].
    pub flow: DVec3,
}

impl Window {
    /// Is a body of radius `r` [m] at (x, y) [m] in the window's water: inside
    /// the rectangle by more than a seam's buffer (h + d) and its radius?
    pub fn holds(&self, x: f64, y: f64, r: f64) -> bool {
        let (lo, hi) = self.rect();
        let Some(w) = self.world.as_deref() else { return false };
        let m = (w.water.params.h() + w.water.params.spacing) as f64 + r;
        x > lo.x as f64 + m && x < hi.x as f64 - m && y > lo.y as f64 + m && y < hi.y as f64 - m
    }

    /// The town's people into the window's world before it steps: those it
    /// holds are bodies there at their place and velocity (the others are
    /// out of it); a person who came in or went out gets an event.
    pub(super) fn sync_bodies(&mut self, town: &Agents, time: f64, events: &mut Vec<Event>) {
        let n = town.len();
        self.inside.resize(n, false);
        self.loads.resize(n, None);
        let now: Vec<bool> =
            (0..n).map(|i| town.state[i].is_active() && self.holds(town.pos[i].x, town.pos[i].y, town.radius[i])).collect();
        for i in 0..n {
            if now[i] != self.inside[i] {
                let cause = if now[i] {
                    format!("entered window {}: a body in its 3D water (SPH)", self.index)
                } else {
                    format!("left window {}: back on the shallow water", self.index)
                };
                let p = town.pos[i];
                events.push(Event {
                    time,
                    agent: town.id[i],
                    position: [p.x, p.y, p.z],
                    from: town.state[i],
                    to: town.state[i],
                    cause,
                    depth: town.depth[i],
                    flow_speed: town.flow[i].truncate().length(),
                });
            }
        }
        let entered = (0..n).any(|i| now[i] && !self.inside[i]);
        self.inside = now;
        let Some(w) = self.world.as_deref_mut() else { return };
        if !self.inside.iter().any(|&b| b) && w.crowd.mirror.is_none() {
            return;
        }
        let a = &mut w.crowd.agents;
        if a.len() != n {
            *a = town.clone();
        }
        for i in 0..n {
            a.pos[i] = town.pos[i];
            a.vel[i] = town.vel[i];
            a.radius[i] = town.radius[i];
            a.height[i] = town.height[i];
            a.mass[i] = town.mass[i];
            a.heading[i] = town.heading[i];
            a.state[i] = if self.inside[i] { town.state[i] } else { AgentState::Exited };
        }
        w.crowd.mirror = Some(Mirror { force: vec![DVec3::ZERO; n], lift: vec![0.0; n], time: 0.0 });
        if entered {
            // a body that comes in stands where the window's water is: that water
            // goes, counted (a body put into the water threw it at 7.7 m/s, d = 0.15 m)
            let (h, d) = (w.water.params.h(), w.water.params.spacing);
            w.budget.removed_by_bodies +=
                crate::sim::coupling::remove_water_in_bodies(&w.crowd.agents, &mut w.water.particles, h, d, &w.solids);
        }
    }

    /// The loads of the window's water on those it held, for the town's coupling.
    pub(super) fn collect_loads(&mut self) {
        self.loads.iter_mut().for_each(|l| *l = None);
        let Some(w) = self.world.as_deref() else { return };
        let Some(m) = w.crowd.mirror.as_ref().filter(|m| m.time > 0.0) else { return };
        let a = &w.crowd.agents;
        for (i, l) in self.loads.iter_mut().enumerate() {
            if self.inside[i] && i < a.len() {
                *l = Some(BodyLoad {
                    force: m.force[i] / m.time,
                    lift: m.lift[i] / m.time,
                    depth: a.sensed_depth[i],
                    flow: a.sensed_flow[i],
                });
            }
        }
    }

    /// Put what the window's water gave the people it holds in place of the
    /// flood's loads and sensing (the town's coupling stage).
    pub(in crate::sim) fn apply_loads(&self, agents: &mut Agents, loads: &mut Loads) {
        for (i, l) in self.loads.iter().enumerate() {
            if let (Some(l), true) = (l, i < agents.len() && i < loads.force.len()) {
                loads.force[i] = l.force;
                loads.lift[i] = l.lift;
                agents.sensed_depth[i] = l.depth;
                agents.sensed_flow[i] = l.flow;
            }
        }
    }
}

/// The window's bodies in its world's agents stage: moved as the town moves
/// them (at their velocity over the step, on the ground), the water's loads
/// on them summed for the town (module docs).
pub(in crate::sim) fn move_mirrored(w: &mut World, cx: &mut StepContext) -> Result<()> {
    let dt = cx.dt as f64;
    let Some(m) = w.crowd.mirror.as_mut() else { return Ok(()) };
    if let Some(l) = cx.loads.take() {
        for (i, (f, lift)) in l.force.iter().zip(&l.lift).enumerate().take(m.force.len()) {
            m.force[i] += *f * dt;
            m.lift[i] += lift * dt;
        }
    }
    m.time += dt;
    let (a, solids) = (&mut w.crowd.agents, &w.solids);
    for i in 0..a.len() {
        if a.state[i].is_gone() {
            continue;
        }
        let (x, y) = (a.pos[i].x + a.vel[i].x * dt, a.pos[i].y + a.vel[i].y * dt);
        a.pos[i] = DVec3::new(x, y, solids.ground_height(x as f32, y as f32) as f64);
    }
    Ok(())
}
