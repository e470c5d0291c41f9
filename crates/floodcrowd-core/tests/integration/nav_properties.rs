//! Property tests of the navigation layer over random maps (issue 3).
use floodcrowd_core::nav::astar::{dijkstra_cost, find_corridor, least_effort_corridor, path_effort};
use floodcrowd_core::nav::metrics::measure;
use floodcrowd_core::nav::smoothing::{shrunk_portals, smooth, Method};
use floodcrowd_core::nav::{Corridor, NavMesh, QueryFilter};
use glam::{DVec2, Vec2};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// A square field `[0, 60]²` with up to 12 non-overlapping rectangular obstacles
/// on a jittered 4 × 4 layout (so the walkable area stays connected); odd seeds
/// keep the bare triangles, even seeds merge them into convex polygons.
fn random_map(seed: u64) -> NavMesh {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let outer = vec![Vec2::new(0.0, 0.0), Vec2::new(60.0, 0.0), Vec2::new(60.0, 60.0), Vec2::new(0.0, 60.0)];
    let mut holes = Vec::new();
    for i in 0..4 {
        for j in 0..4 {
            if rng.random_range(0.0..1.0) < 0.25 {
                continue;
            }
            let (cx, cy) = (7.5 + 15.0 * i as f32 + rng.random_range(-2.0..2.0), 7.5 + 15.0 * j as f32 + rng.random_range(-2.0..2.0));
            let (w, h) = (rng.random_range(2.0..8.0), rng.random_range(2.0..8.0));
            holes.push(vec![
                Vec2::new(cx - w / 2.0, cy - h / 2.0),
                Vec2::new(cx + w / 2.0, cy - h / 2.0),
                Vec2::new(cx + w / 2.0, cy + h / 2.0),
                Vec2::new(cx - w / 2.0, cy + h / 2.0),
            ]);
        }
    }
    NavMesh::build(&outer, &holes, seed.is_multiple_of(2)).expect("valid random map")
}

fn random_walkable(mesh: &NavMesh, rng: &mut Xoshiro256PlusPlus) -> DVec2 {
    loop {
        let p = DVec2::new(rng.random_range(0.5..59.5), rng.random_range(0.5..59.5));
        if mesh.locate(p).is_some() {
            return p;
        }
    }
}

fn inside_walkable(mesh: &NavMesh, p: DVec2) -> bool {
    (0..mesh.len()).any(|t| mesh.polygon_contains(t, p, 1e-6))
}

/// Where segment `p-q` meets segment `a-b` (inclusive, 1e-9 tolerance).
fn crossing_point(p: DVec2, q: DVec2, a: DVec2, b: DVec2) -> Option<DVec2> {
    let (r, s) = (q - p, b - a);
    let den = r.perp_dot(s);
    if den.abs() < 1e-15 {
        return None;
    }
    let t = (a - p).perp_dot(s) / den;
    let u = (a - p).perp_dot(r) / den;
    ((-1e-9..=1.0 + 1e-9).contains(&t) && (-1e-9..=1.0 + 1e-9).contains(&u)).then(|| a + s * u.clamp(0.0, 1.0))
}

/// Shortest path through the shrunk portals in order, by brute force over the
/// visibility graph of start, portal end points and goal.
fn visibility_shortest(c: &Corridor, radius: f64) -> f64 {
    let e = shrunk_portals(c, radius);
    // nodes: (point, portal index it lies on); start at -1, goal at n
    let n = e.len() as i64;
    let mut nodes = vec![(c.start, -1i64)];
    for (i, &(l, r)) in e.iter().enumerate() {
        nodes.push((l, i as i64));
        nodes.push((r, i as i64));
    }
    nodes.push((c.end, n));
    let crosses = |p: DVec2, q: DVec2, a: DVec2, b: DVec2| {
        let (r, s) = (q - p, b - a);
        let den = r.perp_dot(s);
        if den.abs() < 1e-15 {
            return s.length_squared() < 1e-24 && (a - p).perp_dot(r).abs() < 1e-9;
        }
        let t = (a - p).perp_dot(s) / den;
        let u = (a - p).perp_dot(r) / den;
        (-1e-9..=1.0 + 1e-9).contains(&t) && (-1e-9..=1.0 + 1e-9).contains(&u)
    };
    let mut dist = vec![f64::INFINITY; nodes.len()];
    dist[0] = 0.0;
    // nodes are in portal order, so one forward sweep is a DAG shortest path
    for a in 0..nodes.len() {
        if !dist[a].is_finite() {
            continue;
        }
        for b in (a + 1)..nodes.len() {
            let (pa, ia) = nodes[a];
            let (pb, ib) = nodes[b];
            if ib <= ia {
                continue;
            }
            let visible = ((ia + 1)..ib).all(|k| crosses(pa, pb, e[k as usize].0, e[k as usize].1));
            if visible {
                dist[b] = dist[b].min(dist[a] + (pb - pa).length());
            }
        }
    }
    *dist.last().unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn merged_polygons_are_convex_and_cover_the_triangles(seed in 0u64..1_000_000) {
        let mesh = random_map(seed & !1);
        let tri_area: f64 = mesh.triangles.iter().map(|t| {
            let [a, b, c] = t.map(|v| mesh.vertices[v as usize]);
            0.5 * (b - a).perp_dot(c - a)
        }).sum();
        let poly_area: f64 = mesh.areas.iter().sum();
        prop_assert!((tri_area - poly_area).abs() < 1e-9 * tri_area, "areas {tri_area} vs {poly_area}");
        prop_assert!(mesh.len() < mesh.triangles.len(), "{} polygons from {} triangles", mesh.len(), mesh.triangles.len());
        for p in 0..mesh.len() {
            let c: Vec<DVec2> = mesh.corners(p).collect();
            let n = c.len();
            for i in 0..n {
                prop_assert!((c[(i + 1) % n] - c[i]).perp_dot(c[(i + 2) % n] - c[(i + 1) % n]) >= -1e-9, "polygon {p} is not convex");
            }
            prop_assert!(mesh.polygon_contains(p, mesh.centroids[p], 0.0));
        }
        for (t, tri) in mesh.triangles.iter().enumerate() {
            let p = mesh.triangle_polygon[t] as usize;
            for &v in tri {
                prop_assert!(mesh.polygon_contains(p, mesh.vertices[v as usize], 1e-9));
            }
        }
        // adjacency is symmetric and twins are the same segment reversed
        for e in 0..mesh.edge_neighbor.len() {
            if mesh.edge_neighbor[e] >= 0 {
                let f = mesh.edge_twin[e] as usize;
                prop_assert_eq!(mesh.edge_twin[f] as usize, e);
                prop_assert_eq!(mesh.edge_neighbor[f] as u32, mesh.edge_poly[e]);
                let ((a, b), (c, d)) = (mesh.edge(e), mesh.edge(f));
                prop_assert!(a == d && b == c);
            }
        }
    }

    #[test]
    fn locate_equals_a_linear_scan(seed in 0u64..1_000_000) {
        let mesh = random_map(seed);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0xABCD);
        for _ in 0..200 {
            let p = DVec2::new(rng.random_range(-1.0..61.0), rng.random_range(-1.0..61.0));
            prop_assert_eq!(mesh.locate(p), mesh.locate_linear(p));
        }
    }

    #[test]
    fn astar_cost_equals_dijkstra_on_random_costs(seed in 0u64..1_000_000) {
        let mesh = random_map(seed);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x1234);
        let mut f = QueryFilter::uniform(mesh.len());
        for c in f.cost.iter_mut() {
            *c = if rng.random_range(0.0..1.0) < 0.3 { rng.random_range(0.0..5.0) } else { 0.0 };
        }
        for _ in 0..5 {
            let (s, g) = (random_walkable(&mesh, &mut rng), random_walkable(&mesh, &mut rng));
            let c = least_effort_corridor(&mesh, s, g, &f).unwrap();
            let oracle = dijkstra_cost(&mesh, s, g, &f).unwrap().unwrap();
            prop_assert!(!c.partial);
            prop_assert!((c.cost - oracle).abs() <= 1e-9 * oracle.max(1.0), "A* {} vs Dijkstra {}", c.cost, oracle);
            // the route agents take is never more effort than that corridor's funnel path,
            // nor less than the Euclidean shortest path
            let route = find_corridor(&mesh, s, g, &f).unwrap();
            let funnel_effort = path_effort(&f, &c, &smooth(Method::Funnel, &c, 0.0));
            let route_effort = path_effort(&f, &route, &smooth(Method::Funnel, &route, 0.0));
            prop_assert!((route.cost - route_effort).abs() <= 1e-6 * route_effort, "reported {} vs its path {}", route.cost, route_effort);
            prop_assert!(route_effort <= funnel_effort + 1e-9 * funnel_effort, "route {route_effort} vs A* corridor {funnel_effort}");
            let shortest = find_corridor(&mesh, s, g, &QueryFilter { cost: vec![0.0; mesh.len()], passable: f.passable.clone() }).unwrap().cost;
            prop_assert!(route_effort >= shortest - 1e-9 * shortest);
        }
    }

    #[test]
    fn paths_start_end_stay_inside_and_funnel_is_shortest(seed in 0u64..1_000_000) {
        let mesh = random_map(seed);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x77);
        let f = QueryFilter::uniform(mesh.len());
        for _ in 0..4 {
            let (s, g) = (random_walkable(&mesh, &mut rng), random_walkable(&mesh, &mut rng));
            let c = find_corridor(&mesh, s, g, &f).unwrap();
            let radius = 0.25;
            let mut lengths = Vec::new();
            for m in [Method::Funnel, Method::Midpoint, Method::MinRotation] {
                let pts = smooth(m, &c, radius);
                prop_assert!((pts[0] - s).length() < 1e-12, "{m:?} starts at {}", pts[0]);
                prop_assert!((*pts.last().unwrap() - g).length() < 1e-12, "{m:?} ends at {}", pts.last().unwrap());
                for w in pts.windows(2) {
                    for k in 0..=20 {
                        let p = w[0].lerp(w[1], k as f64 / 20.0);
                        prop_assert!(inside_walkable(&mesh, p), "{m:?}: {p} leaves the walkable area");
                    }
                }
                lengths.push(measure(&mesh, &pts).length);
                // radius clearance where the corridor allows it: every portal at least 2r wide
                // is crossed at least r from both of its ends
                for &(l, r) in &c.portals {
                    if (r - l).length() < 2.0 * radius {
                        continue;
                    }
                    let hit = pts.windows(2).find_map(|w| crossing_point(w[0], w[1], l, r));
                    let q = hit.ok_or_else(|| TestCaseError::fail(format!("{m:?} does not cross portal {l}-{r}")))?;
                    prop_assert!((q - l).length() >= radius - 1e-6 && (q - r).length() >= radius - 1e-6,
                        "{m:?} crosses portal {l}-{r} at {q}, closer than {radius} m to an end");
                }
            }
            prop_assert!(lengths[0] <= lengths[1] + 1e-9 && lengths[0] <= lengths[2] + 1e-9, "funnel {:?}", lengths);
            let best = visibility_shortest(&c, radius);
            prop_assert!((lengths[0] - best).abs() <= 1e-6, "funnel {} vs visibility graph {}", lengths[0], best);
        }
    }
}

#[test]
fn unreachable_goal_gives_a_partial_corridor() {
    let mesh = random_map(3);
    let mut f = QueryFilter::uniform(mesh.len());
    let g = DVec2::new(59.0, 59.0);
    let gt = mesh.locate(g).unwrap();
    f.passable[gt] = false;
    let c = find_corridor(&mesh, DVec2::new(1.0, 1.0), g, &f).unwrap();
    assert!(c.partial);
    assert!(!c.polygons.contains(&gt));
    assert!(dijkstra_cost(&mesh, DVec2::new(1.0, 1.0), g, &f).unwrap().is_none());
    // it ends in a polygon next to the blocked one, as close to the goal as the walkable area allows
    assert!((c.end - g).length() < 5.0, "ends at {}", c.end);
}

#[test]
fn invalid_rings_are_rejected_with_their_reason() {
    let sq = |x0: f32, y0: f32, s: f32| vec![Vec2::new(x0, y0), Vec2::new(x0 + s, y0), Vec2::new(x0 + s, y0 + s), Vec2::new(x0, y0 + s)];
    let outer = sq(0.0, 0.0, 10.0);
    let bow = vec![Vec2::new(0.0, 0.0), Vec2::new(10.0, 5.0), Vec2::new(10.0, 0.0), Vec2::new(0.0, 10.0)];
    assert!(NavMesh::from_polygons(&bow, &[]).unwrap_err().to_string().contains("self-intersecting"));
    assert!(NavMesh::from_polygons(&outer, &[sq(8.0, 8.0, 4.0)]).unwrap_err().to_string().contains("not inside"));
    assert!(NavMesh::from_polygons(&outer, &[sq(2.0, 2.0, 3.0), sq(4.0, 4.0, 3.0)]).unwrap_err().to_string().contains("overlap"));
    let flat = vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(2.0, 0.0)];
    assert!(NavMesh::from_polygons(&flat, &[]).unwrap_err().to_string().contains("degenerate"));
}

#[test]
fn min_rotation_goes_straight_when_the_goal_is_visible_and_turns_at_a_bend() {
    // an L-shaped corridor
    let outer = vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(20.0, 0.0),
        Vec2::new(20.0, 20.0),
        Vec2::new(16.0, 20.0),
        Vec2::new(16.0, 4.0),
        Vec2::new(0.0, 4.0),
    ];
    // Measured 2026-12-13 (rotation min_rotation / midpoint / funnel, rad): merged
    // polygons 1.332 / 1.571 / 1.332, bare triangles 2.122 / 1.571 / 1.332: on the
    // finer corridor the paper's claim of least rotation does not hold.
    for merge in [true, false] {
        let mesh = NavMesh::build(&outer, &[], merge).unwrap();
        let f = QueryFilter::uniform(mesh.len());
        // along the first leg the goal is in sight: one straight segment
        let c = find_corridor(&mesh, DVec2::new(1.0, 2.0), DVec2::new(15.0, 2.5), &f).unwrap();
        assert_eq!(smooth(Method::MinRotation, &c, 0.25), vec![DVec2::new(1.0, 2.0), DVec2::new(15.0, 2.5)]);
        // round the bend it must turn; the taut string turns the least any path
        // through the corridor can, and no method beats it on length
        let c = find_corridor(&mesh, DVec2::new(1.0, 2.0), DVec2::new(18.0, 19.0), &f).unwrap();
        let mr = measure(&mesh, &smooth(Method::MinRotation, &c, 0.25));
        let mp = measure(&mesh, &smooth(Method::Midpoint, &c, 0.25));
        let fu = measure(&mesh, &smooth(Method::Funnel, &c, 0.25));
        eprintln!(
            "merge {merge}: rotation min_rotation {:.3}, midpoint {:.3}, funnel {:.3} rad",
            mr.total_rotation, mp.total_rotation, fu.total_rotation
        );
        assert!(mr.turns >= 1 && fu.turns >= 1);
        assert!(mr.total_rotation >= fu.total_rotation - 1e-9 && mp.total_rotation >= fu.total_rotation - 1e-9);
        assert!(fu.total_rotation > 1.0, "the bend forces a turn");
        assert!(fu.length <= mr.length + 1e-9 && fu.length <= mp.length + 1e-9);
    }
}
