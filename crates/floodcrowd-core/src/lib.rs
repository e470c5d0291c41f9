//! floodcrowd-core: all of floodcrowd's computation.
//!
//! Layers (each depends only on the ones above it; see `docs/ARCHITECTURE.md`):
//! - [`geom`]: vectors, boxes, polygons, heightfields;
//! - [`grid`]: the one uniform cell grid of SPEC §S2 (counting/comparison sort by
//!   cell key, 27-cell neighbour queries, a naive O(n²) reference);
//! - [`sph`]: the water (SPEC §S3): kernels, equations of state, Akinci 2012
//!   boundaries, emitters and sinks, the WCSPH solver;
//! - [`swe`]: the 2D shallow-water backend (issue 16), for floods over a town;
//! - [`sim`]: the world and its ordered, timed step (SPEC §S11). It is the only
//!   module that will see water and people together.
//!
//! The core does no file I/O and draws nothing; the Python package does that.
#![warn(missing_docs)]

pub mod agents;
pub mod error;
pub mod geom;
pub mod grid;
pub mod hazard;
pub mod nav;
pub mod params;
pub mod sim;
pub mod sph;
pub mod swe;

pub use error::{FloodcrowdError, Result};
pub use glam::Vec3;
