//! Typed errors of the sizing crate.

use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum SizingError {
    #[error("invalid {field} = {value}: {expected}")]
    InvalidInput {
        field: &'static str,
        value: f64,
        expected: String,
    },
    /// A trajectory that could not be flown (integrator or map failure).
    #[error("flight: {0}")]
    Flight(String),
}

pub type Result<T> = std::result::Result<T, SizingError>;
