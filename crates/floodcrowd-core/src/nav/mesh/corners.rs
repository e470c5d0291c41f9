//! Paths round the mitred corners of an eroded mesh (issue 34 item 6).
//!
//! The erosion mitres the walls' convex corners ([`super::NavMesh::eroded`]):
//! the mesh keeps about as few polygons as the unbroken one, so the search is
//! as fast there, but a path turning at a mitre vertex turns sharply exactly a
//! radius off both walls, and a walker relaxing its velocity into that turn
//! overshoots into the corner (measured: RiMEA test 10's people caught on the
//! jambs of 0.9 m doors). So each turn of a path at a mitre vertex is rounded
//! after the smoothing: the turn becomes the arc of radius `r` about the wall's
//! corner between the tangents to the path's neighbouring points (or the
//! common tangents to the neighbouring corners' arcs), walked as the polygon
//! circumscribing the arc in steps of at most [`ARC_STEP`] (its vertices at
//! `r / cos(δ/2)`, its edges tangent to the circle): the path the round
//! erosion of issue 15 gave, on a mesh with a quarter of its polygons. Every
//! leg lies on a tangent to a corner's circle or on the circumscribing
//! polygon, so it keeps `r` from the corners it rounds; the region between the
//! arc and the mitre vertex is past the end of both walls there, so it keeps
//! `r` from them too. Other walls are not seen by the construction:
//! [`Mitres::round_within`] keeps the rounding within `join` of each turn and
//! has the caller check every piece it made (`NavMesh::path` checks them
//! against the area's walls); a tangent straight to a far turn passed an
//! acute triangle's corner of the obstacles map at 0.143 m (measured).

use crate::geom::plane::segment_distance;
use glam::DVec2;
use rustc_hash::FxHashMap;
use std::collections::HashMap;

/// The largest turn [rad] of one leg of a rounded corner (the round joins of
/// issue 15 took the same 30°).
pub const ARC_STEP: f64 = std::f64::consts::PI / 6.0;

/// The mitre vertices of an eroded mesh (by their exact coordinates, as the
/// path methods copy them from the portals) and the wall corner each stands off.
#[derive(Debug, Clone, Default)]
pub struct Mitres {
    /// The wall corner of each mitre vertex, by the vertex (Fx-hashed: a walked
    /// path looks up each of its turns, and SipHash was a tenth of an
    /// eroded-mesh query, measured with callgrind).
    at: FxHashMap<(u64, u64), DVec2>,
    /// The walls [m] within [`Mitres::near_range`] of each mitre vertex's
    /// corner (by the vertex), what the pieces of a rounded turn are checked
    /// against; none listed: nothing to check.
    near: FxHashMap<(u64, u64), Vec<(DVec2, DVec2)>>,
}

fn key(p: DVec2) -> (u64, u64) {
    (p.x.to_bits(), p.y.to_bits())
}

impl Mitres {
    /// Match each `(corner, mitre point)` [m] to the mesh vertex within 0.1 mm
    /// of the mitre point (none where the offsetting merged the corner's
    /// offsets with another's: no mitre vertex there to round).
    pub(super) fn matched(expected: &[(DVec2, DVec2)], vertices: &[DVec2]) -> Mitres {
        const TOL: f64 = 1e-4;
        let cell = |p: DVec2| ((p.x / TOL).floor() as i64, (p.y / TOL).floor() as i64);
        let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
        for (k, &v) in vertices.iter().enumerate() {
            grid.entry(cell(v)).or_default().push(k);
        }
        let mut at = FxHashMap::default();
        for &(c, m) in expected {
            let (ci, cj) = cell(m);
            let best = (ci - 1..=ci + 1)
                .flat_map(|i| (cj - 1..=cj + 1).map(move |j| (i, j)))
                .filter_map(|k| grid.get(&k))
                .flatten()
                .map(|&k| vertices[k])
                .filter(|v| (*v - m).length() <= TOL)
                .min_by(|a, b| (*a - m).length_squared().total_cmp(&(*b - m).length_squared()));
            if let Some(v) = best {
                at.insert(key(v), c);
            }
        }
        Mitres { at, near: FxHashMap::default() }
    }

    /// Mitres of the vertex (by key) → corner map `at`, no walls near them (tests).
    #[cfg(test)]
    fn of(at: HashMap<(u64, u64), DVec2>) -> Mitres {
        Mitres { at: at.into_iter().collect(), near: FxHashMap::default() }
    }

    /// How far from a corner [m] the pieces of its rounded turn can reach, for
    /// the rounding within `join` [m] at radius `r` [m] checked to `reach` [m]:
    /// a tangent from up to `2 join` away, the arc's vertices at `r / cos 15°`.
    pub fn near_range(r: f64, join: f64, reach: f64) -> f64 {
        2.0 * join + r / (0.5 * ARC_STEP).cos() + reach
    }

    /// List for each mitre vertex the walls `walls_near(corner)` returns (those
    /// within [`Mitres::near_range`] of its corner).
    pub(super) fn set_walls_near(&mut self, walls_near: impl Fn(DVec2) -> Vec<(DVec2, DVec2)>) {
        self.near = self.at.iter().map(|(&k, &c)| (k, walls_near(c))).collect();
    }

    /// No mitre vertex (an unbroken mesh).
    pub fn is_empty(&self) -> bool {
        self.at.is_empty()
    }

    /// The wall corner the mitre vertex `p` stands off, if `p` is one.
    pub fn corner(&self, p: DVec2) -> Option<DVec2> {
        self.at.get(&key(p)).copied()
    }

    /// `path` [m] with each turn at a mitre vertex rounded at radius `r` [m]
    /// about its corner (module docs); the path as it is where a turn cannot
    /// be rounded (a neighbour within `r` of the corner, two corners closer
    /// than `2 r` turned opposite ways, a turn of more than half a circle).
    pub fn round(&self, path: &[DVec2], r: f64) -> Vec<DVec2> {
        self.round_within(path, r, f64::INFINITY, 0.0)
    }

    /// [`Mitres::round`], the rounding kept within `join` [m] of each mitre
    /// vertex: a leg longer than `2 join` that ends at a rounded turn goes on
    /// the method's own leg to `join` from the vertex and only from there on a
    /// tangent (so a long tangent leg, turned a little from the method's, does
    /// not pass some other wall closer than the radius: the obstacles map's
    /// acute triangles, measured), and every piece the rounding made (the
    /// tangents and the arcs' edges, all within [`Mitres::near_range`] of a
    /// corner) must keep `reach` [m] from the walls listed near the corners it
    /// touches; where one does not, the path as it is.
    pub fn round_within(&self, path: &[DVec2], r: f64, join: f64, reach: f64) -> Vec<DVec2> {
        if path.len() < 3 || self.at.is_empty() {
            return path.to_vec();
        }
        // each point of the path, or the circle (corner, side: +1 turning left) it rounds
        let nodes: Vec<Node> = (0..path.len())
            .map(|k| {
                if k == 0 || k + 1 == path.len() {
                    return Node::Point(path[k]);
                }
                let (a, p, b) = (path[k - 1], path[k], path[k + 1]);
                match self.corner(p) {
                    Some(c) => {
                        let s = (p - a).perp_dot(b - p).signum();
                        // the path wraps the corner: on the inside of the turn seen from
                        // both legs (a zig-zag of min_rotation touches a mitre vertex with
                        // the corner inside one leg and outside the other: not a wrap),
                        // both neighbours off its circle
                        let inside = (p - a).perp_dot(c - a) * s > 0.0 && (b - p).perp_dot(c - p) * s > 0.0;
                        if s != 0.0 && inside && (a - c).length() > r && (b - c).length() > r {
                            Node::Circle(c, s)
                        } else {
                            Node::Point(p)
                        }
                    }
                    None => Node::Point(p),
                }
            })
            .collect();
        if nodes.iter().all(|n| matches!(n, Node::Point(_))) {
            return path.to_vec();
        }
        // a point on the method's leg `join` from each rounded turn, where that leg is long
        let circle = |n: &Node| matches!(n, Node::Circle(..));
        // (with each node's point of the method's path: a circle's is its mitre vertex)
        let mut ex = Vec::with_capacity(nodes.len() + 4);
        let mut mitre = Vec::with_capacity(nodes.len() + 4);
        ex.push(nodes[0]);
        mitre.push(path[0]);
        for k in 1..nodes.len() {
            let (a, b) = (path[k - 1], path[k]);
            let len = (b - a).length();
            if len > 2.0 * join && (circle(&nodes[k - 1]) || circle(&nodes[k])) {
                let u = (b - a) / len;
                if circle(&nodes[k - 1]) {
                    ex.push(Node::Point(a + u * join));
                    mitre.push(a + u * join);
                }
                if circle(&nodes[k]) {
                    ex.push(Node::Point(b - u * join));
                    mitre.push(b - u * join);
                }
            }
            ex.push(nodes[k]);
            mitre.push(b);
        }
        let nodes = ex;
        // the tangent leg from each node to the next: (leaving point, arriving point)
        let mut legs = Vec::with_capacity(nodes.len() - 1);
        for w in nodes.windows(2) {
            match leg(w[0], w[1], r) {
                Some(l) => legs.push(l),
                None => return path.to_vec(),
            }
        }
        // the points out, each with the mitre vertex of the arc it is on (None: on the method's path)
        let mut out: Vec<(DVec2, Option<(u64, u64)>)> = Vec::with_capacity(4 * nodes.len());
        out.push((path[0], None));
        for (k, n) in nodes.iter().enumerate().skip(1).take(nodes.len() - 2) {
            match *n {
                Node::Point(p) => out.push((p, None)),
                Node::Circle(c, s) => {
                    let at = Some(key(mitre[k]));
                    let (t_in, t_out) = (legs[k - 1].1, legs[k].0);
                    let (a_in, a_out) = ((t_in - c).to_angle(), (t_out - c).to_angle());
                    let sweep = (s * (a_out - a_in)).rem_euclid(std::f64::consts::TAU);
                    if sweep > std::f64::consts::PI + 1e-9 {
                        return path.to_vec();
                    }
                    if sweep < 1e-9 {
                        out.push((t_in, at));
                        continue;
                    }
                    let steps = (sweep / ARC_STEP - 1e-9).ceil().max(1.0);
                    let d = sweep / steps;
                    let big = r / (0.5 * d).cos();
                    for j in 0..steps as usize {
                        out.push((c + DVec2::from_angle(a_in + s * (j as f64 + 0.5) * d) * big, at));
                    }
                }
            }
        }
        out.push((*path.last().unwrap(), None));
        // the pieces the rounding made (a segment with an arc's point at either
        // end) against the walls near the corners they touch
        let clear = |a: DVec2, b: DVec2, at: Option<(u64, u64)>| {
            at.and_then(|k| self.near.get(&k)).is_none_or(|ws| ws.iter().all(|&(c, d)| segment_distance(a, b, c, d) >= reach))
        };
        // (a piece within one arc is checked once)
        if !out.windows(2).all(|w| clear(w[0].0, w[1].0, w[0].1) && (w[1].1 == w[0].1 || clear(w[0].0, w[1].0, w[1].1))) {
            return path.to_vec();
        }
        out.into_iter().map(|p| p.0).collect()
    }
}

#[derive(Debug, Clone, Copy)]
enum Node {
    Point(DVec2),
    /// The corner [m] and the turn's side (+1 left, −1 right).
    Circle(DVec2, f64),
}

/// The point where a path from `p` touches the circle (`c`, `r`) it turns round
/// on side `s` (+1: the corner on its left), arriving (`arrive`) or leaving.
fn touch(p: DVec2, c: DVec2, r: f64, s: f64, arrive: bool) -> Option<DVec2> {
    let d = (p - c).length();
    if d <= r {
        return None;
    }
    let base = (p - c).to_angle();
    let alpha = (r / d).acos();
    [base + alpha, base - alpha].into_iter().map(|a| c + DVec2::from_angle(a) * r).find(|&t| {
        // arriving p → t or leaving t → p: the corner on side s of the way
        let (from, to) = if arrive { (p, t) } else { (t, p) };
        (to - from).perp_dot(c - from) * s > 0.0
    })
}

/// The leg from node `a` to node `b`: (where it leaves `a`, where it reaches `b`).
fn leg(a: Node, b: Node, r: f64) -> Option<(DVec2, DVec2)> {
    match (a, b) {
        (Node::Point(p), Node::Point(q)) => Some((p, q)),
        (Node::Point(p), Node::Circle(c, s)) => Some((p, touch(p, c, r, s, true)?)),
        (Node::Circle(c, s), Node::Point(q)) => Some((touch(q, c, r, s, false)?, q)),
        (Node::Circle(c1, s1), Node::Circle(c2, s2)) => {
            let d = c2 - c1;
            let len = d.length();
            if s1 == s2 {
                // the outer tangent: parallel to the corners' line, on the far side of both
                let off = -d.perp() / len * (s1 * r);
                (len > 1e-12).then_some((c1 + off, c2 + off))
            } else {
                // the inner tangent, through the point half way between
                if len <= 2.0 * r {
                    return None;
                }
                let m = c1 + 0.5 * d;
                Some((touch(m, c1, r, s1, false)?, touch(m, c2, r, s2, true)?))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dist_to_segment(a: DVec2, b: DVec2, p: DVec2) -> f64 {
        segment_distance(a, b, p, p)
    }

    /// The wall corner (1, 1), its mitre vertex (1.25, 1.25) for r = 0.25 m, and
    /// a path along y = 1 + r eastward that turns there down x = 1 + r.
    fn right_angle() -> (DVec2, Mitres, [DVec2; 3]) {
        let c = DVec2::new(1.0, 1.0);
        let m = Mitres::of(HashMap::from([(key(DVec2::new(1.25, 1.25)), c)]));
        (c, m, [DVec2::new(-2.0, 1.25), DVec2::new(1.25, 1.25), DVec2::new(1.25, -2.0)])
    }

    #[test]
    fn a_right_angle_becomes_the_arc_round_its_corner() {
        // along y = 1 + r eastward, round the corner (1, 1), down x = 1 + r
        let r = 0.25;
        let (c, m, path) = right_angle();
        let out = m.round(&path, r);
        // three legs of 30° on the polygon circumscribing the quarter circle
        assert_eq!(out.len(), 5, "{out:?}");
        let length: f64 = out.windows(2).map(|w| (w[1] - w[0]).length()).sum();
        let expected = 3.0 + 3.0 + 6.0 * r * (ARC_STEP / 2.0).tan();
        assert!((length - expected).abs() < 1e-9, "{length} against {expected}");
        // every leg keeps r from the corner, and the turn is shorter than the mitre's
        for w in out.windows(2) {
            assert!(dist_to_segment(w[0], w[1], c) >= r - 1e-9);
        }
        assert!(length < 6.5);
    }

    #[test]
    fn the_rounding_keeps_to_its_join_and_clear_of_the_walls_near_its_corner() {
        // the right angle above, its legs 3.25 m: within a join of 1 m the path
        // keeps each leg's own line to 1 m from the mitre vertex (a join the
        // test chooses; `NavMesh::path` takes three radii)
        let r = 0.25;
        let (_, m, path) = right_angle();
        let out = m.round_within(&path, r, 1.0, 0.25);
        assert_eq!(out.len(), 7, "{out:?}");
        assert!((out[1] - DVec2::new(0.25, 1.25)).length() < 1e-12 && (out[5] - DVec2::new(1.25, 0.25)).length() < 1e-12);
        // the same length as the tangents straight from the ends (the legs are on one line)
        let length = |p: &[DVec2]| p.windows(2).map(|w| (w[1] - w[0]).length()).sum::<f64>();
        assert!((length(&out) - length(&m.round(&path, r))).abs() < 1e-9);
        // a wall listed near the corner that the arc would pass within reach of:
        // the path as it is; one out of reach, or on the method's own leg: rounded
        let mut near = m.clone();
        near.near.insert(key(DVec2::new(1.25, 1.25)), vec![(DVec2::new(1.3, 1.3), DVec2::new(1.6, 1.6))]);
        assert_eq!(near.round_within(&path, r, 1.0, 0.25), path.to_vec());
        near.near.insert(key(DVec2::new(1.25, 1.25)), vec![(DVec2::new(-2.0, 1.6), DVec2::new(-1.0, 1.6))]);
        assert_eq!(near.round_within(&path, r, 1.0, 0.25), out);
    }

    #[test]
    fn two_corners_of_one_wall_share_their_tangent() {
        // round a 2 m wall end (0,0)-(0,-2)... the two corners (0, 0) and (2, 0) of a
        // block below y = 0, passed above it: turns right at both
        let r = 0.25;
        let (c1, c2) = (DVec2::new(0.0, 0.0), DVec2::new(2.0, 0.0));
        let (v1, v2) = (DVec2::new(-0.25, 0.25), DVec2::new(2.25, 0.25));
        let m = Mitres::of(HashMap::from([(key(v1), c1), (key(v2), c2)]));
        let path = [DVec2::new(-0.25, -3.0), v1, v2, DVec2::new(2.25, -3.0)];
        let out = m.round(&path, r);
        for w in out.windows(2) {
            assert!(dist_to_segment(w[0], w[1], c1) >= r - 1e-9 && dist_to_segment(w[0], w[1], c2) >= r - 1e-9, "{out:?}");
        }
        // the leg between the corners runs at y = r, 2 m long, on the common tangent
        let length: f64 = out.windows(2).map(|w| (w[1] - w[0]).length()).sum();
        let expected = 3.0 + 2.0 + 3.0 + 12.0 * r * (ARC_STEP / 2.0).tan();
        assert!((length - expected).abs() < 1e-9, "{length} against {expected}");
    }

    #[test]
    fn a_turn_it_cannot_round_is_left_as_it_is() {
        // the neighbour within r of the corner
        let c = DVec2::new(1.0, 1.0);
        let m = Mitres::of(HashMap::from([(key(DVec2::new(1.25, 1.25)), c)]));
        let path = [DVec2::new(1.1, 1.2), DVec2::new(1.25, 1.25), DVec2::new(1.25, -2.0)];
        assert_eq!(m.round(&path, 0.25), path.to_vec());
    }
}
