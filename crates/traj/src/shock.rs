//! Normal shock, isentropic stagnation and on-board compression of the ingested CO2
//! (thesis Eqs 38–44), with γ = 1.3 for CO2.

/// Post-shock and stagnation state of the oxidizer stream.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InletState {
    /// Post-shock static pressure, Pa (Eq 38; freestream pressure when subsonic).
    pub p_ps_pa: f64,
    /// Post-shock Mach number (Eq 39).
    pub mach_ps: f64,
    /// Static temperature ratio across the shock (Eq 42).
    pub t_ratio_ps: f64,
    /// Post-shock velocity, m/s (Eq 44, see [`normal_shock`]).
    pub v_ps_m_s: f64,
    /// Isentropic stagnation pressure after the shock, Pa (Eq 40).
    pub p_stag_pa: f64,
    /// Stagnation temperature, K.
    pub t_stag_k: f64,
}

/// Normal shock (if supersonic) and isentropic stagnation of a stream of Mach `mach` at
/// pressure `p_pa`, temperature `t_k`, speed `v_m_s` (Eqs 38–40, 42–44).
///
/// Eq 44 is printed as v_PS = v∞ √(TR·MR); mass conservation across the shock gives
/// v_PS = v∞ · MR · √TR (= v∞ ρ∞/ρ_PS), which is what is computed here. (Thesis Table 2's
/// Mach 4 entry, 174 m/s, fits neither; continuity with its own densities gives 151 m/s.)
pub fn normal_shock(mach: f64, p_pa: f64, t_k: f64, v_m_s: f64, gamma: f64) -> InletState {
    let g = gamma;
    let (p_ps, m_ps, tr, v_ps) = if mach > 1.0 {
        let m2 = mach * mach;
        let p_ps = p_pa * (2.0 * g * m2 - (g - 1.0)) / (g + 1.0);
        let m_ps = (((g - 1.0) * m2 + 2.0) / (2.0 * g * m2 - (g - 1.0))).sqrt();
        let tr = ((g - 1.0) * m2 + 2.0) * (2.0 * g * m2 - (g - 1.0)) / ((g + 1.0).powi(2) * m2);
        let mr = m_ps / mach;
        (p_ps, m_ps, tr, v_m_s * mr * tr.sqrt())
    } else {
        (p_pa, mach, 1.0, v_m_s)
    };
    let f = 1.0 + 0.5 * (g - 1.0) * m_ps * m_ps;
    InletState {
        p_ps_pa: p_ps,
        mach_ps: m_ps,
        t_ratio_ps: tr,
        v_ps_m_s: v_ps,
        p_stag_pa: p_ps * f.powf(g / (g - 1.0)),
        t_stag_k: t_k * tr * f,
    }
}

/// Total-pressure ratio across a normal shock, p0,2/p0,1.
pub fn shock_total_pressure_ratio(mach: f64, gamma: f64) -> f64 {
    if mach <= 1.0 {
        return 1.0;
    }
    let g = gamma;
    let m2 = mach * mach;
    let a = ((g + 1.0) * m2 / ((g - 1.0) * m2 + 2.0)).powf(g / (g - 1.0));
    let b = ((g + 1.0) / (2.0 * g * m2 - (g - 1.0))).powf(1.0 / (g - 1.0));
    a * b
}

/// Freestream total pressure ratio p0/p for Mach `mach` (isentropic).
pub fn total_to_static(mach: f64, gamma: f64) -> f64 {
    (1.0 + 0.5 * (gamma - 1.0) * mach * mach).powf(gamma / (gamma - 1.0))
}

/// Oxidizer state entering the combustor, (pressure Pa, temperature K): the ingested stream
/// of Mach `mach` at `p_pa`, `t_k` through a normal shock (if supersonic, Eqs 38 and 42) and
/// then compressed isentropically by the pressure ratio `pr` with ratio of specific heats
/// `gamma` (thesis §2.3.3, Table 2; the state of the ignition study, §2.4.2).
pub fn compressed_oxidizer(mach: f64, p_pa: f64, t_k: f64, gamma: f64, pr: f64) -> (f64, f64) {
    let s = normal_shock(mach, p_pa, t_k, 0.0, gamma);
    let t_ps = t_k * s.t_ratio_ps;
    (s.p_ps_pa * pr, t_ps * pr.powf((gamma - 1.0) / gamma))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compression_after_the_shock_follows_the_closed_forms() {
        // subsonic: no shock, isentropic compression of the freestream
        let (p, t) = compressed_oxidizer(0.8, 600.0, 210.0, 1.3, 10.0);
        assert!((p - 6000.0).abs() < 1e-9);
        assert!((t - 210.0 * 10f64.powf(0.3 / 1.3)).abs() < 1e-9);
        // Mach 2, γ 1.3: p2/p1 = 1 + 2γ/(γ+1)(M²−1) = 4.3913…, then ×pr
        let (p, t) = compressed_oxidizer(2.0, 600.0, 210.0, 1.3, 1.0);
        assert!((p / 600.0 - (1.0 + 2.0 * 1.3 / 2.3 * 3.0)).abs() < 1e-12);
        let tr = (0.3 * 4.0 + 2.0) * (2.0 * 1.3 * 4.0 - 0.3) / (2.3f64.powi(2) * 4.0);
        assert!((t / 210.0 - tr).abs() < 1e-12);
    }
}
