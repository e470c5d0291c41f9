//! Path methods: pure functions from a [`Corridor`] and a body radius to a
//! polyline (SPEC §S5.3; the paper's Fig. 2 compares them).
//!
//! Every method first shrinks each portal by the radius at both ends
//! ([`shrunk_portals`]), so a body of that radius clears the walls where the
//! corridor is wide enough.

mod funnel;
mod midpoint;
mod min_rotation;

pub use funnel::funnel;
pub use midpoint::midpoint;
pub use min_rotation::min_rotation;

use super::Corridor;
use glam::DVec2;

/// The corridor's portals (left, right) moved inward by `radius` [m] at both
/// ends; a portal shorter than `2 radius` collapses to its midpoint.
pub fn shrunk_portals(c: &Corridor, radius: f64) -> Vec<(DVec2, DVec2)> {
    c.portals
        .iter()
        .map(|&(l, r)| {
            let d = r - l;
            let len = d.length();
            if len <= 2.0 * radius {
                let m = 0.5 * (l + r);
                (m, m)
            } else {
                let u = d / len;
                (l + u * radius, r - u * radius)
            }
        })
        .collect()
}

/// Which path method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The paper's minimal-rotation method.
    MinRotation,
    /// Through the portal midpoints.
    Midpoint,
    /// The inflection-point method (string pulling).
    Funnel,
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "min_rotation" => Ok(Method::MinRotation),
            "midpoint" => Ok(Method::Midpoint),
            "funnel" => Ok(Method::Funnel),
            _ => Err(format!("unknown path method '{s}': use \"min_rotation\", \"midpoint\" or \"funnel\"")),
        }
    }
}

/// Run `method` on `corridor`.
pub fn smooth(method: Method, corridor: &Corridor, radius: f64) -> Vec<DVec2> {
    match method {
        Method::MinRotation => min_rotation(corridor, radius),
        Method::Midpoint => midpoint(corridor, radius),
        Method::Funnel => funnel(corridor, radius),
    }
}

/// `c` is to the left of the ray `a → b` (> 0), on it (0) or right (< 0), times |ab|·dist.
#[inline]
pub(crate) fn cross(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    (b - a).perp_dot(c - a)
}

/// Drop consecutive duplicate points.
pub(crate) fn dedup(mut pts: Vec<DVec2>) -> Vec<DVec2> {
    pts.dedup_by(|a, b| (*a - *b).length_squared() < 1e-24);
    pts
}
