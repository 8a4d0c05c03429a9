//! Impulsive maneuver (thesis §3.3.4.4, Eqs 61–71): the rocket equation with gravity loss and
//! the exit-pressure correction, the propellant mass of maximum Δv, the propellant for a
//! required Δv, and the altitude the burn really needs (which the thesis ignored).

use crate::engine::{ImpulsiveEngine, G0_M_S2};
use crate::error::{Result, TrajError};

/// Δv of an impulsive burn of `m_prop_kg` ending at `m_final_kg` (Eq 68), m/s.
pub fn delta_v(engine: &ImpulsiveEngine, m_final_kg: f64, m_prop_kg: f64, g_m_s2: f64) -> f64 {
    G0_M_S2 * engine.isp_eff_s() * ((m_final_kg + m_prop_kg) / m_final_kg).ln()
        - g_m_s2 * m_prop_kg / engine.mdot_kg_s
}

/// Propellant mass of maximum Δv (Eq 71); `None` when ≤ 0 (thrust-to-weight below one:
/// infeasible).
pub fn m_prop_at_max_dv(engine: &ImpulsiveEngine, m_final_kg: f64, g_m_s2: f64) -> Option<f64> {
    let m = engine.mdot_kg_s * engine.isp_eff_s() * G0_M_S2 / g_m_s2 - m_final_kg;
    (m > 0.0).then_some(m)
}

/// The solved impulsive burn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpulsiveBurn {
    pub m_prop_kg: f64,
    pub duration_s: f64,
    pub delta_v_m_s: f64,
    /// Distance flown during the burn along a vertical descent with constant gravity and no
    /// drag, m: the altitude the burn needs.
    pub altitude_needed_m: f64,
}

/// Propellant for a required Δv `dv_m_s` at initial speed `v0_m_s` (for the altitude
/// estimate), ending at mass `m_final_kg`. Errors when the engine cannot deliver it
/// (Δv above the maximum of Eq 68, or thrust-to-weight below one).
pub fn solve_burn(
    engine: &ImpulsiveEngine,
    m_final_kg: f64,
    dv_m_s: f64,
    v0_m_s: f64,
    g_m_s2: f64,
) -> Result<ImpulsiveBurn> {
    let infeasible = |why: String| TrajError::InvalidInput {
        field: "impulsive delta-v (m/s)",
        value: dv_m_s,
        expected: why,
    };
    let Some(m_max) = m_prop_at_max_dv(engine, m_final_kg, g_m_s2) else {
        return Err(infeasible(
            "infeasible: impulsive thrust-to-weight is below one (Eq 71 <= 0)".into(),
        ));
    };
    let dv_max = delta_v(engine, m_final_kg, m_max, g_m_s2);
    if dv_m_s > dv_max {
        return Err(infeasible(format!(
            "exceeds the engine's maximum {dv_max:.2} m/s (at {m_max:.1} kg)"
        )));
    }
    let m_prop = bisect_propellant(|m| delta_v(engine, m_final_kg, m, g_m_s2), dv_m_s, m_max)?;
    Ok(burn_of(engine, m_final_kg + m_prop, m_prop, v0_m_s, g_m_s2))
}

/// The propellant mass in [0, hi] at which the increasing Δv(m_prop) reaches `dv_m_s`
/// (bisection to 1e-9 relative).
fn bisect_propellant(dv_of: impl Fn(f64) -> f64, dv_m_s: f64, hi: f64) -> Result<f64> {
    let (mut lo, mut hi) = (0.0, hi);
    let mut it = 0;
    while hi - lo > 1e-9 * (1.0 + hi) {
        let mid = 0.5 * (lo + hi);
        if dv_of(mid) < dv_m_s {
            lo = mid;
        } else {
            hi = mid;
        }
        it += 1;
        if it > 200 {
            return Err(TrajError::Integrator(format!(
                "impulsive propellant bisection did not converge in {it} steps (bracket {lo}..{hi} kg)"
            )));
        }
    }
    Ok(0.5 * (lo + hi))
}

/// Propellant for a required Δv `dv_m_s` when the burn starts at mass `m_start_kg` (the
/// impulsive maneuver of a flown trajectory: the mass at its start is known, the final mass is
/// what is left). Δv grows monotonically with the propellant burned as long as the
/// thrust-to-weight at the start exceeds one (Eq 68 at fixed start mass, d Δv/d m_prop =
/// g0 I_SP/m − g/ṁ > 0), so the solution is unique; errors when the start thrust-to-weight is
/// at most one or the burn would consume the whole vehicle.
pub fn solve_burn_from_start(
    engine: &ImpulsiveEngine,
    m_start_kg: f64,
    dv_m_s: f64,
    v0_m_s: f64,
    g_m_s2: f64,
) -> Result<ImpulsiveBurn> {
    let infeasible = |why: String| TrajError::InvalidInput {
        field: "impulsive delta-v (m/s)",
        value: dv_m_s,
        expected: why,
    };
    let tw = engine.thrust_n() / (m_start_kg * g_m_s2);
    if !(tw > 1.0) {
        return Err(infeasible(format!(
            "infeasible: impulsive thrust-to-weight at burn start is {tw:.3} (must exceed 1)"
        )));
    }
    if !(dv_m_s >= 0.0) {
        return Err(infeasible("must be non-negative".into()));
    }
    let dv_at = |m_prop: f64| delta_v(engine, m_start_kg - m_prop, m_prop, g_m_s2);
    // keep a final mass of at least 1e-6 of the start mass
    let hi_max = m_start_kg * (1.0 - 1e-6);
    if dv_at(hi_max) < dv_m_s {
        return Err(infeasible(format!(
            "needs more propellant than the {m_start_kg:.0} kg vehicle carries"
        )));
    }
    let m_prop = bisect_propellant(dv_at, dv_m_s, hi_max)?;
    Ok(burn_of(engine, m_start_kg, m_prop, v0_m_s, g_m_s2))
}

/// Duration, Δv and the vertical distance of a burn of `m_prop_kg` starting at `m_start_kg`
/// with speed `v0_m_s` (Eqs 61–68 integrated at constant ṁ, I_SP and g, no drag).
fn burn_of(
    engine: &ImpulsiveEngine,
    m_start_kg: f64,
    m_prop_kg: f64,
    v0_m_s: f64,
    g_m_s2: f64,
) -> ImpulsiveBurn {
    let t = m_prop_kg / engine.mdot_kg_s;
    let (m0, m1) = (m_start_kg, m_start_kg - m_prop_kg);
    // ∫0^t ln(m0/m(s)) ds = ((m0 - m1) - m1 ln(m0/m1)) / ṁ
    let int_ln = ((m0 - m1) - m1 * (m0 / m1).ln()) / engine.mdot_kg_s;
    let dist = v0_m_s * t - (G0_M_S2 * engine.isp_eff_s() * int_ln - 0.5 * g_m_s2 * t * t);
    ImpulsiveBurn {
        m_prop_kg,
        duration_s: t,
        delta_v_m_s: delta_v(engine, m1, m_prop_kg, g_m_s2),
        altitude_needed_m: dist,
    }
}
