//! `nav-bench IN.json OUT.json`: for `benchmarks/nav_queries.py` (issue 15).
//!
//! Reads the walkable area (`outer`, `holes` [m]), the query pairs (`starts`,
//! `goals` [m]), `radius` [m] (0: the area itself, else the eroded mesh) and
//! `repeats`; builds floodcrowd's mesh, hands the very same polygons to the
//! `polyanya` crate (Cui, Harabor & Grastien 2017, as vleue/polyanya
//! implements it), times its queries on one thread, and computes the exact
//! shortest path of every pair with a visibility graph over the rings'
//! corners (its own geometry, independent of both engines) when `reference`
//! is set. Writes queries/s and the per-pair lengths [m].

use floodcrowd_core::nav::NavMesh;
use glam::{DVec2, Vec2};
use rayon::prelude::*;
use serde::Deserialize;
use std::time::Instant;

#[derive(Deserialize)]
struct Input {
    outer: Vec<[f64; 2]>,
    holes: Vec<Vec<[f64; 2]>>,
    starts: Vec<[f64; 2]>,
    goals: Vec<[f64; 2]>,
    radius: f64,
    repeats: usize,
    /// How many pairs get the visibility-graph reference (0: none).
    reference: usize,
}

/// floodcrowd's mesh as a `polyanya::Mesh`: the same vertices and polygons,
/// each vertex with its polygons counter-clockwise and `u32::MAX` for the
/// outside between two polygons that share no edge there.
fn to_polyanya(m: &NavMesh) -> polyanya::Mesh {
    let nv = m.vertices.len();
    // per vertex: (angle of the polygon's sector start, polygon, next vertex, previous vertex)
    let mut around: Vec<Vec<(f64, u32, u32, u32)>> = vec![Vec::new(); nv];
    for p in 0..m.len() {
        let vs = m.polygon(p);
        let n = vs.len();
        for k in 0..n {
            let (u, v, w) = (vs[(k + n - 1) % n], vs[k], vs[(k + 1) % n]);
            let d = m.vertices[w as usize] - m.vertices[v as usize];
            around[v as usize].push((d.y.atan2(d.x), p as u32, w, u));
        }
    }
    let vertices = (0..nv)
        .map(|v| {
            let mut a = around[v].clone();
            a.sort_by(|x, y| x.0.total_cmp(&y.0));
            let mut polys = Vec::with_capacity(a.len() * 2);
            for i in 0..a.len() {
                polys.push(a[i].1);
                let next = a[(i + 1) % a.len()];
                // contiguous when the next sector starts on this one's closing edge (v → u)
                if next.2 != a[i].3 {
                    polys.push(u32::MAX);
                }
            }
            let p = m.vertices[v];
            polyanya::Vertex::new(glam33::Vec2::new(p.x as f32, p.y as f32), polys)
        })
        .collect();
    let polygons = (0..m.len()).map(|p| polyanya::Polygon::new(m.polygon(p).to_vec(), m.one_way[p])).collect();
    let mut mesh = polyanya::Mesh::new(vertices, polygons).expect("a valid mesh");
    mesh.bake();
    mesh
}

/// Exact shortest paths by the visibility graph of the rings' corners, with a
/// uniform grid over the ring edges for the segment tests.
struct Visibility {
    rings: Vec<Vec<DVec2>>,
    nodes: Vec<DVec2>,
    edges: Vec<(DVec2, DVec2)>,
    grid: Grid,
    adj: Vec<Vec<(u32, f64)>>,
}

struct Grid {
    lo: DVec2,
    cell: f64,
    nx: usize,
    ny: usize,
    items: Vec<Vec<u32>>,
}

impl Grid {
    fn new(edges: &[(DVec2, DVec2)], cell: f64) -> Grid {
        let (mut lo, mut hi) = (DVec2::splat(f64::MAX), DVec2::splat(f64::MIN));
        for &(a, b) in edges {
            lo = lo.min(a).min(b);
            hi = hi.max(a).max(b);
        }
        let nx = ((hi.x - lo.x) / cell).ceil() as usize + 1;
        let ny = ((hi.y - lo.y) / cell).ceil() as usize + 1;
        let mut items = vec![Vec::new(); nx * ny];
        for (k, &(a, b)) in edges.iter().enumerate() {
            let (i0, j0) = (((a.x.min(b.x) - lo.x) / cell) as usize, ((a.y.min(b.y) - lo.y) / cell) as usize);
            let (i1, j1) = (((a.x.max(b.x) - lo.x) / cell) as usize, ((a.y.max(b.y) - lo.y) / cell) as usize);
            for j in j0..=j1.min(ny - 1) {
                for i in i0..=i1.min(nx - 1) {
                    items[j * nx + i].push(k as u32);
                }
            }
        }
        Grid { lo, cell, nx, ny, items }
    }

    /// Edges in the cells of the segment's bounding box (rows of cells it can touch).
    fn near(&self, p: DVec2, q: DVec2, out: &mut Vec<u32>) {
        out.clear();
        let c = |x: f64, lo: f64, n: usize| (((x - lo) / self.cell).max(0.0) as usize).min(n - 1);
        let (i0, i1) = (c(p.x.min(q.x), self.lo.x, self.nx), c(p.x.max(q.x), self.lo.x, self.nx));
        let (j0, j1) = (c(p.y.min(q.y), self.lo.y, self.ny), c(p.y.max(q.y), self.lo.y, self.ny));
        let d = q - p;
        for j in j0..=j1 {
            for i in i0..=i1 {
                // skip cells the segment's line is far from
                let cc = self.lo + DVec2::new((i as f64 + 0.5) * self.cell, (j as f64 + 0.5) * self.cell);
                if d.length_squared() > 0.0 && d.perp_dot(cc - p).abs() / d.length() > self.cell {
                    continue;
                }
                out.extend_from_slice(&self.items[j * self.nx + i]);
            }
        }
        out.sort_unstable();
        out.dedup();
    }
}

fn in_ring(r: &[DVec2], p: DVec2) -> bool {
    let mut inside = false;
    for i in 0..r.len() {
        let (a, b) = (r[i], r[(i + 1) % r.len()]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) {
            inside = !inside;
        }
    }
    inside
}

impl Visibility {
    fn new(outer: Vec<DVec2>, holes: Vec<Vec<DVec2>>) -> Visibility {
        let mut rings = vec![outer];
        rings.extend(holes);
        let edges: Vec<(DVec2, DVec2)> = rings.iter().flat_map(|r| (0..r.len()).map(move |i| (r[i], r[(i + 1) % r.len()]))).collect();
        // corners that can bend a shortest path: convex corners of holes, reflex ones of the outer ring
        let mut nodes = Vec::new();
        for (k, r) in rings.iter().enumerate() {
            let area: f64 = (0..r.len()).map(|i| r[i].perp_dot(r[(i + 1) % r.len()])).sum();
            for i in 0..r.len() {
                let (a, b, c) = (r[(i + r.len() - 1) % r.len()], r[i], r[(i + 1) % r.len()]);
                let turn = (b - a).perp_dot(c - b) * area.signum();
                if (k == 0 && turn < 0.0) || (k > 0 && turn > 0.0) {
                    nodes.push(b);
                }
            }
        }
        let grid = Grid::new(&edges, 10.0);
        let mut v = Visibility { rings, nodes, edges, grid, adj: Vec::new() };
        let n = v.nodes.len();
        v.adj = (0..n)
            .into_par_iter()
            .map(|a| {
                let mut buf = Vec::new();
                (0..n)
                    .filter(|&b| b != a && v.visible(v.nodes[a], v.nodes[b], &mut buf))
                    .map(|b| (b as u32, (v.nodes[b] - v.nodes[a]).length()))
                    .collect()
            })
            .collect();
        v
    }

    fn walkable(&self, p: DVec2) -> bool {
        in_ring(&self.rings[0], p) && self.rings[1..].iter().all(|h| !in_ring(h, p))
    }

    /// The closed segment p–q stays in the walkable area: no proper crossing
    /// of a ring edge, and walkable between the corners it touches.
    fn visible(&self, p: DVec2, q: DVec2, buf: &mut Vec<u32>) -> bool {
        let o = |a: DVec2, b: DVec2, c: DVec2| (b - a).perp_dot(c - a);
        self.grid.near(p, q, buf);
        let mut ts = vec![0.0, 1.0];
        let l2 = (q - p).length_squared();
        for &k in buf.iter() {
            let (a, b) = self.edges[k as usize];
            let (d1, d2, d3, d4) = (o(a, b, p), o(a, b, q), o(p, q, a), o(p, q, b));
            let tol = 1e-9;
            if (d1 > tol && d2 < -tol || d1 < -tol && d2 > tol) && (d3 > tol && d4 < -tol || d3 < -tol && d4 > tol) {
                return false;
            }
            for c in [a, b] {
                let t = ((c - p).dot(q - p) / l2).clamp(0.0, 1.0);
                if (p + (q - p) * t - c).length() < 1e-7 {
                    ts.push(t);
                }
            }
        }
        ts.sort_by(f64::total_cmp);
        // a piece along a building's side is walkable (the boundary belongs to the area)
        let on_edge = |m: DVec2| {
            buf.iter().any(|&k| {
                let (a, b) = self.edges[k as usize];
                let ab = b - a;
                let t = ((m - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
                (a + ab * t - m).length() < 1e-7
            })
        };
        ts.windows(2).all(|w| {
            let m = p.lerp(q, 0.5 * (w[0] + w[1]));
            w[1] - w[0] < 1e-12 || on_edge(m) || self.walkable(m)
        })
    }

    /// The shortest path length from s to g [m] (Dijkstra over the graph plus s and g).
    fn shortest(&self, s: DVec2, g: DVec2) -> f64 {
        let mut buf = Vec::new();
        if self.visible(s, g, &mut buf) {
            return (g - s).length();
        }
        let n = self.nodes.len();
        let to_goal: Vec<f64> =
            (0..n).map(|b| if self.visible(self.nodes[b], g, &mut buf) { (g - self.nodes[b]).length() } else { f64::INFINITY }).collect();
        let mut dist = vec![f64::INFINITY; n];
        let mut heap = std::collections::BinaryHeap::new();
        for a in 0..n {
            if self.visible(s, self.nodes[a], &mut buf) {
                dist[a] = (self.nodes[a] - s).length();
                heap.push(std::cmp::Reverse(((dist[a] + (g - self.nodes[a]).length()).to_bits(), a as u32)));
            }
        }
        let mut best = f64::INFINITY;
        while let Some(std::cmp::Reverse((f, a))) = heap.pop() {
            if f64::from_bits(f) >= best {
                break;
            }
            let a = a as usize;
            let da = dist[a];
            best = best.min(da + to_goal[a]);
            for &(b, w) in &self.adj[a] {
                let d = da + w;
                if d < dist[b as usize] {
                    dist[b as usize] = d;
                    heap.push(std::cmp::Reverse(((d + (g - self.nodes[b as usize]).length()).to_bits(), b)));
                }
            }
        }
        best
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    assert!(args.len() == 3, "usage: nav-bench IN.json OUT.json");
    let input: Input = serde_json::from_str(&std::fs::read_to_string(&args[1]).expect("read input")).expect("parse input");
    let ring = |r: &[[f64; 2]]| r.iter().map(|p| Vec2::new(p[0] as f32, p[1] as f32)).collect::<Vec<_>>();
    let (outer, holes) = (ring(&input.outer), input.holes.iter().map(|h| ring(h)).collect::<Vec<_>>());
    let t0 = Instant::now();
    let mesh = if input.radius > 0.0 { NavMesh::eroded(&outer, &holes, input.radius) } else { NavMesh::from_polygons(&outer, &holes) }
        .expect("mesh");
    let build_ours = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let pm = to_polyanya(&mesh);
    let build_polyanya = t0.elapsed().as_secs_f64();
    let pairs: Vec<(glam33::Vec2, glam33::Vec2)> = input
        .starts
        .iter()
        .zip(&input.goals)
        .map(|(s, g)| (glam33::Vec2::new(s[0] as f32, s[1] as f32), glam33::Vec2::new(g[0] as f32, g[1] as f32)))
        .collect();
    // one thread, as the other engines are timed
    let mut times = Vec::new();
    let mut lengths = Vec::new();
    for _ in 0..input.repeats.max(1) {
        lengths.clear();
        let t0 = Instant::now();
        for &(s, g) in &pairs {
            lengths.push(pm.path(s, g).map(|p| p.length as f64));
        }
        times.push(t0.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let qps = pairs.len() as f64 / times[times.len() / 2];
    let reference: Vec<f64> = if input.reference > 0 {
        let f64ring = |r: &[Vec2]| r.iter().map(|p| p.as_dvec2()).collect::<Vec<_>>();
        let vis = Visibility::new(f64ring(&outer), holes.iter().map(|h| f64ring(h)).collect());
        let k = input.reference.min(pairs.len());
        (0..k).into_par_iter().map(|i| vis.shortest(DVec2::from(input.starts[i]), DVec2::from(input.goals[i]))).collect()
    } else {
        Vec::new()
    };
    let out = serde_json::json!({
        "polyanya_qps": qps,
        "polyanya_lengths": lengths,
        "reference_lengths": reference,
        "mesh_polygons": mesh.len(),
        "mesh_vertices": mesh.vertices.len(),
        "build_ours_s": build_ours,
        "build_polyanya_s": build_polyanya,
    });
    std::fs::write(&args[2], serde_json::to_string(&out).unwrap()).expect("write output");
}
