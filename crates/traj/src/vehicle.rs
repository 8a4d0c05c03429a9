//! Vehicle aerodynamics, stagnation-point heating and the bank-angle profile.

use crate::error::{Result, TrajError};
use serde::{Deserialize, Serialize};

/// Sutton–Graves constant for CO2 atmospheres, kg^0.5/m (q = k sqrt(ρ/R_n) V³, W/m²;
/// shared/reference/literature-notes.md).
pub const SUTTON_GRAVES_CO2: f64 = 1.9027e-4;

/// Aerodynamic shape: drag coefficient, hypersonic L/D, reference area, nose radius.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Aeroshell {
    pub cd: f64,
    pub l_over_d: f64,
    pub reference_area_m2: f64,
    pub nose_radius_m: f64,
}

impl Aeroshell {
    /// 70° sphere-cone, 10 m diameter (thesis §4.2): L/D 0.3, C_D 1.424; nose radius D/4.
    pub fn blunt_10m() -> Self {
        Self {
            cd: 1.424,
            l_over_d: 0.3,
            reference_area_m2: std::f64::consts::PI * 25.0,
            nose_radius_m: 2.5,
        }
    }
    /// Slender mid-L/D body, 10 m diameter (thesis §4.2): L/D 0.68, C_D 1.713; nose radius
    /// taken as the 5 m hemispherical cap (an assumption: the thesis gives none).
    pub fn slender_10m() -> Self {
        Self {
            cd: 1.713,
            l_over_d: 0.68,
            reference_area_m2: std::f64::consts::PI * 25.0,
            nose_radius_m: 5.0,
        }
    }
    /// Sutton–Graves stagnation-point convective heat flux, W/m².
    pub fn heat_flux_w_m2(&self, rho_kg_m3: f64, v_m_s: f64) -> f64 {
        SUTTON_GRAVES_CO2 * (rho_kg_m3 / self.nose_radius_m).sqrt() * v_m_s.powi(3)
    }
}

/// Bank angle (rad) at Mach nodes, linearly interpolated, held beyond the end nodes
/// (thesis §3.3.1: 12 nodes, denser at high Mach).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BankProfile {
    /// Mach nodes, strictly decreasing (entry first).
    pub mach: Vec<f64>,
    pub bank_rad: Vec<f64>,
}

/// The thesis's 12 Mach nodes from entry (Mach ~ 30 at 4 km/s... 125 km) down to Mach 1,
/// denser at high Mach.
pub const DEFAULT_MACH_NODES: [f64; 12] = [
    30.0, 26.0, 22.0, 19.0, 16.0, 13.0, 11.0, 9.0, 7.0, 5.0, 3.0, 1.0,
];

impl BankProfile {
    pub fn new(mach: Vec<f64>, bank_rad: Vec<f64>) -> Result<Self> {
        if mach.len() != bank_rad.len() || mach.is_empty() {
            return Err(TrajError::InvalidInput {
                field: "bank profile",
                value: mach.len() as f64,
                expected: format!(
                    "as many bank angles as Mach nodes ({} vs {})",
                    bank_rad.len(),
                    mach.len()
                ),
            });
        }
        if mach.windows(2).any(|w| !(w[1] < w[0])) {
            return Err(TrajError::InvalidInput {
                field: "bank profile Mach nodes",
                value: mach[0],
                expected: "must decrease strictly".into(),
            });
        }
        Ok(Self { mach, bank_rad })
    }
    /// A constant bank angle on the default nodes.
    pub fn constant(bank_rad: f64) -> Self {
        Self {
            mach: DEFAULT_MACH_NODES.to_vec(),
            bank_rad: vec![bank_rad; DEFAULT_MACH_NODES.len()],
        }
    }
    pub fn at(&self, mach: f64) -> f64 {
        let n = self.mach.len();
        if mach >= self.mach[0] {
            return self.bank_rad[0];
        }
        if mach <= self.mach[n - 1] {
            return self.bank_rad[n - 1];
        }
        let k = self
            .mach
            .iter()
            .position(|&m| m <= mach)
            .unwrap_or(n - 1)
            .max(1);
        let w = (self.mach[k - 1] - mach) / (self.mach[k - 1] - self.mach[k]);
        self.bank_rad[k - 1] + w * (self.bank_rad[k] - self.bank_rad[k - 1])
    }
}
