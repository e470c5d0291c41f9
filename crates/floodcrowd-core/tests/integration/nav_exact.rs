//! Exact shortest paths and clearance by construction (issue 15), checked
//! against an oracle that shares no code with the navigation layer: the
//! visibility graph over the rings' corners, with its own segment tests.
use floodcrowd_core::nav::astar::find_corridor;
use floodcrowd_core::nav::smoothing::{smooth, Method};
use floodcrowd_core::nav::{NavMesh, QueryFilter};
use glam::{DVec2, Vec2};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// A walkable area: outer ring and holes (counter-clockwise or not) [m].
struct Area {
    outer: Vec<DVec2>,
    holes: Vec<Vec<DVec2>>,
}

impl Area {
    fn rings(&self) -> impl Iterator<Item = &Vec<DVec2>> {
        std::iter::once(&self.outer).chain(self.holes.iter())
    }
    fn segments(&self) -> Vec<(DVec2, DVec2)> {
        self.rings().flat_map(|r| (0..r.len()).map(move |i| (r[i], r[(i + 1) % r.len()]))).collect()
    }
    fn as_f32(&self) -> (Vec<Vec2>, Vec<Vec<Vec2>>) {
        let f = |r: &Vec<DVec2>| r.iter().map(|p| p.as_vec2()).collect::<Vec<_>>();
        (f(&self.outer), self.holes.iter().map(f).collect())
    }
}

/// Even-odd point in ring, boundary excluded (the oracle's own).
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

fn dist_to_segment(a: DVec2, b: DVec2, p: DVec2) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-300)).clamp(0.0, 1.0);
    (a + ab * t - p).length()
}

/// Is `p` in the closed walkable area (inside the outer ring or on its
/// boundary, not strictly inside a hole)?
fn walkable(area: &Area, p: DVec2) -> bool {
    let on = |r: &Vec<DVec2>| (0..r.len()).any(|i| dist_to_segment(r[i], r[(i + 1) % r.len()], p) < 1e-9);
    (in_ring(&area.outer, p) || on(&area.outer)) && area.holes.iter().all(|h| !in_ring(h, p) || on(h))
}

/// Does the closed segment `p-q` stay in the walkable area? No proper crossing
/// of a ring edge, and every piece between the ring corners on it walkable at
/// its middle.
fn visible(area: &Area, segs: &[(DVec2, DVec2)], p: DVec2, q: DVec2) -> bool {
    let o = |a: DVec2, b: DVec2, c: DVec2| (b - a).perp_dot(c - a);
    let scale = (q - p).length().max(1e-12);
    for &(a, b) in segs {
        let (d1, d2, d3, d4) = (o(a, b, p), o(a, b, q), o(p, q, a), o(p, q, b));
        let tol = 1e-12 * scale * (b - a).length().max(1.0);
        if (d1 > tol && d2 < -tol || d1 < -tol && d2 > tol) && (d3 > tol && d4 < -tol || d3 < -tol && d4 > tol) {
            return false;
        }
    }
    let mut ts = vec![0.0, 1.0];
    for r in area.rings() {
        for &c in r {
            if dist_to_segment(p, q, c) < 1e-9 {
                ts.push(((c - p).dot(q - p) / (q - p).length_squared()).clamp(0.0, 1.0));
            }
        }
    }
    ts.sort_by(f64::total_cmp);
    ts.windows(2).all(|w| w[1] - w[0] < 1e-12 || walkable(area, p.lerp(q, 0.5 * (w[0] + w[1]))))
}

/// Euclidean shortest path length from `s` to `g` in the area: Dijkstra over
/// the visibility graph of the ring corners (a shortest path bends only there).
fn visibility_graph_length(area: &Area, s: DVec2, g: DVec2) -> f64 {
    let segs = area.segments();
    let mut nodes = vec![s, g];
    nodes.extend(area.rings().flatten().copied());
    let n = nodes.len();
    let mut dist = vec![f64::INFINITY; n];
    let mut done = vec![false; n];
    dist[0] = 0.0;
    for _ in 0..n {
        let Some(a) = (0..n).filter(|&i| !done[i] && dist[i].is_finite()).min_by(|&i, &j| dist[i].total_cmp(&dist[j])) else { break };
        if a == 1 {
            break;
        }
        done[a] = true;
        for b in 0..n {
            if !done[b] && visible(area, &segs, nodes[a], nodes[b]) {
                dist[b] = dist[b].min(dist[a] + (nodes[b] - nodes[a]).length());
            }
        }
    }
    dist[1]
}

/// A 60 m square with up to 16 rectangular buildings: some share a façade line
/// (collinear corners), some leave gaps narrower than a body.
fn random_area(seed: u64) -> Area {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let outer = vec![DVec2::new(0.0, 0.0), DVec2::new(60.0, 0.0), DVec2::new(60.0, 60.0), DVec2::new(0.0, 60.0)];
    let mut holes: Vec<Vec<DVec2>> = Vec::new();
    for i in 0..4 {
        for j in 0..4 {
            if rng.random_range(0.0..1.0) < 0.2 {
                continue;
            }
            // every other row on a shared façade line y = 15 j + 4
            let aligned = j % 2 == 0 && rng.random_range(0.0..1.0) < 0.5;
            let x0 = 15.0 * i as f64 + rng.random_range(1.0..4.0);
            let y0 = if aligned { 15.0 * j as f64 + 4.0 } else { 15.0 * j as f64 + rng.random_range(1.0..5.0) };
            let (w, h) = (rng.random_range(3.0..9.0), rng.random_range(3.0..9.0));
            let rect = |a: f64, b: f64| vec![DVec2::new(a, y0), DVec2::new(b, y0), DVec2::new(b, y0 + h), DVec2::new(a, y0 + h)];
            if rng.random_range(0.0..1.0) < 0.25 {
                // split by an alley 0.2–0.6 m wide: open to some bodies, closed to others
                let (cut, gap) = (x0 + rng.random_range(1.0..w - 1.0), rng.random_range(0.2..0.6));
                holes.push(rect(x0, cut));
                holes.push(rect(cut + gap, x0 + w + gap));
            } else {
                holes.push(rect(x0, x0 + w));
            }
        }
    }
    // keep the buildings that do not touch or overlap earlier ones (0.1 m apart at least)
    let mut kept: Vec<Vec<DVec2>> = Vec::new();
    for h in holes {
        let (lo, hi) = (h[0], h[2]);
        let clear = kept.iter().all(|k| lo.x > k[2].x + 0.15 || hi.x < k[0].x - 0.15 || lo.y > k[2].y + 0.15 || hi.y < k[0].y - 0.15);
        if clear && hi.x < 59.5 && hi.y < 59.5 {
            kept.push(h);
        }
    }
    Area { outer, holes: kept }
}

fn random_point(area: &Area, rng: &mut Xoshiro256PlusPlus, clearance: f64) -> DVec2 {
    let segs = area.segments();
    loop {
        let p = DVec2::new(rng.random_range(0.0..60.0), rng.random_range(0.0..60.0));
        if walkable(area, p) && segs.iter().all(|&(a, b)| dist_to_segment(a, b, p) >= clearance) {
            return p;
        }
    }
}

fn length(pts: &[DVec2]) -> f64 {
    pts.windows(2).map(|w| (w[1] - w[0]).length()).sum()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Radius 0: the funnel over the corridor `find_corridor` returns is the
    /// Euclidean shortest path of the visibility graph, to 1e-6 relative.
    #[test]
    fn funnel_is_the_exact_shortest_path(seed in 0u64..1_000_000) {
        let area = random_area(seed);
        let (o, hs) = area.as_f32();
        // the oracle sees the same (f32-rounded) rings as the mesh
        let area = Area { outer: o.iter().map(|p| p.as_dvec2()).collect(), holes: hs.iter().map(|h| h.iter().map(|p| p.as_dvec2()).collect()).collect() };
        let mesh = NavMesh::build(&o, &hs, seed % 3 != 0).unwrap();
        let f = QueryFilter::uniform(mesh.len());
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x5eed);
        for _ in 0..6 {
            let (s, g) = (random_point(&area, &mut rng, 0.0), random_point(&area, &mut rng, 0.0));
            let c = find_corridor(&mesh, s, g, &f).unwrap();
            prop_assert!(!c.partial);
            let pts = smooth(Method::Funnel, &c, 0.0);
            let best = visibility_graph_length(&area, s, g);
            let got = length(&pts);
            prop_assert!((got - best).abs() <= 1e-6 * best.max(1.0), "seed {seed}: funnel {got} vs visibility graph {best} ({s} → {g})");
            prop_assert!((c.cost - best).abs() <= 1e-6 * best.max(1.0), "search length {} vs {best}", c.cost);
        }
    }

    /// Radius r > 0: every method's path on the eroded mesh keeps at least
    /// r − 1 mm from every wall and never leaves the walkable area.
    #[test]
    fn eroded_paths_keep_the_radius_from_every_wall(seed in 0u64..1_000_000) {
        let area = random_area(seed);
        let (o, hs) = area.as_f32();
        let area = Area { outer: o.iter().map(|p| p.as_dvec2()).collect(), holes: hs.iter().map(|h| h.iter().map(|p| p.as_dvec2()).collect()).collect() };
        let segs = area.segments();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0xc1ea);
        let r = [0.2, 0.25, 0.3][(seed % 3) as usize];
        let mesh = NavMesh::eroded(&o, &hs, r).unwrap();
        prop_assert!(mesh.radius == r);
        let f = QueryFilter::uniform(mesh.len());
        for _ in 0..6 {
            let (s, g) = (random_point(&area, &mut rng, r), random_point(&area, &mut rng, r));
            let Ok(c) = find_corridor(&mesh, s, g, &f) else { continue };
            // the methods' own paths on the mesh, and the same with their turns at
            // the mitred corners rounded (what the agents walk)
            for (m, pts) in [Method::Funnel, Method::Midpoint, Method::MinRotation].into_iter().flat_map(|m| [(m, smooth(m, &c, 0.0)), (m, mesh.path(m, &c, r))]) {
                for w in pts.windows(2) {
                    for k in 0..=40 {
                        let p = w[0].lerp(w[1], k as f64 / 40.0);
                        prop_assert!(walkable(&area, p), "{m:?} leaves the walkable area at {p}");
                        let d = segs.iter().map(|&(a, b)| dist_to_segment(a, b, p)).fold(f64::INFINITY, f64::min);
                        prop_assert!(d >= r - 1e-3, "seed {seed} {m:?}: {p} is {d} m from a wall (radius {r})");
                    }
                }
            }
        }
    }
}

#[test]
fn gaps_narrower_than_the_body_close_and_the_start_is_snapped() {
    // two rooms joined by a 0.4 m door: open at r = 0.15, closed at r = 0.25
    let sq = |x0: f32, y0: f32, x1: f32, y1: f32| vec![Vec2::new(x0, y0), Vec2::new(x1, y0), Vec2::new(x1, y1), Vec2::new(x0, y1)];
    let outer = sq(0.0, 0.0, 10.0, 4.0);
    let wall = [sq(4.9, 0.0001, 5.1, 1.8), sq(4.9, 2.2, 5.1, 3.9999)];
    let (a, b) = (DVec2::new(1.0, 2.0), DVec2::new(9.0, 2.0));
    let open = NavMesh::eroded(&outer, &wall, 0.15).unwrap();
    let c = find_corridor(&open, a, b, &QueryFilter::uniform(open.len())).unwrap();
    assert!(!c.partial && (c.cost - 8.0).abs() < 1e-6, "through the door: {}", c.cost);
    let closed = NavMesh::eroded(&outer, &wall, 0.25).unwrap();
    let c = find_corridor(&closed, a, b, &QueryFilter::uniform(closed.len())).unwrap();
    assert!(c.partial, "a 0.4 m door lets a 0.5 m body through");
    // it ends in the door's mouth, on the wall's face offset by the radius (the
    // mitred offsets of the door's corners meet there), clear of the corners
    let corner = (c.end - DVec2::new(4.9, 1.8)).length().min((c.end - DVec2::new(4.9, 2.2)).length());
    assert!(
        (c.end.x - 4.65).abs() < 1e-3 && (c.end.y - 2.0).abs() < 1e-3 && corner >= 0.25,
        "ends at {}, {corner} m from the door's corners",
        c.end
    );
    // 0.1 m from the west wall: moved onto the mesh, 0.25 m from it
    let c = find_corridor(&closed, DVec2::new(0.1, 2.0), a, &QueryFilter::uniform(closed.len())).unwrap();
    assert!((c.start.y - 2.0).abs() < 1e-9 && (c.start.x - 0.25).abs() < 1e-3, "snapped to {}", c.start);
    // pressed into the room's corner: moved onto the eroded corner, √2 r out
    let c = find_corridor(&closed, DVec2::new(0.02, 0.02), a, &QueryFilter::uniform(closed.len())).unwrap();
    assert!((c.start - DVec2::new(0.25, 0.25)).length() < 1e-3, "snapped to {}", c.start);
    // farther than √2 r from the mesh: an error, not a guess
    assert!(find_corridor(&closed, DVec2::new(-0.5, 2.0), a, &QueryFilter::uniform(closed.len())).is_err());
    // a body wider than every passage
    assert!(NavMesh::eroded(&sq(0.0, 0.0, 1.0, 0.3), &[], 0.2).is_err());
}

#[test]
fn costs_send_the_taut_path_round_the_other_side() {
    // a 20 m × 10 m yard with a 4 m × 4 m block in the middle; from west to east
    // the ways north and south of it are equally long
    let sq = |x0: f32, y0: f32, x1: f32, y1: f32| vec![Vec2::new(x0, y0), Vec2::new(x1, y0), Vec2::new(x1, y1), Vec2::new(x0, y1)];
    let mesh = NavMesh::from_polygons(&sq(0.0, 0.0, 20.0, 10.0), &[sq(8.0, 3.0, 12.0, 7.0)]).unwrap();
    let (s, g) = (DVec2::new(1.0, 5.2), DVec2::new(19.0, 5.2)); // north a little shorter
    let north = |c: &floodcrowd_core::nav::Corridor| smooth(Method::Funnel, c, 0.0).iter().any(|p| p.y > 6.9);
    let free = QueryFilter::uniform(mesh.len());
    let c = find_corridor(&mesh, s, g, &free).unwrap();
    assert!(north(&c));
    let exact = 2.0 * ((7.0f64).powi(2) + 1.8f64.powi(2)).sqrt() + 4.0;
    assert!((c.cost - exact).abs() < 1e-9, "{} vs {exact}", c.cost);
    // every polygon north of the block costs 1: effort doubles there, the south way wins
    let mut f = QueryFilter::uniform(mesh.len());
    for p in 0..mesh.len() {
        if mesh.centroids[p].y > 7.0 {
            f.cost[p] = 1.0;
        }
    }
    let c = find_corridor(&mesh, s, g, &f).unwrap();
    assert!(!north(&c), "round the crowded side: {:?}", smooth(Method::Funnel, &c, 0.0));
    let south = 2.0 * ((7.0f64).powi(2) + 2.2f64.powi(2)).sqrt() + 4.0;
    assert!((c.cost - south).abs() < 1e-9, "{} vs {south}", c.cost);
}

#[test]
fn buildings_may_touch_each_other_and_the_edge_of_the_area() {
    // terraced houses sharing a wall, and one on the area's east edge
    let sq = |x0: f32, y0: f32, x1: f32, y1: f32| vec![Vec2::new(x0, y0), Vec2::new(x1, y0), Vec2::new(x1, y1), Vec2::new(x0, y1)];
    let outer = sq(0.0, 0.0, 30.0, 20.0);
    let houses = [sq(5.0, 5.0, 10.0, 12.0), sq(10.0, 5.0, 15.0, 12.0), sq(25.0, 8.0, 30.0, 14.0)];
    assert!(NavMesh::from_polygons(&outer, &houses).is_err(), "the strict builder refuses touching holes");
    for r in [0.0, 0.25] {
        let mesh = NavMesh::from_area(&outer, &houses, r).unwrap();
        let f = QueryFilter::uniform(mesh.len());
        // around the terrace, not through its shared wall
        let c = find_corridor(&mesh, DVec2::new(2.0, 8.5), DVec2::new(20.0, 8.5), &f).unwrap();
        let pts = smooth(Method::Funnel, &c, 0.0);
        assert!(!c.partial && length(&pts) > 18.0 + 2.0, "r = {r}: {} m", length(&pts));
        assert!(pts.iter().all(|p| !(5.0..15.0).contains(&p.x) || !(5.0..12.0).contains(&p.y)));
        assert!(mesh.locate(DVec2::new(27.0, 11.0)).is_none(), "the edge house is not walkable");
    }
}
