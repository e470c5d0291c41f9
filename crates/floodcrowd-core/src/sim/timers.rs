//! Per-stage wall-clock timers (SPEC §S11: every stage is timed, and the
//! timings go into the run metadata).

use std::time::Instant;

/// Accumulated seconds per named stage, in first-seen order.
#[derive(Debug, Clone, Default)]
pub struct StageTimers {
    /// `(stage, seconds)` pairs.
    pub totals: Vec<(&'static str, f64)>,
}

/// A running lap clock.
pub struct Lap(Instant);

impl StageTimers {
    /// Start a lap clock.
    pub fn start() -> Lap {
        Lap(Instant::now())
    }

    fn add(&mut self, name: &'static str, secs: f64) {
        match self.totals.iter_mut().find(|(n, _)| *n == name) {
            Some((_, s)) => *s += secs,
            None => self.totals.push((name, secs)),
        }
    }
}

impl Lap {
    /// Charge the time since the last lap to `name`.
    pub fn lap(&mut self, timers: &mut StageTimers, name: &'static str) {
        let now = Instant::now();
        timers.add(name, (now - self.0).as_secs_f64());
        self.0 = now;
    }
}
