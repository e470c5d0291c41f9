//! Source terms applied after the flux update: Manning bed friction,
//! semi-implicit (the friction factor at the new discharge, so it never
//! reverses the flow: Toro 2001 §12; as LISFLOOD-FP and ANUGA treat it),
//! and rainfall.

use super::ShallowWater;
use rayon::prelude::*;

/// `q ← q / (1 + dt g n² |u| / h^{4/3})` in every wet cell.
pub fn manning(w: &mut ShallowWater, dt: f64) {
    let n = w.params.manning;
    if n <= 0.0 {
        return;
    }
    let (g, dry) = (w.params.gravity, w.params.dry_depth);
    let h = &w.h;
    w.hu.par_iter_mut().zip(w.hv.par_iter_mut()).enumerate().for_each(|(k, (qu, qv))| {
        let d = h[k];
        if d > dry {
            let speed = (*qu * *qu + *qv * *qv).sqrt() / d;
            let f = 1.0 + dt * g * n * n * speed / (d * d.cbrt()); // h^{4/3}
            *qu /= f;
            *qv /= f;
        }
    });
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
