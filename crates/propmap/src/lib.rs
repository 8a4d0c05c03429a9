//! # absrp-propmap
//!
//! Supersonic-only propulsion maps of the Mg/CO2 ABSRP engine (thesis §2.6, §3.3.4.2–3.3.4.3):
//! for each O/F and combustion model (constant pressure, constant volume, and their mean, the
//! thesis default), I_SP(P_comb, P_exp) and ṁ/A(P_comb, P_exp) on the supersonic branch only
//! (Eq 52, Figs 35–36), the choke flux ṁ/A|choke(P_comb) (Eq 47), and the inverted table
//! P_exp(P_comb, ṁ/A) (Eq 51, Fig 37) with its round-trip check (Fig 38). Reactants are at
//! T_comb from a configurable P–T relation (default thesis Eq 27).
//!
//! Maps are written as versioned, checksummed little-endian files (docs/map-format.md) and
//! read back with [`PropMap::open`]; lookups interpolate in log pressure and never allocate.
//! The trajectory and sizing crates fly on these maps, never on the equilibrium solver.

/// Log-uniform axes.
pub mod axis;
/// Map-set configuration (TOML).
pub mod config;
/// Typed errors.
pub mod error;
/// The binary file format.
pub mod format;
/// Map generation from the thermo crate.
pub mod generate;
/// In-memory maps and lookups.
pub mod map;
/// Map sources: in memory, a directory of map files, or a content-addressed cache.
pub mod store;

pub use config::{MapConfig, MapModel, TemperatureRelation};
pub use error::{PropMapError, Result};
pub use generate::{generate, generate_one, map_file_name};
pub use map::{Lookup, MapHeader, MapSet, MapStats, OutOfRange, PropMap};
pub use store::{cache_key, store_in, MapSource, CACHE_ENV};
