//! Typed errors of the traj crate.

use thiserror::Error;

#[derive(Debug, Error)]
pub enum TrajError {
    #[error("invalid {field} = {value}: {expected}")]
    InvalidInput {
        field: &'static str,
        value: f64,
        expected: String,
    },
    #[error("atmosphere table line {line}: {message}")]
    AtmosphereTable { line: usize, message: String },
    #[error("propulsion map: {0}")]
    Map(#[from] absrp_propmap::PropMapError),
    #[error("integrator: {0}")]
    Integrator(String),
}

pub type Result<T> = std::result::Result<T, TrajError>;
