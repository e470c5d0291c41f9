//! The navigation mesh: a constrained Delaunay triangulation of the walkable area.

use crate::geom::polygon::{ring_problem, segments_intersect};
use glam::{DVec2, Vec2};
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

/// Why a navigation mesh cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NavMeshError {
    /// A ring is not a simple polygon.
    #[error("{ring}: {reason}")]
    BadRing {
        /// `outer` or `holes[i]`.
        ring: String,
        /// What is wrong.
        reason: String,
    },
    /// A hole is not strictly inside the outer ring.
    #[error("holes[{0}] is not inside the outer ring")]
    HoleOutside(usize),
    /// Two holes overlap.
    #[error("holes[{0}] and holes[{1}] overlap")]
    HolesOverlap(usize, usize),
    /// The triangulation failed.
    #[error("triangulation failed: {0}")]
    Triangulation(String),
}

/// The walkable area as triangles (SPEC §S5.1).
#[derive(Debug, Clone)]
pub struct NavMesh {
    /// Vertex positions (x, y) [m].
    pub vertices: Vec<DVec2>,
    /// Triangles as counter-clockwise vertex indices.
    pub triangles: Vec<[u32; 3]>,
    /// `neighbors[t][k]`: the triangle across edge `k` (from vertex `k` to `k + 1`), or −1 (a wall).
    pub neighbors: Vec<[i32; 3]>,
    /// Centroid of each triangle [m].
    pub centroids: Vec<DVec2>,
    /// Wall segments (edges without a neighbour) [m].
    pub walls: Vec<(DVec2, DVec2)>,
    /// `half_leg[t][k]`: distance from `t`'s centroid to the midpoint of its edge `k` [m].
    pub half_leg: Vec<[f64; 3]>,
    /// `back[t][k]`: the index of the same edge in the neighbour across it.
    pub back: Vec<[u8; 3]>,
    locator: Locator,
}

/// A uniform grid over the mesh's bounding box listing the triangles that overlap each cell.
#[derive(Debug, Clone)]
struct Locator {
    origin: DVec2,
    cell: DVec2,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<u32>,
}

fn ring_f64(r: &[Vec2]) -> Vec<DVec2> {
    let mut v: Vec<DVec2> = r.iter().map(|p| p.as_dvec2()).collect();
    if v.len() > 1 && v.first() == v.last() {
        v.pop();
    }
    v
}

fn point_in_ring(ring: &[DVec2], p: DVec2) -> bool {
    let n = ring.len();
    let mut inside = false;
    let mut j = n - 1;
    for i in 0..n {
        let (a, b) = (ring[i], ring[j]);
        if (a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x {
            inside = !inside;
        }
        j = i;
    }
    inside
}

fn rings_cross(a: &[DVec2], b: &[DVec2]) -> bool {
    let f = |p: DVec2| p.as_vec2();
    (0..a.len()).any(|i| {
        (0..b.len()).any(|j| segments_intersect(f(a[i]), f(a[(i + 1) % a.len()]), f(b[j]), f(b[(j + 1) % b.len()])))
    })
}

/// Closest point to `p` on segment `a-b`.
pub fn closest_on_segment(a: DVec2, b: DVec2, p: DVec2) -> DVec2 {
    let ab = b - a;
    let l2 = ab.length_squared();
    if l2 == 0.0 {
        return a;
    }
    a + ab * ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
}

impl NavMesh {
    /// Build from a walkable outer ring [m] and holes (obstacles, buildings).
    pub fn from_polygons(outer: &[Vec2], holes: &[Vec<Vec2>]) -> Result<NavMesh, NavMeshError> {
        let outer = ring_f64(outer);
        let holes: Vec<Vec<DVec2>> = holes.iter().map(|h| ring_f64(h)).collect();
        let as32 = |r: &[DVec2]| r.iter().map(|p| p.as_vec2()).collect::<Vec<_>>();
        if let Some(reason) = ring_problem(&as32(&outer)) {
            return Err(NavMeshError::BadRing { ring: "outer".into(), reason });
        }
        for (i, h) in holes.iter().enumerate() {
            if let Some(reason) = ring_problem(&as32(h)) {
                return Err(NavMeshError::BadRing { ring: format!("holes[{i}]"), reason });
            }
            if !h.iter().all(|&p| point_in_ring(&outer, p)) || rings_cross(h, &outer) {
                return Err(NavMeshError::HoleOutside(i));
            }
        }
        for i in 0..holes.len() {
            for j in (i + 1)..holes.len() {
                if rings_cross(&holes[i], &holes[j]) || point_in_ring(&holes[i], holes[j][0]) || point_in_ring(&holes[j], holes[i][0]) {
                    return Err(NavMeshError::HolesOverlap(i, j));
                }
            }
        }
        let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
        for ring in std::iter::once(&outer).chain(holes.iter()) {
            let handles = ring
                .iter()
                .map(|p| cdt.insert(Point2::new(p.x, p.y)).map_err(|e| NavMeshError::Triangulation(format!("{e:?}"))))
                .collect::<Result<Vec<_>, _>>()?;
            for k in 0..handles.len() {
                let (a, b) = (handles[k], handles[(k + 1) % handles.len()]);
                if a != b {
                    cdt.add_constraint(a, b);
                }
            }
        }
        let vertices: Vec<DVec2> = cdt.vertices().map(|v| DVec2::new(v.position().x, v.position().y)).collect();
        let mut triangles = Vec::new();
        for f in cdt.inner_faces() {
            let vs = f.vertices().map(|v| v.fix().index() as u32);
            let c = (vertices[vs[0] as usize] + vertices[vs[1] as usize] + vertices[vs[2] as usize]) / 3.0;
            if point_in_ring(&outer, c) && !holes.iter().any(|h| point_in_ring(h, c)) {
                let mut t = vs;
                let (a, b, cc) = (vertices[t[0] as usize], vertices[t[1] as usize], vertices[t[2] as usize]);
                if (b - a).perp_dot(cc - a) < 0.0 {
                    t.swap(1, 2);
                }
                triangles.push(t);
            }
        }
        if triangles.is_empty() {
            return Err(NavMeshError::Triangulation("no walkable triangle".into()));
        }
        Ok(Self::from_triangles(vertices, triangles))
    }

    /// Assemble adjacency, centroids, walls and the locator from triangles.
    fn from_triangles(vertices: Vec<DVec2>, triangles: Vec<[u32; 3]>) -> NavMesh {
        // adjacency through a sorted edge list (deterministic, no hashing)
        let mut edges: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(triangles.len() * 3);
        for (t, tri) in triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                edges.push((a.min(b), a.max(b), t as u32, k as u8));
            }
        }
        edges.sort_unstable();
        let mut neighbors = vec![[-1i32; 3]; triangles.len()];
        let mut i = 0;
        while i < edges.len() {
            if i + 1 < edges.len() && edges[i].0 == edges[i + 1].0 && edges[i].1 == edges[i + 1].1 {
                let (e, f) = (edges[i], edges[i + 1]);
                neighbors[e.2 as usize][e.3 as usize] = f.2 as i32;
                neighbors[f.2 as usize][f.3 as usize] = e.2 as i32;
                i += 2;
            } else {
                i += 1;
            }
        }
        let centroids: Vec<DVec2> = triangles
            .iter()
            .map(|t| (vertices[t[0] as usize] + vertices[t[1] as usize] + vertices[t[2] as usize]) / 3.0)
            .collect();
        let mut walls = Vec::new();
        for (t, tri) in triangles.iter().enumerate() {
            for k in 0..3 {
                if neighbors[t][k] < 0 {
                    walls.push((vertices[tri[k] as usize], vertices[tri[(k + 1) % 3] as usize]));
                }
            }
        }
        let locator = Locator::build(&vertices, &triangles);
        let centroids: Vec<DVec2> = centroids;
        let half_leg = (0..triangles.len())
            .map(|t| {
                let tri = triangles[t];
                std::array::from_fn(|k| {
                    let m = 0.5 * (vertices[tri[k] as usize] + vertices[tri[(k + 1) % 3] as usize]);
                    (centroids[t] - m).length()
                })
            })
            .collect();
        let back = (0..triangles.len())
            .map(|t| {
                std::array::from_fn(|k| {
                    let u = neighbors[t][k];
                    if u < 0 { 0 } else { (0..3).find(|&j| neighbors[u as usize][j] == t as i32).unwrap_or(0) as u8 }
                })
            })
            .collect();
        NavMesh { vertices, triangles, neighbors, centroids, walls, half_leg, back, locator }
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// True when the mesh has no triangle.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Corners of triangle `t` [m].
    pub fn corners(&self, t: usize) -> [DVec2; 3] {
        self.triangles[t].map(|v| self.vertices[v as usize])
    }

    /// The portal between `t` and its neighbour across edge `k`: (start, end) [m]
    /// in `t`'s counter-clockwise order.
    pub fn edge(&self, t: usize, k: usize) -> (DVec2, DVec2) {
        let tri = self.triangles[t];
        (self.vertices[tri[k] as usize], self.vertices[tri[(k + 1) % 3] as usize])
    }

    /// Does triangle `t` contain `p` (boundary included, within `eps` [m])?
    pub fn triangle_contains(&self, t: usize, p: DVec2, eps: f64) -> bool {
        let [a, b, c] = self.corners(t);
        let e = |u: DVec2, v: DVec2| {
            let d = v - u;
            d.perp_dot(p - u) / d.length().max(1e-300)
        };
        e(a, b) >= -eps && e(b, c) >= -eps && e(c, a) >= -eps
    }

    /// The triangle holding `p`, or `None` outside the walkable area (lowest index on a shared edge).
    pub fn locate(&self, p: DVec2) -> Option<usize> {
        self.locator.candidates(p).iter().map(|&t| t as usize).filter(|&t| self.triangle_contains(t, p, 1e-9)).min()
    }

    /// Brute-force reference for [`NavMesh::locate`].
    pub fn locate_linear(&self, p: DVec2) -> Option<usize> {
        (0..self.len()).find(|&t| self.triangle_contains(t, p, 1e-9))
    }

    /// The point of triangle `t` closest to `p`.
    pub fn closest_in_triangle(&self, t: usize, p: DVec2) -> DVec2 {
        if self.triangle_contains(t, p, 0.0) {
            return p;
        }
        let [a, b, c] = self.corners(t);
        [closest_on_segment(a, b, p), closest_on_segment(b, c, p), closest_on_segment(c, a, p)]
            .into_iter()
            .min_by(|x, y| (*x - p).length_squared().total_cmp(&(*y - p).length_squared()))
            .unwrap()
    }

    /// Smallest distance from segment `a-b` to any wall [m].
    pub fn clearance(&self, a: DVec2, b: DVec2) -> f64 {
        self.walls.iter().map(|&(c, d)| segment_distance(a, b, c, d)).fold(f64::INFINITY, f64::min)
    }
}

/// Distance between segments `a-b` and `c-d` [m] (0 when they cross).
pub fn segment_distance(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> f64 {
    let orient = |p: DVec2, q: DVec2, r: DVec2| (q - p).perp_dot(r - p);
    let (d1, d2, d3, d4) = (orient(c, d, a), orient(c, d, b), orient(a, b, c), orient(a, b, d));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return 0.0;
    }
    [
        (closest_on_segment(c, d, a) - a).length(),
        (closest_on_segment(c, d, b) - b).length(),
        (closest_on_segment(a, b, c) - c).length(),
        (closest_on_segment(a, b, d) - d).length(),
    ]
    .into_iter()
    .fold(f64::INFINITY, f64::min)
}

impl Locator {
    fn build(vertices: &[DVec2], triangles: &[[u32; 3]]) -> Locator {
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for v in vertices {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
        let size = (hi - lo).max(DVec2::splat(1e-9));
        // about two triangles per cell
        let cell = (size.x * size.y / (triangles.len() as f64 / 2.0).max(1.0)).sqrt().max(1e-9);
        let nx = ((size.x / cell).ceil() as usize).clamp(1, 4096);
        let ny = ((size.y / cell).ceil() as usize).clamp(1, 4096);
        let cellv = DVec2::new(size.x / nx as f64, size.y / ny as f64);
        let idx = |p: DVec2| {
            let q = (p - lo) / cellv;
            ((q.x.floor().max(0.0) as usize).min(nx - 1), (q.y.floor().max(0.0) as usize).min(ny - 1))
        };
        let mut per_cell: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
        for (t, tri) in triangles.iter().enumerate() {
            let ps = tri.map(|v| vertices[v as usize]);
            let (a, b) = (idx(ps[0].min(ps[1]).min(ps[2])), idx(ps[0].max(ps[1]).max(ps[2])));
            for y in a.1..=b.1 {
                for x in a.0..=b.0 {
                    per_cell[y * nx + x].push(t as u32);
                }
            }
        }
        let mut start = Vec::with_capacity(nx * ny + 1);
        let mut items = Vec::new();
        for c in per_cell {
            start.push(items.len() as u32);
            items.extend(c);
        }
        start.push(items.len() as u32);
        Locator { origin: lo, cell: cellv, nx, ny, start, items }
    }

    fn candidates(&self, p: DVec2) -> &[u32] {
        let q = (p - self.origin) / self.cell;
        if q.x < 0.0 || q.y < 0.0 || !q.is_finite() {
            return &[];
        }
        let (x, y) = (q.x as usize, q.y as usize);
        // points on the far border belong to the last cell
        let (x, y) = (if x == self.nx && q.x <= self.nx as f64 + 1e-9 { x - 1 } else { x }, if y == self.ny && q.y <= self.ny as f64 + 1e-9 { y - 1 } else { y });
        if x >= self.nx || y >= self.ny {
            return &[];
        }
        let c = y * self.nx + x;
        &self.items[self.start[c] as usize..self.start[c + 1] as usize]
    }
}
