//! # absrp
//!
//! Atmospheric-breathing supersonic retropropulsion (ABSRP) toolkit for Mars entry, descent
//! and landing. This root crate re-exports the member crates for embedding in other codes.
//!
//! ```
//! // one rocket point of a Mg/CO2 engine (O/F 4, 1 MPa chamber expanded to 1 kPa)
//! use absrp::thermo::{CombustionModel, Expansion, FuelPhase, Oxidizer, Propellant, Rocket, ThermoDb};
//! let db = ThermoDb::embedded();
//! let prop = Propellant::magnesium(&db, FuelPhase::Condensed, 298.15, Oxidizer::Co2, 200.0, 4.0).unwrap();
//! let r = prop.reactants(&db).unwrap();
//! let perf = Rocket::new(&db, &r).unwrap()
//!     .performance(&r, 4.0, 1.0e6, &[1.0e3], CombustionModel::Cp, Expansion::Shifting)
//!     .unwrap();
//! assert!(perf.isp_s > 150.0 && perf.isp_s < 230.0);
//! assert!((absrp::core::G0_M_S2 - 9.80665).abs() < 1e-12);
//! ```

/// Constants, TOML parsing, atomic writes and message formatting shared by every crate.
pub use absrp_core as core;
/// Single Mg particle burning in CO2: quasi-steady two-zone model, burn time, d² law.
pub use absrp_droplet as droplet;
/// The studies as a library: sweeps, Monte Carlo, exploration, map sets, flights, landings,
/// and the driver that runs them (threads, shards, output sets, merges, progress).
pub use absrp_jobs as jobs;
/// Finite-rate Mg/CO2 chemistry: mechanisms, 0-D reactor, ignition delay, burning time.
pub use absrp_kinetics as kinetics;
/// Propulsion maps: supersonic-only I_SP, mass flux and expansion-pressure tables.
pub use absrp_propmap as propmap;
/// Vehicle sizing: mass estimating relations, size-as-you-fly payload.
pub use absrp_sizing as sizing;
/// Thermochemistry: species data, equilibrium, rocket performance.
pub use absrp_thermo as thermo;
/// Trajectories: Mars environment, 3DOF equations of motion, ABSRP engine, impulsive maneuver.
pub use absrp_traj as traj;
