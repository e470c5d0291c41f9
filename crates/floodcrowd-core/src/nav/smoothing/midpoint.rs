//! The midpoint method (a baseline of the paper's Fig. 2): start, the midpoint
//! of every (shrunk) portal, goal.

use super::{dedup, shrunk_portals};
use crate::nav::Corridor;
use glam::DVec2;

/// Path through the portal midpoints [m].
pub fn midpoint(c: &Corridor, radius: f64) -> Vec<DVec2> {
    let mut pts = vec![c.start];
    pts.extend(shrunk_portals(c, radius).iter().map(|&(l, r)| 0.5 * (l + r)));
    pts.push(c.end);
    dedup(pts)
}
