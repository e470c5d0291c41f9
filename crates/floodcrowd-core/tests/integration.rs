//! Integration tests of the core, compiled as one binary (one link step).
//! Physics tests: run with `cargo test --release`.
mod integration {
    pub mod agents_crowd;
    mod agents_water;
    mod checkpoint;
    pub mod common;
    mod nav_exact;
    mod nav_properties;
    mod swe;
    mod swe_window;
    mod swe_world;
    mod water_blowup;
    mod water_budget;
    mod water_conservation;
    mod water_determinism;
    mod water_hydrostatic;
}
