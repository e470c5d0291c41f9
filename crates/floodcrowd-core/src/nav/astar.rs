//! Least-effort global planning (SPEC §S5.2, eq. 1): A* over the polygons,
//! minimising `∫ (1 + cost) dl` along centre → portal midpoint → centre legs,
//! with the straight-line distance to the goal as the (admissible, consistent)
//! heuristic, since `1 + cost ≥ 1`. [`dijkstra_cost`] is the oracle.
//! [`find_corridor`] weighs it against the least-effort taut path (Polyanya).

use super::polyanya::shortest_corridor;
use super::{Corridor, NavMesh, QueryFilter};
use glam::DVec2;
use std::collections::BinaryHeap;

/// Why no corridor exists at all.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PathError {
    /// The start is not on the walkable area.
    #[error("the start ({0}, {1}) is outside the walkable area")]
    StartOutside(f64, f64),
    /// The goal is not on the walkable area.
    #[error("the goal ({0}, {1}) is outside the walkable area")]
    GoalOutside(f64, f64),
    /// The start lies in an impassable polygon.
    #[error("the start lies in an impassable polygon")]
    StartImpassable,
}

/// A heap entry: `f` as its IEEE bits (monotone for non-negative values, so the
/// heap compares integers), ties broken by the lower polygon index.
#[derive(Copy, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct Node(std::cmp::Reverse<(u64, u32)>);

impl Node {
    #[inline]
    fn new(f: f64, t: usize) -> Self {
        debug_assert!(f >= 0.0);
        Node(std::cmp::Reverse((f.to_bits(), t as u32)))
    }
    #[inline]
    fn t(self) -> usize {
        (self.0).0 .1 as usize
    }
}

/// Cost of the leg from `t`'s centre across its edge `e` to the neighbour `u`'s
/// centre (both half legs precomputed by the mesh).
#[inline]
fn leg(mesh: &NavMesh, f: &QueryFilter, t: usize, e: usize, u: usize) -> f64 {
    mesh.half_leg[e] * (1.0 + f.cost[t]) + mesh.half_leg[mesh.edge_twin[e] as usize] * (1.0 + f.cost[u])
}

/// One polygon's search state; valid only when `seen` equals the current query.
#[derive(Clone, Copy, Default)]
struct Slot {
    seen: u32,
    closed: u32,
    /// The polygon this one was reached from.
    prev: u32,
    /// The edge of `prev` crossed to get here.
    via: u32,
    dist: f64,
}

/// Per-thread search state, reused across queries: entries are valid only when
/// their stamp equals the current query's, so nothing is cleared per query.
#[derive(Default)]
struct Search {
    query: u32,
    slots: Vec<Slot>,
    heap: BinaryHeap<Node>,
}

impl Search {
    fn begin(&mut self, n: usize) {
        if self.slots.len() != n || self.query == u32::MAX {
            *self = Search { slots: vec![Slot::default(); n], ..Default::default() };
        }
        self.query += 1;
        self.heap.clear();
    }
}

thread_local! {
    static SEARCH: std::cell::RefCell<Search> = std::cell::RefCell::new(Search::default());
}

fn locate_both(mesh: &NavMesh, start: DVec2, goal: DVec2) -> Result<(usize, usize), PathError> {
    let s = mesh.locate(start).ok_or(PathError::StartOutside(start.x, start.y))?;
    let g = mesh.locate(goal).ok_or(PathError::GoalOutside(goal.x, goal.y))?;
    Ok((s, g))
}

/// The route from `start` to `goal` [m] under `filter` (issue 15):
///
/// - the corridor of the least-effort path that bends only at wall corners,
///   minimising `∫ (1 + cost) dl` (eq. 1 with eq. 14's costs), by Polyanya
///   ([`shortest_corridor`]); with no costs this is the exact Euclidean
///   shortest path, and the funnel over the corridor is it;
/// - with costs, also the least-effort corridor of the centre → portal
///   midpoint → centre graph (A*, the paper's plane-partition search), which
///   may bend inside an open area to skirt a crowded or wet polygon; the
///   corridor whose funnel path has the lower effort wins (ties: the taut one);
/// - the goal cannot be reached: the corridor to the reachable point closest
///   to it (`partial`), the taut path to that point.
///
/// `Corridor::cost` is the effort of the funnel path over the corridor [m].
/// On an eroded mesh (`mesh.radius > 0`) a start or goal off the mesh by no
/// more than `mesh.snap` is moved to the closest point of the mesh (a body
/// standing closer to a wall than its radius); farther off is an error.
pub fn find_corridor(mesh: &NavMesh, start: DVec2, goal: DVec2, filter: &QueryFilter) -> Result<Corridor, PathError> {
    let (s, start) = mesh.snapped(start).ok_or(PathError::StartOutside(start.x, start.y))?;
    let (g, goal) = mesh.snapped(goal).ok_or(PathError::GoalOutside(goal.x, goal.y))?;
    if !filter.passable[s] {
        return Err(PathError::StartImpassable);
    }
    let uniform = filter.cost.iter().all(|&c| c == 0.0);
    if uniform {
        if let Some(c) = shortest_corridor(mesh, start, s, goal, g, filter) {
            return Ok(c);
        }
    }
    let mut a = least_effort(mesh, start, s, goal, g, filter);
    if a.partial || uniform {
        let last = *a.polygons.last().unwrap();
        return Ok(shortest_corridor(mesh, start, s, a.end, last, filter).map(|e| Corridor { partial: a.partial, ..e }).unwrap_or(a));
    }
    // efforts of the funnel paths (what the corridor's taut path costs: with
    // costs, Polyanya's own path may bend at a corner the funnel straightens)
    let effort = |c: &Corridor| path_effort(filter, c, &crate::nav::smoothing::funnel(c, 0.0));
    a.cost = effort(&a);
    Ok(match shortest_corridor(mesh, start, s, goal, g, filter) {
        Some(mut b) => {
            b.cost = effort(&b);
            if b.cost <= a.cost {
                b
            } else {
                a
            }
        }
        None => a,
    })
}

/// `∫ (1 + cost) dl` along the polyline `pts` [m], which runs through the
/// corridor's polygons in order, crossing each of its portals once.
pub fn path_effort(filter: &QueryFilter, c: &Corridor, pts: &[DVec2]) -> f64 {
    let w = |k: usize| 1.0 + filter.cost[c.polygons[k.min(c.polygons.len() - 1)]];
    let mut k = 0; // the polygon the path is in
    let mut effort = 0.0;
    for seg in pts.windows(2) {
        let (a, b) = (seg[0], seg[1]);
        let (r, len) = (b - a, (b - a).length());
        let mut t0 = 0.0;
        while k < c.portals.len() {
            let (pl, pr) = c.portals[k];
            let sv = pr - pl;
            let den = r.perp_dot(sv);
            if den.abs() < 1e-300 {
                break;
            }
            let t = (pl - a).perp_dot(sv) / den;
            let u = (pl - a).perp_dot(r) / den;
            const E: f64 = 1e-9;
            if !((t0 - E..=1.0 + E).contains(&t) && (-E..=1.0 + E).contains(&u)) {
                break;
            }
            let t = t.clamp(t0, 1.0);
            effort += (t - t0) * len * w(k);
            t0 = t;
            k += 1;
        }
        effort += (1.0 - t0) * len * w(k);
    }
    effort
}

/// The least-effort corridor of the centre → portal midpoint → centre graph
/// (eq. 1, A*) alone; its `cost` is that graph's path effort ([`dijkstra_cost`]
/// is its oracle). [`find_corridor`] is the route agents take.
pub fn least_effort_corridor(mesh: &NavMesh, start: DVec2, goal: DVec2, filter: &QueryFilter) -> Result<Corridor, PathError> {
    let (s, g) = locate_both(mesh, start, goal)?;
    if !filter.passable[s] {
        return Err(PathError::StartImpassable);
    }
    Ok(least_effort(mesh, start, s, goal, g, filter))
}

/// A* over the polygons for the least-effort corridor (eq. 1) from `start` in
/// `s` to `goal` in `g`; partial when the goal cannot be reached.
fn least_effort(mesh: &NavMesh, start: DVec2, s: usize, goal: DVec2, g: usize, filter: &QueryFilter) -> Corridor {
    SEARCH.with_borrow_mut(|sr| {
        sr.begin(mesh.len());
        let q = sr.query;
        let h = |t: usize| (mesh.centroids[t] - goal).length();
        let d0 = (start - mesh.centroids[s]).length() * (1.0 + filter.cost[s]);
        sr.slots[s] = Slot { seen: q, closed: 0, prev: s as u32, via: u32::MAX, dist: d0 };
        sr.heap.push(Node::new(d0 + h(s), s));
        let mut reached = false;
        while let Some(node) = sr.heap.pop() {
            let t = node.t();
            if sr.slots[t].closed == q {
                continue;
            }
            sr.slots[t].closed = q;
            if t == g && filter.passable[g] {
                reached = true;
                break;
            }
            let dt = sr.slots[t].dist;
            for e in mesh.edges(t) {
                let u = mesh.edge_neighbor[e];
                if u < 0 {
                    continue;
                }
                let u = u as usize;
                let su = sr.slots[u];
                if su.seen == q && su.closed == q || !filter.passable[u] {
                    continue;
                }
                let d = dt + leg(mesh, filter, t, e, u);
                if su.seen != q || d < su.dist {
                    sr.slots[u] = Slot { seen: q, closed: 0, prev: t as u32, via: e as u32, dist: d };
                    sr.heap.push(Node::new(d + h(u), u));
                }
            }
        }
        let (last, end, partial) = if reached {
            (g, goal, false)
        } else {
            // unreachable: every reachable polygon is closed now; take the one closest to
            // the goal (lowest index on ties), found only on this rare path
            let best = (0..mesh.len())
                .filter(|&t| sr.slots[t].seen == q && sr.slots[t].closed == q)
                .min_by(|&a, &b| h(a).total_cmp(&h(b)).then(a.cmp(&b)))
                .expect("the start polygon is closed");
            (best, mesh.closest_in_polygon(best, goal), true)
        };
        let mut polys = vec![last];
        let mut vias = Vec::new();
        while *polys.last().unwrap() != s {
            let sl = sr.slots[*polys.last().unwrap()];
            vias.push(sl.via as usize);
            polys.push(sl.prev as usize);
        }
        polys.reverse();
        vias.reverse();
        let cost = sr.slots[last].dist + (mesh.centroids[last] - end).length() * (1.0 + filter.cost[last]);
        finish(mesh, start, end, polys, &vias, partial, cost)
    })
}

fn finish(mesh: &NavMesh, start: DVec2, end: DVec2, polygons: Vec<usize>, vias: &[usize], partial: bool, cost: f64) -> Corridor {
    let portals = vias
        .iter()
        .map(|&e| {
            let (a, b) = mesh.edge(e);
            (b, a) // leaving a counter-clockwise polygon across a→b: b is on the left
        })
        .collect();
    Corridor { start, end, polygons, portals, partial, cost }
}

/// Oracle: Dijkstra over the whole polygon graph with the same legs; the cost
/// of the least-effort route to `goal`, or `None` when it is unreachable.
pub fn dijkstra_cost(mesh: &NavMesh, start: DVec2, goal: DVec2, filter: &QueryFilter) -> Result<Option<f64>, PathError> {
    let (s, g) = locate_both(mesh, start, goal)?;
    let n = mesh.len();
    let mut dist = vec![f64::INFINITY; n];
    dist[s] = (start - mesh.centroids[s]).length() * (1.0 + filter.cost[s]);
    let mut done = vec![false; n];
    while let Some(t) = (0..n).filter(|&t| !done[t] && dist[t].is_finite()).min_by(|&a, &b| dist[a].total_cmp(&dist[b])) {
        done[t] = true;
        for e in mesh.edges(t) {
            let u = mesh.edge_neighbor[e];
            if u >= 0 && filter.passable[u as usize] {
                let d = dist[t] + leg(mesh, filter, t, e, u as usize);
                if d < dist[u as usize] {
                    dist[u as usize] = d;
                }
            }
        }
    }
    Ok((dist[g].is_finite() && filter.passable[g]).then(|| dist[g] + (mesh.centroids[g] - goal).length() * (1.0 + filter.cost[g])))
}
