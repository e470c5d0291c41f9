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

/// Fixed or adaptive time stepping.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum TimeStepMode {
    /// CFL-limited step: `dt = min(cfl h / (c + max|v|), 0.25 sqrt(h / max|a|), max_dt)`.
    Adaptive {
        /// Courant number λ_cfl [-]. Default 0.4.
        #[serde(default = "default_cfl")]
        cfl: f32,
        /// Upper bound [s]. Default 0.01 s.
        #[serde(default = "default_max_dt")]
        max_dt: f32,
        /// Floor [s]; a step below it is a blow-up. Default 1e-7 s.
        #[serde(default = "default_min_dt")]
        min_dt: f32,
    },
    /// A constant step [s]; a particle crossing more than `h` in one step is a blow-up.
    Fixed {
        /// The step [s].
        dt: f32,
    },
}

fn default_cfl() -> f32 {
    0.4
}
fn default_max_dt() -> f32 {
    0.01
}
fn default_min_dt() -> f32 {
    1e-7
}

impl Default for TimeStepMode {
    fn default() -> Self {
        TimeStepMode::Adaptive { cfl: default_cfl(), max_dt: default_max_dt(), min_dt: default_min_dt() }
    }
}

/// Parameters of the SPH water (SPEC §S3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaterParams {
    /// Solver. Default `wcsph`; `paper` is the paper's model exactly.
    #[serde(default)]
    pub solver: SolverKind,
    /// Equation of state. Default `ideal_gas` (the paper's eq. 6).
    #[serde(default)]
    pub eos: EosKind,
    /// Initial particle spacing d [m]; particle mass is `ρ0 d³`. [Limit: > 0]
    pub spacing: f32,
    /// Support radius over spacing, `h = support_factor · d` [-]. Default 2 (the
    /// usual 4 particle radii; about 30 neighbours). [Limit: 1.2..=4]
    #[serde(default = "default_support_factor")]
    pub support_factor: f32,
    /// Rest density ρ0 [kg/m³]. Default 1000 (fresh water).
    #[serde(default = "default_rho0")]
    pub rest_density: f32,
    /// Stiffness k of the ideal-gas law [m²/s²] (c = √k). Default 1000
    /// (c ≈ 32 m/s: about 1% density error for flows up to ~3 m/s).
    #[serde(default = "default_stiffness")]
    pub stiffness: f32,
    /// Speed of sound c of the Tait law [m/s]. Default 30.
    #[serde(default = "default_sound_speed")]
    pub sound_speed: f32,
    /// Dynamic viscosity μ of eq. (9) [Pa·s]. Default: from `viscosity_alpha`.
    /// Water's own 1e-3 Pa·s is far too little: the paper's kernel pair (poly6
    /// density, spiky pressure) is not energy-consistent, and under a sustained
    /// pressure gradient (water at rest under gravity) it pumps energy into particle
    /// noise unless viscosity removes it (measured: a 0.1 m layer at d = 15 mm
    /// "boils" at 2 m/s with μ = 0.5 Pa·s and is at rest with μ = 2 Pa·s).
    #[serde(default)]
    pub viscosity: Option<f32>,
    /// Artificial-viscosity number α [-] that sets `μ = α ρ0 c h / 10` when
    /// `viscosity` is not given (the 3D form of Monaghan's ν = α c h / 10, so it
    /// scales with resolution and stiffness). Default 0.025.
    #[serde(default = "default_viscosity_alpha")]
    pub viscosity_alpha: f32,
    /// Viscosity against boundary samples [Pa·s] (wall friction). Default 0 (free slip).
    #[serde(default)]
    pub boundary_viscosity: f32,
    /// Clamp negative pressure to zero (no tensile attraction at the free surface). Default true.
    #[serde(default = "default_true")]
    pub clamp_negative_pressure: bool,
    /// Gravity [m/s²]. Default (0, 0, −9.81).
    #[serde(default = "default_gravity")]
    pub gravity: Vec3,
    /// Time stepping. Default adaptive with λ_cfl = 0.4.
    #[serde(default)]
    pub time_step: TimeStepMode,
    /// Boundary sample spacing over fluid spacing [-]. Default 0.7 (dense enough
    /// that a single sample layer holds the fluid).
    #[serde(default = "default_boundary_spacing")]
    pub boundary_spacing_factor: f32,
    /// Speed above which the run is declared blown up [m/s]. Default: 1.5 c.
    #[serde(default)]
    pub max_speed: Option<f32>,
    /// How the particle mass is set. Default `lattice`.
    #[serde(default)]
    pub mass: MassRule,
    /// DFSPH: mean relative density error the constant-density solver iterates
    /// down to [-]. Default 0.001 (0.1 %; SPlisHSPlasH's default is 0.01 %).
    #[serde(default = "default_density_tolerance")]
    pub density_tolerance: f32,
    /// DFSPH: mean relative density change per step (`dt · Dρ/Dt / ρ0`) the
    /// divergence-free solver iterates down to [-]. Default 0.01 (1 %).
    #[serde(default = "default_divergence_tolerance")]
    pub divergence_tolerance: f32,
    /// DFSPH: iteration cap of each solver per step [-]. Default 100.
    #[serde(default = "default_max_iterations")]
    pub max_iterations: u32,
    /// DFSPH: iterations each solver always runs [-]. Default 2.
    #[serde(default = "default_min_iterations")]
    pub min_iterations: u32,
}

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

fn default_support_factor() -> f32 {
    2.0
}
fn default_rho0() -> f32 {
    1000.0
}
fn default_stiffness() -> f32 {
    1000.0
}
fn default_sound_speed() -> f32 {
    30.0
}
fn default_viscosity_alpha() -> f32 {
    0.025
}
fn default_true() -> bool {
    true
}
fn default_gravity() -> Vec3 {
    Vec3::new(0.0, 0.0, -9.81)
}
fn default_boundary_spacing() -> f32 {
    0.7
}
fn default_density_tolerance() -> f32 {
    1e-3
}
fn default_divergence_tolerance() -> f32 {
    1e-2
}
fn default_max_iterations() -> u32 {
    100
}
fn default_min_iterations() -> u32 {
    2
}

impl WaterParams {
    /// Defaults for a given spacing [m].
    pub fn with_spacing(spacing: f32) -> Self {
        WaterParams {
            solver: SolverKind::Wcsph,
            eos: EosKind::IdealGas,
            spacing,
            support_factor: default_support_factor(),
            rest_density: default_rho0(),
            stiffness: default_stiffness(),
            sound_speed: default_sound_speed(),
            viscosity: None,
            viscosity_alpha: default_viscosity_alpha(),
            boundary_viscosity: 0.0,
            clamp_negative_pressure: true,
            gravity: default_gravity(),
            time_step: TimeStepMode::default(),
            boundary_spacing_factor: default_boundary_spacing(),
            max_speed: None,
            mass: MassRule::Lattice,
            density_tolerance: default_density_tolerance(),
            divergence_tolerance: default_divergence_tolerance(),
            max_iterations: default_max_iterations(),
            min_iterations: default_min_iterations(),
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

    /// Check every value; errors name the field (under `water.`), the value and what is valid.
    pub fn validate(&self) -> Result<()> {
        let pos = |name: &str, v: f32| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(FloodcrowdError::invalid(format!("water.{name}"), v, "a positive, finite number"))
            }
        };
        let nonneg = |name: &str, v: f32| -> Result<()> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(FloodcrowdError::invalid(format!("water.{name}"), v, "a finite number >= 0"))
            }
        };
        pos("spacing", self.spacing)?;
        pos("rest_density", self.rest_density)?;
        pos("stiffness", self.stiffness)?;
        pos("sound_speed", self.sound_speed)?;
        if let Some(mu) = self.viscosity {
            nonneg("viscosity", mu)?;
        }
        nonneg("viscosity_alpha", self.viscosity_alpha)?;
        nonneg("boundary_viscosity", self.boundary_viscosity)?;
        if !(self.support_factor.is_finite() && (1.2..=4.0).contains(&self.support_factor)) {
            return Err(FloodcrowdError::invalid("water.support_factor", self.support_factor, "a number in [1.2, 4]"));
        }
        if !(self.boundary_spacing_factor.is_finite() && (0.25..=1.0).contains(&self.boundary_spacing_factor)) {
            return Err(FloodcrowdError::invalid("water.boundary_spacing_factor", self.boundary_spacing_factor, "a number in [0.25, 1]"));
        }
        if !self.gravity.is_finite() {
            return Err(FloodcrowdError::invalid("water.gravity", self.gravity, "three finite numbers [m/s²]"));
        }
        if let Some(v) = self.max_speed {
            pos("max_speed", v)?;
        }
        if !(self.density_tolerance.is_finite() && self.density_tolerance > 0.0 && self.density_tolerance < 0.1) {
            return Err(FloodcrowdError::invalid("water.density_tolerance", self.density_tolerance, "a fraction in (0, 0.1)"));
        }
        if !(self.divergence_tolerance.is_finite() && self.divergence_tolerance > 0.0 && self.divergence_tolerance < 1.0) {
            return Err(FloodcrowdError::invalid("water.divergence_tolerance", self.divergence_tolerance, "a fraction in (0, 1)"));
        }
        if self.max_iterations == 0 || self.max_iterations > 10_000 {
            return Err(FloodcrowdError::invalid("water.max_iterations", self.max_iterations, "an integer in [1, 10000]"));
        }
        if self.min_iterations > self.max_iterations {
            return Err(FloodcrowdError::invalid(
                "water.min_iterations",
                self.min_iterations,
                format!("an integer <= max_iterations ({})", self.max_iterations),
            ));
        }
        match self.time_step {
            TimeStepMode::Adaptive { cfl, max_dt, min_dt } => {
                if !(cfl.is_finite() && cfl > 0.0 && cfl <= 1.0) {
                    return Err(FloodcrowdError::invalid("water.time_step.cfl", cfl, "a number in (0, 1]"));
                }
                pos("time_step.max_dt", max_dt)?;
                pos("time_step.min_dt", min_dt)?;
                if min_dt >= max_dt {
                    return Err(FloodcrowdError::invalid("water.time_step.min_dt", min_dt, "a value below max_dt"));
                }
            }
            TimeStepMode::Fixed { dt } => pos("time_step.dt", dt)?,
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
