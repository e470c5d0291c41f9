//! The navigation mesh: a constrained Delaunay triangulation of the walkable
//! area, merged into convex polygons.

use crate::geom::plane::orient;
use crate::geom::polygon::{ring_problem, segments_intersect};
use glam::{DVec2, Vec2};
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

mod corners;
mod locator;
mod query;

pub use corners::Mitres;
use locator::{Locator, SegmentGrid};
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
    /// Nothing walkable is left once the area is eroded by the body radius.
    #[error("no walkable area is left at radius {0} m: every passage is narrower than {d} m", d = 2.0 * .0)]
    ErodedAway(f64),
    /// The radius is not a finite number ≥ 0.
    #[error("radius = {0}: must be a finite number ≥ 0 [m]")]
    BadRadius(f64),
}

/// The walkable area as convex polygons (SPEC §S5.1): the constrained Delaunay
/// triangles, optionally merged (Hertel & Mehlhorn 1983) into larger convex
/// polygons. Polygons and their edges live in flat arrays: polygon `p` owns the
/// vertex slots and edges `poly_start[p]..poly_start[p + 1]`, edge `e` runs from
/// `poly_verts[e]` to the next vertex of its polygon, counter-clockwise.
#[derive(Debug, Clone)]
pub struct NavMesh {
    /// Vertex positions (x, y) [m].
    pub vertices: Vec<DVec2>,
    /// Offsets of each polygon's vertices and edges (`len() + 1` entries).
    pub poly_start: Vec<u32>,
    /// Vertex indices of all polygons, counter-clockwise.
    pub poly_verts: Vec<u32>,
    /// The polygon owning each edge.
    pub edge_poly: Vec<u32>,
    /// The polygon across each edge, or −1 (a wall).
    pub edge_neighbor: Vec<i32>,
    /// The same edge seen from the neighbour (its index), or `u32::MAX` at a wall.
    pub edge_twin: Vec<u32>,
    /// Distance from the owning polygon's centroid to the edge's midpoint [m].
    pub half_leg: Vec<f64>,
    /// Area centroid of each polygon [m].
    pub centroids: Vec<DVec2>,
    /// Area of each polygon [m²].
    pub areas: Vec<f64>,
    /// The triangles of the constrained Delaunay triangulation, counter-clockwise.
    pub triangles: Vec<[u32; 3]>,
    /// The polygon each triangle was merged into.
    pub triangle_polygon: Vec<u32>,
    /// Wall segments (edges without a neighbour) [m].
    pub walls: Vec<(DVec2, DVec2)>,
    /// The polygon owning each wall segment.
    pub wall_poly: Vec<u32>,
    /// The walls of the walkable area itself [m] (`walls` unless the mesh is
    /// eroded): what [`NavMesh::clearance`] measures to.
    pub area_walls: Vec<(DVec2, DVec2)>,
    /// The body radius the walkable area was eroded by [m] (0: the area itself).
    /// Every point of the mesh keeps at least this from the original walls.
    pub radius: f64,
    /// How far a point of the walkable area that is off the eroded mesh may be
    /// from it and still snap onto it [m] (0 unless eroded): a body closer to
    /// a wall than its radius, or in a corner the mitred offset cuts off.
    pub snap: f64,
    /// The mitre vertices of an eroded mesh and the wall corners they stand
    /// off: where [`NavMesh::path`] rounds a path's turns.
    pub mitres: Mitres,
    /// Edges touching each vertex (as start or end), `vertex_edge_start[v]..[v + 1]`.
    pub vertex_edge_start: Vec<u32>,
    /// See `vertex_edge_start`.
    pub vertex_edges: Vec<u32>,
    /// A vertex on a wall (a possible turning point of a shortest path).
    pub corner: Vec<bool>,
    /// A polygon with a single neighbour (a dead end: Polyanya's one-way pruning).
    pub one_way: Vec<bool>,
    locator: Locator,
}

/// The sharpest corner angle [rad] the erosion mitres; sharper ones are
/// bevelled (a mitre there would reach past `radius / sin(MITER_LIMIT / 2)`,
/// 2.6 radius at 45°).
pub const MITER_LIMIT: f64 = std::f64::consts::FRAC_PI_4;

fn ring_f64(r: &[Vec2]) -> Vec<DVec2> {
    let mut v: Vec<DVec2> = r.iter().map(|p| p.as_dvec2()).collect();
    if v.len() > 1 && v.first() == v.last() {
        v.pop();
    }
    v
}

fn point_in_ring(ring: &[DVec2], p: DVec2) -> bool {
    crate::geom::polygon::point_in_ring(ring.len(), |i| ring[i], p)
}

fn rings_cross(a: &[DVec2], b: &[DVec2]) -> bool {
    let f = |p: DVec2| p.as_vec2();
    (0..a.len()).any(|i| (0..b.len()).any(|j| segments_intersect(f(a[i]), f(a[(i + 1) % a.len()]), f(b[j]), f(b[(j + 1) % b.len()]))))
}

/// Merge triangles into convex polygons by removing diagonals (Hertel & Mehlhorn
/// 1983), longest shared edge first (as Recast merges its polygons), ties by the
/// vertex indices, so the result is deterministic. A diagonal is removed when
/// both of its end points stay convex (a straight angle counts as convex).
/// Returns the polygons as counter-clockwise vertex loops and each triangle's polygon.
fn merge_convex(vertices: &[DVec2], triangles: &[[u32; 3]]) -> (Vec<Vec<u32>>, Vec<u32>) {
    let mut edges: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(triangles.len() * 3);
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            edges.push((a.min(b), a.max(b), t as u32, k as u8));
        }
    }
    edges.sort_unstable();
    // shared edges: (length, a, b, t1, t2) where t1 holds a→b
    let mut shared: Vec<(f64, u32, u32, u32, u32)> = Vec::new();
    for w in edges.windows(2) {
        if w[0].0 == w[1].0 && w[0].1 == w[1].1 {
            let (t1, k1) = (w[0].2, w[0].3 as usize);
            let a = triangles[t1 as usize][k1];
            let b = triangles[t1 as usize][(k1 + 1) % 3];
            shared.push(((vertices[a as usize] - vertices[b as usize]).length(), a, b, t1, w[1].2));
        }
    }
    shared.sort_by(|x, y| y.0.total_cmp(&x.0).then((x.1, x.2).cmp(&(y.1, y.2))));
    let mut loops: Vec<Vec<u32>> = triangles.iter().map(|t| t.to_vec()).collect();
    let mut owner: Vec<u32> = (0..triangles.len() as u32).collect();
    fn find(owner: &mut [u32], mut t: u32) -> u32 {
        while owner[t as usize] != t {
            owner[t as usize] = owner[owner[t as usize] as usize];
            t = owner[t as usize];
        }
        t
    }
    for &(_, a, b, t1, t2) in &shared {
        let (p, q) = (find(&mut owner, t1), find(&mut owner, t2));
        if p == q {
            continue;
        }
        let (lp, lq) = (&loops[p as usize], &loops[q as usize]);
        let np = lp.len();
        let nq = lq.len();
        // p holds a→b, q holds b→a (both counter-clockwise)
        let (Some(ia), Some(jb)) =
            ((0..np).find(|&i| lp[i] == a && lp[(i + 1) % np] == b), (0..nq).find(|&j| lq[j] == b && lq[(j + 1) % nq] == a))
        else {
            continue;
        };
        // merged loop: p from b round to a, then q from after a round to before b
        let mut m: Vec<u32> = (0..np).map(|s| lp[(ia + 1 + s) % np]).collect(); // b … a
        m.extend((0..nq - 2).map(|s| lq[(jb + 2 + s) % nq])); // after a … before b
        let v = |i: u32| vertices[i as usize];
        let n = m.len();
        let convex_at = |i: usize| orient(v(m[(i + n - 1) % n]), v(m[i]), v(m[(i + 1) % n])) >= 0.0;
        if convex_at(0) && convex_at(np - 1) {
            loops[p as usize] = m;
            loops[q as usize].clear();
            owner[q as usize] = p;
        }
    }
    let mut index = vec![u32::MAX; triangles.len()];
    let mut polys = Vec::new();
    for t in 0..triangles.len() {
        if !loops[t].is_empty() {
            index[t] = polys.len() as u32;
            polys.push(std::mem::take(&mut loops[t]));
        }
    }
    let tri_poly = (0..triangles.len() as u32).map(|t| index[find(&mut owner, t) as usize]).collect();
    (polys, tri_poly)
}

/// The walkable area's reflex corners (the walls' convex corners) that the
/// erosion by `offset` [m] mitres, and where each mitre vertex lands [m]:
/// `c + offset (n₁ + n₂) / (1 + n₁·n₂)` with `n₁`, `n₂` the two walls' unit
/// normals into the area (corners sharper than [`MITER_LIMIT`] are bevelled,
/// not mitred, and left out).
fn mitre_points(area: &geo::MultiPolygon<f64>, offset: f64) -> Vec<(DVec2, DVec2)> {
    let limit = -(std::f64::consts::PI - MITER_LIMIT).cos();
    let mut out = Vec::new();
    for p in area {
        for (l, exterior) in std::iter::once((p.exterior(), true)).chain(p.interiors().iter().map(|l| (l, false))) {
            let mut r: Vec<DVec2> = l.coords().map(|c| DVec2::new(c.x, c.y)).collect();
            if r.len() > 1 && r.first() == r.last() {
                r.pop();
            }
            let n = r.len();
            if n < 3 {
                continue;
            }
            let area2: f64 = (0..n).map(|i| r[i].perp_dot(r[(i + 1) % n])).sum();
            // walkable on the left of every edge: the outer ring counter-clockwise, holes clockwise
            if (area2 > 0.0) != exterior {
                r.reverse();
            }
            for i in 0..n {
                let (a, c, b) = (r[(i + n - 1) % n], r[i], r[(i + 1) % n]);
                if orient(a, c, b) >= 0.0 {
                    continue; // convex for the area (or straight): no join
                }
                let (Some(u1), Some(u2)) = ((c - a).try_normalize(), (b - c).try_normalize()) else { continue };
                let (n1, n2) = (u1.perp(), u2.perp());
                if n1.dot(n2) < -limit {
                    continue; // sharper than the mitre limit: bevelled
                }
                out.push((c, c + offset * (n1 + n2) / (1.0 + n1.dot(n2))));
            }
        }
    }
    out
}

/// A `geo` polygon of an outer ring and holes [m].
fn geo_polygon(outer: &[DVec2], holes: &[Vec<DVec2>]) -> geo::Polygon<f64> {
    use geo::{Coord, LineString};
    let ls = |r: &[DVec2]| LineString::new(r.iter().chain(r.first()).map(|p| Coord { x: p.x, y: p.y }).collect());
    geo::Polygon::new(ls(outer), holes.iter().map(|h| ls(h)).collect())
}

/// The rings as f64 without a closing point, checked: simple rings, holes
/// inside the outer ring, no two holes overlapping.
fn validated(outer: &[Vec2], holes: &[Vec<Vec2>]) -> Result<(Vec<DVec2>, Vec<Vec<DVec2>>), NavMeshError> {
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
    Ok((outer, holes))
}

impl NavMesh {
    /// Build from a walkable outer ring [m] and holes (obstacles, buildings),
    /// with the triangles merged into convex polygons.
    pub fn from_polygons(outer: &[Vec2], holes: &[Vec<Vec2>]) -> Result<NavMesh, NavMeshError> {
        Self::build(outer, holes, true)
    }

    /// Build from a walkable outer ring [m] and holes; `merge = false` keeps
    /// the constrained Delaunay triangles as the polygons.
    pub fn build(outer: &[Vec2], holes: &[Vec<Vec2>], merge: bool) -> Result<NavMesh, NavMeshError> {
        let (outer, holes) = validated(outer, holes)?;
        let mut rings = vec![outer];
        rings.extend(holes);
        Self::triangulate(&rings, merge, 0.0)
    }

    /// The mesh of the walkable area eroded by a body of radius `radius` [m]
    /// (issue 15; Recast erodes its walkable area the same way): the outer ring
    /// offset inward and the holes outward by `radius` (`geo`'s `Buffer`), so
    /// every point of the mesh, and so every path inside it, keeps at least
    /// `radius` from every wall, and gaps narrower than `2 radius` are gone.
    /// The joins at the walls' convex corners are mitred (issue 34 item 6): the
    /// two offset walls meet in one vertex, `radius / sin(φ/2)` from a corner of
    /// angle φ (1.41 radius at a right angle), so a building keeps its four
    /// corners and the eroded mesh about as few polygons as the unbroken one
    /// (the round joins before, three chords a corner, quadrupled them and
    /// their queries ran at 0.55× Detour's). A method's path round a corner
    /// passes it at up to 1.41 radius; the path an agent walks has that turn
    /// rounded about the corner again ([`NavMesh::path`]). Corners sharper than
    /// [`MITER_LIMIT`] are bevelled, and where a bevel or the merging of
    /// neighbouring offsets cuts closer than `radius` the offset grows until
    /// every edge of the result keeps `radius` (measured).
    /// `radius = 0` is [`NavMesh::from_polygons`].
    pub fn eroded(outer: &[Vec2], holes: &[Vec<Vec2>], radius: f64) -> Result<NavMesh, NavMeshError> {
        if !radius.is_finite() || radius < 0.0 {
            return Err(NavMeshError::BadRadius(radius));
        }
        let (o, hs) = validated(outer, holes)?;
        if radius == 0.0 {
            let mut rings = vec![o];
            rings.extend(hs);
            return Self::triangulate(&rings, true, 0.0);
        }
        let area = geo::MultiPolygon::new(vec![geo_polygon(&o, &hs)]);
        Self::erode_area(&area, radius)
    }

    /// The mesh of `outer` minus the union of `holes` (building footprints,
    /// which may touch or overlap each other and the outer ring: terraced
    /// houses, a building on the domain's edge), with `geo`'s boolean
    /// operations, eroded by `radius` [m] as [`NavMesh::eroded`] does (0: not
    /// eroded). Each ring must still be simple.
    pub fn from_area(outer: &[Vec2], holes: &[Vec<Vec2>], radius: f64) -> Result<NavMesh, NavMeshError> {
        use geo::BooleanOps;
        if !radius.is_finite() || radius < 0.0 {
            return Err(NavMeshError::BadRadius(radius));
        }
        let o = ring_f64(outer);
        let as32 = |r: &[DVec2]| r.iter().map(|p| p.as_vec2()).collect::<Vec<_>>();
        if let Some(reason) = ring_problem(&as32(&o)) {
            return Err(NavMeshError::BadRing { ring: "outer".into(), reason });
        }
        let mut blocks = Vec::with_capacity(holes.len());
        for (i, h) in holes.iter().enumerate() {
            let h = ring_f64(h);
            if let Some(reason) = ring_problem(&as32(&h)) {
                return Err(NavMeshError::BadRing { ring: format!("holes[{i}]"), reason });
            }
            blocks.push(geo_polygon(&h, &[]));
        }
        let area = geo_polygon(&o, &[]).difference(&geo::MultiPolygon::new(blocks));
        Self::erode_area(&area, radius)
    }

    /// `area` eroded by `radius` [m] (0: as it is), triangulated; the clearance
    /// of the result measured against `area`'s own boundary.
    fn erode_area(area: &geo::MultiPolygon<f64>, radius: f64) -> Result<NavMesh, NavMeshError> {
        use geo::algorithm::buffer::{BufferStyle, LineJoin};
        use geo::{Buffer, LineString};
        let ring = |l: &LineString<f64>| {
            let mut v: Vec<DVec2> = l.coords().map(|c| DVec2::new(c.x, c.y)).collect();
            if v.len() > 1 && v.first() == v.last() {
                v.pop();
            }
            v
        };
        let rings_of = |mp: &geo::MultiPolygon<f64>| {
            let mut rings = Vec::new();
            for p in mp {
                rings.push(ring(p.exterior()));
                rings.extend(p.interiors().iter().map(ring));
            }
            rings.retain(|r: &Vec<DVec2>| r.len() >= 3);
            rings
        };
        let base = rings_of(area);
        if base.is_empty() {
            return Err(NavMeshError::Triangulation("no walkable area".into()));
        }
        if radius == 0.0 {
            return Self::triangulate(&base, true, 0.0);
        }
        let mut walls: Vec<(DVec2, DVec2)> = Vec::new();
        for r in &base {
            walls.extend((0..r.len()).map(|i| (r[i], r[(i + 1) % r.len()])));
        }
        let near = SegmentGrid::new(&walls, (4.0 * radius).max(1.0));
        // a bevel, or the merging of neighbouring offsets, may cut into the
        // circle: measure, and offset further until nothing does
        let mut offset = radius * (1.0 + 1e-6);
        let mut rings = Vec::new();
        let mut kept = false;
        for _ in 0..12 {
            rings = rings_of(&area.buffer_with_style(BufferStyle::new(-offset).line_join(LineJoin::Miter(MITER_LIMIT))));
            let closest = rings
                .iter()
                .flat_map(|r| (0..r.len()).map(move |i| (r[i], r[(i + 1) % r.len()])))
                .map(|(a, b)| near.distance(&walls, a, b, 2.0 * radius))
                .fold(f64::INFINITY, f64::min);
            if closest >= radius * (1.0 - 1e-6) {
                kept = true;
                break;
            }
            offset += (radius - closest) * 1.05 + 1e-9;
        }
        if !kept {
            return Err(NavMeshError::Triangulation(format!(
                "the walkable area eroded by {radius} m still passes closer than that to a wall"
            )));
        }
        if rings.is_empty() {
            return Err(NavMeshError::ErodedAway(radius));
        }
        let mut mesh = Self::triangulate(&rings, true, radius).map_err(|e| match e {
            NavMeshError::Triangulation(_) => NavMeshError::ErodedAway(radius),
            e => e,
        })?;
        mesh.mitres = Mitres::matched(&mitre_points(area, offset), &mesh.vertices);
        // the walls each rounded turn's pieces can come near (`NavMesh::path`)
        let range = Mitres::near_range(offset, radius * query::ROUND_JOIN, radius);
        mesh.mitres.set_walls_near(|c| near.within(&walls, c, range));
        mesh.area_walls = walls;
        // a body pressed into a right-angled corner is as far from the mitre
        // vertex as that is from the corner (sharper corners: the caller's fallback)
        mesh.snap = offset * std::f64::consts::SQRT_2;
        Ok(mesh)
    }

    /// Constrained Delaunay triangulation of the area inside an odd number of
    /// `rings` (outer rings and their holes, none crossing another).
    fn triangulate(rings: &[Vec<DVec2>], merge: bool, radius: f64) -> Result<NavMesh, NavMeshError> {
        let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
        for ring in rings {
            let handles = ring
                .iter()
                .map(|p| cdt.insert(Point2::new(p.x, p.y)).map_err(|e| NavMeshError::Triangulation(format!("{e:?}"))))
                .collect::<Result<Vec<_>, _>>()?;
            for k in 0..handles.len() {
                let (a, b) = (handles[k], handles[(k + 1) % handles.len()]);
                if a != b {
                    if cdt.can_add_constraint(a, b) {
                        cdt.add_constraint(a, b);
                    } else {
                        // rings from the offsetting may touch a constraint: split it there
                        cdt.add_constraint_and_split(a, b, |p| p);
                    }
                }
            }
        }
        let vertices: Vec<DVec2> = cdt.vertices().map(|v| DVec2::new(v.position().x, v.position().y)).collect();
        let mut triangles = Vec::new();
        for f in cdt.inner_faces() {
            let vs = f.vertices().map(|v| v.fix().index() as u32);
            let c = (vertices[vs[0] as usize] + vertices[vs[1] as usize] + vertices[vs[2] as usize]) / 3.0;
            if rings.iter().filter(|r| point_in_ring(r, c)).count() % 2 == 1 {
                let mut t = vs;
                let (a, b, cc) = (vertices[t[0] as usize], vertices[t[1] as usize], vertices[t[2] as usize]);
                let w = orient(a, b, cc);
                if w == 0.0 {
                    continue; // a sliver from collinear constraint points
                }
                if w < 0.0 {
                    t.swap(1, 2);
                }
                triangles.push(t);
            }
        }
        if triangles.is_empty() {
            return Err(NavMeshError::Triangulation("no walkable triangle".into()));
        }
        let (polys, triangle_polygon) = if merge {
            merge_convex(&vertices, &triangles)
        } else {
            (triangles.iter().map(|t| t.to_vec()).collect(), (0..triangles.len() as u32).collect())
        };
        let mut mesh = Self::assemble(vertices, triangles, triangle_polygon, &polys);
        mesh.radius = radius;
        Ok(mesh)
    }

    /// Adjacency, twins, centroids, areas, walls, half legs and the locator from polygon loops.
    fn assemble(vertices: Vec<DVec2>, triangles: Vec<[u32; 3]>, triangle_polygon: Vec<u32>, polys: &[Vec<u32>]) -> NavMesh {
        let mut poly_start = Vec::with_capacity(polys.len() + 1);
        let mut poly_verts = Vec::new();
        let mut edge_poly = Vec::new();
        for (p, l) in polys.iter().enumerate() {
            poly_start.push(poly_verts.len() as u32);
            poly_verts.extend_from_slice(l);
            edge_poly.extend(std::iter::repeat_n(p as u32, l.len()));
        }
        poly_start.push(poly_verts.len() as u32);
        let ne = poly_verts.len();
        let next = |e: usize| {
            let p = edge_poly[e] as usize;
            if e + 1 == poly_start[p + 1] as usize {
                poly_start[p] as usize
            } else {
                e + 1
            }
        };
        // twins through a sorted edge list (deterministic, no hashing)
        let mut keys: Vec<(u32, u32, u32)> = (0..ne)
            .map(|e| {
                let (a, b) = (poly_verts[e], poly_verts[next(e)]);
                (a.min(b), a.max(b), e as u32)
            })
            .collect();
        keys.sort_unstable();
        let mut edge_twin = vec![u32::MAX; ne];
        let mut edge_neighbor = vec![-1i32; ne];
        for w in keys.windows(2) {
            if w[0].0 == w[1].0 && w[0].1 == w[1].1 {
                let (e, f) = (w[0].2 as usize, w[1].2 as usize);
                edge_twin[e] = f as u32;
                edge_twin[f] = e as u32;
                edge_neighbor[e] = edge_poly[f] as i32;
                edge_neighbor[f] = edge_poly[e] as i32;
            }
        }
        let mut centroids = Vec::with_capacity(polys.len());
        let mut areas = Vec::with_capacity(polys.len());
        for l in polys {
            let o = vertices[l[0] as usize];
            let (mut a2, mut c) = (0.0, DVec2::ZERO);
            for k in 1..l.len() - 1 {
                let (b, d) = (vertices[l[k] as usize], vertices[l[k + 1] as usize]);
                let w = orient(o, b, d);
                a2 += w;
                c += w * (o + b + d) / 3.0;
            }
            areas.push(0.5 * a2);
            centroids.push(if a2 > 0.0 { c / a2 } else { l.iter().map(|&i| vertices[i as usize]).sum::<DVec2>() / l.len() as f64 });
        }
        let mut walls = Vec::new();
        let mut wall_poly = Vec::new();
        let mut half_leg = Vec::with_capacity(ne);
        let nv = vertices.len();
        let mut corner = vec![false; nv];
        let mut per_vertex: Vec<Vec<u32>> = vec![Vec::new(); nv];
        for e in 0..ne {
            let (va, vb) = (poly_verts[e] as usize, poly_verts[next(e)] as usize);
            per_vertex[va].push(e as u32);
            per_vertex[vb].push(e as u32);
            let (a, b) = (vertices[va], vertices[vb]);
            if edge_neighbor[e] < 0 {
                walls.push((a, b));
                wall_poly.push(edge_poly[e]);
                corner[va] = true;
                corner[vb] = true;
            }
            half_leg.push((centroids[edge_poly[e] as usize] - 0.5 * (a + b)).length());
        }
        let boxes: Vec<(DVec2, DVec2)> = polys
            .iter()
            .map(|l| {
                l.iter().fold((DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)), |(lo, hi), &i| {
                    (lo.min(vertices[i as usize]), hi.max(vertices[i as usize]))
                })
            })
            .collect();
        let locator = Locator::build(&vertices, &boxes);
        let mut vertex_edge_start = Vec::with_capacity(nv + 1);
        let mut vertex_edges = Vec::new();
        for l in per_vertex {
            vertex_edge_start.push(vertex_edges.len() as u32);
            vertex_edges.extend(l);
        }
        vertex_edge_start.push(vertex_edges.len() as u32);
        let one_way =
            (0..polys.len()).map(|p| (poly_start[p]..poly_start[p + 1]).filter(|&e| edge_neighbor[e as usize] >= 0).count() == 1).collect();
        NavMesh {
            vertices,
            poly_start,
            poly_verts,
            edge_poly,
            edge_neighbor,
            edge_twin,
            half_leg,
            centroids,
            areas,
            triangles,
            triangle_polygon,
            area_walls: walls.clone(),
            walls,
            wall_poly,
            radius: 0.0,
            snap: 0.0,
            mitres: Mitres::default(),
            vertex_edge_start,
            vertex_edges,
            corner,
            one_way,
            locator,
        }
    }
}
