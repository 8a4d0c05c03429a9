//! # absrp
//!
//! Atmospheric-breathing supersonic retropropulsion (ABSRP) toolkit for Mars entry, descent
//! and landing. This root crate re-exports the member crates for embedding in other codes.

/// Single Mg particle burning in CO2: quasi-steady two-zone model, burn time, d² law.
pub use absrp_droplet as droplet;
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
