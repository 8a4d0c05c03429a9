//! The compressor-power constraint (thesis §4.8, Eqs 81–83): the power to compress the burned
//! oxidizer against the power the excess ingested oxidizer could give, along a design's flown
//! trajectory. The thesis found them of the same order (Fig 55) but never enforced it; here it
//! is reported for every design and optionally required.

use absrp_traj::sim::Trajectory;
use serde::{Deserialize, Serialize};

/// Which compression the required power assumes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CompressionModel {
    /// Eq 81 (no heat extracted; the larger).
    #[default]
    Isentropic,
    /// Eq 82 (with heat extraction).
    Isothermal,
}

/// Whether sizing requires the compressor power to be available.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CompressorRule {
    /// Reported, not required (the thesis).
    #[default]
    None,
    /// Required × (1 + margin) ≤ available at every state the ABSRP engine runs.
    RequiredLeAvailable,
}

/// `[vehicle.compressor]` of a sweep config.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CompressorConstraint {
    pub rule: CompressorRule,
    pub model: CompressionModel,
    /// Fraction of the required power kept in reserve (0: required ≤ available).
    pub margin: f64,
}

/// The worst state of a trajectory for the compressor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CompressorWorst {
    /// Largest required / available over the states where the ABSRP engine runs (∞ where
    /// nothing is available, e.g. an oxidizer-limited engine burning all it ingests).
    pub ratio: f64,
    pub required_w: f64,
    pub available_w: f64,
    pub t_s: f64,
    pub altitude_m: f64,
    pub mach: f64,
}

/// The worst required/available ratio of `model` along `tr` (None: no ABSRP engine state).
pub fn worst(tr: &Trajectory, model: CompressionModel) -> Option<CompressorWorst> {
    tr.samples
        .iter()
        .filter(|s| s.compressor_isentropic_w > 0.0)
        .map(|s| {
            let req = match model {
                CompressionModel::Isentropic => s.compressor_isentropic_w,
                CompressionModel::Isothermal => s.compressor_isothermal_w,
            };
            CompressorWorst {
                // what an oxidizer-limited engine leaves is rounding, not power
                ratio: if s.compressor_available_w > 1e-9 * req {
                    req / s.compressor_available_w
                } else {
                    f64::INFINITY
                },
                required_w: req,
                available_w: s.compressor_available_w,
                t_s: s.t_s,
                altitude_m: s.altitude_m,
                mach: s.mach,
            }
        })
        .max_by(|a, b| a.ratio.total_cmp(&b.ratio).then(b.t_s.total_cmp(&a.t_s)))
}

impl CompressorConstraint {
    /// Why `worst` violates the constraint (None: it holds, or no constraint is set).
    pub fn violation(&self, worst: Option<&CompressorWorst>) -> Option<String> {
        let w = worst?;
        match self.rule {
            CompressorRule::None => None,
            CompressorRule::RequiredLeAvailable if w.ratio * (1.0 + self.margin) <= 1.0 => None,
            CompressorRule::RequiredLeAvailable => Some(format!(
                "compressor power: {} power required {:.1} MW{} exceeds the {:.1} MW available \
                 from the excess oxidizer at t = {:.0} s ({:.1} km, Mach {:.2})",
                match self.model {
                    CompressionModel::Isentropic => "isentropic",
                    CompressionModel::Isothermal => "isothermal",
                },
                1e-6 * w.required_w,
                if self.margin > 0.0 {
                    format!(" (+{:.0} % margin)", 100.0 * self.margin)
                } else {
                    String::new()
                },
                1e-6 * w.available_w,
                w.t_s,
                1e-3 * w.altitude_m,
                w.mach
            )),
        }
    }

    /// The margin must be a fraction in [0, 10].
    pub fn validate(&self) -> crate::Result<()> {
        if !(self.margin.is_finite() && (0.0..=10.0).contains(&self.margin)) {
            return Err(crate::SizingError::InvalidInput {
                field: "vehicle.compressor.margin",
                value: self.margin,
                expected: "a fraction in 0..=10 of the required power".into(),
            });
        }
        Ok(())
    }
}
