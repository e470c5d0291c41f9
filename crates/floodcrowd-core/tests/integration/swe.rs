//! The shallow-water backend (issue 16) against exact properties and analytic
//! solutions: lake at rest, volume, Ritter's dam break, determinism.
use floodcrowd_core::swe::{Hydrograph, ShallowWater, SideBc, SweParams};

fn params(second: bool) -> SweParams {
    SweParams { second_order: second, ..SweParams::default() }
}

/// A channel `nx × ny` of cell `dx` over a flat bed.
fn channel(nx: usize, ny: usize, dx: f64, second: bool) -> ShallowWater {
    ShallowWater::new(params(second), nx, ny, dx, [0.0, 0.0], vec![0.0; nx * ny]).unwrap()
}

fn max_speed(w: &ShallowWater) -> f64 {
    (0..w.h.len()).filter(|&k| w.h[k] > w.params.dry_depth).map(|k| (w.hu[k].powi(2) + w.hv[k].powi(2)).sqrt() / w.h[k]).fold(0.0, f64::max)
}

#[test]
fn a_lake_at_rest_stays_at_rest_over_a_bumpy_bed_with_islands() {
    for second in [false, true] {
        let (nx, ny, dx) = (60, 40, 0.5);
        let bed: Vec<f64> = (0..nx * ny)
            .map(|k| {
                let (x, y) = ((k % nx) as f64 * dx, (k / nx) as f64 * dx);
                // bumps, two of them above the surface (islands), and a building
                0.6 * (-((x - 8.0).powi(2) + (y - 10.0).powi(2)) / 4.0).exp()
                    + 1.4 * (-((x - 20.0).powi(2) + (y - 6.0).powi(2)) / 3.0).exp()
                    + 0.3 * (0.7 * x).sin() * (0.5 * y).cos()
            })
            .collect();
        let mut w = ShallowWater::new(params(second), nx, ny, dx, [0.0, 0.0], bed).unwrap();
        for k in 0..nx * ny {
            let (i, j) = (k % nx, k / nx);
            w.blocked[k] = (40..46).contains(&i) && (20..30).contains(&j);
        }
        w.fill_to_level(0.8);
        let v0 = w.volume();
        for _ in 0..400 {
            w.step(f64::INFINITY);
        }
        assert!(max_speed(&w) < 1e-10, "second order {second}: {} m/s", max_speed(&w));
        assert!((w.volume() - v0).abs() < 1e-10 * v0);
    }
}

#[test]
fn a_closed_box_keeps_its_volume_through_a_dam_break() {
    let mut w = channel(80, 6, 0.05, true);
    for k in 0..w.h.len() {
        w.h[k] = if k % 80 < 30 { 0.4 } else { 0.02 };
    }
    let v0 = w.volume();
    w.advance_to(3.0);
    assert!((w.volume() - v0).abs() < 1e-12 * v0, "{} vs {v0}", w.volume());
    assert_eq!(w.budget.boundary_in + w.budget.boundary_out, 0.0);
    assert!(w.budget.clipped < 1e-12 * v0);
}

/// Ritter (1892): the depth of a dam break on a dry bed at time t [m].
fn ritter(x: f64, x0: f64, h0: f64, t: f64, g: f64) -> f64 {
    let c0 = (g * h0).sqrt();
    let xi = (x - x0) / t;
    if xi <= -c0 {
        h0
    } else if xi >= 2.0 * c0 {
        0.0
    } else {
        (2.0 * c0 - xi).powi(2) / (9.0 * g)
    }
}

fn ritter_l1(nx: usize) -> f64 {
    let (len, h0, t) = (100.0, 1.0, 4.0);
    let dx = len / nx as f64;
    let mut w = channel(nx, 3, dx, true);
    for k in 0..w.h.len() {
        let x = (k % nx) as f64 * dx + 0.5 * dx;
        w.h[k] = if x < 50.0 { h0 } else { 0.0 };
    }
    w.advance_to(t);
    let g = w.params.gravity;
    let row = nx; // the middle row
    (0..nx).map(|i| (w.h[row + i] - ritter(i as f64 * dx + 0.5 * dx, 50.0, h0, t, g)).abs() * dx).sum::<f64>() / (len * 0.5 * h0)
}

#[test]
fn ritters_dam_break_converges_to_the_analytic_depth() {
    let (e1, e2) = (ritter_l1(200), ritter_l1(800));
    assert!(e2 < 0.01, "L1 error at 800 cells: {e2}");
    assert!(e2 < 0.5 * e1, "no convergence: {e1} → {e2}");
}

#[test]
fn an_inflow_hydrograph_brings_its_volume_and_the_outflow_counts_what_leaves() {
    let mut w = channel(50, 4, 1.0, true);
    w.boundaries.west = SideBc::Inflow { discharge: Hydrograph(vec![(0.0, 2.0), (20.0, 2.0)]) };
    w.boundaries.east = SideBc::Outflow;
    w.advance_to(40.0);
    let b = w.budget;
    assert!((b.boundary_in - 80.0).abs() < 0.02 * 80.0, "in {} m³ against 80", b.boundary_in);
    assert!(b.clipped < 1e-6 * b.boundary_in, "clipped {} m³", b.clipped);
    let expected = b.boundary_in - b.boundary_out + b.clipped;
    assert!((w.volume() - expected).abs() < 1e-9 * b.boundary_in, "volume {} against {expected} ({b:?})", w.volume());
}

#[test]
fn a_run_is_the_same_on_one_thread_and_on_two() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut w = channel(64, 32, 0.25, true);
            w.params.manning = 0.03;
            for k in 0..w.h.len() {
                let (i, j) = (k % 64, k / 64);
                w.h[k] = if (i as f64 - 20.0).hypot(j as f64 - 16.0) < 8.0 { 1.0 } else { 0.1 };
            }
            w.advance_to(2.0);
            (w.h, w.hu, w.hv, w.steps)
        })
    };
    assert!(run(1) == run(2));
}

#[test]
fn a_level_side_floods_a_dry_channel_without_overshoot() {
    // west side held at 1 m over a dry bed: the step follows the wave the side
    // sends in, so no cell ever exceeds the level
    let mut w = channel(100, 3, 1.0, true);
    w.boundaries.west = SideBc::Level { level: Hydrograph(vec![(0.0, 1.0)]) };
    w.advance_to(10.0);
    let hmax = w.h.iter().cloned().fold(0.0, f64::max);
    assert!(hmax <= 1.0 + 1e-9, "deepest {hmax} m under a 1 m level");
    let b = w.budget;
    assert!(b.clipped < 1e-9 * b.boundary_in.max(1.0), "{b:?}");
    assert!((w.volume() - (b.boundary_in - b.boundary_out + b.clipped)).abs() < 1e-9 * b.boundary_in);
    // a level held at the boundary passes at most the critical discharge of that depth, √g h^{3/2}
    let q = w.hu[100] + 0.0;
    assert!(q > 0.5 && q <= (9.81f64).sqrt() * 1.0 + 1e-6, "unit discharge {q} m²/s through the level side");
}
