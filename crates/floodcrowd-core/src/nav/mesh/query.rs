//! What a built mesh answers: its polygons and edges, point location, the
//! closest walkable point, clearance.

use super::NavMesh;
use crate::geom::plane::{closest_on_segment, segment_distance};
use glam::DVec2;

/// How far from a mitre vertex a path's rounded turn may leave the method's
/// path, in radii (`NavMesh::path`).
pub(super) const ROUND_JOIN: f64 = 3.0;

impl NavMesh {
    /// Number of polygons.
    pub fn len(&self) -> usize {
        self.centroids.len()
    }

    /// True when the mesh has no polygon.
    pub fn is_empty(&self) -> bool {
        self.centroids.is_empty()
    }

    /// The edges (and vertex slots) of polygon `p`, as indices into the edge arrays.
    #[inline]
    pub fn edges(&self, p: usize) -> std::ops::Range<usize> {
        self.poly_start[p] as usize..self.poly_start[p + 1] as usize
    }

    /// Vertex indices of polygon `p`, counter-clockwise.
    pub fn polygon(&self, p: usize) -> &[u32] {
        &self.poly_verts[self.edges(p)]
    }

    /// Corners of polygon `p` [m], counter-clockwise.
    pub fn corners(&self, p: usize) -> impl Iterator<Item = DVec2> + '_ {
        self.polygon(p).iter().map(|&v| self.vertices[v as usize])
    }

    /// Edge `e` as (start, end) [m], counter-clockwise in its polygon.
    #[inline]
    pub fn edge(&self, e: usize) -> (DVec2, DVec2) {
        let p = self.edge_poly[e] as usize;
        let n = if e + 1 == self.poly_start[p + 1] as usize { self.poly_start[p] as usize } else { e + 1 };
        (self.vertices[self.poly_verts[e] as usize], self.vertices[self.poly_verts[n] as usize])
    }

    /// Does polygon `p` contain `pt` (boundary included, within `eps` [m])?
    pub fn polygon_contains(&self, p: usize, pt: DVec2, eps: f64) -> bool {
        self.edges(p).all(|e| {
            let (a, b) = self.edge(e);
            let d = b - a;
            d.perp_dot(pt - a) / d.length().max(1e-300) >= -eps
        })
    }

    /// The polygon holding `p`, or `None` outside the walkable area (lowest index on a shared edge).
    pub fn locate(&self, p: DVec2) -> Option<usize> {
        self.locator.candidates(p).iter().map(|&t| t as usize).filter(|&t| self.polygon_contains(t, p, 1e-9)).min()
    }

    /// Brute-force reference for [`NavMesh::locate`].
    pub fn locate_linear(&self, p: DVec2) -> Option<usize> {
        (0..self.len()).find(|&t| self.polygon_contains(t, p, 1e-9))
    }

    /// The point of polygon `t` closest to `p`.
    pub fn closest_in_polygon(&self, t: usize, p: DVec2) -> DVec2 {
        if self.polygon_contains(t, p, 0.0) {
            return p;
        }
        self.edges(t)
            .map(|e| {
                let (a, b) = self.edge(e);
                closest_on_segment(a, b, p)
            })
            .min_by(|x, y| (*x - p).length_squared().total_cmp(&(*y - p).length_squared()))
            .expect("a polygon has edges")
    }

    /// The polygon holding `p` and `p` itself, or, outside the mesh, the closest
    /// point of the mesh within `max_dist` [m] and its polygon.
    pub fn nearest(&self, p: DVec2, max_dist: f64) -> Option<(usize, DVec2)> {
        if let Some(t) = self.locate(p) {
            return Some((t, p));
        }
        let (k, q) = self
            .walls
            .iter()
            .enumerate()
            .map(|(k, &(a, b))| (k, closest_on_segment(a, b, p)))
            .min_by(|x, y| (x.1 - p).length_squared().total_cmp(&(y.1 - p).length_squared()))?;
        ((q - p).length() <= max_dist).then_some((self.wall_poly[k] as usize, q))
    }

    /// The polygon a query from `p` starts in: where `p` lies, or on an
    /// eroded mesh the one `p` snaps into (within the radius), as
    /// [`crate::nav::find_corridor`] snaps it.
    pub fn start_polygon(&self, p: DVec2) -> Option<usize> {
        self.snapped(p).map(|(t, _)| t)
    }

    /// `p` on the mesh and its polygon: `p` itself, or on an eroded mesh the
    /// closest point of the mesh when `p` is off it by no more than
    /// [`NavMesh::snap`] (a body standing closer to a wall than its radius, or
    /// in a corner the mitred erosion cuts off).
    pub fn snapped(&self, p: DVec2) -> Option<(usize, DVec2)> {
        self.nearest(p, self.snap * (1.0 + 1e-6) + 1e-9)
    }

    /// The path [m] of `method` over `corridor` for a body of `radius` [m]: the
    /// smoothed path ([`crate::nav::smoothing::smooth`], portals shrunk by
    /// [`NavMesh::portal_shrink`]), its turns at the mitred corners of an
    /// eroded mesh rounded about the walls' corners ([`super::Mitres::round_within`]).
    pub fn path(&self, method: crate::nav::smoothing::Method, corridor: &crate::nav::Corridor, radius: f64) -> Vec<DVec2> {
        let pts = crate::nav::smoothing::smooth(method, corridor, self.portal_shrink(radius));
        if self.mitres.is_empty() || self.portal_shrink(radius) > 0.0 {
            pts
        } else {
            // rounded at the round erosion's chord distance (`r / cos 15°`, 9 mm
            // more than r at 0.25 m): on legs that touch the circle of radius r
            // a walker a centimetre off them has the corner within `r − 1 cm`,
            // where the walls' test of its way (`csm::clear_path`) stops it;
            // the rounding within three radii of each turn (0.75 m at 0.25 m:
            // its legs stay shorter than the metre by which `csm::look_ahead`
            // tells a rounded corner's legs; at 1 m RiMEA 15's corner took
            // 91.0 s against 79.6 s), every piece it made checked against the
            // area's walls (`Mitres::round_within`)
            let reach = self.radius * (1.0 - 1e-6);
            self.mitres.round_within(&pts, self.radius / (0.5 * super::corners::ARC_STEP).cos(), self.radius * ROUND_JOIN, reach)
        }
    }

    /// How far a path method still shrinks each portal for a body of `radius`
    /// [m] on this mesh: what the radius exceeds the erosion by.
    pub fn portal_shrink(&self, radius: f64) -> f64 {
        (radius - self.radius).max(0.0)
    }

    /// Smallest distance from segment `a-b` to any wall of the walkable area [m]
    /// (on an eroded mesh: to the area's own walls, not the eroded boundary).
    pub fn clearance(&self, a: DVec2, b: DVec2) -> f64 {
        self.area_walls.iter().map(|&(c, d)| segment_distance(a, b, c, d)).fold(f64::INFINITY, f64::min)
    }
}
