//! Source terms applied after the flux update: Manning bed friction,
//! semi-implicit (the friction factor at the new discharge, so it never
//! reverses the flow: Toro 2001 §12; as LISFLOOD-FP and ANUGA treat it),
//! and rainfall.

use super::ShallowWater;
use rayon::prelude::*;

/// Cells per task of [`clip_and_friction`] (fixed, so that the clipped
/// volume is summed in the same order whatever the thread count).
const CHUNK: usize = 4096;

/// After a step, in one pass over the cells: round-off negative depths to
/// zero (the volume added is counted in the budget), dry cells still, then
/// Manning's friction `q ← q / (1 + dt g n² |u| / h^{4/3})` in every wet cell.
pub fn clip_and_friction(w: &mut ShallowWater, dt: f64) {
    let n = w.params.manning;
    let (g, dry) = (w.params.gravity, w.params.dry_depth);
    let added: Vec<f64> =
        w.h.par_chunks_mut(CHUNK)
            .zip(w.hu.par_chunks_mut(CHUNK))
            .zip(w.hv.par_chunks_mut(CHUNK))
            .map(|((h, hu), hv)| {
                let mut added = 0.0;
                for ((d, qu), qv) in h.iter_mut().zip(hu.iter_mut()).zip(hv.iter_mut()) {
                    if *d < 0.0 {
                        added -= *d;
                        *d = 0.0;
                    }
                    if *d <= dry {
                        (*qu, *qv) = (0.0, 0.0);
                    } else if n > 0.0 {
                        let speed = (*qu * *qu + *qv * *qv).sqrt() / *d;
                        let f = 1.0 + dt * g * n * n * speed / (*d * cbrt(*d)); // h^{4/3}
                        *qu /= f;
                        *qv /= f;
                    }
                }
                added
            })
            .collect();
    w.budget.clipped += added.iter().sum::<f64>() * w.cell * w.cell;
}

/// The cube root of a positive normal `x` to 1e-14 (relative): an exponent-thirds
/// first guess (within 4 %), then two Halley steps, each cubing the error
/// (`y ← y (y³ + 2x) / (2y³ + x)`). Twice as fast here as the soft-float
/// `cbrt` the toolchain links, and Manning's factor needs it in every wet cell.
#[inline]
pub fn cbrt(x: f64) -> f64 {
    debug_assert!(x > 0.0 && x.is_normal());
    let mut y = f64::from_bits(x.to_bits() / 3 + 0x2a9f_7893_782d_a1ce);
    for _ in 0..2 {
        let y3 = y * y * y;
        y *= (y3 + 2.0 * x) / (2.0 * y3 + x);
    }
    y
}

/// Rain over `[t, t + dt]` on every open cell (the rate [mm/h] at the step's start).
pub fn rain(w: &mut ShallowWater, t: f64, dt: f64) {
    let rate = w.rain.at(t) / 3.6e6; // mm/h → m/s
    if rate <= 0.0 {
        return;
    }
    let add = rate * dt;
    let mut cells = 0usize;
    for k in 0..w.h.len() {
        if !w.blocked[k] {
            w.h[k] += add;
            cells += 1;
        }
    }
    w.budget.rain += add * cells as f64 * w.cell * w.cell;
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_cube_root_to_1e_14() {
        // from the dry threshold to a 100 m column, and across exponent boundaries
        let mut worst: f64 = 0.0;
        let mut x = 1e-6;
        while x < 100.0 {
            for y in [x, x * 1.000_000_1, x * 0.999_999_9] {
                worst = worst.max((super::cbrt(y) / y.cbrt() - 1.0).abs());
            }
            x *= 1.013;
        }
        assert!(worst < 1e-14, "worst relative error {worst:e}");
    }
}
