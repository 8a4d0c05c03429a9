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
//!
//! Embedded in a flight code through the member crates (`absrp-thermo`, `absrp-traj`): the
//! engine's I_SP,eff through a nozzle of area ratio 40, then the fuel-optimal landing that
//! burns at it.
//!
//! ```
//! use absrp_thermo::{CombustionModel, ExitCondition, Expansion, FuelPhase, Oxidizer};
//! use absrp_thermo::{Propellant, Rocket, ThermoDb};
//! use absrp_traj::atmosphere::Exponential;
//! use absrp_traj::guidance::{solve, GuidanceDrag, GuidanceSettings, LandingProblem};
//! let db = ThermoDb::embedded();
//! let prop = Propellant::magnesium(&db, FuelPhase::Condensed, 298.15, Oxidizer::Co2, 200.0, 4.0)?;
//! let r = prop.reactants(&db)?;
//! let nozzle = [ExitCondition::AreaRatio(40.0)];
//! let engine = Rocket::new(&db, &r)?
//!     .performance_at(&r, 4.0, 1.0e6, &nozzle, CombustionModel::Cp, Expansion::Shifting)?;
//! let mars = Exponential { rho0_kg_m3: 0.0132, scale_height_m: 11_100.0, t_k: 210.0 };
//! let landing = LandingProblem {
//!     mass_kg: 80e3, min_mass_kg: 50e3, gravity_m_s2: 3.71,
//!     position_m: [0.0, 0.0, 3000.0], velocity_m_s: [250.0, 0.0, -150.0],
//!     thrust_min_n: 480e3, thrust_max_n: 1.2e6, isp_s: engine.isp_eff_s,
//!     pointing_max_rad: std::f64::consts::FRAC_PI_2,
//!     drag: Some(GuidanceDrag { cd_area_m2: 111.8, atmosphere: &mars }),
//!     target_m: None, glide_slope_rad: None, vertical_descent_fraction: 0.0, t_f_hint_s: None,
//! };
//! let plan = solve(&landing, &GuidanceSettings::default())?;
//! assert!(plan.propellant_kg > 0.0 && plan.propellant_kg < 30e3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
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
