//! Timing scratch for the shallow-water step (the scene of benchmarks/swe_vs_anuga.py).
use floodcrowd_core::swe::{ShallowWater, SweParams};
fn main() {
    let n: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(140);
    let dur: f64 = std::env::args().nth(2).map(|s| s.parse().unwrap()).unwrap_or(600.0);
    let l = 1000.0;
    let dx = l / n as f64;
    let bed: Vec<f64> = (0..n * n).map(|k| 0.001 * (l - ((k % n) as f64 + 0.5) * dx)).collect();
    let mut w = ShallowWater::new(SweParams { manning: 0.03, ..SweParams::default() }, n, n, dx, [0.0, 0.0], bed).unwrap();
    for k in 0..n * n {
        let x = ((k % n) as f64 + 0.5) * dx;
        w.h[k] = if x < 250.0 { 2.0 } else { 0.0 };
    }
    let t = std::time::Instant::now();
    w.advance_to(dur);
    let s = t.elapsed().as_secs_f64();
    println!("cells {} steps {} wall {s:.2} s cell-updates/s {:.3e}", n * n, w.steps, (n * n) as f64 * w.steps as f64 / s);
}
