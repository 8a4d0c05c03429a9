//! # absrp-sizing
//!
//! Vehicle sizing for the ABSRP study (thesis §3.3.4.5, Chapter 4): the mass estimating
//! relations of Eqs 72–80 with margins and the size-as-you-fly payload. The staging map,
//! hypersonic bank optimisation and design sweeps of the sizing issue build on this.

/// Typed errors.
pub mod error;
/// Mass estimating relations and payload.
pub mod mass;

pub use error::{Result, SizingError};
pub use mass::{size, FlownVehicle, MassBreakdown, MassParams, Shape};
