//! The water: weakly compressible SPH after the paper (§P3.2) and SPEC §S3.
//!
//! - [`kernel`]: poly6 (density), spiky (pressure), viscosity (Müller 2003);
//! - [`eos`]: the paper's linear law `p = k (ρ − ρ0)` and Tait;
//! - [`boundary`]: Akinci 2012 boundary samples of the solids;
//! - [`friction`]: Manning's bed friction on each column of water (the shallow water's);
//! - [`sources`]: inflow emitters and outflow sinks;
//! - [`neighbors`]: the neighbour lists both solvers read, in fixed chunks;
//! - [`wcsph`]: the stages of one WCSPH step (density, pressure, forces,
//!   integration, solids), called in order by `sim::World::step`;
//! - [`dfsph`]: the divergence-free solver's factor and its two solves;
//! - [`time_step`]: either solver's step size;
//! - [`params`]: every tunable, with units and defaults.

pub mod boundary;
pub mod dfsph;
pub mod eos;
pub mod friction;
pub mod kernel;
pub mod neighbors;
pub mod params;
pub mod particles;
pub mod sources;
pub mod time_step;
pub mod wcsph;

pub use boundary::Boundary;
pub use params::{EosKind, MassRule, TimeStepMode, WaterParams};
pub use particles::WaterParticles;
