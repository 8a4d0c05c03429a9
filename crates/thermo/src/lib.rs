#![doc = include_str!("../README.md")]

/// Species database (embedded default or user file).
pub mod db;
/// Chemical equilibrium solver and mixture properties.
pub mod equilibrium;
/// Typed errors.
pub mod error;
mod linalg;
mod lp;
/// Reactant mixtures (fuel, oxidizer, O/F).
pub mod mixture;
/// Chamber, throat, nozzle expansion and specific impulse.
pub mod rocket;
/// NASA-9 species records: parsing and evaluation.
pub mod species;

pub use db::{ThermoDb, DEFAULT_THERMO_DATA};
pub use equilibrium::{
    ChemicalSystem, Constraint, Convergence, EquilibriumState, MixtureProperties, Plateau,
    CONDENSED_EXTRAPOLATION_K,
};
pub use error::{display_number, field_value, Result, ThermoError};
pub use mixture::{Component, FuelPhase, Oxidizer, Propellant, Reactants, MARS_AIR_MOLE_FRACTIONS};
pub use rocket::{
    AreaRatioExit, CombustionModel, ExitCondition, Expansion, Rocket, RocketPerformance, Station,
    Throat, AREA_RATIO_MAX, G0_M_S2, OF_MAX, OF_MIN,
};
pub use species::{Phase, Species, P_STANDARD_PA, R_J_MOL_K};
