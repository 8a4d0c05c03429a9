#![doc = include_str!("../README.md")]

/// Atmosphere models (layered default, exponential, user table).
pub mod atmosphere;
/// Continuity checks at the joins of a flown trajectory.
pub mod continuity;
/// The ABSRP and impulsive engines.
pub mod engine;
/// Closed-loop entry guidance: bank predictor–corrector to the staging target.
pub mod entry_guidance;
/// Typed errors.
pub mod error;
/// Fuel-optimal landing guidance: lossless convexification, Clarabel SOCP.
pub mod guidance;
/// The impulsive maneuver (Eqs 61–71).
pub mod impulsive;
/// Dormand–Prince 5(4) with dense output and events.
pub mod integrator;
/// The flown powered landing: engines, closed-loop guidance, ignition search.
pub mod landing;
/// Whole flights from TOML: phases, engines, impulsive maneuver.
pub mod mission;
/// Monte Carlo dispersion analysis of a flown mission.
pub mod montecarlo;
/// Mars constants and gravity.
pub mod planet;
/// Normal shock and stagnation (Eqs 38–44).
pub mod shock;
/// Equations of motion, phases, trajectories.
pub mod sim;
/// Phase stops (re-exported as `sim::Stop`).
pub mod stop;
/// Aeroshells, heating, bank profile.
pub mod vehicle;

pub use error::{GuidanceError, Result, TrajError};

// The types one trajectory needs, at the crate root (`use absrp_traj::{Flight, Phase, ...}`).
pub use atmosphere::{
    AtmState, Atmosphere, Exponential, LayeredExponential, PerturbedAtmosphere, TableAtmosphere,
    Windy,
};
pub use engine::{AbsrpEngine, G0_M_S2};
pub use guidance::{GuidanceSettings, GuidanceSolution, GuidanceStatus, LandingProblem};
pub use integrator::Settings;
pub use landing::{fly_landing, LandingEngine, LandingOptions};
pub use mission::{MissionConfig, MissionResult};
pub use planet::Planet;
pub use sim::{
    Flight, Initial, Phase, Propulsion, Sample, State, Steering, Stop, Trajectory, VehicleState,
};
pub use vehicle::{Aeroshell, BankProfile};
