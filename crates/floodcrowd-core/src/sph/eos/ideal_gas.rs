//! The paper's equation of state (eq. 6; Müller et al. 2003 eq. 12):
//! `p = k (ρ − ρ0)`, a linear ("ideal-gas") law with sound speed `c = √k`.

use super::EquationOfState;

/// `p = k (ρ − ρ0)`.
#[derive(Debug, Clone, Copy)]
pub struct IdealGas {
    /// Stiffness `k` [m²/s²] (= c²).
    pub k: f32,
    /// Rest density ρ0 [kg/m³].
    pub rho0: f32,
}

impl EquationOfState for IdealGas {
    #[inline]
    fn pressure(&self, rho: f32) -> f32 {
        self.k * (rho - self.rho0)
    }
    fn sound_speed(&self) -> f32 {
        self.k.sqrt()
    }
}
