//! Conversions between the core's types and numpy arrays (one place for all
//! bindings).

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;

/// `[(N, 3) f64]` from f64 vectors.
pub fn dvec3_array<'py>(py: Python<'py>, v: &[glam::DVec3]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flat_map(|p| p.to_array()).collect();
    PyArray1::from_vec(py, flat).reshape([v.len(), 3])
}

/// `[(N,) f64]` from a slice.
pub fn f64_array<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// `[(N, 3) f32]` from f32 vectors (one copy, no per-element conversion).
pub fn vec3_array<'py>(py: Python<'py>, v: &[glam::Vec3]) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let flat: &[f32] = bytemuck::cast_slice(v);
    PyArray1::from_slice(py, flat).reshape([v.len(), 3])
}
