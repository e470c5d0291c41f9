//! Tait's equation of state (Monaghan 1994; Becker & Teschner 2007, "Weakly
//! compressible SPH for free surface flows"): `p = B ((ρ/ρ0)^7 − 1)`,
//! `B = ρ0 c² / 7`, so that `dp/dρ = c²` at rest.

use super::EquationOfState;

/// `p = B((ρ/ρ0)^7 − 1)`.
#[derive(Debug, Clone, Copy)]
pub struct Tait {
    /// `B = ρ0 c² / 7` [Pa].
    pub b: f32,
    /// Rest density ρ0 [kg/m³].
    pub rho0: f32,
    /// Speed of sound c [m/s].
    pub c: f32,
}

impl Tait {
    /// From rest density [kg/m³] and speed of sound [m/s].
    pub fn new(rho0: f32, c: f32) -> Self {
        Tait { b: rho0 * c * c / 7.0, rho0, c }
    }
}

impl EquationOfState for Tait {
    #[inline]
    fn pressure(&self, rho: f32) -> f32 {
        let x = rho / self.rho0;
        let x2 = x * x;
        self.b * (x2 * x2 * x2 * x - 1.0)
    }
    fn sound_speed(&self) -> f32 {
        self.c
    }
}
