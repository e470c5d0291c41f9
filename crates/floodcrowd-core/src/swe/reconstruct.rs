//! Second-order reconstruction (MUSCL, van Leer 1979) with the minmod limiter,
//! of the depth, the surface and the velocities, as Audusse et al. (2004, §4)
//! reconstruct them: the bed at a face is the surface minus the depth there,
//! so a lake at rest stays flat at second order too. The slopes are taken in
//! `kernel.rs` :: `row_faces`, where a missing neighbour (a wall, a building,
//! the domain's edge) reads as the cell itself and so gives a flat cell.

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minmod_keeps_face_values_between_neighbours() {
        assert_eq!(minmod(1.0, 2.0), 1.0);
        assert_eq!(minmod(-3.0, -2.0), -2.0);
        assert_eq!(minmod(1.0, -1.0), 0.0);
        // the slope of q = 2 between neighbours 1 and 1.5: at an extremum the
        // cell is flat, no new maximum at a face
        assert_eq!(minmod(2.0 - 1.0, 1.5 - 2.0), 0.0);
        // between 1 and 4: the face values stay between the neighbours
        let s = minmod(2.0 - 1.0, 4.0 - 2.0);
        assert!(2.0 + 0.5 * s <= 4.0 && 2.0 - 0.5 * s >= 1.0);
    }
}
