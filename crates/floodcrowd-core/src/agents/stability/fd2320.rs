//! The UK flood hazard rating (Defra/EA FD2320, FD2321; REFERENCES §1.3):
//! `HR = d (v + 0.5) + DF`, depth `d` [m], velocity `v` [m/s], debris factor `DF`.
//!
//! Convention (recorded in every output that uses it): DF from FD2321 Table 3.1
//! by land use; classes from FD2320 Table 4 with the Extreme threshold at 2.0
//! (FD2321 uses 2.5). Intervals are closed below: Low `HR < 0.75`, Moderate
//! `0.75 ≤ HR < 1.25`, Significant `1.25 ≤ HR ≤ 2.0`, Extreme `HR > 2.0`.

/// Land use, for the debris factor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LandUse {
    /// Pasture or arable land.
    Pasture,
    /// Woodland.
    Woodland,
    /// Urban areas (the default: the largest debris factor).
    #[default]
    Urban,
}

/// FD2321 Table 3.1: debris factor for depth `d` [m] and velocity `v` [m/s].
/// The table's rows are depth bands, the velocity only raises the middle band:
/// `d ≤ 0.25 m` → 0 whatever the speed (a film at 3 m/s carries no debris that
/// hurts); `0.25 < d ≤ 0.75 m` → pasture 0, woodland 0.5, urban 1, unless
/// `v > 2 m/s`; `d > 0.75 m` or (`d > 0.25 m` and `v > 2 m/s`) → 0.5, 1, 1.
pub fn debris_factor(d: f64, v: f64, land: LandUse) -> f64 {
    if d <= 0.25 {
        return 0.0;
    }
    let high = d > 0.75 || v > 2.0;
    match land {
        LandUse::Pasture => {
            if high {
                0.5
            } else {
                0.0
            }
        }
        LandUse::Woodland => {
            if high {
                1.0
            } else {
                0.5
            }
        }
        LandUse::Urban => 1.0,
    }
}

/// `HR = d (v + 0.5) + DF` [-]; 0 in dry conditions.
pub fn hazard_rating(d: f64, v: f64, land: LandUse) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    d * (v + 0.5) + debris_factor(d, v, land)
}

/// FD2320 Table 4 hazard classes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum HazardClass {
    /// "Caution": shallow flowing or deep standing water.
    Low,
    /// "Dangerous for some (i.e. children)".
    Moderate,
    /// "Dangerous for most people".
    Significant,
    /// "Dangerous for all".
    Extreme,
}

/// The class of a hazard rating.
pub fn hazard_class(hr: f64) -> HazardClass {
    if hr < 0.75 {
        HazardClass::Low
    } else if hr < 1.25 {
        HazardClass::Moderate
    } else if hr <= 2.0 {
        HazardClass::Significant
    } else {
        HazardClass::Extreme
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classes_are_right_at_their_boundaries() {
        let below = |x: f64| x - 1e-12;
        assert_eq!(hazard_class(0.0), HazardClass::Low);
        assert_eq!(hazard_class(below(0.75)), HazardClass::Low);
        assert_eq!(hazard_class(0.75), HazardClass::Moderate);
        assert_eq!(hazard_class(below(1.25)), HazardClass::Moderate);
        assert_eq!(hazard_class(1.25), HazardClass::Significant);
        assert_eq!(hazard_class(2.0), HazardClass::Significant);
        assert_eq!(hazard_class(2.0 + 1e-12), HazardClass::Extreme);
    }

    #[test]
    fn rating_follows_the_formula_and_debris_table() {
        // 0.2 m at 1 m/s on pasture: no debris, HR = 0.3
        assert!((hazard_rating(0.2, 1.0, LandUse::Pasture) - 0.3).abs() < 1e-12);
        // 0.5 m at 1 m/s: woodland DF 0.5, urban DF 1
        assert!((hazard_rating(0.5, 1.0, LandUse::Woodland) - 1.25).abs() < 1e-12);
        assert!((hazard_rating(0.5, 1.0, LandUse::Urban) - 1.75).abs() < 1e-12);
        // deep or fast: pasture DF 0.5
        assert!((debris_factor(0.8, 0.1, LandUse::Pasture) - 0.5).abs() < 1e-12);
        assert!((debris_factor(0.3, 2.5, LandUse::Pasture) - 0.5).abs() < 1e-12);
        // shallow water carries no debris factor at any speed (the depth band rules)
        for land in [LandUse::Pasture, LandUse::Woodland, LandUse::Urban] {
            assert_eq!(debris_factor(0.01, 2.1, land), 0.0);
            assert_eq!(debris_factor(0.25, 5.0, land), 0.0);
        }
        assert_eq!(debris_factor(0.5, 1.0, LandUse::Pasture), 0.0);
        assert_eq!(hazard_rating(0.0, 3.0, LandUse::Urban), 0.0);
        // still, shallow urban water is Low; 1 m at 1.5 m/s is Extreme
        assert_eq!(hazard_class(hazard_rating(0.2, 0.0, LandUse::Urban)), HazardClass::Low);
        assert_eq!(hazard_class(hazard_rating(1.0, 1.5, LandUse::Urban)), HazardClass::Extreme);
    }
}
