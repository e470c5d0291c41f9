//! PyO3 bindings of floodcrowd-core, imported as `floodcrowd._floodcrowd`.
//! No logic lives here: conversions, bulk numpy arrays, and the error mapping.

mod errors;
mod nav;
mod world;

use pyo3::prelude::*;

/// The native module.
#[pymodule]
fn _floodcrowd(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    world::register(m)?;
    nav::register(m)?;
    Ok(())
}
