//! Tactical layer (SPEC §S5.2): the route. One [`RouteFilter`] per hazard
//! interval (eq. 14 costs from the crowd and the water, polygons closed per
//! agent by its own Xia onset); writes `path`, `next`, `replans` through
//! `Agents::plan` (the replanning triggers are in `World::agent_step`).

use crate::agents::Agents;
use crate::nav::{NavMesh, QueryFilter};
use crate::sim::World;
use glam::DVec2;

impl World {
    /// The mesh agent `i` plans on now (an index into `meshes`) and its filter
    /// for agent `i` in this hazard interval.
    pub(in crate::sim) fn agent_route(&self, i: usize) -> (usize, QueryFilter) {
        let k = crate::sim::usable_mesh(&self.meshes, &self.agent_mesh, &self.agents, i);
        let routes = self.route.as_ref().expect("the route filters are made at the start of the agent step");
        let mesh = &self.meshes[k];
        (k, routes[k].for_agent(&self.agents, i, mesh.start_polygon(self.agents.pos[i].truncate())))
    }

    /// Plan agent `i`'s path to its goal on its mesh (tactical layer); when its
    /// class mesh has no way there, on the walkable area itself.
    pub(in crate::sim) fn replan(&mut self, i: usize) {
        let (k, fi) = self.agent_route(i);
        self.agents.path_mesh[i] = k as u32;
        if !self.agents.plan(i, &self.meshes[k], &fi, self.method) && k != 0 {
            let routes = self.route.as_ref().expect("the route filters are made at the start of the agent step");
            let fi = routes[0].for_agent(&self.agents, i, self.meshes[0].start_polygon(self.agents.pos[i].truncate()));
            self.agents.plan(i, &self.meshes[0], &fi, self.method);
            self.agents.path_mesh[i] = 0;
        }
    }

    /// The query filter for routing (SPEC §S5.2): eq. 14 costs from the agents
    /// and the water now (`route_alpha` per person/m², `route_beta` per m/s of
    /// wet-weighted water speed), and the water each polygon holds for closing
    /// it per agent ([`RouteFilter::for_agent`]).
    pub(in crate::sim) fn route_filter(&self, mesh: &NavMesh) -> RouteFilter {
        let m = &self.agent_model;
        if !m.routing.hazard_routing {
            return RouteFilter {
                base: QueryFilter::uniform(mesh.len()),
                water: Vec::new(),
                wet_depth: m.body.wet_depth,
                closed: BodyCache::default(),
            };
        }
        let base = if m.routing.route_alpha > 0.0 || m.routing.route_beta > 0.0 {
            let people: Vec<DVec2> =
                (0..self.agents.len()).filter(|&i| self.agents.state[i].is_active()).map(|i| self.agents.pos[i].truncate()).collect();
            match &self.swe {
                // the flood's wet cells as the water samples, each wetting one cell
                Some(w) => {
                    let wet: Vec<usize> = (0..w.h.len()).filter(|&k| !w.blocked[k] && w.h[k] >= m.body.wet_depth).collect();
                    let pos: Vec<glam::Vec3> = wet
                        .iter()
                        .map(|&k| {
                            let c = w.centre(k);
                            glam::Vec3::new(c[0] as f32, c[1] as f32, 0.0)
                        })
                        .collect();
                    let vel: Vec<glam::Vec3> =
                        wet.iter().map(|&k| glam::Vec3::new((w.hu[k] / w.h[k]) as f32, (w.hv[k] / w.h[k]) as f32, 0.0)).collect();
                    QueryFilter::from_crowd_and_water(mesh, &people, &pos, &vel, m.routing.route_alpha, m.routing.route_beta, w.cell)
                }
                None => QueryFilter::from_crowd_and_water(
                    mesh,
                    &people,
                    &self.water.pos,
                    &self.water.vel,
                    m.routing.route_alpha,
                    m.routing.route_beta,
                    self.params.spacing as f64,
                ),
            }
        } else {
            QueryFilter::uniform(mesh.len())
        };
        // the water over each polygon's whole area: the hazard cells whose centres
        // lie in it, and the cell of its centroid (a polygon smaller than a cell)
        let water = match &self.hazard {
            None => Vec::new(),
            Some(hz) => (0..mesh.len())
                .map(|p| {
                    let (lo, hi) = mesh
                        .edges(p)
                        .map(|e| mesh.edge(e).0)
                        .fold((DVec2::splat(f64::MAX), DVec2::splat(f64::MIN)), |(a, b), v| (a.min(v), b.max(v)));
                    let mut cells: Vec<usize> = Vec::new();
                    let c = mesh.centroids[p];
                    cells.extend(hz.cell_of(glam::Vec2::new(c.x as f32, c.y as f32)));
                    let cs = hz.cell as f64;
                    let (o, nx, ny) = (hz.origin.as_dvec2(), hz.nx as i64, hz.ny as i64);
                    let (i0, i1) = ((((lo.x - o.x) / cs).floor() as i64).max(0), (((hi.x - o.x) / cs).ceil() as i64).min(nx - 1));
                    let (j0, j1) = ((((lo.y - o.y) / cs).floor() as i64).max(0), (((hi.y - o.y) / cs).ceil() as i64).min(ny - 1));
                    for j in j0..=j1 {
                        for i in i0..=i1 {
                            let k = (j * nx + i) as usize;
                            if mesh.polygon_contains(p, hz.center(k).as_dvec2(), 1e-9) {
                                cells.push(k);
                            }
                        }
                    }
                    cells.sort_unstable();
                    cells.dedup();
                    let water: Vec<(f64, f64)> = cells
                        .into_iter()
                        .filter(|&k| hz.depth[k] as f64 >= m.body.wet_depth)
                        .map(|k| (hz.depth[k] as f64, hz.velocity[k].truncate().length() as f64))
                        .collect();
                    pareto_front(water)
                })
                .collect(),
        };
        RouteFilter { base, water, wet_depth: m.body.wet_depth, closed: BodyCache::default() }
    }
}

/// The cells of a polygon that decide whether it is closed to a body: those
/// no other cell is both deeper and faster than (descending depth). Xia
/// 2014's onset velocities do not rise with depth: with `r = d/H` (d ≤ H),
/// `∂ ln U_s/∂d = β_s/d + ½ ∂ ln s/∂d ≤ (β_s − ½)/d < 0`, since
/// `s = m/(ρHd) − (a₁r + b₁)V/H²` falls at least as fast as `1/d`; likewise
/// `∂ ln U_t/∂d ≤ (β_t − 1)/d < 0`; above the head both stay constant. So a
/// deeper, faster cell is beyond the onset whenever a shallower, slower one
/// is, and the front alone gives the same verdict for every body, at the
/// cost of a few Xia evaluations per polygon instead of one per wet cell.
fn pareto_front(mut cells: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    cells.sort_by(|a, b| b.0.total_cmp(&a.0).then(b.1.total_cmp(&a.1)));
    let mut out: Vec<(f64, f64)> = Vec::new();
    for c in cells {
        if out.last().is_none_or(|l| c.1 > l.1) {
            out.push(c);
        }
    }
    out
}

/// The routing filter of one hazard interval: the shared eq. 14 costs, and per
/// polygon the water (depth [m], depth-averaged speed [m/s]) of the hazard
/// cells over its whole area. Built once per `hazard.interval` (at the agent
/// step after each refresh of the hazard fields) and used by every plan of
/// the interval.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub(crate) struct RouteFilter {
    pub(crate) base: QueryFilter,
    pub(crate) water: Vec<Vec<(f64, f64)>>,
    pub(crate) wet_depth: f64,
    /// The polygons closed for each body (height, mass bits) met so far in
    /// this interval: the Xia onsets are the same for every body of a size.
    #[serde(skip)]
    pub(crate) closed: BodyCache,
}

/// A cache that starts empty when cloned (each filter fills its own).
#[derive(Debug, Default)]
pub(crate) struct BodyCache(std::sync::Mutex<ClosedByBody>);

/// Per body (height, mass bits), the polygons its Xia onsets close.
type ClosedByBody = std::collections::HashMap<(u64, u64), std::sync::Arc<Vec<bool>>>;

impl Clone for BodyCache {
    fn clone(&self) -> Self {
        BodyCache::default()
    }
}

impl RouteFilter {
    /// The filter for agent `i`: a polygon is closed when any of its water is
    /// beyond this body's Xia 2014 onset (the lower of its sliding and toppling
    /// velocities at that depth; water shallower than `wet_depth` never closes
    /// one), so a child is routed round water an adult may cross. The polygon
    /// the agent stands in (`here`) stays open: it may always leave it.
    pub(crate) fn for_agent(&self, agents: &Agents, i: usize, here: Option<usize>) -> QueryFilter {
        let mut f = self.base.clone();
        if self.water.is_empty() {
            return f;
        }
        let (hgt, mass) = (agents.height[i], agents.mass[i]);
        let key = (hgt.to_bits(), mass.to_bits());
        let cached = self.closed.0.lock().expect("route cache").get(&key).cloned();
        let closed = cached.unwrap_or_else(|| {
            let xia = crate::agents::stability::xia2014::XiaCoefficients::default();
            let c: Vec<bool> = self
                .water
                .iter()
                .map(|cells| {
                    // (the wet cells' Pareto front: `pareto_front`)
                    cells.iter().any(|&(d, u)| {
                        d >= self.wet_depth && {
                            let inc = xia.incipient(hgt, mass, d);
                            u >= inc.sliding.min(inc.toppling)
                        }
                    })
                })
                .collect();
            let c = std::sync::Arc::new(c);
            self.closed.0.lock().expect("route cache").insert(key, c.clone());
            c
        });
        for (p, &shut) in closed.iter().enumerate() {
            if shut {
                f.passable[p] = false;
            }
        }
        if let Some(p) = here {
            f.passable[p] = true;
        }
        f
    }
}

#[cfg(test)]
mod tests {
    use super::pareto_front;
    use crate::agents::stability::xia2014::XiaCoefficients;
    use rand::{RngExt, SeedableRng};

    /// The front gives every body the verdict of all the cells (the Xia onsets
    /// do not rise with depth), over random polygons and bodies from a child
    /// to a heavy adult, and it is small.
    #[test]
    fn the_pareto_front_closes_a_polygon_for_exactly_the_bodies_all_its_cells_do() {
        let xia = XiaCoefficients::default();
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(16);
        let closes = |cells: &[(f64, f64)], h: f64, m: f64| {
            cells.iter().any(|&(d, u)| {
                let inc = xia.incipient(h, m, d);
                u >= inc.sliding.min(inc.toppling)
            })
        };
        let (mut agree, mut closed, mut front_len) = (0, 0, 0usize);
        for _ in 0..2000 {
            let n = rng.random_range(1..30);
            let cells: Vec<(f64, f64)> = (0..n).map(|_| (rng.random_range(0.05..0.8), rng.random_range(0.0..0.8))).collect();
            let front = pareto_front(cells.clone());
            front_len = front_len.max(front.len());
            for _ in 0..10 {
                let (h, m) = (rng.random_range(1.0..2.0), rng.random_range(15.0..110.0));
                let all = closes(&cells, h, m);
                assert_eq!(closes(&front, h, m), all, "body {h} m {m} kg, cells {cells:?}, front {front:?}");
                agree += 1;
                closed += usize::from(all);
            }
        }
        // both verdicts occur, and the front is a handful of cells
        assert!(closed > 2000 && closed < agree - 2000, "{closed} of {agree}");
        assert!(front_len <= 12, "{front_len}");
    }
}
