//! The inflection-point method (a baseline of the paper's Fig. 2): the taut
//! string through the portal end points, by the funnel algorithm (Lee &
//! Preparata 1984; Mononen's "simple stupid funnel"). Within the corridor it
//! gives the shortest path.

use super::{cross, dedup, shrunk_portals};
use crate::nav::Corridor;
use glam::DVec2;

/// The shortest path inside the corridor's shrunk portals [m].
pub fn funnel(c: &Corridor, radius: f64) -> Vec<DVec2> {
    let mut portals = vec![(c.start, c.start)];
    portals.extend(shrunk_portals(c, radius));
    portals.push((c.end, c.end));
    let mut path = vec![c.start];
    let (mut apex, mut left, mut right) = (c.start, c.start, c.start);
    let (mut left_i, mut right_i) = (0usize, 0usize);
    let mut i = 1;
    while i < portals.len() {
        let (pl, pr) = portals[i];
        // tighten the right side: pr left of (or on) apex→right
        if cross(apex, right, pr) >= 0.0 {
            if apex == right || cross(apex, left, pr) < 0.0 {
                right = pr;
                right_i = i;
            } else {
                // pr crosses the left side: the left point is a corner of the path
                path.push(left);
                apex = left;
                let ai = left_i;
                (left, right, left_i, right_i) = (apex, apex, ai, ai);
                i = ai + 1;
                continue;
            }
        }
        // tighten the left side: pl right of (or on) apex→left
        if cross(apex, left, pl) <= 0.0 {
            if apex == left || cross(apex, right, pl) > 0.0 {
                left = pl;
                left_i = i;
            } else {
                path.push(right);
                apex = right;
                let ai = right_i;
                (left, right, left_i, right_i) = (apex, apex, ai, ai);
                i = ai + 1;
                continue;
            }
        }
        i += 1;
    }
    path.push(c.end);
    dedup(path)
}
