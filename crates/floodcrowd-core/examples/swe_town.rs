//! Timing scratch for the shallow-water step: the scene of
//! benchmarks/swe_vs_anuga.py (a 1 km floodplain sloping east, a 2 m
//! reservoir on its west quarter, 20 square 30 m buildings, Manning 0.03).
//! Prints the step count, the wall time, cell-updates/s and a hash of the
//! final state (to check that a change to the kernel keeps the bits).
//!
//! `cargo run --release -p floodcrowd-core --example swe_town -- [cells per side] [seconds]`;
//! `WET=1` floods the whole plain (every cell wet from the start).
use floodcrowd_core::swe::{ShallowWater, SweParams};

fn main() {
    let n: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(140);
    let dur: f64 = std::env::args().nth(2).map(|s| s.parse().unwrap()).unwrap_or(600.0);
    let all_wet = std::env::var("WET").is_ok();
    let l = 1000.0;
    let dx = l / n as f64;
    // buildings from a fixed linear congruential sequence (not the benchmark's numpy draw)
    let mut s: u64 = 1;
    let mut rnd = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let blds: Vec<(f64, f64)> = (0..20).map(|_| (350.0 + 600.0 * rnd(), 50.0 + 900.0 * rnd())).collect();
    let bed: Vec<f64> = (0..n * n).map(|k| 0.001 * (l - ((k % n) as f64 + 0.5) * dx)).collect();
    let params = SweParams { manning: 0.03, ..SweParams::default() };
    let mut w = ShallowWater::new(params, n, n, dx, [0.0, 0.0], bed).unwrap();
    for k in 0..n * n {
        let (x, y) = (((k % n) as f64 + 0.5) * dx, ((k / n) as f64 + 0.5) * dx);
        w.blocked[k] = blds.iter().any(|&(bx, by)| (x - bx).abs() < 15.0 && (y - by).abs() < 15.0);
        w.h[k] = if (x < 250.0 || all_wet) && !w.blocked[k] { 2.0 } else { 0.0 };
    }
    let t0 = std::time::Instant::now();
    w.advance_to(dur);
    let wall = t0.elapsed().as_secs_f64();
    let hash = w.h.iter().chain(&w.hu).chain(&w.hv).fold(0u64, |a, x| a.rotate_left(5) ^ x.to_bits());
    let vol: f64 = w.h.iter().sum::<f64>() * dx * dx;
    let rate = (n * n) as f64 * w.steps as f64 / wall;
    println!("cells {} steps {} wall {wall:.3} s cell-updates/s {rate:.3e} volume {vol:.6} m3 hash {hash:016x}", n * n, w.steps);
}
