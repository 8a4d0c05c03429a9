//! Burn-time integration (thesis §2.5.1): the Mg mass from the initial size to burnout with
//! the instantaneous quasi-steady state at each step; MgO and C from the surface reaction
//! stay on the particle (they add to its radius but do not hinder vaporization or reaction,
//! the thesis's assumption).

use crate::error::{DropletError, Result};
use crate::props::Properties;
use crate::quasi_steady::{solve, Problem, QuasiSteady};
use serde::Serialize;

/// RK4 steps in u = (m_Mg/m0)^(1/3) from 1 to 0 (dt/du is linear in u for a pure d² law and
/// smooth at burnout when deposits keep the radius finite).
pub const DEFAULT_STEPS: usize = 16;

/// Smallest u = (m_Mg/m0)^(1/3) a quasi-steady state is solved at.
const W_MIN: f64 = 1e-6;

/// One point of the burn history.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BurnPoint {
    pub t_s: f64,
    pub mg_mass_kg: f64,
    pub deposit_mass_kg: f64,
    pub surface_radius_m: f64,
    pub surface_temperature_k: f64,
    pub flame_temperature_k: f64,
    pub flame_radius_m: f64,
    pub mg_consumption_kg_s: f64,
}

/// Burn time and history.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Burn {
    pub burn_time_s: f64,
    pub initial_diameter_m: f64,
    pub history: Vec<BurnPoint>,
    /// Quasi-steady solves made.
    pub solves: usize,
}

/// State along the burn: Mg mass and deposited MgO and C masses.
#[derive(Clone, Copy)]
struct Masses {
    mg: f64,
    mgo: f64,
    c: f64,
}

fn radius(p: &Properties, m: &Masses) -> f64 {
    let v = m.mg.max(0.0) / p.rho_mg_kg_m3 + m.mgo / p.rho_mgo_kg_m3 + m.c / p.rho_c_kg_m3;
    (3.0 * v / (4.0 * std::f64::consts::PI)).cbrt()
}

/// Burn a Mg sphere of initial diameter `d0_m` in `base`'s ambient (its radius is replaced
/// along the burn) to burnout; `steps` RK4 steps (≥ 2).
pub fn burn(p: &Properties, base: &Problem, d0_m: f64, steps: usize) -> Result<Burn> {
    if !(d0_m > 0.0 && d0_m < 2e-2) {
        return Err(DropletError::InvalidInput {
            field: "diameter_m",
            value: d0_m,
            expected: "must be in (0, 0.02) m".into(),
        });
    }
    let steps = steps.max(2);
    let m0 = p.rho_mg_kg_m3 * std::f64::consts::PI * d0_m.powi(3) / 6.0;
    let mut solves = 0;
    let mut last: Option<QuasiSteady> = None;
    // derivative of (t, m_MgO, m_C) with respect to w, and the state for the history
    let mut rhs = |w: f64, dep: (f64, f64)| -> Result<([f64; 3], QuasiSteady, f64)> {
        // at burnout without deposits the radius vanishes; dt/du → 0 there (ṁ ∝ r ∝ u), taken
        // at a tiny u
        let w = w.max(W_MIN);
        let m = Masses {
            mg: m0 * w.powi(3),
            mgo: dep.0,
            c: dep.1,
        };
        let r = radius(p, &m);
        let pr = Problem {
            surface_radius_m: r,
            ..*base
        };
        let qs = solve(p, &pr, last.as_ref())?;
        solves += 1;
        last = Some(qs);
        // dm_Mg/du = 3 m0 u²; dt/du = −(dm_Mg/du)/ṁ_Mg (u decreases as t grows)
        let dm_dw = 3.0 * m0 * w * w;
        let dt_dw = -dm_dw / qs.mg_consumption_kg_s;
        let co = qs.co_consumption_kg_s;
        Ok((
            [
                dt_dw,
                co * p.w_mgo / p.w_co * dt_dw,
                co * p.w_c / p.w_co * dt_dw,
            ],
            qs,
            r,
        ))
    };
    let mut y = [0.0f64, 0.0, 0.0];
    let mut w = 1.0;
    let h = -1.0 / steps as f64;
    let mut history = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let (k1, qs, r) = rhs(w, (y[1], y[2]))?;
        history.push(BurnPoint {
            t_s: y[0],
            mg_mass_kg: m0 * w.max(0.0).powi(3),
            deposit_mass_kg: y[1] + y[2],
            surface_radius_m: r,
            surface_temperature_k: qs.surface_temperature_k,
            flame_temperature_k: qs.flame_temperature_k,
            flame_radius_m: qs.flame_radius_m,
            mg_consumption_kg_s: qs.mg_consumption_kg_s,
        });
        if k == steps {
            break;
        }
        let add = |a: &[f64; 3], b: &[f64; 3], f: f64| {
            [a[0] + f * b[0], a[1] + f * b[1], a[2] + f * b[2]]
        };
        let y2 = add(&y, &k1, 0.5 * h);
        let (k2, _, _) = rhs(w + 0.5 * h, (y2[1], y2[2]))?;
        let y3 = add(&y, &k2, 0.5 * h);
        let (k3, _, _) = rhs(w + 0.5 * h, (y3[1], y3[2]))?;
        let y4 = add(&y, &k3, h);
        let (k4, _, _) = rhs((w + h).max(0.0), (y4[1], y4[2]))?;
        for i in 0..3 {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        w = (w + h).max(0.0);
    }
    Ok(Burn {
        burn_time_s: y[0],
        initial_diameter_m: d0_m,
        history,
        solves,
    })
}
