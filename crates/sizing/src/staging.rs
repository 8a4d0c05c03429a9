//! Supersonic staging map (thesis §3.3.2, Fig 31): the propellant a design needs if
//! propulsion starts at each (altitude, speed, flight-path angle), from the targeted powered
//! descent of [`crate::evaluate`], on a rectilinear grid evaluated in parallel. The hypersonic
//! optimisation reads it along candidate entries.

use crate::design::{AeroshellKind, Architecture, Design};
use crate::error::{Result, SizingError};
use crate::evaluate::{evaluate, Setup, Staging};
use absrp_propmap::PropMap;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::Arc;

/// Rectilinear staging grid (each axis strictly increasing).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StagingGrid {
    pub altitude_m: Vec<f64>,
    pub speed_m_s: Vec<f64>,
    pub gamma_rad: Vec<f64>,
}

impl StagingGrid {
    /// 10 × 10 × 6 = 600 states over 2–20 km, 300–1800 m/s, −60° to +10° (the region entries of
    /// 70 t vehicles pass through between Mach 1.5 and 8).
    pub fn default_grid() -> Self {
        let lin = |a: f64, b: f64, n: usize| {
            (0..n)
                .map(|k| a + (b - a) * k as f64 / (n - 1) as f64)
                .collect::<Vec<_>>()
        };
        Self {
            altitude_m: lin(2e3, 20e3, 10),
            speed_m_s: lin(300.0, 1800.0, 10),
            gamma_rad: lin(-60f64.to_radians(), 10f64.to_radians(), 6),
        }
    }
    pub fn len(&self) -> usize {
        self.altitude_m.len() * self.speed_m_s.len() * self.gamma_rad.len()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Flat index of grid state (altitude i, speed j, gamma k).
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        (i * self.speed_m_s.len() + j) * self.gamma_rad.len() + k
    }
    fn validate(&self) -> Result<()> {
        for (name, ax) in [
            ("altitude_m", &self.altitude_m),
            ("speed_m_s", &self.speed_m_s),
            ("gamma_rad", &self.gamma_rad),
        ] {
            if ax.len() < 2 || ax.windows(2).any(|w| !(w[1] > w[0])) {
                return Err(SizingError::InvalidInput {
                    field: name,
                    value: ax.len() as f64,
                    expected: "a staging axis needs at least two strictly increasing nodes".into(),
                });
            }
        }
        Ok(())
    }
}

/// The map: propellant and flown peak ABSRP thrust per state (NaN where infeasible) and the
/// reasons.
#[derive(Debug, Clone, Serialize)]
pub struct StagingMap {
    pub grid: StagingGrid,
    pub propellant_kg: Vec<f64>,
    /// Largest ABSRP thrust flown from the state (descent or impulsive), N; 0 for Rocket-Only.
    /// It sizes the ABSRP engine (Eq 76).
    pub absrp_thrust_n: Vec<f64>,
    pub reasons: Vec<String>,
    pub feasible_states: usize,
}

fn locate(ax: &[f64], x: f64) -> Option<(usize, f64)> {
    let n = ax.len();
    if !(x >= ax[0] && x <= ax[n - 1]) {
        return None;
    }
    let i = ax.partition_point(|&v| v <= x).clamp(1, n - 1) - 1;
    Some((i, (x - ax[i]) / (ax[i + 1] - ax[i])))
}

impl StagingMap {
    /// Evaluate `design` at every grid state (rayon-parallel). `heading_rad`, latitude and
    /// longitude set the direction of flight at staging.
    pub fn build(
        setup: &Setup,
        arch: Architecture,
        kind: AeroshellKind,
        design: &Design,
        map: Option<Arc<PropMap>>,
        grid: StagingGrid,
        heading_rad: f64,
    ) -> Result<Self> {
        grid.validate()?;
        design.validate_physical(arch)?;
        let (na, nv, ng) = (
            grid.altitude_m.len(),
            grid.speed_m_s.len(),
            grid.gamma_rad.len(),
        );
        let states: Vec<(usize, usize, usize)> = (0..na)
            .flat_map(|i| (0..nv).flat_map(move |j| (0..ng).map(move |k| (i, j, k))))
            .collect();
        let out: Vec<(f64, f64, String)> = states
            .par_iter()
            .map(|&(i, j, k)| {
                let st = Staging {
                    altitude_m: grid.altitude_m[i],
                    speed_m_s: grid.speed_m_s[j],
                    gamma_rad: grid.gamma_rad[k],
                    heading_rad,
                    latitude_rad: 0.0,
                    longitude_rad: 0.0,
                    heat_load_j_cm2: 0.0,
                    q_max_pa: 0.0,
                };
                match evaluate(setup, arch, kind, design, map.clone(), &st) {
                    Ok(ev)
                        if ev.reason.is_empty()
                            || ev.reason.starts_with(crate::evaluate::NEGATIVE_PAYLOAD) =>
                    {
                        (ev.propellant_kg, ev.absrp_max_thrust_n, String::new())
                    }
                    Ok(ev) => (f64::NAN, f64::NAN, ev.reason),
                    Err(e) => (f64::NAN, f64::NAN, e.to_string()),
                }
            })
            .collect();
        let mut propellant = vec![f64::NAN; grid.len()];
        let mut thrust = vec![f64::NAN; grid.len()];
        let mut reasons = vec![String::new(); grid.len()];
        for (&(i, j, k), (p, t, r)) in states.iter().zip(out) {
            let idx = grid.index(i, j, k);
            propellant[idx] = p;
            thrust[idx] = t;
            reasons[idx] = r;
        }
        let feasible_states = propellant.iter().filter(|p| p.is_finite()).count();
        Ok(Self {
            grid,
            propellant_kg: propellant,
            absrp_thrust_n: thrust,
            reasons,
            feasible_states,
        })
    }

    /// Trilinear interpolation of the propellant at a state. Feasible corridors are often one
    /// cell wide, so a cell with infeasible corners still answers when its feasible corners
    /// carry at least half of the trilinear weight (the value is renormalised over them);
    /// None outside the grid or nearer the infeasible side. Callers verify the chosen state by
    /// flying it ([`crate::run::run_design`]).
    pub fn propellant_at(&self, altitude_m: f64, speed_m_s: f64, gamma_rad: f64) -> Option<f64> {
        self.interpolate(&self.propellant_kg, altitude_m, speed_m_s, gamma_rad)
    }

    /// Trilinear interpolation of the flown peak ABSRP thrust at a state (same support as
    /// [`Self::propellant_at`]).
    pub fn absrp_thrust_at(&self, altitude_m: f64, speed_m_s: f64, gamma_rad: f64) -> Option<f64> {
        self.interpolate(&self.absrp_thrust_n, altitude_m, speed_m_s, gamma_rad)
    }

    /// Distance from a state to the nearest feasible grid state, in grid cells (each axis
    /// scaled by its mean node spacing); infinite when no state is feasible.
    pub fn distance_to_feasible(&self, altitude_m: f64, speed_m_s: f64, gamma_rad: f64) -> f64 {
        let g = &self.grid;
        let cell = |ax: &[f64]| (ax[ax.len() - 1] - ax[0]) / (ax.len() - 1) as f64;
        let (ch, cv, cg) = (cell(&g.altitude_m), cell(&g.speed_m_s), cell(&g.gamma_rad));
        let mut best = f64::INFINITY;
        for (i, h) in g.altitude_m.iter().enumerate() {
            for (j, v) in g.speed_m_s.iter().enumerate() {
                for (k, gm) in g.gamma_rad.iter().enumerate() {
                    if self.propellant_kg[g.index(i, j, k)].is_finite() {
                        let d = ((altitude_m - h) / ch).powi(2)
                            + ((speed_m_s - v) / cv).powi(2)
                            + ((gamma_rad - gm) / cg).powi(2);
                        best = best.min(d);
                    }
                }
            }
        }
        best.sqrt()
    }

    fn interpolate(
        &self,
        field: &[f64],
        altitude_m: f64,
        speed_m_s: f64,
        gamma_rad: f64,
    ) -> Option<f64> {
        let g = &self.grid;
        let (i, a) = locate(&g.altitude_m, altitude_m)?;
        let (j, b) = locate(&g.speed_m_s, speed_m_s)?;
        let (k, c) = locate(&g.gamma_rad, gamma_rad)?;
        let (mut v, mut w_ok) = (0.0, 0.0);
        for (di, wi) in [(0, 1.0 - a), (1, a)] {
            for (dj, wj) in [(0, 1.0 - b), (1, b)] {
                for (dk, wk) in [(0, 1.0 - c), (1, c)] {
                    let w = wi * wj * wk;
                    if w == 0.0 {
                        continue;
                    }
                    let p = field[g.index(i + di, j + dj, k + dk)];
                    if p.is_finite() {
                        v += w * p;
                        w_ok += w;
                    }
                }
            }
        }
        (w_ok >= 0.5).then(|| v / w_ok)
    }
}
