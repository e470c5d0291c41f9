//! The SPH water's stages (SPEC §S3–§S4, §S11): the weakly compressible
//! and the divergence-free step, each with the bodies two-way coupled
//! (`sim::coupling`). The lists are data ([`WCSPH`], [`DFSPH`]); the runner
//! is `sim/step.rs`.

use crate::error::{BlowUpKind, Result};
use crate::sim::step::{agents, stage, Stage, StepContext};
use crate::sim::{argmax, coupling, World, SPRAY_NEIGHBOURS};
use crate::sph::dfsph::Dfsph;
use crate::sph::time_step::choose_dt;
use crate::sph::{wcsph, TimeStepMode};
use glam::Vec3;
use rayon::prelude::*;

/// The weakly compressible SPH step (SPEC §S3, eq. 4–10) with the bodies (§S4).
pub(in crate::sim) const WCSPH: &[Stage] = &[
    stage("grid", grid),
    stage("neighbours", neighbours),
    stage("contacts", contacts),
    stage("density_pressure", density_pressure),
    stage("forces", forces),
    stage("coupling", exchange),
    stage("hazard", hazard),
    stage("time_step", time_step),
    stage("bed_friction", bed_friction),
    stage("reactions", reactions),
    stage("integrate", integrate_wcsph),
    stage("open_boundaries", open_boundaries),
    stage("solids", solids),
    stage("agents", water_agents),
    stage("projection", projection),
    stage("checks", checks),
    stage("sources", sources),
];

/// The divergence-free SPH step (SPEC §S3, Bender & Koschier 2017 Alg. 1–3) with the bodies (§S4).
pub(in crate::sim) const DFSPH: &[Stage] = &[
    stage("grid", grid),
    stage("neighbours", neighbours),
    stage("contacts", contacts),
    stage("density", density_dfsph),
    stage("divergence_solve", divergence_solve),
    stage("forces", forces),
    stage("coupling", exchange),
    stage("hazard", hazard),
    stage("time_step", time_step),
    stage("bed_friction", bed_friction),
    stage("reactions", reactions),
    stage("density_solve", density_solve),
    stage("integrate", integrate_dfsph),
    stage("open_boundaries", open_boundaries),
    stage("solids", solids),
    stage("agents", water_agents),
    stage("projection", projection),
    stage("checks", checks),
    stage("sources", sources),
];

/// The cell grid (SPEC §S2): sort particles by cell, reorder every array.
fn grid(w: &mut World, _: &mut StepContext) -> Result<()> {
    let perm = w.water.grid.build(&w.water.particles.pos);
    w.water.particles.reorder(perm, &mut w.water.scratch);
    Ok(())
}

/// Neighbour lists (pairs closer than h).
fn neighbours(w: &mut World, _: &mut StepContext) -> Result<()> {
    w.water.neighbors.build(&w.water.grid, &w.water.particles.pos, &w.water.boundary, w.water.params.h());
    Ok(())
}

/// The bodies as columns and the water touching them (buffer water near a body
/// released as free water).
fn contacts(w: &mut World, cx: &mut StepContext) -> Result<()> {
    if w.crowd.agents.is_empty() {
        return Ok(());
    }
    let h = w.water.params.h();
    cx.cols = coupling::columns(&w.crowd.agents, h, &w.solids);
    let water = &mut w.water.particles;
    if !w.sources.inlets.is_empty() {
        // buffer water within 2 h of a body is released as free water: a
        // body and a buffer that cannot yield squeeze the water between
        // them (DFSPH shot it up at 67 m/s in flood_path_planning)
        coupling::release_near_bodies(&cx.cols, &w.water.grid, &water.pos, 2.0 * h, &mut water.kind);
    }
    coupling::touches(&cx.cols, &w.water.grid, &water.pos, &water.kind, h, &mut w.coupling.touches);
    Ok(())
}

/// WCSPH: density (with the bodies' share) and pressure (eq. 4–6).
fn density_pressure(w: &mut World, _: &mut StepContext) -> Result<()> {
    let params = &w.water.params;
    let (h, mass) = (params.h(), params.particle_mass());
    let water = &mut w.water.particles;
    wcsph::density(&w.water.neighbors, &water.pos, &w.water.boundary, mass, h, &mut water.rho);
    if !w.crowd.agents.is_empty() {
        coupling::add_density(&w.coupling.touches, &w.coupling.tables, params.rest_density, &mut water.rho, &mut w.coupling.wall_share);
    }
    wcsph::pressure(params, &water.rho, &mut water.p);
    Ok(())
}

/// DFSPH: the bodies as moving walls, densities and factors α.
fn density_dfsph(w: &mut World, cx: &mut StepContext) -> Result<()> {
    let params = &w.water.params;
    cx.dt_v = if w.clock.last_dt > 0.0 { w.clock.last_dt } else { Dfsph::cfl_dt(params, w.clock.last_max_speed) };
    let water = &mut w.water.particles;
    let walls = if w.crowd.agents.is_empty() {
        None
    } else {
        coupling::moving_walls(&cx.cols, &w.coupling.touches, &w.coupling.dfsph_tables, water.len(), &mut w.coupling.moving_walls);
        Some(&w.coupling.moving_walls)
    };
    w.water.dfsph.prepare(&w.water.neighbors, &water.pos, &w.water.boundary, params, walls, &mut water.rho);
    Ok(())
}

/// DFSPH: the divergence-free solve over the last step.
fn divergence_solve(w: &mut World, cx: &mut StepContext) -> Result<()> {
    let water = &mut w.water.particles;
    w.water.dfsph.divergence_solve(&w.water.neighbors, &w.water.params, &mut water.vel, &mut water.kappa_v, &water.kind, cx.dt_v);
    // the contact terms of the forces come from the solvers here, not from p
    water.p.iter_mut().for_each(|p| *p = 0.0);
    Ok(())
}

/// Forces on the water (eq. 7–10, gravity, boundaries; DFSPH: without pressure).
fn forces(w: &mut World, _: &mut StepContext) -> Result<()> {
    let water = &mut w.water.particles;
    wcsph::forces(&w.water.neighbors, &w.water.params, &water.pos, &water.vel, &water.rho, &water.p, &w.water.boundary, &mut water.acc);
    Ok(())
}

/// The exchange with the bodies: what each senses and the loads (SPEC §S4),
/// their reaction on the water's accelerations.
fn exchange(w: &mut World, cx: &mut StepContext) -> Result<()> {
    if w.crowd.agents.is_empty() {
        return Ok(());
    }
    let params = &w.water.params;
    let (h, d, mass) = (params.h(), params.spacing, params.particle_mass());
    let water = &mut w.water.particles;
    let solids = &w.solids;
    let b = solids.domain.bounds;
    let ground = |x: f32, y: f32| {
        if x < b.min.x || x > b.max.x || y < b.min.y || y > b.max.y {
            return None;
        }
        let g = solids.ground_height(x, y);
        (!solids.is_inside(Vec3::new(x, y, g + 0.5 * h))).then_some(g)
    };
    // the way from a body to a sample point, checked every 0.25 m
    let clear = |a: glam::Vec2, b: glam::Vec2| {
        let n = ((b - a).length() / 0.25).ceil().max(1.0) as usize;
        (1..n).all(|k| {
            let p = a.lerp(b, k as f32 / n as f32);
            !solids.is_inside(Vec3::new(p.x, p.y, solids.ground_height(p.x, p.y) + 0.5 * h))
        })
    };
    let side = coupling::WaterSide {
        pos: &water.pos,
        vel: &water.vel,
        rho: &water.rho,
        p: &water.p,
        mass,
        rho0: params.rest_density,
        ps: params.pressure_force_scale(),
        mu_b: params.boundary_viscosity,
        h,
        spacing: d,
        g: params.gravity.length(),
        neighbors: &w.water.neighbors,
        ground: &ground,
        clear: &clear,
    };
    cx.loads = Some(coupling::exchange(
        &mut w.crowd.agents,
        &cx.cols,
        &w.coupling.touches,
        &w.water.grid,
        &side,
        &w.coupling.tables,
        &w.crowd.agent_model,
        &mut water.acc,
    ));
    Ok(())
}

/// Per-cell flow statistics and hazard fields (SPEC §S7), on their own schedule.
fn hazard(w: &mut World, _: &mut StepContext) -> Result<()> {
    let water = &w.water.particles;
    if w.clock.time < w.hazard.next - 1e-9 || water.pos.is_empty() {
        return Ok(());
    }
    let b = w.solids.domain.bounds;
    let sinks: Vec<glam::Vec2> = w.sources.sinks.iter().map(|s| (0.5 * (s.min + s.max)).truncate()).collect();
    let nb = &w.water.neighbors;
    let keep: Vec<bool> = (0..water.len()).into_par_iter().map(|j| nb.fluid_count(j) >= SPRAY_NEIGHBOURS).collect();
    let solids = &w.solids;
    let bed = |p: glam::Vec2| solids.ground_height(p.x, p.y);
    let mut hz = crate::hazard::HazardField::compute(
        &water.pos,
        &water.vel,
        &keep,
        w.water.params.spacing,
        b.min.truncate(),
        b.max.truncate(),
        &sinks,
        &bed,
        &w.hazard.params,
    );
    // water leaving through an open side face falls off the domain
    use crate::geom::Face;
    let dom = &w.solids.domain;
    hz.clear_open_edges([Face::XMin, Face::XMax, Face::YMin, Face::YMax].map(|f| !dom.is_closed(f)));
    w.publish_hazard(hz);
    Ok(())
}

/// The time step (chosen before integrating, from the current v and a),
/// landing on `max_dt` when given; sets `dt` and `vmax`.
fn time_step(w: &mut World, cx: &mut StepContext) -> Result<()> {
    let params = &w.water.params;
    let dfsph = params.solver == crate::sph::params::SolverKind::Dfsph;
    let water = &w.water.particles;
    let (mut dt, vmax) = choose_dt(params, &water.vel, &water.acc);
    if let TimeStepMode::Adaptive { min_dt, .. } = params.time_step_mode() {
        if dt < min_dt {
            let i = argmax(&water.acc);
            return Err(w.blow_up(
                BlowUpKind::TimeStepCollapse,
                i,
                format!("adaptive dt {dt:.3e} s fell below min_dt {min_dt:.1e} s; |a| = {:.3e} m/s²", water.acc[i].length()),
            ));
        }
        if let Some(m) = cx.max_dt {
            let m = m.max(min_dt);
            // DFSPH corrects a step's density error within that step, so a
            // sliver of a step would turn a small error into a large velocity:
            // what is left before a landing time is split into two halves
            dt = if dfsph && m > dt && m < 2.0 * dt { 0.5 * m } else { dt.min(m) };
        }
    }
    if let Some(i) = water.acc.par_iter().position_first(|a| !a.is_finite()) {
        return Err(w.blow_up(BlowUpKind::NonFinite, i, "non-finite acceleration".into()));
    }
    cx.dt = dt;
    cx.vmax = Some(vmax);
    Ok(())
}

/// Manning's bed friction over this step (`sph::friction`; none when `bed_manning` is 0).
fn bed_friction(w: &mut World, cx: &mut StepContext) -> Result<()> {
    let params = &w.water.params;
    if params.bed_manning <= 0.0 {
        return Ok(());
    }
    let solids = &w.solids;
    let b = solids.domain.bounds;
    let water = &mut w.water.particles;
    crate::sph::friction::add_bed_friction(
        &water.pos,
        &water.vel,
        &water.kind,
        (b.min.truncate(), b.max.truncate()),
        &|x, y| solids.ground_height(x, y),
        (params.bed_manning, params.gravity.length()),
        (params.h(), params.spacing),
        cx.dt,
        &mut water.acc,
    );
    Ok(())
}

/// The bodies' reactions handed back to the water's velocities over dt.
fn reactions(w: &mut World, cx: &mut StepContext) -> Result<()> {
    if let Some(l) = cx.loads.as_mut() {
        let mass = w.water.params.particle_mass();
        coupling::hand_back_reactions(&w.crowd.agents, &w.crowd.agent_model, cx.dt, mass, &mut w.water.particles.vel, l);
    }
    Ok(())
}

/// WCSPH: integrate (symplectic Euler).
fn integrate_wcsph(w: &mut World, cx: &mut StepContext) -> Result<()> {
    let water = &mut w.water.particles;
    wcsph::integrate(&mut water.pos, &mut water.vel, &water.acc, cx.dt);
    Ok(())
}

/// DFSPH: predict `v += a dt`, solve for constant density, settle the bodies'
/// contacts, the pressures for the output.
fn density_solve(w: &mut World, cx: &mut StepContext) -> Result<()> {
    let (params, dt) = (&w.water.params, cx.dt);
    let mass = params.particle_mass();
    let water = &mut w.water.particles;
    water.vel.par_iter_mut().zip(water.acc.par_iter()).for_each(|(v, a)| *v += *a * dt);
    w.water.dfsph.density_solve(&w.water.neighbors, params, &mut water.vel, &mut water.kappa, &water.kind, dt);
    if let Some(l) = cx.loads.as_mut() {
        coupling::settle_dfsph_contacts(
            &w.crowd.agents,
            &w.coupling.touches,
            &w.coupling.dfsph_tables,
            &w.coupling.moving_walls.wall,
            &w.crowd.agent_model,
            &water.kappa,
            &water.kappa_v,
            cx.dt_v,
            dt,
            mass,
            &mut water.vel,
            l,
        );
    }
    Dfsph::pressures(params, &water.rho, &water.kappa, &water.kappa_v, cx.dt_v, dt, &mut water.p);
    Ok(())
}

/// DFSPH: move, `x += v dt`.
fn integrate_dfsph(w: &mut World, cx: &mut StepContext) -> Result<()> {
    let (water, dt) = (&mut w.water.particles, cx.dt);
    water.pos.par_iter_mut().zip(water.vel.par_iter()).for_each(|(x, v)| *x += *v * dt);
    Ok(())
}

/// The inlet buffers and outlets prescribed.
fn open_boundaries(w: &mut World, cx: &mut StepContext) -> Result<()> {
    w.prescribe_open_boundaries(cx.dt);
    Ok(())
}

/// No particle ends a step inside a solid; the deepest correction for the checks.
fn solids(w: &mut World, cx: &mut StepContext) -> Result<()> {
    let d = w.water.params.spacing;
    let water = &mut w.water.particles;
    cx.deepest = wcsph::resolve_solids(&w.solids, &mut water.pos, &mut water.vel, 1e-3 * d);
    Ok(())
}

/// Among SPH water: the agents' step, keeping the water each body touched for
/// the projection; none when there are no agents.
fn water_agents(w: &mut World, cx: &mut StepContext) -> Result<()> {
    if w.crowd.agents.is_empty() {
        return Ok(());
    }
    if let Some(l) = cx.loads.as_mut() {
        cx.body_water = std::mem::take(&mut l.water);
    }
    if w.crowd.mirror.is_some() {
        return super::window::move_mirrored(w, cx);
    }
    agents(w, cx)
}

/// No water inside a body after the people moved.
fn projection(w: &mut World, cx: &mut StepContext) -> Result<()> {
    if w.crowd.agents.is_empty() {
        return Ok(());
    }
    let (h, mass) = (w.water.params.h(), w.water.params.particle_mass());
    let water = &mut w.water.particles;
    w.coupling.last_projected = coupling::project_out(
        &mut w.crowd.agents,
        &w.crowd.agent_model,
        &w.water.grid,
        &mut water.pos,
        &mut water.vel,
        &water.kind,
        &cx.body_water,
        mass,
        h,
        &w.solids,
    );
    Ok(())
}

/// Blow-up checks (non-finite state, runaway speed, a fixed step that crosses
/// h, a particle deep inside a solid).
fn checks(w: &mut World, cx: &mut StepContext) -> Result<()> {
    let params = &w.water.params;
    let h = params.h();
    let water = &w.water.particles;
    if let Some(i) = water.pos.par_iter().zip(water.vel.par_iter()).position_first(|(x, v)| !x.is_finite() || !v.is_finite()) {
        return Err(w.blow_up(BlowUpKind::NonFinite, i, "non-finite position or velocity".into()));
    }
    let limit = params.speed_limit();
    if let Some(i) = water.vel.par_iter().position_first(|v| v.length_squared() > limit * limit) {
        let s = water.vel[i].length();
        return Err(w.blow_up(BlowUpKind::RunawaySpeed, i, format!("speed {s:.2} m/s exceeds the limit {limit:.2} m/s")));
    }
    let vmax = cx.vmax.unwrap_or(0.0);
    if let TimeStepMode::Fixed { dt } = params.time_step_mode() {
        if vmax * dt > h {
            let i = argmax(&water.vel);
            return Err(w.blow_up(
                BlowUpKind::CflViolation,
                i,
                format!("speed {vmax:.2} m/s × dt {dt:.2e} s = {:.4} m > h = {h:.4} m", vmax * dt),
            ));
        }
    }
    if let Some((i, depth)) = cx.deepest {
        if depth > h {
            return Err(w.blow_up(BlowUpKind::InsideSolid, i, format!("it was {depth:.4} m inside a solid (h = {h:.4} m)")));
        }
    }
    Ok(())
}

/// Sinks, outlets and open faces remove and count; inlets and emitters add.
fn sources(w: &mut World, cx: &mut StepContext) -> Result<()> {
    w.exchange_sources(cx.dt);
    Ok(())
}
