//! The core's error type. Every variant carries enough context for a message a
//! user can act on; the Python bindings map each variant to an exception class.

use glam::Vec3;
use thiserror::Error;

/// Result alias used throughout the core.
pub type Result<T> = std::result::Result<T, FloodcrowdError>;

/// Why a blow-up was declared (SPEC §S3: "never silently explode").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BlowUpKind {
    /// A position, velocity or acceleration became NaN or infinite.
    NonFinite,
    /// A particle exceeded the configured runaway speed.
    RunawaySpeed,
    /// A particle crossed more than one support radius in one step (fixed dt too large).
    CflViolation,
    /// A particle ended a step deeper than one support radius inside a solid.
    InsideSolid,
    /// The adaptive time step fell below its floor.
    TimeStepCollapse,
}

impl BlowUpKind {
    /// The likely cause, in words, for the error message.
    pub fn likely_cause(self) -> &'static str {
        match self {
            BlowUpKind::NonFinite => {
                "the time step is too large for the stiffness (try a smaller fixed dt or the adaptive step), \
                 or the initial state is invalid"
            }
            BlowUpKind::RunawaySpeed => {
                "the time step is too large or the stiffness too low (particles are compressed and then \
                 released), or particles started inside a solid"
            }
            BlowUpKind::CflViolation => {
                "the fixed time step is too large: dt * speed exceeds the support radius; lower dt or use \
                 time_step = \"adaptive\""
            }
            BlowUpKind::InsideSolid => {
                "particles tunnelled through a boundary: the time step is too large or the boundary \
                 sampling too coarse"
            }
            BlowUpKind::TimeStepCollapse => {
                "accelerations are exploding; the scene is unstable (stiffness too low, particles \
                 overlapping at start, or water inside a solid)"
            }
        }
    }
}

/// All errors of the core.
#[derive(Debug, Error)]
pub enum FloodcrowdError {
    /// A parameter has an invalid value.
    #[error("invalid parameter `{field}` = {value}: {expected}")]
    InvalidParameter {
        /// Dotted path of the field, e.g. `water.spacing`.
        field: String,
        /// The value as given.
        value: String,
        /// What would be valid.
        expected: String,
    },
    /// Inconsistent or degenerate geometry.
    #[error("invalid geometry in `{field}`: {reason}")]
    Geometry {
        /// Dotted path of the offending item.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// The simulation diverged.
    #[error(
        "simulation blew up at step {step} (t = {time:.6} s): particle {particle} at \
         ({:.4}, {:.4}, {:.4}) m with velocity ({:.3}, {:.3}, {:.3}) m/s: {detail}. Likely cause: {}",
        position.x, position.y, position.z, velocity.x, velocity.y, velocity.z, kind.likely_cause()
    )]
    BlowUp {
        /// What was detected.
        kind: BlowUpKind,
        /// Step number at which it was detected.
        step: u64,
        /// Simulated time [s].
        time: f64,
        /// Stable particle id.
        particle: u32,
        /// Particle position [m].
        position: Vec3,
        /// Particle velocity [m/s].
        velocity: Vec3,
        /// Extra numbers (speed, limit, depth).
        detail: String,
    },
    /// The scene would need more memory than allowed.
    #[error("scene too large: {reason}")]
    TooLarge {
        /// Estimated need and the limit.
        reason: String,
    },
}

impl FloodcrowdError {
    /// Shorthand for [`FloodcrowdError::InvalidParameter`].
    pub fn invalid(field: impl Into<String>, value: impl std::fmt::Display, expected: impl Into<String>) -> Self {
        FloodcrowdError::InvalidParameter { field: field.into(), value: value.to_string(), expected: expected.into() }
    }
}
