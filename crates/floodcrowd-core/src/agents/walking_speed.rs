//! Walking speed in floodwater (REFERENCES §2): the specific force per unit
//! width `M = v² d / g + d² / 2` [m²] (Ishigaki et al.) and the speed law
//! `v = α M^β` of Bernardini et al. 2020 by age group, with the rules of the
//! Shirvani et al. simulator: no reduction below 0.2 m of depth, never faster
//! than the dry speed, and 1.6% slower per year above 68 (Dobbs et al. 1993).
//! The law was fitted in still water over 0.2–0.7 m; deeper or faster water uses
//! the same formula (a person there is usually already unstable by Xia 2014).

/// Gravity [m/s²].
const G: f64 = 9.81;

/// `M = v² d / g + d² / 2` [m²] for depth `d` [m] and flow speed `v` [m/s].
pub fn specific_force(d: f64, v: f64) -> f64 {
    v * v * d / G + 0.5 * d * d
}

/// Bernardini et al. 2020 walking coefficients (α, β) for an age [years].
pub fn bernardini_walking(age: f64) -> (f64, f64) {
    match age {
        a if a < 21.0 => (0.54, -0.07),
        a if a < 29.0 => (0.36, -0.13),
        a if a < 37.0 => (0.35, -0.19),
        a if a < 45.0 => (0.43, -0.13),
        a if a < 53.0 => (0.57, -0.03),
        a if a < 61.0 => (0.32, -0.17),
        _ => (0.16, -0.43),
    }
}

/// Walking speed [m/s] of a person with dry speed `v_dry` [m/s] and `age`
/// [years] in water `d` [m] deep flowing at `v` [m/s].
pub fn walking_speed(v_dry: f64, age: f64, d: f64, v: f64) -> f64 {
    if d < 0.2 {
        return v_dry;
    }
    let (a, b) = bernardini_walking(age);
    let mut s = (a * specific_force(d, v).powf(b)).min(v_dry);
    if age > 68.0 {
        s /= 1.0 + 0.016 * (age - 68.0);
    }
    s
}

/// The older law `v = 0.53 M^−0.19` (Ishigaki et al. 2009 via Postacchini 2018).
pub fn ishigaki_speed(d: f64, v: f64) -> f64 {
    0.53 * specific_force(d, v).powf(-0.19)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_the_reference_values() {
        // REFERENCES §2.2: 1.11 m/s at 0.2 m, 0.86 at 0.4 m, 0.73 at 0.6 m in still water
        for (d, want) in [(0.2, 1.11), (0.4, 0.86), (0.6, 0.73)] {
            assert!((ishigaki_speed(d, 0.0) - want).abs() < 0.006, "{d}: {}", ishigaki_speed(d, 0.0));
        }
        assert!((specific_force(0.5, 2.0) - (4.0 * 0.5 / 9.81 + 0.125)).abs() < 1e-12);
    }

    #[test]
    fn speed_rules_hold() {
        // dry below 0.2 m, capped at the dry speed, slower in deeper and faster water
        assert_eq!(walking_speed(1.34, 30.0, 0.1, 1.0), 1.34);
        assert!(walking_speed(1.34, 30.0, 0.2, 0.0) <= 1.34);
        assert!(walking_speed(1.34, 30.0, 0.6, 0.0) < walking_speed(1.34, 30.0, 0.3, 0.0));
        assert!(walking_speed(1.34, 30.0, 0.4, 1.5) < walking_speed(1.34, 30.0, 0.4, 0.0));
        // age beyond 68 slows by 1.6 % per year
        let a = walking_speed(1.2, 68.0, 0.4, 0.0);
        let b = walking_speed(1.2, 78.0, 0.4, 0.0);
        assert!((b - a / 1.16).abs() < 1e-12);
    }
}
