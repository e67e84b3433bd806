//! Blade response: the modal blade model ([`model`]), the hub's motion it may sit on
//! ([`base`]), the periodic harmonic-balance solver
//! ([`periodic`]), the time-marching reference ([`march`]) and the FFT interpolation of the
//! indicial option ([`upsample`]). Pure numerics.

pub mod base;
pub mod march;
pub mod model;
pub mod periodic;
pub mod upsample;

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
