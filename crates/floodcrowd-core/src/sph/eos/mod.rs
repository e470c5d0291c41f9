//! Equations of state p(ρ) for weakly compressible SPH (SPEC §S3, paper eq. 6).

mod ideal_gas;
mod tait;

pub use ideal_gas::IdealGas;
pub use tait::Tait;

/// An equation of state.
pub trait EquationOfState: Copy + Send + Sync {
    /// Pressure [Pa] at density `rho` [kg/m³] (before any clamping).
    fn pressure(&self, rho: f32) -> f32;
    /// Numerical speed of sound [m/s], used by the CFL condition.
    fn sound_speed(&self) -> f32;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_vanish_at_rest_and_grow_with_density() {
        let g = IdealGas { k: 400.0, rho0: 1000.0 };
        let t = Tait::new(1000.0, 20.0);
        assert_eq!(g.pressure(1000.0), 0.0);
        assert_eq!(t.pressure(1000.0), 0.0);
        assert!((g.pressure(1010.0) - 4000.0).abs() < 1e-2);
        // both have dp/dρ = c² at rest
        let dt = (t.pressure(1000.1) - t.pressure(999.9)) / 0.2;
        assert!((dt - 400.0).abs() / 400.0 < 1e-2, "Tait dp/dρ at rest = {dt}");
        assert!((g.sound_speed() - 20.0).abs() < 1e-6 && (t.sound_speed() - 20.0).abs() < 1e-6);
    }
}
