//! One metrics function for any path (SPEC §S5.3): length, total rotation
//! `Σ|Δθ|`, turns (> 1°), largest single turn, smallest clearance to the walls.

use super::NavMesh;
use glam::DVec2;

/// Figures of one path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathMetrics {
    /// Length [m].
    pub length: f64,
    /// Sum of absolute heading changes [rad].
    pub total_rotation: f64,
    /// Heading changes above 1°.
    pub turns: usize,
    /// Largest heading change [rad].
    pub max_turn: f64,
    /// Smallest distance from the path to a wall [m].
    pub min_clearance: f64,
}

/// Length of the polyline `points` [m].
pub fn polyline_length(points: &[DVec2]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).length()).sum()
}

/// The length [m] of the path a body of `radius` [m] walks from `from` to
/// `to` on `mesh` under `filter`, smoothed by `method` (the path
/// `Agents::plan` makes), or `None` when no complete corridor leads there.
pub fn walking_length(
    mesh: &NavMesh,
    filter: &super::QueryFilter,
    from: DVec2,
    to: DVec2,
    radius: f64,
    method: super::smoothing::Method,
) -> Option<f64> {
    super::find_corridor(mesh, from, to, filter).ok().filter(|c| !c.partial).map(|c| polyline_length(&mesh.path(method, &c, radius)))
}

/// Measure `points` on `mesh`.
pub fn measure(mesh: &NavMesh, points: &[DVec2]) -> PathMetrics {
    let segs: Vec<(DVec2, DVec2)> = points.windows(2).map(|w| (w[0], w[1])).filter(|(a, b)| (*b - *a).length_squared() > 1e-24).collect();
    let length = segs.iter().map(|(a, b)| (*b - *a).length()).sum();
    let mut total_rotation = 0.0;
    let mut turns = 0;
    let mut max_turn: f64 = 0.0;
    for w in segs.windows(2) {
        let th = (w[0].1 - w[0].0).angle_to(w[1].1 - w[1].0).abs();
        total_rotation += th;
        max_turn = max_turn.max(th);
        if th > 1f64.to_radians() {
            turns += 1;
        }
    }
    let min_clearance = segs.iter().map(|&(a, b)| mesh.clearance(a, b)).fold(f64::INFINITY, f64::min);
    PathMetrics { length, total_rotation, turns, max_turn, min_clearance }
}
