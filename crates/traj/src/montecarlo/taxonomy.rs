//! Why a dispersed run did not land: one cause per failed run, from the flight's own reason.
//!
//! The reasons are written by the flight code ([`crate::landing::Lander::fly`], the
//! mission's ignition rules, [`super::fly_run`]); each starts with words that name its cause,
//! and [`FailureCause::classify`] reads them. A reason no rule recognises is `Other` (a test
//! keeps every reason the code writes classified).

use serde::Serialize;

/// The cause of a failed run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureCause {
    /// The hypersonic phase reached the ground before its staging trigger fired.
    StagingNeverTriggered,
    /// The ground came during oxidizer ingestion (before the store reached its target).
    GroundWhileIngesting,
    /// No cycle of the ignition rule found a burn that stops the vehicle above the ground.
    NoFeasibleIgnition,
    /// The guidance found no landing even at full thrust and after its braking fallbacks.
    GuidanceInfeasible,
    /// The stored oxidizer (or the carried propellant) ran out during the landing.
    PropellantExhausted,
    /// The vehicle touched down faster than the touchdown limits.
    TouchdownTooFast,
    /// The landing ended (or hovered) above the ground.
    StalledAboveGround,
    /// The flight's time limit came first.
    TimeLimit,
    /// The dispersed inputs made an invalid vehicle (e.g. a negative mass).
    InvalidInput,
    /// The flight itself failed (integrator, map lookup, ...).
    FlightError,
    Other,
}

impl FailureCause {
    /// Every cause, in report order.
    pub const ALL: [FailureCause; 11] = [
        Self::StagingNeverTriggered,
        Self::GroundWhileIngesting,
        Self::NoFeasibleIgnition,
        Self::GuidanceInfeasible,
        Self::PropellantExhausted,
        Self::TouchdownTooFast,
        Self::StalledAboveGround,
        Self::TimeLimit,
        Self::InvalidInput,
        Self::FlightError,
        Self::Other,
    ];

    /// The snake_case name (as in `mc_summary.json` and `runs.csv`).
    pub fn name(self) -> &'static str {
        match self {
            Self::StagingNeverTriggered => "staging_never_triggered",
            Self::GroundWhileIngesting => "ground_while_ingesting",
            Self::NoFeasibleIgnition => "no_feasible_ignition",
            Self::GuidanceInfeasible => "guidance_infeasible",
            Self::PropellantExhausted => "propellant_exhausted",
            Self::TouchdownTooFast => "touchdown_too_fast",
            Self::StalledAboveGround => "stalled_above_ground",
            Self::TimeLimit => "time_limit",
            Self::InvalidInput => "invalid_input",
            Self::FlightError => "flight_error",
            Self::Other => "other",
        }
    }

    /// The cause named `name` ([`FailureCause::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|c| c.name() == name)
    }

    /// The cause of a failed run from its reason, and the phase the flight ended in (its
    /// propulsion kind's name: "none" for the first, lifting phase, "ingest", ...).
    pub fn classify(reason: &str, ended_in_first_phase: bool, ended_ingesting: bool) -> Self {
        let r = reason.to_ascii_lowercase();
        if r.starts_with("invalid dispersed input") {
            Self::InvalidInput
        } else if r.starts_with("flight failed") {
            Self::FlightError
        } else if r.starts_with("guidance infeasible") {
            Self::GuidanceInfeasible
        } else if r.starts_with("propellant exhausted") {
            Self::PropellantExhausted
        } else if r.starts_with("touchdown too fast") {
            Self::TouchdownTooFast
        } else if r.contains("above the ground") && !r.starts_with("no ") {
            Self::StalledAboveGround
        } else if r.contains("time limit") {
            Self::TimeLimit
        } else if ended_in_first_phase {
            Self::StagingNeverTriggered
        } else if ended_ingesting {
            Self::GroundWhileIngesting
        } else if r.starts_with("no feasible ignition") || r.starts_with("no landing") {
            Self::NoFeasibleIgnition
        } else {
            Self::Other
        }
    }
}

/// Failed runs of one cause and the dispersed inputs that drive it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CauseCount {
    pub cause: FailureCause,
    pub count: usize,
    /// Spearman rank correlation of each dispersed input with the indicator of this cause
    /// over all runs, largest magnitude first (the inputs that push runs into it).
    pub drivers: Vec<(String, f64)>,
}
