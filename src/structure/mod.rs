//! Blade structural dynamics: rotating-beam finite elements and rotating natural modes.
//!
//! [`beam`] assembles mass, stiffness and damping matrices of one blade; [`lanczos`] solves the
//! generalized eigenproblem for its lowest modes; [`modes`] labels them; [`shape`] holds the
//! element shape functions; [`calibrate`] fits a blade's scale factors to target frequencies
//! (the presets' provenance); [`reference`](mod@reference) holds independent reference cases.
//! Pure numerics: no I/O, no printing.

pub mod beam;
pub mod calibrate;
pub mod lanczos;
pub mod modes;
pub mod reference;
pub mod shape;

pub use beam::{BeamOptions, DEFAULT_ELEMENTS, Mesh};
pub use modes::{
    BladeModes, DEFAULT_MODE_COUNT, Mode, ModeKind, ModeOptions, blade_modes, fan_plot,
};

/// Errors of the structural solver.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum StructureError {
    #[error("the blade mass matrix is not positive definite (a negative or zero local mass?)")]
    MassNotPositiveDefinite,
    #[error("eigen solver failed: {0}")]
    Eigen(String),
}
