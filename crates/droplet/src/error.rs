//! Typed errors of the droplet crate.

use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum DropletError {
    #[error("invalid {field} = {}: {expected}", readable(*value))]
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

/// Plain for ordinary magnitudes, exponent form beyond (never hundreds of digits).
fn readable(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-4..1e7).contains(&v.abs()) {
        format!("{v:.6e}")
    } else {
        format!("{v}")
    }
}
