//! One exhaustive mapping from the core's error enum to a Python exception tree
//! rooted at `FloodcrowdError` (as polars does): a new core variant forces a
//! decision here.

use floodcrowd_core::FloodcrowdError as CoreError;
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(_floodcrowd, FloodcrowdError, PyException, "Base class of every floodcrowd error.");
create_exception!(_floodcrowd, ScenarioError, FloodcrowdError, "A scenario value or geometry is invalid.");
create_exception!(_floodcrowd, BlowUpError, FloodcrowdError, "The simulation diverged (NaN, runaway speed, tunnelling).");
create_exception!(_floodcrowd, SceneTooLargeError, ScenarioError, "The scene would need more memory than allowed.");

/// Convert a core error into the matching Python exception.
pub fn to_py(e: CoreError) -> PyErr {
    let msg = e.to_string();
    match e {
        CoreError::InvalidParameter { .. } | CoreError::Geometry { .. } => ScenarioError::new_err(msg),
        CoreError::BlowUp { .. } => BlowUpError::new_err(msg),
        CoreError::TooLarge { .. } => SceneTooLargeError::new_err(msg),
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("FloodcrowdError", py.get_type::<FloodcrowdError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("BlowUpError", py.get_type::<BlowUpError>())?;
    m.add("SceneTooLargeError", py.get_type::<SceneTooLargeError>())?;
    Ok(())
}
