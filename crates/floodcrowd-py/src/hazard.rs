//! Bindings of `floodcrowd_core::hazard`: the water column's depth.

use pyo3::prelude::*;

/// Water depth [m] per cell, `[(ny, nx) f32]`, of the particles `positions`
/// `[(N, 3) f32]` of spacing `spacing` [m] and support radius `h` [m], on
/// `nx × ny` cells of edge `cell` [m] from `origin` (x, y) [m]: the column
/// definition the agents and the flood map use (spray, fewer than 5 neighbours
/// within h, left out), for water frames read back from a run directory.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn depth_map<'py>(
    py: Python<'py>,
    positions: numpy::PyReadonlyArray2<'py, f32>,
    spacing: f32,
    h: f32,
    origin: (f32, f32),
    cell: f32,
    nx: usize,
    ny: usize,
) -> PyResult<Bound<'py, numpy::PyArray2<f32>>> {
    use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
    let shape = positions.shape();
    if shape.len() != 2 || shape[1] != 3 {
        return Err(pyo3::exceptions::PyValueError::new_err(format!("positions must have shape (N, 3), got {shape:?}")));
    }
    if !(spacing > 0.0 && h > 0.0 && cell > 0.0) || nx == 0 || ny == 0 {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "depth_map: spacing {spacing} m, h {h} m, cell {cell} m must be > 0 and nx {nx}, ny {ny} at least 1"
        )));
    }
    let a = positions.as_array();
    let pos: Vec<glam::Vec3> = (0..shape[0]).map(|i| glam::Vec3::new(a[[i, 0]], a[[i, 1]], a[[i, 2]])).collect();
    use floodcrowd_core::hazard::column::{cell_columns, water_mask};
    let keep = water_mask(&pos, h, floodcrowd_core::sim::SPRAY_NEIGHBOURS);
    let vel = vec![glam::Vec3::ZERO; pos.len()];
    let (depth, _, _) = cell_columns(&pos, &vel, &keep, spacing, glam::Vec2::new(origin.0, origin.1), cell, nx, ny);
    PyArray1::from_vec(py, depth).reshape([ny, nx])
}

/// Add this module's functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(depth_map, m)?)?;
    Ok(())
}
