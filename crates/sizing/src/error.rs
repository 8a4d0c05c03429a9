//! Typed errors of the sizing crate.

use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum SizingError {
    #[error("invalid {}: {expected}", absrp_thermo::field_value(field, *value))]
    InvalidInput {
        field: &'static str,
        value: f64,
        expected: String,
    },
    /// A config that cannot be parsed (syntax, unknown key, wrong type, non-finite number).
    #[error("{0}")]
    Config(String),
    /// A trajectory that could not be flown (integrator or map failure).
    #[error("flight: {0}")]
    Flight(String),
}

pub type Result<T> = std::result::Result<T, SizingError>;
