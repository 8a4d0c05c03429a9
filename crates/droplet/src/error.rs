//! Typed errors of the droplet crate.

use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum DropletError {
    #[error("invalid {field} = {value}: {expected}")]
    InvalidInput {
        field: &'static str,
        value: f64,
        expected: String,
    },
    #[error("property data: {0}")]
    Data(String),
    /// The quasi-steady Newton solve did not converge.
    #[error("quasi-steady solve did not converge after {iterations} iterations (residual {residual:.3e}): {why}")]
    NoConvergence {
        iterations: usize,
        residual: f64,
        why: String,
    },
}

pub type Result<T> = std::result::Result<T, DropletError>;
