//! PyO3 bindings of floodcrowd-core, imported as `floodcrowd._floodcrowd`.
//! No logic lives here: conversions (`conv.rs`), bulk numpy arrays, and the
//! error mapping (`errors.rs`); one file per core module (`agents`, `geom`,
//! `hazard`, `nav`, `params`, `sim` with the `World` class in `world.rs`, `swe`).

mod agents;
mod conv;
mod errors;
mod geom;
mod hazard;
mod nav;
mod params;
mod sim;
mod swe;
mod world;

use pyo3::prelude::*;

/// The native module.
#[pymodule]
fn _floodcrowd(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // the agent states by code: the one enum of the core, the run directory and Python
    m.add("AGENT_STATES", floodcrowd_core::agents::AgentState::ALL.map(|s| s.name()).to_vec())?;
    errors::register(m)?;
    world::register(m)?;
    nav::register(m)?;
    agents::register(m)?;
    hazard::register(m)?;
    params::register(m)?;
    geom::register(m)?;
    sim::register(m)?;
    swe::register(m)?;
    Ok(())
}
