//! Typed errors of the traj crate.

use thiserror::Error;

#[derive(Debug, Error)]
pub enum TrajError {
    #[error("invalid {}: {expected}", absrp_core::field_value(field, *value))]
    InvalidInput {
        field: &'static str,
        value: f64,
        expected: String,
    },
    /// A config that cannot be parsed (syntax, unknown key, wrong type, non-finite number).
    #[error("{0}")]
    Config(String),
    #[error("atmosphere table line {line}: {message}")]
    AtmosphereTable { line: usize, message: String },
    #[error("propulsion map: {0}")]
    Map(#[from] absrp_propmap::PropMapError),
    #[error("integrator: {0}")]
    Integrator(String),
    /// The guidance solver failed on a problem it should solve (numerics, not physics).
    #[error("landing guidance: {0}")]
    Guidance(#[from] GuidanceError),
    /// No landing exists from the state (physics: too low, too fast, too little thrust or
    /// propellant).
    #[error("cannot land from here: {0}")]
    LandingInfeasible(String),
    /// The drag fixed-point of a landing solve did not settle: the plan's drag model is not
    /// self-consistent (numerics of the planning model, not a missing landing).
    #[error(
        "landing guidance: drag fixed-point did not converge in {iterations} iterations \
         (last change {residual_m_s2:.2e} m/s²)"
    )]
    DragNotConverged {
        iterations: usize,
        residual_m_s2: f64,
    },
    /// Two legs of a trajectory that do not join (a state jump that is not a declared event).
    #[error("trajectory discontinuity: {0}")]
    Discontinuity(String),
}

/// Why the landing-guidance SOCP failed on a problem it should solve; the solver's own error
/// is kept as the source.
#[derive(Debug, Error)]
pub enum GuidanceError {
    #[error("solver settings: {0}")]
    Settings(#[from] clarabel::solver::DefaultSettingsBuilderError),
    #[error("SOCP set-up: {0:?}")]
    Setup(#[source] clarabel::solver::SolverError),
    /// Clarabel stopped with a status that is neither a solution nor infeasibility.
    #[error(
        "SOCP ended {status:?} after {iterations} iterations (primal residual {primal_residual:.2e})"
    )]
    Ended {
        status: clarabel::solver::SolverStatus,
        iterations: u32,
        primal_residual: f64,
    },
    #[error("SOCP returned a non-finite solution")]
    NonFinite,
}

pub type Result<T> = std::result::Result<T, TrajError>;
