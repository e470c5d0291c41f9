//! Second-order reconstruction (MUSCL, van Leer 1979) with the minmod limiter,
//! of the depth, the surface and the velocities, as Audusse et al. (2004, §4)
//! reconstruct them: the bed at a face is the surface minus the depth there,
//! so a lake at rest stays flat at second order too.

/// minmod(a, b): the smaller slope when both have the same sign, else 0.
#[inline(always)]
pub fn minmod(a: f64, b: f64) -> f64 {
    // written as two selects, no branch: the signs of a smooth flow's
    // differences are a coin toss for the branch predictor
    let m = if a.abs() < b.abs() { a } else { b };
    if a * b > 0.0 {
        m
    } else {
        0.0
    }
}

/// Limited slope (per cell) of `q` from its two neighbours; a missing
/// neighbour (a wall, a building, the domain's edge) gives a flat cell.
#[inline]
pub fn slope(lo: Option<f64>, q: f64, hi: Option<f64>) -> f64 {
    match (lo, hi) {
        (Some(a), Some(b)) => minmod(q - a, b - q),
        _ => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minmod_keeps_face_values_between_neighbours() {
        assert_eq!(minmod(1.0, 2.0), 1.0);
        assert_eq!(minmod(-3.0, -2.0), -2.0);
        assert_eq!(minmod(1.0, -1.0), 0.0);
        // at an extremum the cell is flat: no new maximum at a face
        assert_eq!(slope(Some(1.0), 2.0, Some(1.5)), 0.0);
        let s = slope(Some(1.0), 2.0, Some(4.0));
        assert!(2.0 + 0.5 * s <= 4.0 && 2.0 - 0.5 * s >= 1.0);
    }
}
