//! The 0-D adiabatic reactor: rates of progress (Eqs K1–K4), species and energy equations at
//! constant pressure or constant volume (Eqs K5–K7) and their exact Jacobian (Eq K8).

use crate::error::{KineticsError, Result};
use crate::mechanism::{Mechanism, RateLaw, ThermoPoint};
use absrp_thermo::species::TPowers;
use absrp_thermo::{P_STANDARD_PA, R_J_MOL_K};
use nalgebra::DMatrix;

/// Which thermodynamic variable the adiabatic reactor holds fixed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReactorKind {
    /// Fixed pressure, Pa: enthalpy is conserved.
    ConstantPressure { p_pa: f64 },
    /// Fixed gas volume per kg of mixture, m³/kg: internal energy is conserved.
    ConstantVolume { v_m3_kg: f64 },
}

/// Activity of a condensed species of amount n (mol/kg): θ = n/(|n| + ε) (Eq K3), ε this
/// fraction of the mixture's total element amount. θ ≈ 1 once any condensate exists, so the
/// long-time state is the heterogeneous equilibrium to within ε.
pub const CONDENSED_ACTIVITY_EPS: f64 = 1e-9;

/// Largest ln(1/K_c) evaluated (e^690 ≈ 1e300): below ~300 K, reactions such as
/// CO + M ⇌ C + O + M have ln(1/K_c) beyond the f64 range. Capping it changes the
/// equilibrium of such a reaction only where its reverse-side product is below 1e-300.
pub const LN_INV_KC_MAX: f64 = 690.0;

/// Relative tolerance of the energy projection (Eq K7), |E − E0| / Σ|n_i e_i|.
pub const ENERGY_TOLERANCE: f64 = 1e-9;

/// Lowest temperature the reactor's thermo is evaluated at, K. The gas records start at
/// 200–300 K; Mg, O and C are monatomic with cp = 2.5 R there, so their extrapolation is
/// exact, and CO2/CO/O2 are used down to 200 K, their data limit.
pub const T_FLOOR_K: f64 = 150.0;
/// Highest temperature, K (the records end at 6000 K).
pub const T_CEILING_K: f64 = 6000.0;

/// An adiabatic reactor of one kg of mixture. State y = (T, n_1 … n_S), T in K and n in mol
/// per kg of mixture.
#[derive(Debug, Clone)]
pub struct Reactor<'m> {
    pub mech: &'m Mechanism,
    pub kind: ReactorKind,
    /// Conserved energy, J/kg: enthalpy (constant P) or internal energy (constant V).
    pub energy_j_kg: f64,
    /// ε of the condensed activity (mol/kg).
    pub eps_cond: f64,
    /// Element amounts of the initial state, mol/kg.
    pub b0: Vec<f64>,
}

/// Gas volume per kg of amounts `n` at (T, P), m³/kg (ideal gas; condensed volume neglected).
pub fn gas_volume_m3_kg(mech: &Mechanism, t_k: f64, p_pa: f64, n: &[f64]) -> f64 {
    let ng: f64 = mech
        .species
        .iter()
        .zip(n)
        .filter(|(s, _)| s.gas)
        .map(|(_, x)| x)
        .sum();
    R_J_MOL_K * t_k * ng / p_pa
}

/// Scratch space and the results of one rate evaluation.
#[derive(Debug, Clone)]
pub struct Work {
    pub thermo: Vec<ThermoPoint>,
    /// x: gas concentration (mol/m³) or condensed activity.
    pub x: Vec<f64>,
    /// ω: net molar production rate per gas volume, mol/(m³ s).
    pub omega: Vec<f64>,
    /// ∂ω/∂T at fixed x.
    pub domega_dt: Vec<f64>,
    /// ∂ω_i/∂x_j, row-major S×S.
    pub domega_dx: Vec<f64>,
    /// Rate of progress of each reaction, mol/(m³ s).
    pub q: Vec<f64>,
}

impl Work {
    pub fn new(mech: &Mechanism) -> Self {
        let s = mech.n_species();
        Self {
            thermo: vec![ThermoPoint::default(); s],
            x: vec![0.0; s],
            omega: vec![0.0; s],
            domega_dt: vec![0.0; s],
            domega_dx: vec![0.0; s * s],
            q: vec![0.0; mech.reactions.len()],
        }
    }
}

impl<'m> Reactor<'m> {
    /// A reactor holding the initial state (T, n) and its energy.
    pub fn new(mech: &'m Mechanism, kind: ReactorKind, t_k: f64, n: &[f64]) -> Result<Self> {
        if n.len() != mech.n_species() {
            return Err(KineticsError::InvalidInput {
                field: "species amounts",
                value: n.len() as f64,
                expected: format!("one per mechanism species ({})", mech.n_species()),
            });
        }
        if !(t_k.is_finite() && (T_FLOOR_K..=T_CEILING_K).contains(&t_k)) {
            return Err(KineticsError::InvalidInput {
                field: "temperature (K)",
                value: t_k,
                expected: format!("must be in {T_FLOOR_K}-{T_CEILING_K} K"),
            });
        }
        if n.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
            return Err(KineticsError::InvalidInput {
                field: "species amounts (mol/kg)",
                value: n.iter().copied().fold(f64::NAN, f64::min),
                expected: "must be finite and >= 0".into(),
            });
        }
        let gas: f64 = mech
            .species
            .iter()
            .zip(n)
            .filter(|(s, _)| s.gas)
            .map(|(_, x)| x)
            .sum();
        if !(gas > 0.0) {
            return Err(KineticsError::InvalidInput {
                field: "gas amount (mol/kg)",
                value: gas,
                expected: "the mixture needs a gas phase".into(),
            });
        }
        match kind {
            ReactorKind::ConstantPressure { p_pa }
            | ReactorKind::ConstantVolume { v_m3_kg: p_pa }
                if !(p_pa.is_finite() && p_pa > 0.0) =>
            {
                return Err(KineticsError::InvalidInput {
                    field: "pressure (Pa) or specific volume (m3/kg)",
                    value: p_pa,
                    expected: "must be finite and > 0".into(),
                })
            }
            _ => {}
        }
        let b0 = mech.element_amounts(n);
        let total: f64 = b0.iter().sum();
        let mut r = Self {
            mech,
            kind,
            energy_j_kg: 0.0,
            eps_cond: CONDENSED_ACTIVITY_EPS * total,
            b0,
        };
        r.energy_j_kg = r.energy(t_k, n);
        Ok(r)
    }

    /// The state vector (T, n).
    pub fn state(t_k: f64, n: &[f64]) -> Vec<f64> {
        let mut y = Vec::with_capacity(n.len() + 1);
        y.push(t_k);
        y.extend_from_slice(n);
        y
    }

    fn constant_pressure(&self) -> bool {
        matches!(self.kind, ReactorKind::ConstantPressure { .. })
    }

    /// Σ over gas species of n.
    pub fn gas_moles(&self, n: &[f64]) -> f64 {
        self.mech
            .species
            .iter()
            .zip(n)
            .filter(|(s, _)| s.gas)
            .map(|(_, x)| x)
            .sum()
    }

    /// Gas volume per kg, m³/kg (Eq K5).
    pub fn volume_m3_kg(&self, t_k: f64, n: &[f64]) -> f64 {
        match self.kind {
            ReactorKind::ConstantPressure { p_pa } => gas_volume_m3_kg(self.mech, t_k, p_pa, n),
            ReactorKind::ConstantVolume { v_m3_kg } => v_m3_kg,
        }
    }

    /// Pressure, Pa.
    pub fn pressure_pa(&self, t_k: f64, n: &[f64]) -> f64 {
        match self.kind {
            ReactorKind::ConstantPressure { p_pa } => p_pa,
            ReactorKind::ConstantVolume { v_m3_kg } => {
                R_J_MOL_K * t_k * self.gas_moles(n) / v_m3_kg
            }
        }
    }

    /// Molar energy e_i (h, or u = h − RT for gas at constant volume), J/mol, and heat
    /// capacity (cp or cv), J/(mol K), of species `i` at `t`.
    #[inline]
    fn energy_and_capacity(&self, i: usize, tp: &ThermoPoint, t: f64) -> (f64, f64) {
        let h = tp.h_rt * R_J_MOL_K * t;
        let cp = tp.cp_r * R_J_MOL_K;
        if !self.constant_pressure() && self.mech.species[i].gas {
            (h - R_J_MOL_K * t, cp - R_J_MOL_K)
        } else {
            (h, cp)
        }
    }

    /// Energy E = Σ n_i e_i (J/kg), heat capacity Σ n_i c_i (J/(kg K)) and the scale of the
    /// energy balance max(Σ |n_i e_i|, C T) of state (T, n), from one thermo evaluation.
    fn energy_terms(&self, t_k: f64, n: &[f64]) -> (f64, f64, f64) {
        let p = TPowers::new(t_k);
        let (mut e, mut c, mut abs) = (0.0, 0.0, 0.0);
        for (i, s) in self.mech.species.iter().enumerate() {
            let (ei, ci) = self.energy_and_capacity(i, &s.eval(&p), t_k);
            e += n[i] * ei;
            c += n[i] * ci;
            abs += (n[i] * ei).abs();
        }
        (e, c, abs.max(c * t_k))
    }

    /// The conserved energy (H or U per kg) of state (T, n), J/kg.
    pub fn energy(&self, t_k: f64, n: &[f64]) -> f64 {
        self.energy_terms(t_k, n).0
    }

    /// Mixture heat capacity (cp or cv per kg), J/(kg K).
    pub fn heat_capacity(&self, t_k: f64, n: &[f64]) -> f64 {
        self.energy_terms(t_k, n).1
    }

    /// Σ |n_i e_i|: the scale of the energy balance, J/kg.
    pub fn energy_scale(&self, t_k: f64, n: &[f64]) -> f64 {
        self.energy_terms(t_k, n).2
    }

    /// Temperature at which the state's energy equals the reactor's (Newton on Eq K7, the
    /// thesis's Eq 20 enforced after each accepted step). Returns (T, iterations, relative
    /// energy residual |E − E0| / scale at that T).
    pub fn temperature_for_energy(&self, t_guess: f64, n: &[f64]) -> Result<(f64, usize, f64)> {
        let mut t = t_guess.clamp(T_FLOOR_K, T_CEILING_K);
        let mut last = f64::INFINITY;
        for it in 1..=50 {
            let (e, c, scale) = self.energy_terms(t, n);
            let r = e - self.energy_j_kg;
            last = r;
            // NASA-9 intervals meet with a small enthalpy step (~1e-10 of the scale), so the
            // tolerance is set above it
            if r.abs() <= ENERGY_TOLERANCE * scale {
                return Ok((t, it, r.abs() / scale));
            }
            let dt = r / c;
            if !(t - dt).is_finite() {
                break;
            }
            if dt.abs() < 1e-13 * t {
                return Ok((t - dt, it, r.abs() / scale));
            }
            t -= dt;
        }
        Err(KineticsError::NoConvergence {
            solver: "reactor temperature from energy",
            iterations: 50,
            residual: last,
            reason: format!("energy {:.6e} J/kg", self.energy_j_kg),
        })
    }

    /// Rates of progress and species production rates at (T, x) (Eqs K1–K4); with
    /// `jacobian`, also ∂ω/∂T and ∂ω/∂x.
    pub fn rates(&self, t: f64, w: &mut Work, jacobian: bool) {
        let mech = self.mech;
        let s = mech.n_species();
        let p = TPowers::new(t);
        for (i, sp) in mech.species.iter().enumerate() {
            w.thermo[i] = sp.eval(&p);
        }
        w.omega.iter_mut().for_each(|v| *v = 0.0);
        if jacobian {
            w.domega_dt.iter_mut().for_each(|v| *v = 0.0);
            w.domega_dx.iter_mut().for_each(|v| *v = 0.0);
        }
        let ln_c0 = (P_STANDARD_PA / (R_J_MOL_K * t)).ln();
        let mut grad = [0.0f64; 64];
        for (r, rx) in mech.reactions.iter().enumerate() {
            // third-body concentration
            let m = if rx.uses_third_body() {
                (0..s).map(|j| rx.efficiencies[j] * w.x[j]).sum::<f64>()
            } else {
                1.0
            };
            // rate coefficient factor (k, or k [M]) and its derivatives (Eq K2)
            let (kfac, dlnk_dt, dkfac_dm) = match &rx.law {
                RateLaw::Elementary(a) => {
                    let (k, d) = a.eval(p.ln_t, p.inv_t);
                    (k, d, 0.0)
                }
                RateLaw::ThreeBody(a) => {
                    let (k, d) = a.eval(p.ln_t, p.inv_t);
                    (k * m, d, k)
                }
                RateLaw::Falloff { low, high } => {
                    let (k0, d0) = low.eval(p.ln_t, p.inv_t);
                    let (ki, di) = high.eval(p.ln_t, p.inv_t);
                    let pr = k0 * m / ki;
                    let k = ki * pr / (1.0 + pr);
                    (
                        k,
                        di + (d0 - di) / (1.0 + pr),
                        k0 / ((1.0 + pr) * (1.0 + pr)),
                    )
                }
            };
            let fwd = mass_action(&rx.reactants, &w.x);
            let (rev, inv_kc, dlnkc_dt) = if rx.reversible {
                // Eq K4: ln K_c = −Σ ν g°/RT + Δν_gas ln(P°/RT)
                let mut ln_kc = rx.delta_gas as f64 * ln_c0;
                let mut dh = 0.0;
                for (i, &nu) in rx.net.iter().enumerate() {
                    if nu != 0 {
                        let tp = &w.thermo[i];
                        ln_kc -= nu as f64 * (tp.h_rt - tp.s_r);
                        dh += nu as f64 * tp.h_rt;
                    }
                }
                (
                    mass_action(&rx.products, &w.x),
                    (-ln_kc).min(LN_INV_KC_MAX).exp(),
                    (dh - rx.delta_gas as f64) * p.inv_t,
                )
            } else {
                (0.0, 0.0, 0.0)
            };
            let d = fwd - rev * inv_kc;
            let q = kfac * d;
            w.q[r] = q;
            for (i, &nu) in rx.net.iter().enumerate() {
                if nu != 0 {
                    w.omega[i] += nu as f64 * q;
                }
            }
            if !jacobian {
                continue;
            }
            let dq_dt = kfac * (dlnk_dt * d + rev * inv_kc * dlnkc_dt);
            // ∂q/∂x_j
            let g = &mut grad[..s];
            g.iter_mut().for_each(|v| *v = 0.0);
            mass_action_gradient(&rx.reactants, &w.x, kfac, g);
            if rx.reversible {
                mass_action_gradient(&rx.products, &w.x, -kfac * inv_kc, g);
            }
            if dkfac_dm != 0.0 {
                for j in 0..s {
                    g[j] += dkfac_dm * rx.efficiencies[j] * d;
                }
            }
            for (i, &nu) in rx.net.iter().enumerate() {
                if nu != 0 {
                    let nu = nu as f64;
                    w.domega_dt[i] += nu * dq_dt;
                    let row = &mut w.domega_dx[i * s..(i + 1) * s];
                    for j in 0..s {
                        row[j] += nu * g[j];
                    }
                }
            }
        }
    }

    /// Fill x (gas concentrations, condensed activities) from the state; returns v (m³/kg).
    fn fill_x(&self, y: &[f64], w: &mut Work) -> f64 {
        let t = y[0];
        let n = &y[1..];
        let v = self.volume_m3_kg(t, n);
        for (i, sp) in self.mech.species.iter().enumerate() {
            w.x[i] = if sp.gas {
                n[i] / v
            } else {
                n[i] / (n[i].abs() + self.eps_cond)
            };
        }
        v
    }

    /// Right-hand side dy/dt (Eqs K5–K7).
    pub fn rhs(&self, y: &[f64], f: &mut [f64], w: &mut Work) {
        let t = y[0];
        let n = &y[1..];
        let v = self.fill_x(y, w);
        self.rates(t, w, false);
        let mut num = 0.0;
        let mut cap = 0.0;
        for i in 0..n.len() {
            let fi = v * w.omega[i];
            f[i + 1] = fi;
            let (e, c) = self.energy_and_capacity(i, &w.thermo[i], t);
            num += e * fi;
            cap += n[i] * c;
        }
        f[0] = -num / cap;
    }

    /// Right-hand side and its exact Jacobian ∂f/∂y (Eq K8).
    pub fn rhs_jacobian(&self, y: &[f64], f: &mut [f64], jac: &mut DMatrix<f64>, w: &mut Work) {
        let t = y[0];
        let n = &y[1..];
        let s = n.len();
        let v = self.fill_x(y, w);
        self.rates(t, w, true);
        let cp_mode = self.constant_pressure();
        let ng = self.gas_moles(n);
        // (∂ω/∂x) x over gas columns, used by the constant-pressure volume terms
        let mut jx_x = [0.0f64; 64];
        if cp_mode {
            for i in 0..s {
                let row = &w.domega_dx[i * s..(i + 1) * s];
                jx_x[i] = (0..s)
                    .filter(|&k| self.mech.species[k].gas)
                    .map(|k| row[k] * w.x[k])
                    .sum();
            }
        }
        // species rows
        for i in 0..s {
            f[i + 1] = v * w.omega[i];
            let row = &w.domega_dx[i * s..(i + 1) * s];
            let dfi_dt = if cp_mode {
                v / t * (w.omega[i] - jx_x[i]) + v * w.domega_dt[i]
            } else {
                v * w.domega_dt[i]
            };
            jac[(i + 1, 0)] = dfi_dt;
            for j in 0..s {
                let sp = &self.mech.species[j];
                jac[(i + 1, j + 1)] = if sp.gas {
                    if cp_mode {
                        row[j] + v / ng * (w.omega[i] - jx_x[i])
                    } else {
                        row[j]
                    }
                } else {
                    let e = self.eps_cond;
                    let a = n[j].abs() + e;
                    v * row[j] * e / (a * a)
                };
            }
        }
        // energy row
        let mut num = 0.0;
        let mut cap = 0.0;
        let mut dcap_dt = 0.0;
        let mut e_i = [0.0f64; 64];
        let mut c_i = [0.0f64; 64];
        for i in 0..s {
            let (e, c) = self.energy_and_capacity(i, &w.thermo[i], t);
            e_i[i] = e;
            c_i[i] = c;
            num += e * f[i + 1];
            cap += n[i] * c;
            dcap_dt += n[i] * w.thermo[i].dcp_r_dt * R_J_MOL_K;
        }
        let ft = -num / cap;
        f[0] = ft;
        let mut d_t = 0.0;
        for i in 0..s {
            d_t += c_i[i] * f[i + 1] + e_i[i] * jac[(i + 1, 0)];
        }
        jac[(0, 0)] = -d_t / cap - ft * dcap_dt / cap;
        for j in 0..s {
            let mut d = 0.0;
            for i in 0..s {
                d += e_i[i] * jac[(i + 1, j + 1)];
            }
            jac[(0, j + 1)] = -d / cap - ft * c_i[j] / cap;
        }
    }
}

/// Π x_i^ν_i over the terms (Eq K1).
#[inline]
fn mass_action(terms: &[(usize, u32)], x: &[f64]) -> f64 {
    terms.iter().map(|&(i, nu)| x[i].powi(nu as i32)).product()
}

/// g_j += scale · ∂(Π x^ν)/∂x_j.
#[inline]
fn mass_action_gradient(terms: &[(usize, u32)], x: &[f64], scale: f64, g: &mut [f64]) {
    for (k, &(i, nu)) in terms.iter().enumerate() {
        let mut d = nu as f64 * x[i].powi(nu as i32 - 1);
        for (l, &(j, mu)) in terms.iter().enumerate() {
            if l != k {
                d *= x[j].powi(mu as i32);
            }
        }
        g[i] += scale * d;
    }
}
