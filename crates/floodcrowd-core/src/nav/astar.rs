//! Least-effort global planning (SPEC §S5.2, eq. 1): A* over the triangles,
//! minimising `∫ (1 + cost) dl` along centre → portal midpoint → centre legs,
//! with the straight-line distance to the goal as the (admissible, consistent)
//! heuristic, since `1 + cost ≥ 1`. [`dijkstra_cost`] is the oracle.

use super::{NavMesh, QueryFilter};
use glam::DVec2;
use std::collections::BinaryHeap;

/// The polygons and portals from start to goal (complete or partial).
#[derive(Debug, Clone, PartialEq)]
pub struct Corridor {
    /// Start point [m].
    pub start: DVec2,
    /// End point [m]: the goal, or the reachable point closest to it when `partial`.
    pub end: DVec2,
    /// Triangles from the start's to the end's.
    pub triangles: Vec<usize>,
    /// Portal `k` (between `triangles[k]` and `triangles[k + 1]`) as (left, right)
    /// seen in the direction of travel [m].
    pub portals: Vec<(DVec2, DVec2)>,
    /// The goal could not be reached; the corridor leads to the closest reachable polygon.
    pub partial: bool,
    /// Path effort of the centre/midpoint graph (eq. 1) [m].
    pub cost: f64,
}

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
/// heap compares integers), ties broken by the lower triangle index.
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

/// Cost of the leg from `t`'s centre across edge `k` to the neighbour `u`'s centre
/// (both half legs precomputed by the mesh).
#[inline]
fn leg(mesh: &NavMesh, f: &QueryFilter, t: usize, k: usize, u: usize) -> f64 {
    mesh.half_leg[t][k] * (1.0 + f.cost[t]) + mesh.half_leg[u][mesh.back[t][k] as usize] * (1.0 + f.cost[u])
}

/// Per-thread search state, reused across queries: entries are valid only when
/// their stamp equals the current query's, so nothing is cleared per query.
#[derive(Default)]
struct Search {
    query: u32,
    seen: Vec<u32>,
    closed: Vec<u32>,
    dist: Vec<f64>,
    prev: Vec<u32>,
    heap: BinaryHeap<Node>,
}

impl Search {
    fn begin(&mut self, n: usize) {
        if self.seen.len() != n || self.query == u32::MAX {
            *self = Search { seen: vec![0; n], closed: vec![0; n], dist: vec![0.0; n], prev: vec![0; n], ..Default::default() };
        }
        self.query += 1;
        self.heap.clear();
    }
    #[inline]
    fn dist(&self, t: usize) -> f64 {
        if self.seen[t] == self.query { self.dist[t] } else { f64::INFINITY }
    }
    #[inline]
    fn set(&mut self, t: usize, d: f64, p: usize) {
        self.seen[t] = self.query;
        self.dist[t] = d;
        self.prev[t] = p as u32;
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

/// A* from `start` to `goal` [m] under `filter`.
pub fn find_corridor(mesh: &NavMesh, start: DVec2, goal: DVec2, filter: &QueryFilter) -> Result<Corridor, PathError> {
    let (s, g) = locate_both(mesh, start, goal)?;
    if !filter.passable[s] {
        return Err(PathError::StartImpassable);
    }
    SEARCH.with_borrow_mut(|sr| {
        sr.begin(mesh.len());
        let h = |t: usize| (mesh.centroids[t] - goal).length();
        let d0 = (start - mesh.centroids[s]).length() * (1.0 + filter.cost[s]);
        sr.set(s, d0, s);
        sr.heap.push(Node::new(d0 + h(s), s));
        let mut reached = false;
        while let Some(node) = sr.heap.pop() {
            let t = node.t();
            if sr.closed[t] == sr.query {
                continue;
            }
            sr.closed[t] = sr.query;
            if t == g && filter.passable[g] {
                reached = true;
                break;
            }
            let dt = sr.dist[t];
            for k in 0..3 {
                let u = mesh.neighbors[t][k];
                if u < 0 {
                    continue;
                }
                let u = u as usize;
                if sr.closed[u] == sr.query || !filter.passable[u] {
                    continue;
                }
                let d = dt + leg(mesh, filter, t, k, u);
                if d < sr.dist(u) {
                    sr.set(u, d, t);
                    sr.heap.push(Node::new(d + h(u), u));
                }
            }
        }
        let (last, end, partial) = if reached {
            (g, goal, false)
        } else {
            // unreachable: every reachable triangle is closed now; take the one closest to
            // the goal (lowest index on ties), found only on this rare path
            let q = sr.query;
            let best = (0..mesh.len())
                .filter(|&t| sr.closed[t] == q)
                .min_by(|&a, &b| h(a).total_cmp(&h(b)).then(a.cmp(&b)))
                .expect("the start triangle is closed");
            (best, mesh.closest_in_triangle(best, goal), true)
        };
        let mut tris = vec![last];
        while *tris.last().unwrap() != s {
            tris.push(sr.prev[*tris.last().unwrap()] as usize);
        }
        tris.reverse();
        let cost = sr.dist[last] + (mesh.centroids[last] - end).length() * (1.0 + filter.cost[last]);
        Ok(finish(mesh, start, end, tris, partial, cost))
    })
}

fn finish(mesh: &NavMesh, start: DVec2, end: DVec2, tris: Vec<usize>, partial: bool, cost: f64) -> Corridor {
    let portals = tris
        .windows(2)
        .map(|w| {
            let k = (0..3).find(|&k| mesh.neighbors[w[0]][k] == w[1] as i32).expect("adjacent");
            let (a, b) = mesh.edge(w[0], k);
            (b, a) // leaving a counter-clockwise triangle across a→b: b is on the left
        })
        .collect();
    Corridor { start, end, triangles: tris, portals, partial, cost }
}

/// Oracle: Dijkstra over the whole triangle graph with the same legs; the cost
/// of the least-effort route to `goal`, or `None` when it is unreachable.
pub fn dijkstra_cost(mesh: &NavMesh, start: DVec2, goal: DVec2, filter: &QueryFilter) -> Result<Option<f64>, PathError> {
    let (s, g) = locate_both(mesh, start, goal)?;
    let n = mesh.len();
    let mut dist = vec![f64::INFINITY; n];
    dist[s] = (start - mesh.centroids[s]).length() * (1.0 + filter.cost[s]);
    let mut done = vec![false; n];
    while let Some(t) = (0..n).filter(|&t| !done[t] && dist[t].is_finite()).min_by(|&a, &b| dist[a].total_cmp(&dist[b])) {
        done[t] = true;
        for k in 0..3 {
            let u = mesh.neighbors[t][k];
            if u >= 0 && filter.passable[u as usize] {
                let d = dist[t] + leg(mesh, filter, t, k, u as usize);
                if d < dist[u as usize] {
                    dist[u as usize] = d;
                }
            }
        }
    }
    Ok((dist[g].is_finite() && filter.passable[g]).then(|| dist[g] + (mesh.centroids[g] - goal).length() * (1.0 + filter.cost[g])))
}
