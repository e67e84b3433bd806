//! Blade response: the modal blade model ([`model`]), the periodic harmonic-balance solver
//! ([`periodic`]) and the time-marching reference ([`march`]). Pure numerics.

pub mod march;
pub mod model;
pub mod periodic;

/// Errors of the response solvers, with the numbers that explain them.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum DynamicsError {
    #[error(
        "periodic response did not converge: {iterations} iterations, last change {residual:.3e}"
    )]
    NotConverged { iterations: usize, residual: f64 },
    #[error("the harmonic balance matrix of harmonic {harmonic} is singular (undamped resonance?)")]
    Singular { harmonic: usize },
    #[error("{0}")]
    Model(String),
}
