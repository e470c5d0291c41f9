//! The world built from its configuration (validated first): the solids, the
//! water (particles or the shallow-water grid), its sources, the agents with
//! their navigation meshes and walls.

use super::water::{shallow, WaterModel};
use super::{checkpoint, coupling, estimated_memory, usable_mesh, StageTimers, WaterBudget, World, WorldConfig, PLACE_APART};
use crate::agents::{AgentModel, Agents, Walls};
use crate::error::{FloodcrowdError, Result};
use crate::geom::{Aabb, Polygon2, Prism, Solids};
use crate::grid::CellGrid;
use crate::nav::smoothing::Method;
use crate::nav::{NavMesh, QueryFilter};
use crate::sph::dfsph::{Dfsph, MovingWalls};
use crate::sph::neighbors::Neighbors;
use crate::sph::params::SolverKind;
use crate::sph::particles::Scratch;
use crate::sph::sources::{fill_block, Emitter, Inlet, Placer};
use crate::sph::{Boundary, WaterParticles};
use glam::{DVec2, Vec2};

impl World {
    /// Build the world from a configuration (validating it first).
    pub fn new(config: WorldConfig) -> Result<World> {
        config.validate()?;
        // the thread count is checked on its own (0 = one per core is resolved below)
        let config_hash = checkpoint::config_hash(&format!("{:?}", WorldConfig { threads: 0, ..config.clone() }));
        let params = config.water.clone();
        let d = params.spacing;
        let h = params.h();
        let prisms = config
            .buildings
            .iter()
            .enumerate()
            .map(|(i, b)| {
                let footprint = Polygon2::new(b.polygon.iter().map(|&[x, y]| Vec2::new(x, y)).collect())
                    .map_err(|reason| FloodcrowdError::Geometry { field: format!("buildings[{i}].polygon"), reason })?;
                Ok(Prism { footprint, z_min: b.z_min, z_max: b.z_max })
            })
            .collect::<Result<Vec<_>>>()?;
        let solids = Solids { domain: config.domain.clone(), terrain: config.terrain.clone(), prisms };
        let threads = config.threads;
        let pool = std::sync::Arc::new(
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| FloodcrowdError::invalid("threads", threads, format!("a usable thread count ({e})")))?,
        );
        let threads = pool.current_num_threads();

        // estimate memory before allocating anything large (the shallow-water
        // grid's own estimate is in `water::shallow::build`)
        let swe_mode = config.swe.is_some();
        let (n_fluid_est, bytes) = if swe_mode { (0.0, 0.0) } else { estimated_memory(config.blocks.iter().map(|b| (b.min, b.max)), d) };
        if bytes > config.max_memory_bytes as f64 {
            return Err(FloodcrowdError::TooLarge {
                reason: format!(
                    "about {:.0} water particles at spacing {d} m would need about {:.1} GiB, above the limit of {:.1} GiB; \
                     use a coarser water.spacing",
                    n_fluid_est,
                    bytes / 2f64.powi(30),
                    config.max_memory_bytes as f64 / 2f64.powi(30)
                ),
            });
        }

        let clearance = params.rest_distance();
        let swe = pool.install(|| shallow::build(&config, &solids))?;
        let (boundary, water, emitters, inlets) = pool.install(|| -> Result<_> {
            if swe_mode {
                // the flood is the shallow-water grid: no particles, no boundary samples
                return Ok((Boundary::from_samples(Vec::new(), h, params.rest_density), WaterParticles::default(), Vec::new(), Vec::new()));
            }
            let samples = crate::sph::boundary::sample_solids(&solids, d * params.boundary_spacing_factor);
            let boundary = if params.solver == SolverKind::Dfsph {
                Boundary::from_samples_with::<crate::sph::kernel::CubicSpline>(samples, h, params.rest_density)
            } else {
                Boundary::from_samples(samples, h, params.rest_density)
            };
            let mut water = WaterParticles::default();
            let mut id = 0u32;
            // inlets own their buffers; blocks fill around them, never on existing water
            let mut placer = Placer::new(PLACE_APART * d);
            let mut inlets = Vec::with_capacity(config.inlets.len());
            for (k, c) in config.inlets.iter().enumerate() {
                let mut inlet = Inlet::new(c.clone(), k, d, h, clearance, &solids)?;
                if c.start > 0.0 {
                    inlets.push(inlet);
                    continue;
                }
                inlet.fill(d, |x, v| {
                    placer.insert(x);
                    water.push(x, v, id, params.rest_density);
                    *water.kind.last_mut().unwrap() = 1 + k as u8;
                    id += 1;
                });
                inlets.push(inlet);
            }
            for b in &config.blocks {
                for x in fill_block(b, d, clearance, &solids, &mut placer) {
                    if config.inlets.iter().any(|c| Aabb::new(c.min, c.max).contains(x)) {
                        continue;
                    }
                    water.push(x, b.velocity_at(x), id, params.rest_density);
                    id += 1;
                }
            }
            let emitters = config
                .emitters
                .iter()
                .enumerate()
                .map(|(i, e)| Emitter::new(e.clone(), i, d, clearance, &solids))
                .collect::<Result<Vec<_>>>()?;
            Ok((boundary, water, emitters, inlets))
        })?;
        let outlets = config
            .outlets
            .iter()
            .enumerate()
            .map(|(i, o)| o.validate(i, &solids.domain, h).map(|(a, s)| (o.clone(), a, s)))
            .collect::<Result<Vec<_>>>()?;
        let model = config.agent_model.clone();
        let method: Method = model
            .routing
            .path_method
            .parse()
            .map_err(|e: String| FloodcrowdError::invalid("agent_model.path_method", &model.routing.path_method, e))?;
        let land = model.land_use()?;
        // (the config's stairs are valid: `WorldConfig::validate` checked each)
        let stairs: Vec<_> = config.stairs.iter().filter_map(|c| crate::agents::terrain_speed::Stairs::new(c).ok()).collect();
        let (agents, meshes, agent_mesh, walls) = build_agents(&config, &solids, &model, method, &stairs)?;
        let mut water = water;
        // ids are unique over the run: new water numbers on from the whole fill
        let next_id = water.id.iter().max().map_or(0, |&m| m + 1);
        // the bodies are where the people stand: no water starts inside them (it
        // is held, for a spin-up to put back: the water runs without the people)
        let held = coupling::take_water_in_bodies(&agents, &mut water, h, d, &solids);
        let n0 = water.len() as u64;
        Ok(World {
            solids,
            clock: super::Clock::default(),
            water: super::WaterState {
                model: WaterModel::new(swe, config.swe.as_ref().is_some_and(|s| s.external), &config.windows),
                params,
                particles: water,
                boundary,
                grid: CellGrid::new(h),
                neighbors: Neighbors::default(),
                scratch: Scratch::default(),
                dfsph: Dfsph::default(),
                remove: Vec::new(),
                leave: Vec::new(),
                next_id,
            },
            sources: super::Sources {
                emitters,
                inlets,
                outlets,
                sinks: config.sinks.iter().map(|s| s.aabb()).collect(),
                spinning: false,
                held,
            },
            coupling: super::CouplingState {
                tables: coupling::WallTables::new(h),
                dfsph_tables: coupling::WallTables::cubic(h),
                moving_walls: MovingWalls::default(),
                touches: Vec::new(),
                wall_share: Vec::new(),
                last_projected: 0,
            },
            crowd: super::Crowd {
                agents,
                agent_model: model,
                meshes,
                agent_mesh,
                events: Vec::new(),
                safe_zones: config.safe_zones.clone(),
                stairs,
                households: std::sync::OnceLock::new(),
                walls,
                method,
                land,
                crowd_buf: Vec::new(),
                route: None,
                next_route: 0.0,
                last_overlap: 0.0,
                mirror: None,
            },
            hazard: super::HazardState { field: None, params: config.hazard.clone(), next: 0.0 },
            budget: WaterBudget {
                initial: n0,
                removed_by_sink: vec![0; config.sinks.len()],
                removed_by_outlet: vec![0; config.outlets.len()],
                ..Default::default()
            },
            timers: StageTimers::default(),
            exec: super::Exec { pool, threads, seed: config.seed, config_hash, max_memory_bytes: config.max_memory_bytes },
        })
    }
}

/// The agents, their navigation meshes (the walkable area and one eroded mesh
/// per body radius class), the mesh of each agent, and the walls; every agent
/// planned to its goal.
fn build_agents(
    config: &WorldConfig,
    solids: &Solids,
    model: &AgentModel,
    method: Method,
    stairs: &[crate::agents::terrain_speed::Stairs],
) -> Result<(Agents, Vec<NavMesh>, Vec<u32>, Walls)> {
    let mut agents = Agents::default();
    if config.agents.is_empty() {
        return Ok((agents, Vec::new(), Vec::new(), Walls::default()));
    }
    // the jam stop must be reachable by these bodies (SPEC §S5.5, issue 13)
    let r_mean = config.agents.iter().map(|a| a.radius).sum::<f64>() / config.agents.len() as f64;
    let packing = 1.0 / (2.0 * 3f64.sqrt() * r_mean * r_mean);
    if model.density.density_stop >= packing {
        return Err(FloodcrowdError::invalid(
            "agent_model.density_stop",
            model.density.density_stop,
            format!("a density below {packing:.2} persons/m², the densest packing of bodies of the mean radius {r_mean:.3} m (a jam stop above it can never act)"),
        ));
    }
    let (outer, holes): (Vec<Vec2>, Vec<Vec<Vec2>>) = match &config.navigation {
        Some(n) => (
            n.outer.iter().map(|p| Vec2::new(p[0] as f32, p[1] as f32)).collect(),
            n.holes.iter().map(|h| h.iter().map(|p| Vec2::new(p[0] as f32, p[1] as f32)).collect()).collect(),
        ),
        None => {
            let b = solids.domain.bounds;
            let outer =
                vec![Vec2::new(b.min.x, b.min.y), Vec2::new(b.max.x, b.min.y), Vec2::new(b.max.x, b.max.y), Vec2::new(b.min.x, b.max.y)];
            let holes = solids.prisms.iter().map(|p| p.footprint.vertices.clone()).collect();
            (outer, holes)
        }
    };
    // an explicit [navigation] area is taken as given (its holes inside its outer ring,
    // apart); the default one is the domain's footprint minus the buildings, which may
    // touch each other or the domain's edge (terraced houses, GIS footprints)
    let derived = config.navigation.is_none();
    let build = |r: f64| if derived { NavMesh::from_area(&outer, &holes, r) } else { NavMesh::eroded(&outer, &holes, r) };
    let mesh = build(0.0).map_err(|e| FloodcrowdError::Geometry {
        field: if config.navigation.is_some() { "navigation".into() } else { "buildings (as holes of the walkable area)".into() },
        reason: e.to_string(),
    })?;
    for (i, a) in config.agents.iter().enumerate() {
        let p = DVec2::new(a.position[0], a.position[1]);
        if mesh.locate(p).is_none() {
            return Err(FloodcrowdError::Geometry {
                field: format!("agents[{i}].position"),
                reason: format!("({}, {}) is outside the walkable area", p.x, p.y),
            });
        }
        if let Some(g) = a.goal {
            if mesh.locate(DVec2::new(g[0], g[1])).is_none() {
                return Err(FloodcrowdError::Geometry {
                    field: format!("agents[{i}].goal"),
                    reason: format!("({}, {}) is outside the walkable area", g[0], g[1]),
                });
            }
        }
        for (k, e) in a.exits.iter().enumerate() {
            if mesh.locate(DVec2::new(e[0], e[1])).is_none() {
                return Err(FloodcrowdError::Geometry {
                    field: format!("agents[{i}].exits[{k}]"),
                    reason: format!("({}, {}) is outside the walkable area", e[0], e[1]),
                });
            }
        }
        agents.push(a, solids.ground_height(p.x as f32, p.y as f32) as f64);
    }
    // a periodic crowd (issue 30): distances take the nearest image, and the
    // walkable area's edges along a periodic side are no walls
    let b = solids.domain.bounds;
    let (lo, hi) = ([b.min.x as f64, b.min.y as f64], [b.max.x as f64, b.max.y as f64]);
    for k in 0..2 {
        if solids.domain.periodic[k] {
            agents.period[k] = hi[k] - lo[k];
            agents.period_origin[k] = lo[k];
        }
    }
    let on_periodic_side = |a: DVec2, c: DVec2| {
        (0..2).any(|k| {
            let at = |v: f64| (v - lo[k]).abs() < 1e-6 || (v - hi[k]).abs() < 1e-6;
            solids.domain.periodic[k] && at(a[k]) && at(c[k]) && (a[k] - c[k]).abs() < 1e-6
        })
    };
    let walls = Walls::new(
        mesh.walls.iter().copied().filter(|&(a, c)| !on_periodic_side(a, c)).collect(),
        (2.0 * config.agents.iter().map(|a| a.radius).fold(0.0, f64::max) + model.social.interaction_cutoff).max(1.0),
    );
    // one eroded mesh per body radius class (clearance by construction, issue 15);
    // a class whose every passage is narrower than the body plans on the area itself
    let mut meshes = vec![mesh];
    let mut class_of: Vec<(f64, u32)> = Vec::new();
    let mut agent_mesh = Vec::with_capacity(agents.len());
    for i in 0..agents.len() {
        let r = body_class_radius(agents.radius[i], model.routing.radius_bin);
        if !model.routing.erode || r <= 0.0 {
            agent_mesh.push(0);
            continue;
        }
        let k = match class_of.iter().find(|c| c.0 == r) {
            Some(&(_, k)) => k,
            None => {
                let k = match build(r) {
                    Ok(m) => {
                        meshes.push(m);
                        meshes.len() as u32 - 1
                    }
                    Err(_) => 0,
                };
                class_of.push((r, k));
                k
            }
        };
        agent_mesh.push(k);
    }
    let filters: Vec<QueryFilter> = meshes
        .iter()
        .map(|m| {
            let mut f = QueryFilter::uniform(m.len());
            crate::agents::terrain_speed::add_stairs_cost(stairs, m, &mut f.cost);
            f
        })
        .collect();
    // exits chosen by congestion (issue 30): at the start, nobody queues yet; the nearest by path
    for i in 0..agents.len() {
        if agents.goal[i].is_some() || agents.exits[i].is_empty() {
            continue;
        }
        let k = usable_mesh(&meshes, &agent_mesh, &agents, i);
        let x = agents.pos[i].truncate();
        let length = |e: DVec2| {
            crate::nav::metrics::walking_length(&meshes[k], &filters[k], x, e, agents.radius[i], method).unwrap_or(f64::INFINITY)
        };
        let best = agents.exits[i].iter().copied().map(|e| (length(e), e)).min_by(|p, q| p.0.total_cmp(&q.0)).map(|p| p.1);
        agents.goal[i] = best;
    }
    for i in 0..agents.len() {
        let k = usable_mesh(&meshes, &agent_mesh, &agents, i);
        agents.path_mesh[i] = k as u32;
        if !agents.plan(i, &meshes[k], &filters[k], method) && k != 0 {
            agents.plan(i, &meshes[0], &filters[0], method);
            agents.path_mesh[i] = 0;
        }
    }
    Ok((agents, meshes, agent_mesh, walls))
}

/// The radius of a body's navigation class [m]: `radius` rounded up to a
/// multiple of `bin` (so the class mesh keeps at least the body's own radius
/// from the walls); `bin = 0`: the radius itself.
pub fn body_class_radius(radius: f64, bin: f64) -> f64 {
    if bin <= 0.0 {
        radius
    } else {
        ((radius / bin - 1e-9).ceil() * bin).max(0.0)
    }
}
