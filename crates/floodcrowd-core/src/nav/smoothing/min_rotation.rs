//! The minimal-rotation path: the paper's own method (§P3.4, Fig. 2), exactly
//! as SPEC §S5.3 writes it. From the current point, look straight at the goal:
//! if the line reaches it inside the corridor, go there; if it crosses some
//! portals first, go to where it leaves through the last of them; if it crosses
//! none, go to the end point of the next portal that turns the least away from
//! the goal direction.

use super::{dedup, shrunk_portals};
use crate::nav::Corridor;
use glam::DVec2;

/// Intersection parameter of segment `p → q` with segment `a – b` (both inclusive,
/// with a small tolerance), as the point on `a – b`.
fn crossing(p: DVec2, q: DVec2, a: DVec2, b: DVec2) -> Option<DVec2> {
    let r = q - p;
    let s = b - a;
    let den = r.perp_dot(s);
    const EPS: f64 = 1e-9;
    if den.abs() < 1e-15 {
        // parallel: a degenerate (collapsed) portal lying on the line counts as crossed
        if s.length_squared() < 1e-24 && (a - p).perp_dot(r).abs() < EPS * r.length().max(1.0) {
            let t = (a - p).dot(r) / r.length_squared().max(1e-300);
            return (-EPS..=1.0 + EPS).contains(&t).then_some(a);
        }
        return None;
    }
    let t = (a - p).perp_dot(s) / den; // along p → q
    let u = (a - p).perp_dot(r) / den; // along a → b
    let ok = (-EPS..=1.0 + EPS).contains(&t) && (-EPS..=1.0 + EPS).contains(&u);
    ok.then(|| a + s * u.clamp(0.0, 1.0))
}

/// The paper's minimal-rotation path [m] (SPEC §S5.3 pseudo-code).
pub fn min_rotation(c: &Corridor, radius: f64) -> Vec<DVec2> {
    let e = shrunk_portals(c, radius);
    let n = e.len();
    let goal = c.end;
    let mut trace = vec![c.start];
    let mut cur = c.start;
    let mut k = 0; // first portal not yet passed (0-based: e[0] is SPEC's e_1)
    loop {
        if k >= n {
            trace.push(goal);
            break;
        }
        // portals crossed in order by the line cur → goal
        let mut m = k;
        let mut last_q = None;
        while m < n {
            match crossing(cur, goal, e[m].0, e[m].1) {
                Some(q) => {
                    last_q = Some(q);
                    m += 1;
                }
                None => break,
            }
        }
        if m == n {
            // E is visible
            trace.push(goal);
            break;
        }
        if let Some(q) = last_q {
            // crossed e_k..e_{m-1}: stop where the line leaves through the last one
            trace.push(q);
            cur = q;
            k = m;
        } else {
            // no portal crossed: the end point of e_k closest in angle to cur → goal
            let (a, b) = e[k];
            let dir = goal - cur;
            let ang = |p: DVec2| {
                let v = p - cur;
                if v.length_squared() < 1e-24 {
                    0.0
                } else {
                    dir.angle_to(v).abs()
                }
            };
            let c2 = if ang(a) <= ang(b) { a } else { b };
            trace.push(c2);
            cur = c2;
            k += 1;
        }
    }
    dedup(trace)
}
