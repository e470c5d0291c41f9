//! Bindings of `floodcrowd_core::geom`: the one point-in-polygon, ring check and ground height.

use pyo3::prelude::*;

/// Which of `points` `[(N, 2)] f64` [m] lie inside the ring `[(M, 2)] f64` [m]
/// (even–odd rule, either orientation): `[(N,) bool]`. The core's one
/// point-in-polygon (`geom::polygon::point_in_ring`).
#[pyfunction]
fn points_in_ring<'py>(
    py: Python<'py>,
    ring: numpy::PyReadonlyArray2<'py, f64>,
    points: numpy::PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, numpy::PyArray1<bool>>> {
    use glam::DVec2;
    let (r, p) = (ring.as_array(), points.as_array());
    if r.ncols() != 2 || p.ncols() != 2 {
        return Err(pyo3::exceptions::PyValueError::new_err("points_in_ring: ring and points must be (M, 2) and (N, 2) arrays [m]"));
    }
    let v: Vec<DVec2> = r.rows().into_iter().map(|q| DVec2::new(q[0], q[1])).collect();
    let inside: Vec<bool> =
        p.rows().into_iter().map(|q| floodcrowd_core::geom::polygon::point_in_ring(v.len(), |i| v[i], DVec2::new(q[0], q[1]))).collect();
    Ok(numpy::PyArray1::from_vec(py, inside))
}

/// Why the ring `[(M, 2)]` [m] is not a simple polygon (too few vertices, not
/// finite, zero area, self-intersecting), or None: the core's check
/// (`geom::polygon::ring_problem`), a closing repeat of the first vertex dropped.
#[pyfunction]
fn ring_problem(ring: Vec<(f64, f64)>) -> Option<String> {
    let mut v: Vec<glam::Vec2> = ring.iter().map(|&(x, y)| glam::Vec2::new(x as f32, y as f32)).collect();
    if v.len() > 1 && v.first() == v.last() {
        v.pop();
    }
    floodcrowd_core::geom::polygon::ring_problem(&v)
}

/// Ground heights [m] at `points` `[(N, 2)] f64` [m] of the height grid
/// `heights` `[(ny, nx)] f32` [m] with nodes `cell` [m] apart from `origin`
/// (x0, y0) [m]: bilinear, clamped at the edges (the core's
/// `geom::Heightfield::height`): `[(N,)] f32`.
#[pyfunction]
fn ground_heights<'py>(
    py: Python<'py>,
    origin: (f32, f32),
    cell: f32,
    heights: numpy::PyReadonlyArray2<'py, f32>,
    points: numpy::PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, numpy::PyArray1<f32>>> {
    let h = heights.as_array();
    let (ny, nx) = (h.nrows(), h.ncols());
    let hf = floodcrowd_core::geom::Heightfield {
        origin: glam::Vec2::new(origin.0, origin.1),
        cell,
        nx,
        ny,
        heights: h.iter().copied().collect(),
    };
    hf.validate().map_err(pyo3::exceptions::PyValueError::new_err)?;
    let p = points.as_array();
    Ok(numpy::PyArray1::from_vec(py, p.rows().into_iter().map(|q| hf.height(q[0] as f32, q[1] as f32)).collect()))
}

/// Add this module's functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(points_in_ring, m)?)?;
    m.add_function(wrap_pyfunction!(ring_problem, m)?)?;
    m.add_function(wrap_pyfunction!(ground_heights, m)?)?;
    Ok(())
}
