//! Least-effort global planning (SPEC §S5.2, eq. 1): A* over the triangles,
//! minimising `∫ (1 + cost) dl` along centre → portal midpoint → centre legs,
//! with the straight-line distance to the goal as the (admissible, consistent)
//! heuristic, since `1 + cost ≥ 1`. [`dijkstra_cost`] is the oracle.

use super::{NavMesh, QueryFilter};
use glam::DVec2;
use std::cmp::Ordering;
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

#[derive(Copy, Clone, PartialEq)]
struct Node {
    f: f64,
    t: usize,
}
impl Eq for Node {}
impl Ord for Node {
    fn cmp(&self, o: &Self) -> Ordering {
        // min-heap on f, ties by lower triangle index: deterministic
        o.f.total_cmp(&self.f).then_with(|| o.t.cmp(&self.t))
    }
}
impl PartialOrd for Node {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

fn mid(mesh: &NavMesh, t: usize, k: usize) -> DVec2 {
    let (a, b) = mesh.edge(t, k);
    0.5 * (a + b)
}

/// Cost of the leg from `t`'s centre across edge `k` to the neighbour's centre.
fn leg(mesh: &NavMesh, f: &QueryFilter, t: usize, k: usize, u: usize) -> f64 {
    let m = mid(mesh, t, k);
    (mesh.centroids[t] - m).length() * (1.0 + f.cost[t]) + (m - mesh.centroids[u]).length() * (1.0 + f.cost[u])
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
    let n = mesh.len();
    let mut dist = vec![f64::INFINITY; n];
    let mut prev = vec![usize::MAX; n];
    let mut closed = vec![false; n];
    let h = |t: usize| (mesh.centroids[t] - goal).length();
    dist[s] = (start - mesh.centroids[s]).length() * (1.0 + filter.cost[s]);
    let mut heap = BinaryHeap::new();
    heap.push(Node { f: dist[s] + h(s), t: s });
    let mut best = (h(s), s); // closest reached triangle to the goal, for partial paths
    let mut reached = false;
    while let Some(Node { t, .. }) = heap.pop() {
        if closed[t] {
            continue;
        }
        closed[t] = true;
        if t == g && filter.passable[g] {
            reached = true;
            break;
        }
        let ht = h(t);
        if ht < best.0 || (ht == best.0 && t < best.1) {
            best = (ht, t);
        }
        for k in 0..3 {
            let u = mesh.neighbors[t][k];
            if u < 0 {
                continue;
            }
            let u = u as usize;
            if closed[u] || !filter.passable[u] {
                continue;
            }
            let d = dist[t] + leg(mesh, filter, t, k, u);
            if d < dist[u] {
                dist[u] = d;
                prev[u] = t;
                heap.push(Node { f: d + h(u), t: u });
            }
        }
    }
    let (last, end, partial) = if reached { (g, goal, false) } else { (best.1, mesh.closest_in_triangle(best.1, goal), true) };
    let mut tris = vec![last];
    while *tris.last().unwrap() != s {
        tris.push(prev[*tris.last().unwrap()]);
    }
    tris.reverse();
    let portals = tris
        .windows(2)
        .map(|w| {
            let k = (0..3).find(|&k| mesh.neighbors[w[0]][k] == w[1] as i32).expect("adjacent");
            let (a, b) = mesh.edge(w[0], k);
            (b, a) // leaving a counter-clockwise triangle across a→b: b is on the left
        })
        .collect();
    let cost = dist[last] + (mesh.centroids[last] - end).length() * (1.0 + filter.cost[last]);
    Ok(Corridor { start, end, triangles: tris, portals, partial, cost })
}

/// Oracle: Dijkstra over the whole triangle graph with the same legs; the cost
/// of the least-effort route to `goal`, or `None` when it is unreachable.
pub fn dijkstra_cost(mesh: &NavMesh, start: DVec2, goal: DVec2, filter: &QueryFilter) -> Result<Option<f64>, PathError> {
    let (s, g) = locate_both(mesh, start, goal)?;
    let n = mesh.len();
    let mut dist = vec![f64::INFINITY; n];
    dist[s] = (start - mesh.centroids[s]).length() * (1.0 + filter.cost[s]);
    let mut done = vec![false; n];
    loop {
        let Some(t) = (0..n).filter(|&t| !done[t] && dist[t].is_finite()).min_by(|&a, &b| dist[a].total_cmp(&dist[b])) else { break };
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
