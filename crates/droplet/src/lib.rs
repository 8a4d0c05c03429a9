//! # absrp-droplet
//!
//! A single magnesium particle burning in CO2 (thesis §2.5): King's two-zone quasi-steady
//! model rebuilt from its description, the burn-time integration, and the analytic d² law.
//!
//! ## Model (Eqs D1–D12)
//!
//! Spherical, quasi-steady, Lewis number 1 with constant cp, λ and ρD = λ/cp (Γ). The liquid
//! particle (radius r_s, uniform temperature T_s) vaporizes Mg at ṁ_v. A flame sheet at r_f
//! burns Mg(g) + CO2 → MgO(c) + CO and releases q_f per kg Mg; the MgO condenses there (the
//! thesis's variant). Part of the CO diffuses back and reacts on the surface,
//! Mg(l) + CO → MgO(c) + C(c), consuming ṁ_c of CO and releasing q_s per kg CO; its products
//! stay on the particle. Far field: pressure P, temperature T∞, CO2 mass fraction Y∞ (rest
//! inert). Stoichiometry per kg Mg: ν_ox = W_CO2/W_Mg, ν_MgO = W_MgO/W_Mg.
//!
//! - D1 (mass): net outward gas flow ṁ1 = ṁ_v − ṁ_c in r_s < r < r_f and
//!   ṁ2 = ṁ1 − ν_MgO ṁ_v (< 0, inward Stefan flow) outside the flame.
//! - D2 (species in a reaction-free region): ṁ Y_i − 4πr²Γ dY_i/dr = ṁ_i (constant species
//!   flow), so Y_i = ṁ_i/ṁ + C exp(−ṁ/(4πΓr)).
//! - D3 (Mg, region 1, Y_Mg(r_f) = 0): Y_Mg,s = ṁ_v g φ(ṁ1 g) with
//!   g = (1/r_s − 1/r_f)/(4πΓ) and φ(x) = (1 − e^{−x})/x.
//! - D4 (CO2, region 2, Y_CO2(r_f) = 0, Y_CO2(∞) = Y∞): ξ_f = exp(−ṁ2/(4πΓ r_f)) =
//!   ν_ox ṁ_v / (ν_ox ṁ_v − Y∞ |ṁ2|), which places the flame: r_f = |ṁ2|/(4πΓ ln ξ_f).
//! - D5 (inert, zero flow): Y_I,s = (1 − Y∞) ξ_f e^{−ṁ1 g}; CO fills the rest,
//!   Y_CO,s = 1 − Y_Mg,s − Y_I,s (only Mg, CO and inert between surface and flame).
//! - D6 (phase equilibrium): the Mg mole fraction at the surface equals p_vap(T_s)/P,
//!   p_vap from Clausius–Clapeyron through the normal boiling point.
//! - D7 (surface reaction): ṁ_c = 4π r_s² ρ_s k Y_CO,s, k = A exp(−E/(R T_s)), A the
//!   collision limit sqrt(R T_s/(2π W_CO)) (sticking probability 1); transport-limited:
//!   Y_CO,s = 0; none: ṁ_c = 0.
//! - D8 (energy in a region): ṁ cp T − 4πr²λ dT/dr is constant (equal cp for all gases), so
//!   T = A + B exp(−ṁ/(4πΓr)) with T(r_s) = T_s, T(r_f) = T_f, T(∞) = T∞.
//! - D9 (conduction): into the surface Q_c = cp (T_f − T_s) ψ(ṁ1 g)/g with ψ(x) = x/(e^x − 1);
//!   from the flame inward Q_1f = Q_c e^{ṁ1 g} (Q_1f − Q_c = ṁ1 cp (T_f − T_s) heats the
//!   outward gas); from the flame outward Q_2f = cp |ṁ2| (T_f − T∞) ξ_f/(ξ_f − 1).
//! - Radiation: the flame zone and the particle (both emissivity ε) exchange
//!   Q_r = ε² σ 4π r_s² (T_f⁴ − T_s⁴) (this form reproduces King's radiative feedback in thesis
//!   Table 3 from his flame temperatures to 3 %); the flame zone loses
//!   Q_r∞ = ε σ 4π r_f² (T_f⁴ − T∞⁴) to the far field.
//! - D10 (surface energy, Table 3's columns): ṁ_v L = ṁ_c q_s + Q_c + Q_r.
//! - D11 (flame-sheet energy, from the jump of the energy flow Σṁ_i h_i − 4πr²λ dT/dr with
//!   equal cp; the CO flows cancel): ṁ_v q_f = Q_1f + Q_2f + Q_r + Q_r∞.
//! - D12 (burn): dm_Mg/dt = −(ṁ_v + (W_Mg/W_CO) ṁ_c); MgO and C of the surface reaction
//!   accumulate; r_s follows the volume of Mg plus deposits; integrated with RK4 in
//!   u = (m_Mg/m0)^{1/3}.
//!
//! Unknowns (ṁ_v, ṁ_c, T_s, T_f) solve D6, D7, D10, D11 by damped Newton (scaled, log rates
//! and temperatures, finite-difference Jacobian, backtracking); solves report iterations and
//! residual and fail with [`DropletError::NoConvergence`] rather than returning NaN.
//!
//! Properties (`data/droplet/mg_co2.toml`, each with its source): one value is fitted, the
//! conductivity λ (ρD = λ/cp), to King's transport-limited burn constant K = 0.83 s/mm² at
//! 1 atm, 300 K, ε = 0, r0 = 0.02 cm (thesis Table 4, Eq 25a). Every other published number
//! (thesis Table 3, the rest of Table 4, K = 3.08 s/mm², the analytic 1.56 s/mm²) is
//! validation.

/// Burn-time integration.
pub mod burn;
/// The analytic d² law (Eqs 22–24).
pub mod d2;
/// Typed errors.
pub mod error;
/// Property values.
pub mod props;
/// The quasi-steady two-zone solve.
pub mod quasi_steady;

pub use burn::{burn, Burn, BurnPoint};
pub use error::{DropletError, Result};
pub use props::Properties;
pub use quasi_steady::{solve, Ambient, FlameModel, Problem, QuasiSteady, SurfaceReaction};
