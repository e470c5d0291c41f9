//! Xia, Falconer, Wang & Xiao (2014), "New criterion for the stability of a
//! human body in floodwaters", Journal of Hydraulic Research 52(1):93–104.
//! Incipient flow velocities for sliding and toppling of a body of height
//! `h_p` [m] and mass `m_p` [kg] in water of depth `h_f` [m]; Table 1
//! coefficients (model body), as reproduced in `../shared/REFERENCES.md` §1.1:
//!
//! `U_c,s = α_s (h_f/h_p)^β_s √( m_p/(ρ_f h_p h_f) − (a1 h_f/h_p + b1)(a2 m_p + b2)/h_p² )`
//! `U_c,t = α_t (h_f/h_p)^β_t √( m_p/(ρ_f h_f²) − (a1/h_p² + b1/(h_f h_p))(a2 m_p + b2) )`
//!
//! The square roots are the buoyancy-reduced weight against drag; when the
//! body's submerged volume outweighs it (it floats) the argument is negative and
//! the incipient velocity is 0: any flow carries it.

/// Table 1 of Xia et al. 2014 (calibrated on a model of a human body).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct XiaCoefficients {
    /// Sliding constant α_s [m^0.5/s].
    pub alpha_s: f64,
    /// Sliding exponent β_s [-].
    pub beta_s: f64,
    /// Toppling constant α_t [m^0.5/s].
    pub alpha_t: f64,
    /// Toppling exponent β_t [-].
    pub beta_t: f64,
    /// Body-shape constants of the submerged-volume law [-].
    pub a1: f64,
    /// See `a1`.
    pub b1: f64,
    /// Body volume per mass [m³/kg].
    pub a2: f64,
    /// Body volume offset [m³].
    pub b2: f64,
    /// Water density ρ_f [kg/m³].
    pub rho_f: f64,
}

impl Default for XiaCoefficients {
    fn default() -> Self {
        XiaCoefficients {
            alpha_s: 7.975,
            beta_s: 0.018,
            alpha_t: 3.472,
            beta_t: 0.188,
            a1: 0.633,
            b1: 0.367,
            a2: 1.015e-3,
            b2: -4.927e-3,
            rho_f: 1000.0,
        }
    }
}

/// The two incipient velocities [m/s] of one body in water `depth` [m] deep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Incipient {
    /// Sliding (friction) instability U_c,s [m/s].
    pub sliding: f64,
    /// Toppling (moment) instability U_c,t [m/s].
    pub toppling: f64,
}

impl XiaCoefficients {
    /// Incipient velocities for a body of `height` [m] and `mass` [kg] in water
    /// `depth` [m] deep. In dry conditions (`depth <= 0`) both are infinite.
    pub fn incipient(&self, height: f64, mass: f64, depth: f64) -> Incipient {
        if depth <= 0.0 {
            return Incipient { sliding: f64::INFINITY, toppling: f64::INFINITY };
        }
        let (hf, hp, mp) = (depth.min(height), height, mass);
        let vp = self.a2 * mp + self.b2;
        let r = hf / hp;
        let s_arg = mp / (self.rho_f * hp * hf) - (self.a1 * r + self.b1) * vp / (hp * hp);
        let t_arg = mp / (self.rho_f * hf * hf) - (self.a1 / (hp * hp) + self.b1 / (hf * hp)) * vp;
        Incipient {
            sliding: self.alpha_s * r.powf(self.beta_s) * s_arg.max(0.0).sqrt(),
            toppling: self.alpha_t * r.powf(self.beta_t) * t_arg.max(0.0).sqrt(),
        }
    }
}

/// How a body fails in a flow of `speed` [m/s], if it does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Instability {
    /// Below both incipient velocities.
    Stable,
    /// Only the sliding velocity is exceeded.
    Sliding,
    /// Only the toppling velocity is exceeded.
    Toppling,
    /// Both are exceeded.
    Both,
}

/// Classify a flow of `speed` [m/s] against the incipient velocities (a body is
/// stable when `speed` is strictly below both).
pub fn classify(inc: Incipient, speed: f64) -> Instability {
    match (speed >= inc.sliding, speed >= inc.toppling) {
        (false, false) => Instability::Stable,
        (true, false) => Instability::Sliding,
        (false, true) => Instability::Toppling,
        (true, true) => Instability::Both,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// REFERENCES §1.1 table: adult 1.71 m / 68.7 kg and child 1.21 m / 22 kg,
    /// (depth, adult U_c,s, adult U_c,t, child U_c,s, child U_c,t).
    const TABLE: [(f64, f64, f64, f64, f64); 6] = [
        (0.2, 3.35, 2.96, 2.25, 1.78),
        (0.4, 2.32, 1.63, 1.54, 0.96),
        (0.6, 1.82, 1.12, 1.17, 0.64),
        (0.8, 1.48, 0.83, 0.92, 0.46),
        (1.0, 1.22, 0.63, 0.69, 0.32),
        (1.2, 0.99, 0.48, 0.46, 0.20),
    ];

    #[test]
    fn reproduces_the_adult_and_child_table_to_a_centimetre_per_second() {
        let x = XiaCoefficients::default();
        for (d, as_, at, cs, ct) in TABLE {
            let a = x.incipient(1.71, 68.7, d);
            let c = x.incipient(1.21, 22.0, d);
            for (got, want, what) in [
                (a.sliding, as_, "adult sliding"),
                (a.toppling, at, "adult toppling"),
                (c.sliding, cs, "child sliding"),
                (c.toppling, ct, "child toppling"),
            ] {
                assert!((got - want).abs() <= 0.01 + 1e-9, "{what} at {d} m: {got:.4} vs {want}");
            }
        }
    }

    #[test]
    fn deeper_water_is_less_stable_and_classification_is_strict() {
        let x = XiaCoefficients::default();
        let mut last = x.incipient(1.71, 68.7, 0.1);
        for k in 2..12 {
            let now = x.incipient(1.71, 68.7, 0.1 * k as f64);
            assert!(now.sliding < last.sliding && now.toppling < last.toppling);
            last = now;
        }
        let inc = x.incipient(1.71, 68.7, 0.6);
        assert_eq!(classify(inc, 0.5), Instability::Stable);
        assert_eq!(classify(inc, inc.toppling), Instability::Toppling);
        assert_eq!(classify(inc, inc.sliding), Instability::Both);
        assert_eq!(x.incipient(1.7, 70.0, 0.0).sliding, f64::INFINITY);
    }
}
