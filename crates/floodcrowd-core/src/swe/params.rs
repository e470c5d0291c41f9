//! Parameters of the shallow-water backend (`[water] model = "swe"`, issue 16).

crate::declare_params! {
    /// Parameters of the 2D shallow-water solver, declared once.
    pub struct SweParams in "swe" {
        /// Courant number: dt ≤ cfl / max((|u| + c)/dx + (|v| + c)/dy) (≤ 0.5 keeps the second-order scheme positive)
        cfl: f64 = 0.45, unit "-", gt 0.0, le 1.0;
        /// Upper bound of the step
        max_dt: f64 = 5.0, unit "s", gt 0.0;
        /// Second order in space and time (MUSCL with minmod slopes, Heun's SSP Runge–Kutta); off: first order, explicit Euler
        second_order: bool = true, unit "-";
        /// Manning's roughness n (0: no bed friction)
        manning: f64 = 0.0, unit "s/m^(1/3)", ge 0.0, le 1.0;
        /// Below this depth a cell is dry: its velocity is zero
        dry_depth: f64 = 1e-6, unit "m", gt 0.0, le 0.1;
        /// Acceleration of gravity
        gravity: f64 = 9.81, unit "m/s²", gt 0.0;
        /// Cell edge of the grid over the domain (default: the terrain's node spacing; needed on flat ground)
        cell: Option<f64> = None, unit "m", gt 0.0;
        /// Still water up to this surface elevation at the start, wherever the bed is lower (besides [[water.blocks]])
        level: Option<f64> = None, unit "m";
    }
}
