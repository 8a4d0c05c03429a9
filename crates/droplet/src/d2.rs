//! The analytic d² law (thesis Eqs 22–24) with the conserved-scalar transfer number.

use crate::props::Properties;

/// Spalding transfer number (Eq 24 with the sensible-heat term): B = [Y_ox q_f/ν + cp (T∞ −
/// T_s)] / L, ν the CO2 mass per unit Mg mass. Thesis Eq 24 drops the sensible term.
pub fn transfer_number(p: &Properties, y_ox_inf: f64, t_inf_k: f64, t_s_k: f64) -> f64 {
    (y_ox_inf * p.q_flame_j_kg_mg / p.nu_co2() + p.cp_j_kg_k * (t_inf_k - t_s_k))
        / p.latent_heat_j_kg
}

/// Inverse burning-rate constant K = ρ_c cp / (8 λ ln(1+B)) (Eq 23), s/m².
pub fn burn_constant_s_m2(p: &Properties, y_ox_inf: f64, t_inf_k: f64, t_s_k: f64) -> f64 {
    let b = transfer_number(p, y_ox_inf, t_inf_k, t_s_k);
    p.rho_mg_kg_m3 * p.cp_j_kg_k / (8.0 * p.lambda_w_m_k * b.ln_1p())
}

/// Burning time t = K d0² (Eq 22), s.
pub fn burn_time_s(k_s_m2: f64, d0_m: f64) -> f64 {
    k_s_m2 * d0_m * d0_m
}
