//! Walking speed in floodwater (REFERENCES §2): the specific force per unit
//! width `M = v² d / g + d² / 2` [m²] (Ishigaki et al.) and the speed law
//! `v = α M^β` of Bernardini et al. 2020 by age group.
//!
//! The coefficients are those of the Shirvani et al. simulator (REFERENCES §2.2,
//! `SahebSh/flood-pedestrian-simulator`, `functions.c`, `move`); Bernardini's own
//! table could not be read (issue 13 asked for the recheck: only the abstract is
//! reachable, and it says speed falls as depth and age rise). Decisions, so that
//! the law says what the paper reports (docs/agents.md, "Walking in water"):
//! - **13–20**: the source has no bin (its code sends them to the over-61 law);
//!   teenagers walk with the 21–28 law.
//! - **Ordered by age**: for ages from 13 on, the speed at any M is the lowest of
//!   the laws of the bins up to that age, so nobody walks faster than a younger
//!   person in the same water (the transcribed 61–68 law, `0.16 M^−0.43`, is
//!   faster than the 21–28 one below 0.4 m); 5–12-year-olds keep their own law.
//! - **Continuous in depth**: the law was fitted over 0.2–0.7 m; below 0.2 m the
//!   speed runs linearly from the dry speed at 0 m to the law's value at 0.2 m
//!   (the source jumped from the dry speed to the law at 0.2 m: 1.34 → 0.74 m/s).
//! - Never faster than the dry speed; 1.6 % slower per year above 68 (Dobbs et
//!   al. 1993). Deeper or faster water uses the same formula (a person there is
//!   usually already unstable by Xia 2014).

/// Gravity [m/s²].
const G: f64 = 9.81;

/// Depth below which the law is blended into the dry speed [m].
pub const LAW_FROM: f64 = 0.2;

/// `M = v² d / g + d² / 2` [m²] for depth `d` [m] and flow speed `v` [m/s].
pub fn specific_force(d: f64, v: f64) -> f64 {
    v * v * d / G + 0.5 * d * d
}

/// The age bins of the source: (from age [years], α, β) of the walking law.
const BINS: [(f64, f64, f64); 7] = [
    (21.0, 0.36, -0.13),
    (29.0, 0.35, -0.19),
    (37.0, 0.43, -0.13),
    (45.0, 0.57, -0.03),
    (53.0, 0.32, -0.17),
    (61.0, 0.16, -0.43),
    (f64::INFINITY, 0.0, 0.0),
];

/// Bernardini et al. 2020 walking coefficients (α, β) of the bin of an age
/// [years] as transcribed (children below 13: 5–12; 13–20: the 21–28 law).
pub fn bernardini_walking(age: f64) -> (f64, f64) {
    if age < 13.0 {
        return (0.54, -0.07);
    }
    let k = BINS.iter().rposition(|b| age >= b.0).unwrap_or(0);
    (BINS[k].1, BINS[k].2)
}

/// The law's speed [m/s] at specific force `m` [m²] for an age [years]: the
/// child law below 13, else the lowest law of the bins up to the age.
pub fn law_speed(age: f64, m: f64) -> f64 {
    if age < 13.0 {
        return 0.54 * m.powf(-0.07);
    }
    BINS.iter().take_while(|b| b.0 <= age.max(21.0)).map(|b| b.1 * m.powf(b.2)).fold(f64::INFINITY, f64::min)
}

/// Walking speed [m/s] of a person with dry speed `v_dry` [m/s] and `age`
/// [years] in water `d` [m] deep flowing at `v` [m/s].
pub fn walking_speed(v_dry: f64, age: f64, d: f64, v: f64) -> f64 {
    if d <= 0.0 {
        return v_dry;
    }
    let at = |depth: f64| {
        let mut s = law_speed(age, specific_force(depth, v)).min(v_dry);
        if age > 68.0 {
            s /= 1.0 + 0.016 * (age - 68.0);
        }
        s
    };
    if d < LAW_FROM {
        let s0 = at(LAW_FROM);
        return v_dry + (s0 - v_dry) * d / LAW_FROM;
    }
    at(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_specific_force_is_momentum_plus_pressure_per_unit_width() {
        // M = u² d / g + d² / 2 (per unit width and weight): 0.5 m at 2 m/s
        assert!((specific_force(0.5, 2.0) - (4.0 * 0.5 / 9.81 + 0.125)).abs() < 1e-12);
    }

    #[test]
    fn speed_is_continuous_in_depth_slower_in_deeper_faster_water_and_ordered_by_age() {
        // continuous in depth: no step larger than the slope allows (1 mm steps)
        for age in [8.0, 16.0, 25.0, 40.0, 65.0, 75.0] {
            let mut last = walking_speed(1.34, age, 0.0, 0.0);
            assert_eq!(last, 1.34);
            for k in 1..=1000 {
                let s = walking_speed(1.34, age, k as f64 * 1e-3, 0.0);
                assert!((s - last).abs() < 0.01, "age {age}: jump {last} -> {s} at {} m", k as f64 * 1e-3);
                assert!(s <= last + 1e-12, "age {age}: faster in deeper water at {} m", k as f64 * 1e-3);
                last = s;
            }
        }
        // in flowing water slower than in still water at the same depth
        assert!(walking_speed(1.34, 30.0, 0.4, 1.5) < walking_speed(1.34, 30.0, 0.4, 0.0));
        // from 13 on, never faster than a younger person in the same water (0.2–0.7 m, as fitted)
        for k in 0..=50 {
            let d = 0.2 + 0.01 * k as f64;
            let mut last = f64::INFINITY;
            for age in 13..=85 {
                let s = walking_speed(1.34, age as f64, d, 0.0);
                assert!(s <= last + 1e-12, "{age} y walks faster than {} y at {d} m", age - 1);
                last = s;
            }
        }
        // the transcribed laws where they are the lowest so far: 21–28 at 0.4 m is 0.36 M^−0.13
        let m = specific_force(0.4, 0.0);
        assert!((walking_speed(1.34, 25.0, 0.4, 0.0) - 0.36 * m.powf(-0.13)).abs() < 1e-12);
        assert_eq!(bernardini_walking(16.0), (0.36, -0.13));
        // age beyond 68 slows by 1.6 % per year
        let a = walking_speed(1.2, 68.0, 0.4, 0.0);
        let b = walking_speed(1.2, 78.0, 0.4, 0.0);
        assert!((b - a / 1.16).abs() < 1e-12);
    }
}
