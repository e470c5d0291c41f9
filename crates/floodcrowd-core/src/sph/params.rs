//! Parameters of the water solver. Every field has a unit and a reasoned default;
//! the struct (de)serialises, so the resolved values go into the run directory.

use crate::error::{FloodcrowdError, Result};
use glam::Vec3;
use serde::{Deserialize, Serialize};

/// Which equation of state turns density into pressure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum EosKind {
    /// The paper's eq. (6): `p = k (ρ − ρ0)`.
    #[default]
    IdealGas,
    /// `p = B((ρ/ρ0)^7 − 1)`, `B = ρ0 c² / 7`.
    Tait,
}

/// Which solver steps the water.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SolverKind {
    /// The paper's WCSPH (§P3.2): poly6 density, spiky pressure in Müller's
    /// symmetric form `(p_i + p_j) / (2 ρ_j)`, viscosity-kernel Laplacian,
    /// gravity, symplectic Euler. Note: in the fluid's interior that form
    /// applies `−½ ∇p / ρ`, so water at rest settles with an equation-of-state
    /// pressure of `2 ρ0 g d` (tested); forces are self-consistent.
    Paper,
    /// The same, with the standard symmetric pressure force of Monaghan 1992
    /// (`ρ_i (p_i / ρ_i² + p_j / ρ_j²)`, as in Becker & Teschner 2007), which
    /// applies the full `−∇p / ρ`, scaled by the lattice gradient correction
    /// ([`WaterParams::pressure_force_scale`]): water at rest is hydrostatic,
    /// `p = ρ0 g d` (tested). The default: pressures are physical.
    #[default]
    Wcsph,
    /// Divergence-free SPH (Bender & Koschier 2015, SCA; 2017, IEEE TVCG 23):
    /// incompressible, with a constant-density and a divergence-free pressure
    /// solver (both warm-started), the cubic spline kernel for density and
    /// gradient, and a time step limited by the CFL condition on the flow speed
    /// (`dt = cfl · h / max|v|`), not on a sound speed. See `sph::dfsph`.
    Dfsph,
}

/// Fixed or adaptive time stepping, as [`WaterParams::time_step_mode`] reads
/// the declared keys `time_step`, `cfl`, `max_dt`, `min_dt`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeStepMode {
    /// CFL-limited step: `dt = min(cfl h / (c + max|v|), 0.25 sqrt(h / max|a|), max_dt)`.
    Adaptive {
        /// Courant number λ_cfl [-].
        cfl: f32,
        /// Upper bound [s].
        max_dt: f32,
        /// Floor [s]; a step below it is a blow-up.
        min_dt: f32,
    },
    /// A constant step [s]; a particle crossing more than `h` in one step is a blow-up.
    Fixed {
        /// The step [s].
        dt: f32,
    },
}

crate::declare_params! {
    /// Parameters of the SPH water (`[water]`, SPEC §S3), declared once (issue 14).
    pub struct WaterParams in "water" {
        /// Solver: `wcsph` (default), `dfsph` (incompressible) or `paper` (the paper's model exactly)
        solver: SolverKind = SolverKind::Wcsph, unit "-";
        /// Equation of state of the weakly compressible solvers
        eos: EosKind = EosKind::IdealGas, unit "-";
        /// Initial particle spacing d; particle mass is about ρ0 d³
        spacing: f32 = 0.1, unit "m", gt 0.0, required true;
        /// Support radius over spacing, h = support_factor · d (2: about 30 neighbours)
        support_factor: f32 = 2.0, unit "-", ge 1.2, le 4.0;
        /// Rest density ρ0 (fresh water)
        rest_density: f32 = 1000.0, unit "kg/m³", gt 0.0;
        // c ≈ 32 m/s: about 1 % density error for flows up to ~3 m/s
        /// Stiffness k of the ideal-gas law p = k (ρ − ρ0); c = √k
        stiffness: f32 = 1000.0, unit "m²/s²", gt 0.0;
        /// Speed of sound c of the Tait law
        sound_speed: f32 = 30.0, unit "m/s", gt 0.0;
        // water's own 1e-3 Pa·s is far too little: the paper's kernel pair (poly6 density, spiky
        // pressure) is not energy-consistent, and under a sustained pressure gradient it pumps
        // energy into particle noise unless viscosity removes it (a 0.1 m layer at d = 15 mm
        // "boils" at 2 m/s with μ = 0.5 Pa·s and is at rest with μ = 2 Pa·s)
        /// Dynamic viscosity μ of eq. 9; default from viscosity_alpha
        viscosity: Option<f32> = None, unit "Pa·s", ge 0.0;
        /// Artificial-viscosity number α: μ = α ρ0 c h / 10 when viscosity is not given
        viscosity_alpha: f32 = 0.025, unit "-", ge 0.0;
        /// Viscosity against boundary samples (wall friction; 0 = free slip)
        boundary_viscosity: f32 = 0.0, unit "Pa·s", ge 0.0;
        /// Manning's n of the bed: each column of water loses momentum as the shallow water's does (`sph::friction`); 0 = none
        bed_manning: f32 = 0.0, unit "s/m^(1/3)", ge 0.0, le 1.0;
        /// Clamp negative pressure to zero (no tensile attraction at the free surface)
        clamp_negative_pressure: bool = true, unit "-";
        /// Gravity
        gravity: Vec3 = Vec3::new(0.0, 0.0, -9.81), unit "m/s²";
        /// `"adaptive"` (CFL-limited) or a fixed step
        time_step: TimeStep = TimeStep::Named(TimeStepName::Adaptive), unit "s", gt 0.0;
        /// Courant number λ of the adaptive step, dt ≤ λ h / (c + the largest speed)
        cfl: f32 = 0.4, unit "-", gt 0.0, le 1.0;
        /// Upper bound of the adaptive step
        max_dt: f32 = 0.01, unit "s", gt 0.0;
        /// Floor of the adaptive step: a step below it is a blow-up
        min_dt: f32 = 1e-7, unit "s", gt 0.0;
        // dense enough that a single sample layer holds the fluid
        /// Boundary sample spacing over fluid spacing
        boundary_spacing_factor: f32 = 0.7, unit "-", ge 0.25, le 1.0;
        /// Speed above which the run is declared blown up; default 1.5 c
        max_speed: Option<f32> = None, unit "m/s", gt 0.0;
        /// How the particle mass is set: `lattice` (rest density on the lattice) or `rho0_d3`
        mass: MassRule = MassRule::Lattice, unit "-";
        /// DFSPH: mean relative density error the constant-density solver iterates down to
        density_tolerance: f32 = 1e-3, unit "-", gt 0.0, lt 0.1;
        /// DFSPH: mean relative density change per step the divergence-free solver iterates down to
        divergence_tolerance: f32 = 1e-2, unit "-", gt 0.0, lt 1.0;
        /// DFSPH: iteration cap of each solver per step
        max_iterations: u32 = 100, unit "-", ge 1, le 10000;
        /// DFSPH: iterations each solver always runs
        min_iterations: u32 = 2, unit "-", ge 0, le 10000;
    }
}

/// The `time_step` key: the name `"adaptive"` or a fixed step [s].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum TimeStep {
    /// A fixed step [s].
    Fixed(f32),
    /// A named mode.
    Named(TimeStepName),
}

/// The named time-step modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TimeStepName {
    /// CFL-limited (`cfl`, `max_dt`, `min_dt`).
    Adaptive,
}

impl crate::params::ParamValue for TimeStep {
    const KIND: &'static str = "time_step";
    fn number(&self) -> Option<f64> {
        match self {
            TimeStep::Fixed(dt) => Some(*dt as f64),
            TimeStep::Named(_) => None,
        }
    }
    fn toml(&self) -> String {
        match self {
            TimeStep::Fixed(dt) => crate::params::ParamValue::toml(dt),
            TimeStep::Named(TimeStepName::Adaptive) => "\"adaptive\"".into(),
        }
    }
    fn choices() -> Vec<&'static str> {
        vec!["adaptive"]
    }
    fn choice(&self) -> Option<String> {
        match self {
            TimeStep::Fixed(_) => None,
            TimeStep::Named(TimeStepName::Adaptive) => Some("adaptive".into()),
        }
    }
}

crate::param_choice!(SolverKind { SolverKind::Paper => "paper", SolverKind::Wcsph => "wcsph", SolverKind::Dfsph => "dfsph" });
crate::param_choice!(EosKind { EosKind::IdealGas => "ideal_gas", EosKind::Tait => "tait" });
crate::param_choice!(MassRule { MassRule::Lattice => "lattice", MassRule::Rho0D3 => "rho0_d3" });

/// How the (uniform) particle mass is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MassRule {
    /// `m = ρ0 / Σ_k W_poly6(|k| d)` over the cubic lattice: a particle inside
    /// the initial lattice has exactly the rest density. At `h = 2 d` this is
    /// `ρ0 d³ / 1.0098`; without it the 1% excess of the kernel sum becomes a
    /// standing pressure offset of `0.0098 k ρ0` that never relaxes.
    #[default]
    Lattice,
    /// `m = ρ0 d³`, as SPEC §S3 writes it.
    Rho0D3,
}

impl WaterParams {
    /// Defaults for a given spacing [m].
    pub fn with_spacing(spacing: f32) -> Self {
        WaterParams { spacing, ..Default::default() }
    }

    /// The time stepping the keys `time_step`, `cfl`, `max_dt` and `min_dt` describe.
    pub fn time_step_mode(&self) -> TimeStepMode {
        match self.time_step {
            TimeStep::Fixed(dt) => TimeStepMode::Fixed { dt },
            TimeStep::Named(TimeStepName::Adaptive) => TimeStepMode::Adaptive { cfl: self.cfl, max_dt: self.max_dt, min_dt: self.min_dt },
        }
    }

    /// Support radius h [m].
    pub fn h(&self) -> f32 {
        self.spacing * self.support_factor
    }

    /// Particle mass [kg], by [`MassRule`].
    pub fn particle_mass(&self) -> f32 {
        let m = self.rest_density * self.spacing.powi(3);
        match self.mass {
            MassRule::Rho0D3 => m,
            MassRule::Lattice => match self.solver {
                SolverKind::Dfsph => m / lattice_kernel_sum_of::<crate::sph::kernel::CubicSpline>(self.support_factor),
                _ => m / lattice_kernel_sum(self.support_factor),
            },
        }
    }

    /// Speed of sound of the chosen EOS [m/s].
    pub fn sound_speed(&self) -> f32 {
        match self.eos {
            EosKind::IdealGas => self.stiffness.sqrt(),
            EosKind::Tait => self.sound_speed,
        }
    }

    /// Dynamic viscosity μ in use [Pa·s].
    pub fn mu(&self) -> f32 {
        self.viscosity.unwrap_or(self.viscosity_alpha * self.rest_density * self.sound_speed() * self.h() / 10.0)
    }

    /// Factor on the pressure force [-]: 1 for `paper`; for `wcsph`, the inverse
    /// of the lattice moment of the spiky gradient (see [`lattice_gradient_moment`]),
    /// so that a linear pressure field yields exactly its gradient on the initial
    /// lattice (at h = 2 d the uncorrected sum is 5.3% short, and water at rest
    /// settled 8% too steep). A constant factor keeps the pair forces antisymmetric.
    pub fn pressure_force_scale(&self) -> f32 {
        match self.solver {
            SolverKind::Paper | SolverKind::Dfsph => 1.0,
            SolverKind::Wcsph => {
                let v = self.particle_mass() / self.rest_density / self.spacing.powi(3);
                1.0 / (v * lattice_gradient_moment(self.support_factor))
            }
        }
    }

    /// DFSPH: factor from the solver's pressure variable to pressure [-]:
    /// `p = pressure_report_scale · κ ρ² / ρ0`. The symmetric cubic-spline
    /// gradient of a linear field on the lattice is short by its lattice moment
    /// (0.947 at h = 2 d), so the κ that holds water at rest is that much too
    /// large; reported pressures are physical.
    pub fn pressure_report_scale(&self) -> f32 {
        let v = self.particle_mass() / self.rest_density / self.spacing.powi(3);
        v * lattice_gradient_moment_of::<crate::sph::kernel::CubicSpline>(self.support_factor)
    }

    /// The Akinci rest distance from a wall [m] for this solver's density kernel
    /// ([`crate::sph::boundary::rest_distance`]): where blocks, inlets and
    /// emitters place the water next to a solid.
    pub fn rest_distance(&self) -> f32 {
        use crate::sph::boundary::rest_distance;
        use crate::sph::kernel::{CubicSpline, Poly6};
        self.spacing
            * match self.solver {
                SolverKind::Dfsph => rest_distance::<CubicSpline>(self.support_factor, self.boundary_spacing_factor),
                _ => rest_distance::<Poly6>(self.support_factor, self.boundary_spacing_factor),
            }
    }

    /// Runaway speed limit [m/s].
    pub fn speed_limit(&self) -> f32 {
        self.max_speed.unwrap_or(1.5 * self.sound_speed())
    }

    /// Check every value (the declared bounds and choices, then the rules
    /// between keys); errors name the field (under `water.`), the value and what is valid.
    pub fn validate(&self) -> Result<()> {
        self.check()?;
        if self.min_iterations > self.max_iterations {
            return Err(FloodcrowdError::invalid(
                "water.min_iterations",
                self.min_iterations,
                format!("an integer <= max_iterations ({})", self.max_iterations),
            ));
        }
        if self.min_dt >= self.max_dt {
            return Err(FloodcrowdError::invalid("water.min_dt", self.min_dt, format!("a value below max_dt = {} [s]", self.max_dt)));
        }
        Ok(())
    }
}

/// `Σ_k f(k)` over the integer lattice points `k ∈ Z³` with `|k| ≤ ceil(factor)` per axis.
fn lattice_sum(factor: f32, f: impl Fn(i32, i32, i32) -> f64) -> f32 {
    let n = factor.ceil() as i32;
    let mut s = 0.0f64;
    for i in -n..=n {
        for j in -n..=n {
            for k in -n..=n {
                s += f(i, j, k);
            }
        }
    }
    s as f32
}

/// `Σ_k W_poly6(|k| d) d³` over the integer lattice `k ∈ Z³`, for `h = factor · d`
/// (exactly 1 for a continuous integral; 1.0098 at factor 2).
pub fn lattice_kernel_sum(factor: f32) -> f32 {
    lattice_kernel_sum_of::<crate::sph::kernel::Poly6>(factor)
}

/// [`lattice_kernel_sum`] for any kernel `K` (1.0 for a continuous integral).
pub fn lattice_kernel_sum_of<K: crate::sph::kernel::Kernel>(factor: f32) -> f32 {
    let w = K::new(factor);
    lattice_sum(factor, |i, j, k| w.w(((i * i + j * j + k * k) as f32).sqrt()) as f64)
}

/// `Σ_k (k_z d) ∂W_spiky/∂z (−k d) d³` over the lattice `k ∈ Z³` for
/// `h = factor · d`: the discrete version of `∫ x_z ∂W/∂z dV = 1`
/// (0.956 at factor 2).
pub fn lattice_gradient_moment(factor: f32) -> f32 {
    lattice_gradient_moment_of::<crate::sph::kernel::Spiky>(factor)
}

/// [`lattice_gradient_moment`] for any kernel `K`.
pub fn lattice_gradient_moment_of<K: crate::sph::kernel::Kernel>(factor: f32) -> f32 {
    let w = K::new(factor);
    lattice_sum(factor, |i, j, k| {
        let r = ((i * i + j * j + k * k) as f32).sqrt();
        if r > 0.0 && r < factor {
            // x_i − x_j = −k, so ∂W/∂z_i = (−k / r) dW/dr; the moment weights it by (x_j − x_i)_z = k
            (k as f32 * (-(k as f32) / r) * w.dw_dr(r)) as f64
        } else {
            0.0
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_moment_matches_the_direct_value() {
        assert!((lattice_gradient_moment(2.0) - 0.95629).abs() < 1e-4);
        assert!((lattice_gradient_moment(4.0) - 1.0).abs() < 0.02);
    }

    #[test]
    fn lattice_sum_matches_the_direct_value() {
        assert!((lattice_kernel_sum(2.0) - 1.009775).abs() < 1e-5);
        assert!((lattice_kernel_sum(4.0) - 1.0).abs() < 1e-4);
    }
}
