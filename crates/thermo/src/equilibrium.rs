//! Chemical equilibrium of ideal-gas mixtures with condensed phases (thesis §2.3.1, Eqs 9–16;
//! constant-volume variant Eq 28), by Gibbs-energy minimisation with element potentials.
//!
//! The iteration is the Newton scheme of Gordon & McBride (NASA RP-1311, 1994, §2.2–2.5):
//! unknowns are the element potentials π_i, the condensed amounts n_c, (for fixed pressure)
//! the total gas moles n, and (unless T is fixed) ln T; gaseous amounts follow from
//! Δln n_j = -μ_j/RT + Σ a_ij π_i + Δln n + (H_j/RT) Δln T. Condensed phases enter when their
//! Gibbs energy falls below the element-potential sum, leave when their amount goes negative,
//! switch to the adjacent phase when T leaves a phase's data range, and when the two phases of
//! a compound alternate, T is pinned at the transition and the energy (or entropy) equation
//! fixes the split between them (the MgO melting plateau at 3100 K).
//!
//! A result is returned only after an independent check of element balance, the equilibrium
//! condition (μ_j = Σ a_ij π_i for every present species, no absent condensed phase favoured)
//! and the state constraint; otherwise the solver returns [`ThermoError::NoConvergence`].
//!
//! Units: amounts in mol per kg of mixture, energies in J/kg, SI throughout.

use crate::db::{same_formula, ThermoDb};
use crate::error::{Result, ThermoError};
use crate::linalg::{SmallSystem, MAXN};
use crate::lp;
use crate::species::{Dimensionless, Interval, Species, TPowers, P_STANDARD_PA, R_J_MOL_K};
use serde::Serialize;

/// Most elements a system may hold.
pub const MAX_ELEMENTS: usize = 6;

/// ln(1e8): gas species below this mole-fraction logarithm are "trace" for the step control
/// (RP-1311 Eq 3.2).
const LN_TRACE: f64 = -18.420_680_743_952_367;
/// ln(1e4): a trace species may grow at most to mole fraction 1e-4 in one step (RP-1311 Eq 3.2).
const LN_TRACE_GROWTH: f64 = 9.210_340_371_976_184;
/// Newton step tolerance on mole-weighted changes (RP-1311 uses 0.5e-5; we go much tighter so
/// element balance closes to round-off).
const STEP_TOL: f64 = 1e-10;
/// Step tolerance while the condensed-phase set is still being decided.
const LOOSE_TOL: f64 = 1e-4;
/// Gas species with mole fraction above this are "present" for the equilibrium-condition check.
pub const PRESENT_MOLE_FRACTION: f64 = 1e-25;
/// Lowest and highest temperature the iteration may visit, K.
/// (The iteration is further confined to the span of the system's gas data.)
const T_FLOOR_K: f64 = 100.0;
const T_CEIL_K: f64 = 20_000.0;
const MAX_NEWTON: usize = 150;
/// Temperature span searched by the bracketing fallback, K (the Mg–C–O–N–Ar data span).
const BRACKET_T_MIN_K: f64 = 200.0;
const BRACKET_T_MAX_K: f64 = 6000.0;
/// Temperature of the fixed-T first stage of a cold (H,P), (S,P) or (U,V) solve, K.
const COLD_START_T_K: f64 = 3000.0;
const MAX_SET_CHANGES: usize = 40;
/// A phase is out of its range when T passes the bound by more than this relative amount.
const RANGE_EPS_REL: f64 = 1e-9;
/// Acceptance thresholds of the final verification.
const VERIFY_ELEMENT_REL: f64 = 1e-10;
const VERIFY_MU: f64 = 1e-7;
const VERIFY_CONSTRAINT_REL: f64 = 1e-9;
/// Relative mismatch allowed between the iteration's total gas moles n and Σ n_j, i.e. the
/// relative error of the pressure the gas exerts. Near a gas phase's vanishing point (a vapour
/// over condensed products) the total-moles equation is ill-conditioned and closes only to ~1e-7.
const VERIFY_MOLES_REL: f64 = 1e-6;

/// The thermodynamic constraint of an equilibrium problem (per kg of mixture).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Constraint {
    /// Fixed temperature and pressure.
    Tp { t_k: f64, p_pa: f64 },
    /// Fixed enthalpy (J/kg) and pressure: adiabatic constant-pressure combustion.
    Hp { h_j_kg: f64, p_pa: f64 },
    /// Fixed entropy (J/(kg K)) and pressure: isentropic expansion.
    Sp { s_j_kg_k: f64, p_pa: f64 },
    /// Fixed temperature and specific volume (m³/kg).
    Tv { t_k: f64, v_m3_kg: f64 },
    /// Fixed internal energy (J/kg) and specific volume: adiabatic constant-volume combustion.
    Uv { u_j_kg: f64, v_m3_kg: f64 },
}

impl std::fmt::Display for Constraint {
    /// The state in words, for messages.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use crate::error::display_number as n;
        match *self {
            Constraint::Tp { t_k, p_pa } => {
                write!(f, "the state at {} K and {} Pa", n(t_k), n(p_pa))
            }
            Constraint::Hp { h_j_kg, p_pa } => write!(
                f,
                "the adiabatic state at {} Pa (h = {} J/kg)",
                n(p_pa),
                n(h_j_kg)
            ),
            Constraint::Sp { s_j_kg_k, p_pa } => write!(
                f,
                "the isentropic expansion to {} Pa (s = {} J/(kg K))",
                n(p_pa),
                n(s_j_kg_k)
            ),
            Constraint::Tv { t_k, v_m3_kg } => {
                write!(f, "the state at {} K and {} m^3/kg", n(t_k), n(v_m3_kg))
            }
            Constraint::Uv { u_j_kg, v_m3_kg } => write!(
                f,
                "the constant-volume state at {} m^3/kg (u = {} J/kg)",
                n(v_m3_kg),
                n(u_j_kg)
            ),
        }
    }
}

impl Constraint {
    fn fixed_pressure(&self) -> bool {
        matches!(
            self,
            Constraint::Tp { .. } | Constraint::Hp { .. } | Constraint::Sp { .. }
        )
    }
    fn fixed_temperature(&self) -> Option<f64> {
        match *self {
            Constraint::Tp { t_k, .. } | Constraint::Tv { t_k, .. } => Some(t_k),
            _ => None,
        }
    }
    fn validate(&self) -> Result<()> {
        let pos = |field: &'static str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ThermoError::InvalidInput {
                    field,
                    value: v,
                    expected: "must be finite and > 0".into(),
                })
            }
        };
        let fin = |field: &'static str, v: f64| -> Result<()> {
            if v.is_finite() {
                Ok(())
            } else {
                Err(ThermoError::InvalidInput {
                    field,
                    value: v,
                    expected: "must be finite".into(),
                })
            }
        };
        match *self {
            Constraint::Tp { t_k, p_pa } => {
                pos("temperature (K)", t_k)?;
                pos("pressure (Pa)", p_pa)
            }
            Constraint::Hp { h_j_kg, p_pa } => {
                fin("enthalpy (J/kg)", h_j_kg)?;
                pos("pressure (Pa)", p_pa)
            }
            Constraint::Sp { s_j_kg_k, p_pa } => {
                fin("entropy (J/(kg K))", s_j_kg_k)?;
                pos("pressure (Pa)", p_pa)
            }
            Constraint::Tv { t_k, v_m3_kg } => {
                pos("temperature (K)", t_k)?;
                pos("specific volume (m3/kg)", v_m3_kg)
            }
            Constraint::Uv { u_j_kg, v_m3_kg } => {
                fin("internal energy (J/kg)", u_j_kg)?;
                pos("specific volume (m3/kg)", v_m3_kg)
            }
        }
    }
}

/// How the solve went: iterations and the residuals of the final verification.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Convergence {
    /// Newton iterations over all condensed-phase sets.
    pub iterations: usize,
    /// Number of condensed-phase set changes (additions, removals, phase switches).
    pub phase_changes: usize,
    /// max_i |b_i - b0_i| / max_i b0_i.
    pub element_residual: f64,
    /// max over present species of |μ_j/RT - Σ a_ij π_i|.
    pub equilibrium_residual: f64,
    /// Relative residual of the H, S or U constraint (0 for fixed-T problems).
    pub constraint_residual: f64,
}

/// A species of a chemical system with its element row and thermo data.
#[derive(Debug, Clone)]
pub struct ProductSpecies {
    pub name: String,
    pub molar_mass_kg_mol: f64,
    /// Atoms of each system element in one molecule.
    pub a: [f64; MAX_ELEMENTS],
    intervals: Vec<Interval>,
    pub t_min_k: f64,
    pub t_max_k: f64,
}

impl ProductSpecies {
    fn from_species(sp: &Species, elements: &[String]) -> Self {
        let mut a = [0.0; MAX_ELEMENTS];
        for (e, n) in &sp.elements {
            if let Some(i) = elements.iter().position(|x| x == e) {
                a[i] = *n;
            }
        }
        let (lo, hi) = sp.t_range_k();
        Self {
            name: sp.name.clone(),
            molar_mass_kg_mol: sp.molar_mass_kg_mol,
            a,
            intervals: sp.intervals.clone(),
            t_min_k: lo,
            t_max_k: hi,
        }
    }

    /// Evaluate, extrapolating the nearest interval outside the data range (used only inside
    /// the iteration; converged states are checked against the ranges).
    #[inline]
    fn eval_clamped(&self, p: &TPowers) -> Dimensionless {
        let n = self.intervals.len();
        let mut k = n - 1;
        for (i, iv) in self.intervals.iter().enumerate() {
            if p.t <= iv.t_max_k {
                k = i;
                break;
            }
        }
        self.intervals[k].eval(p)
    }

    #[inline]
    fn in_range(&self, t: f64) -> bool {
        t >= self.t_min_k * (1.0 - RANGE_EPS_REL) && t <= self.t_max_k * (1.0 + RANGE_EPS_REL)
    }
}

/// The set of product species for a given list of elements.
#[derive(Debug, Clone)]
pub struct ChemicalSystem {
    elements: Vec<String>,
    gas: Vec<ProductSpecies>,
    cond: Vec<ProductSpecies>,
    /// Group (compound) of each condensed species.
    cond_group: Vec<usize>,
    /// Condensed species of each group, ordered by temperature range.
    groups: Vec<Vec<usize>>,
    /// Temperature span where product equilibrium is defined, K: gas data exist and every
    /// condensed compound has a phase with data.
    t_span: (f64, f64),
    /// The species whose data set the lower end of `t_span`.
    t_span_limit: String,
}

/// The T-pinned two-phase state of a compound at its transition temperature.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Plateau {
    /// Condensed species indices (lower-T phase, higher-T phase).
    pub phases: (usize, usize),
    pub t_k: f64,
}

/// Thermodynamic properties of an equilibrium state (per kg of mixture).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct MixtureProperties {
    pub h_j_kg: f64,
    pub s_j_kg_k: f64,
    pub u_j_kg: f64,
    pub rho_kg_m3: f64,
    /// CEA's M: mixture mass per mole of gas (kg/mol), so that P v = R T / M.
    pub molar_mass_kg_mol: f64,
    /// Molar mass of the gas phase alone (kg/mol).
    pub gas_molar_mass_kg_mol: f64,
    pub condensed_mass_fraction: f64,
    /// Frozen heat capacity (all species, fixed composition), J/(kg K).
    pub cp_frozen_j_kg_k: f64,
    pub gamma_frozen: f64,
    /// Equilibrium (shifting) heat capacity, J/(kg K). `None` where T is pinned at fixed P
    /// (a melting plateau, or as many condensed phases as elements): heat is then absorbed at
    /// constant temperature and cp is unbounded.
    pub cp_equilibrium_j_kg_k: Option<f64>,
    /// Isentropic exponent γ_s = -(∂ln P/∂ln v)_s with shifting equilibrium (frozen γ for
    /// frozen states).
    pub gamma_s: f64,
    /// (∂ln v/∂ln T)_P and (∂ln v/∂ln P)_T (RP-1311 Eqs 2.50–2.51); `None` where undefined.
    pub dlnv_dlnt_p: Option<f64>,
    pub dlnv_dlnp_t: Option<f64>,
    /// Equilibrium sound speed sqrt(γ_s P/ρ), m/s.
    pub sound_speed_m_s: f64,
    pub sound_speed_frozen_m_s: f64,
}

/// A converged equilibrium state.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EquilibriumState {
    pub t_k: f64,
    pub p_pa: f64,
    pub v_m3_kg: f64,
    /// Gas amounts, mol/kg, in the system's gas order.
    pub n_gas: Vec<f64>,
    /// Condensed amounts, mol/kg, in the system's condensed order (0 when absent).
    pub n_cond: Vec<f64>,
    /// Element potentials π_i = λ_i/(RT), in the system's element order.
    pub pi: Vec<f64>,
    pub plateau: Option<Plateau>,
    pub props: MixtureProperties,
    pub convergence: Convergence,
    /// Gas species left out of this state because its temperature is outside their data
    /// range (their polynomials are never extrapolated; typically trace species below 300 K).
    pub excluded: Vec<String>,
    #[serde(skip)]
    ln_n: Vec<f64>,
    #[serde(skip)]
    n_var: f64,
    #[serde(skip)]
    active: Vec<bool>,
}

/// Frozen expansions may carry gas species below this mole fraction past the end of their
/// data range (their extrapolated properties then change the mixture's by less than this).
pub const FROZEN_TRACE_FRACTION: f64 = 1e-10;

/// Below this fraction of all moles in the gas, the state has no gas phase to hold the
/// pressure (e.g. MgO + MgCO3 + C(gr) at low temperature) and is reported infeasible.
pub const GAS_FREE_FRACTION: f64 = 1e-9;

impl ChemicalSystem {
    /// All product species of `db` made only of `elements` (reactant-only records excluded).
    pub fn new(db: &ThermoDb, elements: &[&str]) -> Result<Self> {
        Self::with_filter(db, elements, |_| true)
    }

    /// Like [`ChemicalSystem::new`] but keeping only species for which `keep(name)` is true
    /// (CEA's `only`/`omit`).
    pub fn with_filter(
        db: &ThermoDb,
        elements: &[&str],
        keep: impl Fn(&str) -> bool,
    ) -> Result<Self> {
        if elements.is_empty() {
            return Err(ThermoError::InvalidMixture("no elements".into()));
        }
        if elements.len() > MAX_ELEMENTS {
            return Err(ThermoError::InvalidMixture(format!(
                "{} elements; at most {MAX_ELEMENTS} are supported",
                elements.len()
            )));
        }
        let elements: Vec<String> = elements.iter().map(|s| s.to_string()).collect();
        let mut gas = Vec::new();
        let mut cond_sp: Vec<&Species> = Vec::new();
        for sp in db.species() {
            if sp.reactant_only || sp.intervals.is_empty() || !keep(&sp.name) {
                continue;
            }
            if !sp.elements.iter().all(|(e, _)| elements.contains(e)) {
                continue;
            }
            if sp.is_gas() {
                gas.push(ProductSpecies::from_species(sp, &elements));
            } else {
                cond_sp.push(sp);
            }
        }
        if gas.is_empty() {
            return Err(ThermoError::InvalidMixture(format!(
                "no gaseous product species of elements {:?} in the database",
                elements
            )));
        }
        let mut groups: Vec<Vec<usize>> = Vec::new();
        let mut cond_group = Vec::new();
        let mut cond = Vec::new();
        for (k, sp) in cond_sp.iter().enumerate() {
            let g = (0..k)
                .find(|&j| same_formula(cond_sp[j], sp))
                .map(|j| cond_group[j]);
            let g = match g {
                Some(g) => g,
                None => {
                    groups.push(Vec::new());
                    groups.len() - 1
                }
            };
            cond_group.push(g);
            groups[g].push(k);
            cond.push(ProductSpecies::from_species(sp, &elements));
        }
        for g in groups.iter_mut() {
            g.sort_by(|&a, &b| cond[a].t_min_k.total_cmp(&cond[b].t_min_k));
        }
        // phase rule: at most elements + 1 condensed species are active at once
        let nrows = 2 * elements.len() + 3;
        if nrows > MAXN {
            return Err(ThermoError::InvalidMixture(format!(
                "{} elements: at most {} are supported by the Newton system size",
                elements.len(),
                (MAXN - 3) / 2
            )));
        }
        // Product equilibrium is defined only where gas data exist and every condensed compound
        // has a phase with data: below MgO(cr)'s 300 K the oxide could not form and the answer
        // would be wrong, not merely less accurate.
        let mut t_lo = gas
            .iter()
            .map(|g| g.t_min_k)
            .fold(f64::INFINITY, f64::min)
            .max(T_FLOOR_K);
        let mut limit = gas
            .iter()
            .min_by(|a, b| a.t_min_k.total_cmp(&b.t_min_k))
            .map(|g| g.name.clone());
        for g in &groups {
            if let Some(&c0) = g.first() {
                if cond[c0].t_min_k > t_lo {
                    t_lo = cond[c0].t_min_k;
                    limit = Some(cond[c0].name.clone());
                }
            }
        }
        let t_hi = gas
            .iter()
            .map(|g| g.t_max_k)
            .fold(0.0, f64::max)
            .min(T_CEIL_K);
        Ok(Self {
            elements,
            gas,
            cond,
            cond_group,
            groups,
            t_span: (t_lo, t_hi),
            t_span_limit: limit.unwrap_or_default(),
        })
    }

    /// Temperature span (K) in which this system's product equilibrium is defined.
    pub fn temperature_span_k(&self) -> (f64, f64) {
        self.t_span
    }

    pub fn elements(&self) -> &[String] {
        &self.elements
    }
    pub fn gas_species(&self) -> &[ProductSpecies] {
        &self.gas
    }
    pub fn condensed_species(&self) -> &[ProductSpecies] {
        &self.cond
    }

    /// Index of an element of this system.
    pub fn element_index(&self, e: &str) -> Option<usize> {
        self.elements.iter().position(|x| x == e)
    }

    /// Element amounts b_i (mol/kg) of a state.
    pub fn element_amounts(&self, st: &EquilibriumState) -> Vec<f64> {
        let l = self.elements.len();
        let mut b = vec![0.0; l];
        for (j, sp) in self.gas.iter().enumerate() {
            for (i, bi) in b.iter_mut().enumerate() {
                *bi += sp.a[i] * st.n_gas[j];
            }
        }
        for (j, sp) in self.cond.iter().enumerate() {
            for (i, bi) in b.iter_mut().enumerate() {
                *bi += sp.a[i] * st.n_cond[j];
            }
        }
        b
    }

    /// Mole fractions over all species (gas then condensed), with names, largest first,
    /// above `threshold`.
    pub fn mole_fractions(&self, st: &EquilibriumState, threshold: f64) -> Vec<(String, f64)> {
        let tot: f64 = st.n_gas.iter().sum::<f64>() + st.n_cond.iter().sum::<f64>();
        let mut v: Vec<(String, f64)> = self
            .gas
            .iter()
            .zip(&st.n_gas)
            .chain(self.cond.iter().zip(&st.n_cond))
            .map(|(s, n)| (s.name.clone(), n / tot))
            .filter(|(_, x)| *x > threshold)
            .collect();
        v.sort_by(|a, b| b.1.total_cmp(&a.1));
        v
    }

    /// Solve for equilibrium from a cold start (CEA's initial estimate).
    pub fn equilibrate(&self, b0: &[f64], c: Constraint) -> Result<EquilibriumState> {
        self.equilibrate_from(b0, c, None)
    }

    /// Solve for equilibrium, starting from `guess` when given (warm start: composition,
    /// temperature and the condensed set of a nearby state).
    pub fn equilibrate_from(
        &self,
        b0: &[f64],
        c: Constraint,
        guess: Option<&EquilibriumState>,
    ) -> Result<EquilibriumState> {
        c.validate()?;
        let l = self.elements.len();
        if b0.len() != l {
            return Err(ThermoError::InvalidMixture(format!(
                "element vector has {} entries, system has {l} elements",
                b0.len()
            )));
        }
        for (i, &b) in b0.iter().enumerate() {
            if !(b.is_finite() && b > 0.0) {
                return Err(ThermoError::InvalidMixture(format!(
                    "element {} amount {b} mol/kg; every system element must be present (> 0)",
                    self.elements[i]
                )));
            }
        }
        if let Some(t) = c.fixed_temperature() {
            if t < self.t_span.0 || t > self.t_span.1 {
                return Err(ThermoError::TemperatureOutOfRange {
                    species: self.t_span_limit.clone(),
                    t_k: t,
                    t_min_k: self.t_span.0,
                    t_max_k: self.t_span.1,
                    hint: " (product equilibrium needs data for every condensed product)".into(),
                });
            }
        }
        // Start strategies, tried in order until one converges: the caller's warm start, the
        // linear-programming estimate, and CEA's equal-amounts estimate.
        let mut starts: Vec<Start> = Vec::with_capacity(3);
        if let Some(g) = guess {
            starts.push(Start::Guess(g));
        }
        starts.push(Start::Lp);
        starts.push(Start::Uniform);
        let mut first_err = None;
        let mut iterations = 0;
        for start in starts {
            match self.attempt(b0, c, start, iterations) {
                Ok(st) => return Ok(st),
                Err((e, its)) => {
                    iterations = its;
                    // a definitive answer (no gas phase, out of the data) from any start wins
                    // over a start that merely failed to converge
                    let retry = matches!(e, ThermoError::NoConvergence { .. });
                    if first_err.is_none() || !retry {
                        first_err = Some(e);
                    }
                    if !retry {
                        break;
                    }
                }
            }
        }
        if let (Constraint::Tv { t_k, v_m3_kg }, Some(ThermoError::NoConvergence { .. })) =
            (c, &first_err)
        {
            if let Ok(st) = self.pressure_bracket_solve(b0, t_k, v_m3_kg) {
                return Ok(st);
            }
        }
        if c.fixed_temperature().is_none()
            && matches!(first_err, Some(ThermoError::NoConvergence { .. }))
        {
            match self.bracket_solve(b0, c, guess) {
                Ok(st) => return Ok(st),
                Err(e @ (ThermoError::NoGasPhase { .. } | ThermoError::Infeasible(_))) => {
                    return Err(e)
                }
                Err(_) => {}
            }
        }
        Err(first_err.expect("at least one start was tried"))
    }

    /// Fallback for (T,V): the (T,P) family is the more robust one, and v(T,P) falls
    /// monotonically with P, so bracket ln P on v(T,P) = v and polish with the (T,V) iteration.
    fn pressure_bracket_solve(
        &self,
        b0: &[f64],
        t_k: f64,
        v_m3_kg: f64,
    ) -> Result<EquilibriumState> {
        let eval =
            |p: f64, g: Option<&EquilibriumState>| -> Result<(f64, Option<EquilibriumState>)> {
                match self.equilibrate_from(b0, Constraint::Tp { t_k, p_pa: p }, g) {
                    Ok(st) => Ok(((st.v_m3_kg / v_m3_kg).ln(), Some(st))),
                    // no gas: the volume collapses to the condensed products', far below v
                    Err(ThermoError::NoGasPhase { .. }) => Ok((f64::NEG_INFINITY, None)),
                    Err(e) => Err(e),
                }
            };
        // ideal-gas first guess from the element amounts
        let n0 = 0.5 * b0.iter().sum::<f64>();
        let mut pa = (n0 * R_J_MOL_K * t_k / v_m3_kg).clamp(1e-6, 1e9);
        let (mut fa, mut sa) = eval(pa, None)?;
        let step: f64 = if fa > 0.0 { 3.0 } else { 1.0 / 3.0 };
        let (mut pb, mut fb, mut sb);
        let mut k = 0;
        loop {
            pb = pa * step;
            let (f, s) = eval(pb, sa.as_ref())?;
            fb = f;
            sb = s;
            if (fa > 0.0) != (fb > 0.0) {
                break;
            }
            k += 1;
            if k > 60 {
                return Err(ThermoError::Infeasible(format!(
                    "(T,V) = ({t_k} K, {v_m3_kg} m3/kg): no pressure gives this volume"
                )));
            }
            pa = pb;
            fa = fb;
            sa = sb;
        }
        // f = ln(v/v0) decreases with P: keep f(lo) > 0 > f(hi)
        let (mut lo, mut flo, mut slo, mut hi, mut fhi, mut shi) = if fa > 0.0 {
            (pa, fa, sa, pb, fb, sb)
        } else {
            (pb, fb, sb, pa, fa, sa)
        };
        for _ in 0..200 {
            if (hi / lo).ln() <= 1e-12 {
                break;
            }
            let p = falsi_ln(lo, flo, hi, fhi);
            let (f, s) = eval(p, slo.as_ref().or(shi.as_ref()))?;
            if f > 0.0 {
                lo = p;
                flo = f;
                slo = s;
            } else {
                hi = p;
                fhi = f;
                shi = s;
            }
            if f.abs() < 1e-13 {
                break;
            }
        }
        let start = slo.as_ref().or(shi.as_ref()).ok_or_else(|| {
            ThermoError::Infeasible(format!(
                "(T,V) = ({t_k} K, {v_m3_kg} m3/kg): no gas-bearing state found"
            ))
        })?;
        match self.attempt(b0, Constraint::Tv { t_k, v_m3_kg }, Start::Guess(start), 0) {
            Ok(st) => Ok(st),
            Err((e, _)) => {
                // the (T,P) state itself meets v to the bracketing tolerance
                if (start.v_m3_kg / v_m3_kg - 1.0).abs() <= VERIFY_CONSTRAINT_REL {
                    let mut st = start.clone();
                    st.convergence.constraint_residual = (start.v_m3_kg / v_m3_kg - 1.0).abs();
                    Ok(st)
                } else {
                    Err(e)
                }
            }
        }
    }

    /// Last-resort solve of an (H,P), (S,P) or (U,V) problem by the thesis's decomposition
    /// (§2.3.1): composition at fixed T (robust), then T bracketed on the monotonic h(T),
    /// s(T) or u(T) by the Illinois variant of regula falsi in ln T; finally the constrained
    /// Newton iteration is polished from the bracketed state (which also resolves a jump of
    /// h(T) at a melting point into the pinned two-phase state).
    fn bracket_solve(
        &self,
        b0: &[f64],
        c: Constraint,
        guess: Option<&EquilibriumState>,
    ) -> Result<EquilibriumState> {
        let at = |t: f64| match c {
            Constraint::Hp { p_pa, .. } | Constraint::Sp { p_pa, .. } => {
                Constraint::Tp { t_k: t, p_pa }
            }
            Constraint::Uv { v_m3_kg, .. } => Constraint::Tv { t_k: t, v_m3_kg },
            _ => unreachable!("bracketing is only for constraints with free T"),
        };
        let gap = |st: &EquilibriumState| match c {
            Constraint::Hp { h_j_kg, .. } => st.props.h_j_kg - h_j_kg,
            Constraint::Sp { s_j_kg_k, .. } => st.props.s_j_kg_k - s_j_kg_k,
            Constraint::Uv { u_j_kg, .. } => st.props.u_j_kg - u_j_kg,
            _ => 0.0,
        };
        // f(T) = property - target, increasing in T; a gas-free state counts as "too cold"
        let eval =
            |t: f64, g: Option<&EquilibriumState>| -> Result<(f64, Option<EquilibriumState>)> {
                match self.equilibrate_from(b0, at(t), g) {
                    Ok(st) => Ok((gap(&st), Some(st))),
                    Err(ThermoError::NoGasPhase { .. }) => Ok((f64::NEG_INFINITY, None)),
                    Err(e) => Err(e),
                }
            };
        let (t_min, t_max) = (
            self.t_span.0.max(BRACKET_T_MIN_K),
            self.t_span.1.min(BRACKET_T_MAX_K),
        );
        let t0 = guess
            .map(|g| g.t_k)
            .unwrap_or(COLD_START_T_K)
            .clamp(t_min, t_max);
        let (mut ta, (mut fa, mut sa)) = (t0, eval(t0, guess)?);
        let step: f64 = if fa > 0.0 { 1.0 / 1.4 } else { 1.4 };
        let (mut tb, mut fb, mut sb);
        loop {
            tb = (ta * step).clamp(t_min, t_max);
            // do not step over the end of an active condensed phase's data: h(T) jumps there
            // (the phase ceases to exist), so the bound itself must be tried
            if let Some(st) = sa.as_ref() {
                for (k, sp) in self.cond.iter().enumerate() {
                    if st.n_cond[k] > 0.0 {
                        for bound in [sp.t_min_k, sp.t_max_k] {
                            if (tb < bound && bound < ta) || (ta < bound && bound < tb) {
                                tb = bound;
                            }
                        }
                    }
                }
            }
            let (f, s) = eval(tb, sa.as_ref())?;
            fb = f;
            sb = s;
            if (fa > 0.0) != (fb > 0.0) {
                break;
            }
            let moles_rt = |st: &EquilibriumState| {
                let n = st.gas_moles_per_kg() + st.n_cond.iter().sum::<f64>();
                n * R_J_MOL_K
                    * if matches!(c, Constraint::Sp { .. }) {
                        1.0
                    } else {
                        st.t_k
                    }
            };
            if sb
                .as_ref()
                .is_some_and(|st| fb.abs() <= VERIFY_CONSTRAINT_REL * moles_rt(st))
            {
                if let Some(st) = sb.as_ref() {
                    // the constraint is met at a data bound: polish there
                    if let Ok(done) = self.attempt(b0, c, Start::Guess(st), 0) {
                        return Ok(done);
                    }
                    // the fixed-T equilibrium there already meets the constraint
                    let mut done = st.clone();
                    done.convergence.constraint_residual = (fb / moles_rt(st)).abs();
                    return Ok(done);
                }
            }
            if tb == t_min || tb == t_max {
                return Err(ThermoError::Infeasible(format!(
                    "{c}: no temperature in {t_min:.2}-{t_max:.2} K (where the product data, {}, are defined) reaches it",
                    if tb == t_min { format!("lower end set by {}", self.t_span_limit) } else { "upper end".into() }
                )));
            }
            ta = tb;
            fa = fb;
            sa = sb;
        }
        // (lo, hi) with f(lo) < 0 < f(hi)
        let (mut lo, mut flo, mut slo, mut hi, mut fhi, mut shi) = if fa < 0.0 {
            (ta, fa, sa, tb, fb, sb)
        } else {
            (tb, fb, sb, ta, fa, sa)
        };
        let mut side = 0i32;
        for _ in 0..200 {
            if (hi - lo) <= 1e-11 * hi {
                break;
            }
            let t = falsi_ln(lo, flo, hi, fhi);
            let (f, s) = eval(
                t,
                if flo.is_finite() {
                    slo.as_ref()
                } else {
                    shi.as_ref()
                },
            )?;
            if f < 0.0 {
                lo = t;
                flo = f;
                slo = s;
                if side == -1 {
                    fhi *= 0.5;
                }
                side = -1;
            } else {
                hi = t;
                fhi = f;
                shi = s;
                if side == 1 && flo.is_finite() {
                    flo *= 0.5;
                }
                side = 1;
            }
            if f.abs() <= 1e-12 * (1.0 + f.abs()) {
                break;
            }
        }
        let start = slo.as_ref().or(shi.as_ref()).ok_or_else(|| {
            ThermoError::Infeasible(format!("{c}: the bracketed state has no gas phase"))
        })?;
        match self.attempt(b0, c, Start::Guess(start), start.convergence.iterations) {
            Ok(st) => Ok(st),
            Err((e, _)) => match shi.as_ref() {
                Some(s2) if !std::ptr::eq(s2, start) => self
                    .attempt(b0, c, Start::Guess(s2), 0)
                    .map_err(|(e2, _)| e2),
                _ => Err(e),
            },
        }
    }

    /// One solve from one start. A cold (H,P), (S,P) or (U,V) start first converges the
    /// composition, condensed phases included, at a fixed temperature (thesis §2.3.1) and then
    /// releases T: starting the energy-constrained Newton iteration from a gas-only estimate can
    /// drive T far below the data ranges before condensed MgO is ever tested.
    fn attempt(
        &self,
        b0: &[f64],
        c: Constraint,
        start: Start,
        prior_iterations: usize,
    ) -> std::result::Result<EquilibriumState, (ThermoError, usize)> {
        let lp = matches!(start, Start::Lp);
        let fail = |w: &Work, e: ThermoError| (e, w.iterations);
        if let (Start::Lp | Start::Uniform, None) = (&start, c.fixed_temperature()) {
            let t0 = COLD_START_T_K;
            let tc = match c {
                Constraint::Uv { v_m3_kg, .. } => Constraint::Tv { t_k: t0, v_m3_kg },
                Constraint::Hp { p_pa, .. } | Constraint::Sp { p_pa, .. } => {
                    Constraint::Tp { t_k: t0, p_pa }
                }
                _ => unreachable!("fixed-T constraints have no first stage"),
            };
            let mut w0 = Work::new(self, b0, tc, None, lp);
            w0.iterations = prior_iterations;
            // a starting point only: the loose stage suffices
            w0.loose_only = true;
            w0.run().map_err(|e| fail(&w0, e))?;
            let first = w0.snapshot();
            let mut w = Work::new(self, b0, c, Some(&first), false);
            w.iterations = w0.iterations;
            w.changes = w0.changes;
            w.run().map_err(|e| fail(&w, e))?;
            let its = w.iterations;
            return w.finish().map_err(|e| (e, its));
        }
        let guess = match start {
            Start::Guess(g) => Some(g),
            _ => None,
        };
        let mut w = Work::new(self, b0, c, guess, lp);
        w.iterations = prior_iterations;
        w.run().map_err(|e| fail(&w, e))?;
        let its = w.iterations;
        w.finish().map_err(|e| (e, its))
    }
}

/// Outcome of the vanishing-gas test.
enum GasCheck {
    Fine,
    /// The condensed set was wrong and has been changed.
    Fixed,
    /// No gas phase exists: the condensed assemblage's vapour pressure is below P.
    GasFree {
        p_pa: f64,
        p_vap: f64,
    },
}

/// Initial estimate of one solve attempt.
enum Start<'g> {
    Guess(&'g EquilibriumState),
    Lp,
    Uniform,
}

/// Next abscissa of regula falsi in ln-coordinates between `lo` and `hi` (function values
/// `flo`, `fhi` of opposite signs); bisection when an end value is infinite or the secant
/// falls outside the bracket.
fn falsi_ln(lo: f64, flo: f64, hi: f64, fhi: f64) -> f64 {
    let (l, h) = (lo.ln(), hi.ln());
    let x = if flo.is_finite() && fhi.is_finite() {
        l - flo * (h - l) / (fhi - flo)
    } else {
        0.5 * (l + h)
    };
    if x > l && x < h {
        x.exp()
    } else {
        (0.5 * (l + h)).exp()
    }
}

/// Solver workspace for one solve.
struct Work<'a> {
    sys: &'a ChemicalSystem,
    b0: &'a [f64],
    c: Constraint,
    fixed_p: bool,
    t_fixed: bool,
    t: f64,
    ln_n: Vec<f64>,
    n_var: f64,
    n_cond: Vec<f64>,
    active: Vec<bool>,
    /// Phases of each group tried in this solve (bit per position in the group).
    visited: Vec<u32>,
    plateau: Option<Plateau>,
    pi: [f64; MAX_ELEMENTS],
    gp: Vec<Dimensionless>,
    cp: Vec<Dimensionless>,
    /// Temperature at which `gp` and `cp` were evaluated.
    t_eval: f64,
    /// Step tolerance of the current stage (loose while the condensed set may still change).
    tol: f64,
    gas_n: Vec<f64>,
    /// Gas species with data at the current T (the others are held at zero).
    gas_ok: Vec<bool>,
    gas_mu: Vec<f64>,
    gas_e: Vec<f64>,
    iterations: usize,
    changes: usize,
    last_added: Option<usize>,
    /// Consecutive iterations projected onto a condensed phase's data bound.
    at_bound: usize,
    /// Stop after the loose stage (first stage of a cold start).
    loose_only: bool,
    /// ln(P/(n P°)) (or ln(RT/(v P°))) cached for the (T, n) at which it was computed.
    ln_pn_c: f64,
    ln_pn_at: (f64, f64),
}

impl<'a> Work<'a> {
    fn new(
        sys: &'a ChemicalSystem,
        b0: &'a [f64],
        c: Constraint,
        guess: Option<&EquilibriumState>,
        lp: bool,
    ) -> Self {
        let ng = sys.gas.len();
        let nc = sys.cond.len();
        let t_fixed = c.fixed_temperature().is_some();
        let mut w = Self {
            sys,
            b0,
            c,
            fixed_p: c.fixed_pressure(),
            t_fixed,
            t: c.fixed_temperature().unwrap_or(3800.0),
            ln_n: vec![(100.0 / ng as f64).ln(); ng],
            n_var: 100.0,
            n_cond: vec![0.0; nc],
            active: vec![false; nc],
            visited: vec![0; sys.groups.len()],
            plateau: None,
            pi: [0.0; MAX_ELEMENTS],
            gp: vec![Dimensionless::default(); ng],
            cp: vec![Dimensionless::default(); nc],
            t_eval: f64::NAN,
            tol: LOOSE_TOL,
            gas_n: vec![0.0; ng],
            gas_ok: vec![true; ng],
            gas_mu: vec![0.0; ng],
            gas_e: vec![0.0; ng],
            iterations: 0,
            changes: 0,
            last_added: None,
            at_bound: 0,
            loose_only: false,
            ln_pn_c: 0.0,
            ln_pn_at: (f64::NAN, f64::NAN),
        };
        if guess.is_none() && lp {
            w.lp_estimate();
        }
        if let Some(g) = guess {
            if g.ln_n.len() == ng && g.n_cond.len() == nc {
                let ln_tot = g.n_var.ln();
                for (d, s) in w.ln_n.iter_mut().zip(&g.ln_n) {
                    // lift deep-trace species so that the step control can move them quickly
                    *d = s.max(ln_tot - 40.0);
                }
                w.n_var = g.n_var;
                if !t_fixed {
                    w.t = g.t_k;
                }
                w.n_cond.copy_from_slice(&g.n_cond);
                w.active.copy_from_slice(&g.active);
                if let Some(pl) = g.plateau {
                    if t_fixed {
                        // a fixed-T problem cannot hold a plateau: keep the lower phase
                        w.active[pl.phases.1] = false;
                        w.n_cond[pl.phases.0] += w.n_cond[pl.phases.1];
                        w.n_cond[pl.phases.1] = 0.0;
                    } else {
                        w.plateau = Some(pl);
                        w.t = pl.t_k;
                    }
                }
            }
        }
        w
    }

    /// Cold-start estimate from the linear program of [`crate::lp`] at the current T.
    /// Leaves the uniform estimate in place if the LP fails.
    fn lp_estimate(&mut self) {
        let sys = self.sys;
        let l = sys.elements.len();
        let p = TPowers::new(self.t);
        let nbar = 0.5 * self.b0.iter().sum::<f64>();
        let ln_gas = match self.c {
            Constraint::Tp { p_pa, .. }
            | Constraint::Hp { p_pa, .. }
            | Constraint::Sp { p_pa, .. } => (p_pa / P_STANDARD_PA).ln(),
            Constraint::Tv { v_m3_kg, .. } | Constraint::Uv { v_m3_kg, .. } => {
                (R_J_MOL_K * self.t * nbar / (v_m3_kg * P_STANDARD_PA)).ln()
            }
        };
        let mut cols: Vec<&[f64]> = Vec::with_capacity(sys.gas.len() + sys.cond.len());
        let mut cost = Vec::with_capacity(cols.capacity());
        let mut gcost = Vec::with_capacity(sys.gas.len());
        let mut gas_cols = Vec::with_capacity(sys.gas.len());
        for (j, sp) in sys.gas.iter().enumerate() {
            if !sp.in_range(self.t) {
                continue;
            }
            cols.push(&sp.a[..l]);
            let c = sp.eval_clamped(&p).g_rt() + ln_gas;
            cost.push(c);
            gcost.push(c);
            gas_cols.push(j);
        }
        let mut cond_cols = Vec::new();
        for (k, sp) in sys.cond.iter().enumerate() {
            if self.t >= sp.t_min_k && self.t <= sp.t_max_k {
                cols.push(&sp.a[..l]);
                cost.push(sp.eval_clamped(&p).g_rt());
                cond_cols.push(k);
            }
        }
        let Some(sol) = lp::solve_lp(&cols, &cost, self.b0) else {
            return;
        };
        let ng = gas_cols.len();
        let mut n_tot: f64 = sol.x[..ng].iter().sum();
        if !(n_tot > 1e-9 * nbar) {
            // An all-condensed basis. Its potentials fix every gas partial pressure,
            // p_j/P = exp(Σ a_ij π_i - c_j); if they sum below P the state really is gas-free
            // and the estimate stands, otherwise the mixing entropy the LP ignores brings in a
            // gas phase and this estimate would only mislead: keep the uniform one.
            let mut sum_x = 0.0;
            for (k, &j) in gas_cols.iter().enumerate() {
                let s: f64 = (0..l).map(|i| sys.gas[j].a[i] * sol.pi[i]).sum();
                sum_x += (s - gcost[k]).exp();
            }
            if !self.fixed_p {
                // at fixed volume the gas is the vapour over the condensed products, fixed by
                // their potentials: n_j = exp(Σ a_ij π_i - g°_j/RT) P° v / (RT)
                if let Constraint::Tv { v_m3_kg, .. } | Constraint::Uv { v_m3_kg, .. } = self.c {
                    let ln_scale = (P_STANDARD_PA * v_m3_kg / (R_J_MOL_K * self.t)).ln();
                    let floor = nbar.ln() - 690.0;
                    for v in self.ln_n.iter_mut() {
                        *v = floor;
                    }
                    for &j in gas_cols.iter() {
                        let s: f64 = (0..l).map(|i| sys.gas[j].a[i] * sol.pi[i]).sum();
                        self.ln_n[j] =
                            (s - sys.gas[j].eval_clamped(&p).g_rt() + ln_scale).max(floor);
                    }
                    self.activate_lp_condensed(&cond_cols, &sol.x[ng..], nbar);
                    for i in 0..l {
                        self.pi[i] = sol.pi[i];
                    }
                }
                return;
            }
            if !(sum_x < 1.0) {
                return;
            }
            n_tot = 1e-3 * nbar;
        }
        let ln_tot = n_tot.ln();
        for v in self.ln_n.iter_mut() {
            *v = ln_tot - 50.0;
        }
        for (k, &j) in gas_cols.iter().enumerate() {
            let sp = &sys.gas[j];
            let ln_est = if sol.x[k] > 1e-12 * n_tot {
                sol.x[k].ln()
            } else {
                let mut s = 0.0;
                for i in 0..l {
                    s += sp.a[i] * sol.pi[i];
                }
                ln_tot + (s - gcost[k]).min(0.0)
            };
            self.ln_n[j] = ln_est.max(ln_tot - 50.0);
        }
        self.activate_lp_condensed(&cond_cols, &sol.x[ng..], n_tot);
        self.n_var = n_tot;
        for i in 0..l {
            self.pi[i] = sol.pi[i];
        }
    }

    /// Activate the condensed species of an LP basis with their LP amounts.
    fn activate_lp_condensed(&mut self, cond_cols: &[usize], x: &[f64], scale: f64) {
        let sys = self.sys;
        for (k, &c) in cond_cols.iter().enumerate() {
            if x[k] > 1e-12 * scale {
                self.active[c] = true;
                self.n_cond[c] = x[k];
                let g = sys.cond_group[c];
                let pos = sys.groups[g].iter().position(|&m| m == c).unwrap_or(0);
                self.visited[g] |= 1 << pos;
            }
        }
    }

    /// The current iterate as a state usable for a warm start (properties not computed).
    fn snapshot(&self) -> EquilibriumState {
        let sum_n: f64 = self.ln_n.iter().map(|x| x.exp()).sum();
        EquilibriumState {
            t_k: self.t,
            p_pa: 0.0,
            v_m3_kg: 0.0,
            n_gas: Vec::new(),
            n_cond: self.n_cond.clone(),
            pi: self.pi[..self.sys.elements.len()].to_vec(),
            plateau: self.plateau,
            props: MixtureProperties::default(),
            convergence: Convergence::default(),
            excluded: Vec::new(),
            ln_n: self.ln_n.clone(),
            n_var: if self.fixed_p { self.n_var } else { sum_n },
            active: self.active.clone(),
        }
    }

    fn ln_n_tot(&self) -> f64 {
        if self.fixed_p {
            self.n_var.ln()
        } else {
            self.gas_n.iter().sum::<f64>().ln()
        }
    }

    /// Evaluate thermo at the current T and the gas chemical potentials.
    fn evaluate(&mut self) {
        if self.t != self.t_eval {
            let p = TPowers::new(self.t);
            for (d, s) in self.gp.iter_mut().zip(&self.sys.gas) {
                *d = s.eval_clamped(&p);
            }
            for (d, s) in self.cp.iter_mut().zip(&self.sys.cond) {
                *d = s.eval_clamped(&p);
            }
            for (ok, s) in self.gas_ok.iter_mut().zip(&self.sys.gas) {
                *ok = s.in_range(self.t);
            }
            self.t_eval = self.t;
        }
        for j in 0..self.ln_n.len() {
            self.gas_n[j] = if self.gas_ok[j] {
                self.ln_n[j].exp()
            } else {
                0.0
            };
        }
        // ln(p_j/P0) = ln n_j + ln_pn
        let ln_pn = self.ln_pn_uncached();
        self.ln_pn_c = ln_pn;
        self.ln_pn_at = (self.t, self.n_var);
        let v_family = !self.fixed_p;
        for j in 0..self.ln_n.len() {
            let g = &self.gp[j];
            self.gas_mu[j] = g.h_rt - g.s_r + self.ln_n[j] + ln_pn;
            // energy-like weight: H/RT at fixed P, U/RT at fixed V
            self.gas_e[j] = if v_family { g.h_rt - 1.0 } else { g.h_rt };
        }
    }

    fn active_list(&self) -> ([usize; MAXN], usize) {
        let mut idx = [0usize; MAXN];
        let mut k = 0;
        for (c, &a) in self.active.iter().enumerate() {
            if a {
                idx[k] = c;
                k += 1;
            }
        }
        (idx, k)
    }

    /// The energy-row weights for gas j: (π/Δln n weight, quantity whose constraint this is).
    /// Returns the gas weight w_j used in the energy/entropy row.
    fn energy_weight_gas(&self, j: usize, ln_pn: f64) -> f64 {
        let g = &self.gp[j];
        match self.c {
            Constraint::Hp { .. } => g.h_rt,
            Constraint::Sp { .. } => g.s_r - self.ln_n[j] - ln_pn,
            Constraint::Uv { .. } => g.h_rt - 1.0,
            _ => 0.0,
        }
    }

    fn energy_weight_cond(&self, c: usize) -> f64 {
        let d = &self.cp[c];
        match self.c {
            Constraint::Sp { .. } => d.s_r,
            _ => d.h_rt,
        }
    }

    fn ln_pn(&self) -> f64 {
        if self.ln_pn_at == (self.t, self.n_var) {
            return self.ln_pn_c;
        }
        self.ln_pn_uncached()
    }

    fn ln_pn_uncached(&self) -> f64 {
        match self.c {
            Constraint::Tp { p_pa, .. }
            | Constraint::Hp { p_pa, .. }
            | Constraint::Sp { p_pa, .. } => (p_pa / P_STANDARD_PA).ln() - self.n_var.ln(),
            Constraint::Tv { v_m3_kg, .. } | Constraint::Uv { v_m3_kg, .. } => {
                (R_J_MOL_K * self.t / (v_m3_kg * P_STANDARD_PA)).ln()
            }
        }
    }

    /// Residual of the energy/entropy constraint in units of R T per kg (or R for entropy),
    /// i.e. target minus current.
    fn constraint_gap(&self) -> f64 {
        let rt = R_J_MOL_K * self.t;
        let ln_pn = self.ln_pn();
        match self.c {
            Constraint::Hp { h_j_kg, .. } => {
                let mut h = 0.0;
                for j in 0..self.gas_n.len() {
                    h += self.gas_n[j] * self.gp[j].h_rt;
                }
                for c in 0..self.cp.len() {
                    if self.active[c] {
                        h += self.n_cond[c] * self.cp[c].h_rt;
                    }
                }
                h_j_kg / rt - h
            }
            Constraint::Sp { s_j_kg_k, .. } => {
                let mut s = 0.0;
                for j in 0..self.gas_n.len() {
                    if self.gas_n[j] > 0.0 {
                        s += self.gas_n[j] * (self.gp[j].s_r - self.ln_n[j] - ln_pn);
                    }
                }
                for c in 0..self.cp.len() {
                    if self.active[c] {
                        s += self.n_cond[c] * self.cp[c].s_r;
                    }
                }
                s_j_kg_k / R_J_MOL_K - s
            }
            Constraint::Uv { u_j_kg, .. } => {
                let mut u = 0.0;
                for j in 0..self.gas_n.len() {
                    u += self.gas_n[j] * (self.gp[j].h_rt - 1.0);
                }
                for c in 0..self.cp.len() {
                    if self.active[c] {
                        u += self.n_cond[c] * self.cp[c].h_rt;
                    }
                }
                u_j_kg / rt - u
            }
            _ => 0.0,
        }
    }

    /// One Newton iteration. Returns Ok(true) when converged (step below tolerance).
    /// Assemble the Newton matrix and right-hand side of the current iterate (RP-1311
    /// Eqs 2.24–2.28 and their constant-volume counterparts) into `m`.
    fn assemble(&mut self, m: &mut SmallSystem) -> Layout {
        self.evaluate();
        let sys = self.sys;
        let l = sys.elements.len();
        let (act, na) = self.active_list();
        let ln_pn = self.ln_pn();
        let t_free = !self.t_fixed && self.plateau.is_none();
        let energy_row =
            (!self.t_fixed) && !matches!(self.c, Constraint::Tp { .. } | Constraint::Tv { .. });
        let second_phase = self.plateau.map(|p| p.phases.1);
        // unknown layout
        let col_cond = l;
        let col_n = l + na;
        let col_t = col_n + usize::from(self.fixed_p);
        let nunk = col_t + usize::from(t_free);
        m.reset(nunk);
        let sum_n: f64 = self.gas_n.iter().sum();

        // --- element rows: one pass over the gas, symmetric l x l block
        let mut blk = [[0.0f64; MAX_ELEMENTS]; MAX_ELEMENTS];
        let mut wn = [0.0f64; MAX_ELEMENTS];
        let mut we = [0.0f64; MAX_ELEMENTS];
        let mut rhs_e = [0.0f64; MAX_ELEMENTS];
        for (j, sp) in sys.gas.iter().enumerate() {
            let nj = self.gas_n[j];
            if nj == 0.0 {
                continue;
            }
            let (ej, mj) = (self.gas_e[j], self.gas_mu[j] - 1.0);
            for i in 0..l {
                let anj = sp.a[i] * nj;
                if anj == 0.0 {
                    continue;
                }
                for k in 0..=i {
                    blk[i][k] += sp.a[k] * anj;
                }
                wn[i] += anj;
                we[i] += anj * ej;
                rhs_e[i] += anj * mj;
            }
        }
        for i in 0..l {
            for k in 0..=i {
                m[(i, k)] = blk[i][k];
                m[(k, i)] = blk[i][k];
            }
            if self.fixed_p {
                m[(i, col_n)] = wn[i];
            }
            if t_free {
                m[(i, col_t)] = we[i];
            }
            let mut rhs = self.b0[i] + rhs_e[i];
            for (k, &c) in act[..na].iter().enumerate() {
                let aic = sys.cond[c].a[i];
                m[(i, col_cond + k)] = aic;
                rhs -= aic * self.n_cond[c];
            }
            m.b[i] = rhs;
        }
        // --- condensed rows (one per active condensed species; a plateau's second phase
        // shares the first's row)
        let mut row = l;
        for &c in act[..na].iter() {
            if Some(c) == second_phase {
                continue;
            }
            for i in 0..l {
                m[(row, i)] = sys.cond[c].a[i];
            }
            if t_free {
                m[(row, col_t)] = self.cp[c].h_rt;
            }
            m.b[row] = self.cp[c].g_rt();
            row += 1;
        }
        // --- total moles row (fixed pressure)
        if self.fixed_p {
            let mut rhs = self.n_var - sum_n;
            let mut tcoef = 0.0;
            for (j, sp) in sys.gas.iter().enumerate() {
                let nj = self.gas_n[j];
                for i in 0..l {
                    m[(row, i)] += sp.a[i] * nj;
                }
                tcoef += nj * self.gas_e[j];
                rhs += nj * self.gas_mu[j];
            }
            m[(row, col_n)] = sum_n - self.n_var;
            if t_free {
                m[(row, col_t)] = tcoef;
            }
            m.b[row] = rhs;
            row += 1;
        }
        // --- energy / entropy row
        if energy_row {
            let mut rhs = self.constraint_gap();
            let mut lncoef = 0.0;
            let mut tcoef = 0.0;
            for (j, sp) in sys.gas.iter().enumerate() {
                let nj = self.gas_n[j];
                let wj = self.energy_weight_gas(j, ln_pn);
                for i in 0..l {
                    m[(row, i)] += sp.a[i] * nj * wj;
                }
                lncoef += nj * wj;
                rhs += nj * wj * self.gas_mu[j];
                let cpj = if self.fixed_p {
                    self.gp[j].cp_r
                } else {
                    self.gp[j].cp_r - 1.0
                };
                tcoef += nj * cpj + nj * wj * self.gas_e[j];
            }
            for (k, &c) in act[..na].iter().enumerate() {
                m[(row, col_cond + k)] = self.energy_weight_cond(c);
                tcoef += self.n_cond[c] * self.cp[c].cp_r;
            }
            if self.fixed_p {
                if matches!(self.c, Constraint::Sp { .. }) {
                    lncoef += sum_n - self.n_var;
                    rhs += self.n_var - sum_n;
                }
                m[(row, col_n)] = lncoef;
            }
            if t_free {
                m[(row, col_t)] = tcoef;
            }
            m.b[row] = rhs;
            row += 1;
        }
        debug_assert_eq!(row, nunk);
        Layout {
            act,
            na,
            col_cond,
            col_n,
            col_t,
            t_free,
            sum_n,
        }
    }

    /// One Newton iteration. Returns Ok(true) when converged (step below tolerance).
    fn newton_step(&mut self, m: &mut SmallSystem) -> std::result::Result<bool, StepFailure> {
        let Layout {
            act,
            na,
            col_cond,
            col_n,
            col_t,
            t_free,
            sum_n,
        } = self.assemble(m);
        let sys = self.sys;
        let l = sys.elements.len();
        if !m.solve() {
            // degenerate (e.g. C and O tied 1:2 by CO2 alone): minimum-norm solution if the
            // system is consistent, else the condensed set is at fault
            self.assemble(m);
            if !m.solve_pinv() {
                return Err(StepFailure::Singular);
            }
        }
        let x = &m.b;
        self.pi[..l].copy_from_slice(&x[..l]);
        let dln_n = if self.fixed_p { x[col_n] } else { 0.0 };
        let mut dln_t = if t_free { x[col_t] } else { 0.0 };

        // gas corrections and step control (RP-1311 Eqs 3.1–3.3)
        let ln_tot = self.ln_n_tot();
        let mut big = 5.0 * dln_t.abs().max(dln_n.abs());
        let mut lam2 = 1.0f64;
        let mut conv = true;
        let mut dlnj = [0.0f64; 128];
        let ng = sys.gas.len();
        let use_stack = ng <= dlnj.len();
        let mut dvec = if use_stack { Vec::new() } else { vec![0.0; ng] };
        for (j, sp) in sys.gas.iter().enumerate() {
            let mut s = 0.0;
            for i in 0..l {
                s += sp.a[i] * x[i];
            }
            let d = if self.gas_ok[j] {
                -self.gas_mu[j] + s + dln_n + self.gas_e[j] * dln_t
            } else {
                0.0
            };
            if use_stack {
                dlnj[j] = d;
            } else {
                dvec[j] = d;
            }
            if !self.gas_ok[j] {
                continue;
            }
            let lnx = self.ln_n[j] - ln_tot;
            if lnx > LN_TRACE {
                if d > 0.0 {
                    big = big.max(d);
                }
            } else if d >= 0.0 && d - dln_n > 0.0 {
                lam2 = lam2.min(((-lnx - LN_TRACE_GROWTH) / (d - dln_n)).abs());
            }
            // RP-1311 Eq 3.5: mole-weighted change. Trace species need no test of their own:
            // with a full final step every species satisfies μ_j = Σ a_ij π_i to round-off,
            // which the verification checks for all species above PRESENT_MOLE_FRACTION.
            if self.gas_n[j] * d.abs() > self.tol * sum_n {
                conv = false;
            }
        }
        let lam1 = if big > 2.0 { 2.0 / big } else { 1.0 };
        let mut lam = 1.0f64.min(lam1).min(lam2);
        // keep T inside the data of every active condensed phase that has no neighbouring
        // phase on that side (e.g. MgO(cr) below 300 K has no data and no lower phase)
        if t_free && dln_t != 0.0 {
            let (t_lo, t_hi) = self.t_box(&act[..na]);
            let t_new = self.t * (lam * dln_t).exp();
            if t_new < t_lo || t_new > t_hi {
                let bound = if t_new < t_lo { t_lo } else { t_hi };
                let lam_t = ((bound / self.t).ln() / dln_t).max(0.0);
                if lam_t < 1e-12 {
                    // at the bound and pushed outward: project the step (T stays); a root on
                    // the bound converges, one beyond it does not and is caught by the limit
                    self.at_bound += 1;
                    if self.at_bound > 25 {
                        return Err(StepFailure::OutOfData(bound));
                    }
                    dln_t = 0.0;
                    conv = false;
                } else {
                    lam = lam.min(lam_t);
                }
            } else {
                self.at_bound = 0;
            }
        }
        let tot_all = sum_n + act[..na].iter().map(|&c| self.n_cond[c]).sum::<f64>();
        for (k, _) in act[..na].iter().enumerate() {
            if x[col_cond + k].abs() > self.tol * tot_all {
                conv = false;
            }
        }
        if dln_n.abs() > self.tol || dln_t.abs() > self.tol {
            conv = false;
        }
        // apply
        for j in 0..ng {
            let d = if use_stack { dlnj[j] } else { dvec[j] };
            if !self.gas_ok[j] {
                // no data at this T: held out; re-enters as a trace species if T comes back
                self.ln_n[j] = ln_tot - 50.0;
                continue;
            }
            self.ln_n[j] += lam * d;
            // keep amounts representable (exp(-700) ~ 1e-304)
            if self.ln_n[j] < ln_tot - 690.0 {
                self.ln_n[j] = ln_tot - 690.0;
            }
        }
        if self.fixed_p {
            self.n_var *= (lam * dln_n).exp();
        }
        if t_free {
            self.t = (self.t * (lam * dln_t).exp()).clamp(self.sys.t_span.0, self.sys.t_span.1);
        }
        let mut worst: Option<(usize, f64)> = None;
        for (k, &c) in act[..na].iter().enumerate() {
            self.n_cond[c] += lam * x[col_cond + k];
            if self.n_cond[c] < 0.0 && worst.is_none_or(|(_, v)| self.n_cond[c] < v) {
                worst = Some((c, self.n_cond[c]));
            }
        }
        if let Some((c, _)) = worst {
            return Err(StepFailure::NegativeCondensed(c));
        }
        Ok(conv && lam == 1.0)
    }

    /// Temperature interval allowed by the active condensed phases' data: a phase's bound
    /// limits T unless the compound has an adjacent phase beyond it.
    fn t_box(&self, act: &[usize]) -> (f64, f64) {
        let sys = self.sys;
        let (mut lo, mut hi) = sys.t_span;
        for &c in act {
            let members = &sys.groups[sys.cond_group[c]];
            let pos = members.iter().position(|&m| m == c).unwrap_or(0);
            if pos == 0 {
                lo = lo.max(sys.cond[c].t_min_k);
            }
            if pos + 1 == members.len() {
                hi = hi.min(sys.cond[c].t_max_k);
            }
        }
        (lo, hi)
    }

    fn remove_condensed(&mut self, c: usize) {
        self.active[c] = false;
        self.n_cond[c] = 0.0;
        if let Some(pl) = self.plateau {
            if pl.phases.0 == c || pl.phases.1 == c {
                self.plateau = None;
                // T leaves the transition on the side of the remaining phase
                self.t = pl.t_k;
            }
        }
        self.changes += 1;
    }

    /// Newton iterations for the current condensed set, with removal of condensed species that
    /// go negative.
    fn converge(&mut self) -> Result<()> {
        let mut it = 0usize;
        let mut m = SmallSystem::new(0);
        loop {
            if it >= MAX_NEWTON {
                return Err(self.no_conv("Newton iteration limit reached"));
            }
            it += 1;
            self.iterations += 1;
            let step = self.newton_step(&mut m);
            if step.is_ok() {
                match self.gas_vanishing_check() {
                    GasCheck::Fine => {}
                    GasCheck::Fixed => {
                        self.bump_changes()?;
                        it = 0;
                        continue;
                    }
                    GasCheck::GasFree { p_pa, p_vap } => {
                        return Err(ThermoError::NoGasPhase {
                            t_k: self.t,
                            p_pa,
                            vapor_pressure_pa: p_vap,
                        });
                    }
                }
            }
            match step {
                Ok(true) => return Ok(()),
                Ok(false) => {}
                Err(StepFailure::OutOfData(t_b)) => {
                    // not definitive from one start: another start, or the bracketing fallback,
                    // decides whether the answer really lies beyond the data
                    return Err(self.no_conv(&format!(
                        "iteration pushed past {t_b:.2} K, where condensed data end"
                    )));
                }
                Err(StepFailure::NegativeCondensed(c)) => {
                    self.remove_condensed(c);
                    self.bump_changes()?;
                    it = 0;
                }
                Err(StepFailure::Singular) => {
                    // drop the most recently added condensed species, else the largest-index
                    let victim = self
                        .last_added
                        .filter(|&c| self.active[c])
                        .or_else(|| (0..self.active.len()).rev().find(|&c| self.active[c]));
                    match victim {
                        Some(c) => {
                            self.remove_condensed(c);
                            self.last_added = None;
                            self.bump_changes()?;
                            it = 0;
                        }
                        None => return Err(self.no_conv("singular Newton matrix")),
                    }
                }
            }
        }
    }

    /// With as many condensed phases as elements, π is fixed by the condensed rows, and the
    /// gas partial pressures p_j = P° exp(Σ a_ij π_i - g°_j/RT) no longer depend on the gas
    /// amount. If they sum to more than P, no gas-free state exists, yet the Newton iteration
    /// drives the gas moles to zero: the condensed set is wrong. Remove its smallest member and
    /// restart the gas with the current relative composition. Returns true if it acted.
    /// A gas amount below [`GAS_FREE_FRACTION`] whose assemblage vapour pressure is below P is
    /// reported as a gas-free state.
    fn gas_vanishing_check(&mut self) -> GasCheck {
        let (Constraint::Tp { p_pa, .. }
        | Constraint::Hp { p_pa, .. }
        | Constraint::Sp { p_pa, .. }) = self.c
        else {
            return GasCheck::Fine;
        };
        let n_cond: f64 = (0..self.active.len())
            .filter(|&c| self.active[c])
            .map(|c| self.n_cond[c])
            .sum();
        // cheap screen on the iteration's total-moles variable before re-evaluating the gas
        if n_cond == 0.0 || self.n_var >= 1e-3 * (self.n_var + n_cond) {
            return GasCheck::Fine;
        }
        self.evaluate();
        let sum_n: f64 = self.gas_n.iter().sum();
        if sum_n >= 1e-6 * (sum_n + n_cond) {
            return GasCheck::Fine;
        }
        let l = self.sys.elements.len();
        let mut ln_p = Vec::with_capacity(self.sys.gas.len());
        let mut p_vap = 0.0;
        for (j, sp) in self.sys.gas.iter().enumerate() {
            let s: f64 = (0..l).map(|i| sp.a[i] * self.pi[i]).sum();
            let lp = s - self.gp[j].g_rt();
            ln_p.push(lp);
            if self.gas_ok[j] {
                p_vap += P_STANDARD_PA * lp.exp();
            }
        }
        if !(p_vap > p_pa * (1.0 + 1e-6)) {
            if sum_n < GAS_FREE_FRACTION * (sum_n + n_cond) && self.gas_ok.iter().any(|&ok| ok) {
                return GasCheck::GasFree { p_pa, p_vap };
            }
            return GasCheck::Fine;
        }
        let smallest = (0..self.active.len())
            .filter(|&c| self.active[c])
            .min_by(|&a, &b| self.n_cond[a].total_cmp(&self.n_cond[b]));
        let Some(c) = smallest else {
            return GasCheck::Fine;
        };
        self.remove_condensed(c);
        let n_new = 0.1 * self.b0.iter().sum::<f64>();
        let ln_pv = (p_vap / P_STANDARD_PA).ln();
        for (j, v) in self.ln_n.iter_mut().enumerate() {
            *v = n_new.ln() + (ln_p[j] - ln_pv).max(-50.0);
        }
        self.n_var = n_new;
        GasCheck::Fixed
    }

    fn bump_changes(&mut self) -> Result<()> {
        if self.changes > MAX_SET_CHANGES {
            return Err(self.no_conv("condensed-phase set keeps changing"));
        }
        Ok(())
    }

    fn no_conv(&self, reason: &str) -> ThermoError {
        ThermoError::NoConvergence {
            solver: "equilibrium",
            iterations: self.iterations,
            residual: self.element_residual(),
            reason: format!("{reason} ({}, T {:.1} K)", self.c, self.t),
        }
    }

    fn element_residual(&self) -> f64 {
        let l = self.sys.elements.len();
        let bmax = self.b0.iter().cloned().fold(0.0, f64::max);
        let mut worst = 0.0f64;
        for i in 0..l {
            let mut b = 0.0;
            for (j, sp) in self.sys.gas.iter().enumerate() {
                if self.gas_ok[j] {
                    b += sp.a[i] * self.ln_n[j].exp();
                }
            }
            for (c, sp) in self.sys.cond.iter().enumerate() {
                if self.active[c] {
                    b += sp.a[i] * self.n_cond[c];
                }
            }
            worst = worst.max((b - self.b0[i]).abs() / bmax);
        }
        worst
    }

    /// Full solve: converge, then adjust the condensed set until no change is needed.
    fn run(&mut self) -> Result<()> {
        loop {
            self.converge()?;
            if self.phase_range_fix()? {
                self.tol = LOOSE_TOL;
                continue;
            }
            if self.add_condensed() {
                self.tol = LOOSE_TOL;
                continue;
            }
            if self.tol > STEP_TOL && !self.loose_only {
                // the set looks final: converge tightly, then test the set once more
                self.tol = STEP_TOL;
                continue;
            }
            return Ok(());
        }
    }

    /// Swap or pin phases whose data range no longer holds T. Returns true if the set changed.
    fn phase_range_fix(&mut self) -> Result<bool> {
        let sys = self.sys;
        for c in 0..sys.cond.len() {
            if !self.active[c] {
                continue;
            }
            if let Some(pl) = self.plateau {
                if pl.phases.0 == c || pl.phases.1 == c {
                    continue;
                }
            }
            let sp = &sys.cond[c];
            if sp.in_range(self.t) {
                continue;
            }
            let g = sys.cond_group[c];
            let members = &sys.groups[g];
            let pos = members.iter().position(|&m| m == c).unwrap_or(0);
            let up = self.t > sp.t_max_k;
            let next = if up {
                members.get(pos + 1)
            } else {
                pos.checked_sub(1).and_then(|p| members.get(p))
            };
            self.changes += 1;
            self.bump_changes()?;
            match next {
                None => {
                    // no phase of this compound exists at T
                    self.active[c] = false;
                    self.n_cond[c] = 0.0;
                }
                Some(&c2) => {
                    let pos2 = members.iter().position(|&m| m == c2).unwrap_or(0);
                    let t_b = if up { sp.t_max_k } else { sp.t_min_k };
                    if !self.t_fixed && (self.visited[g] >> pos2) & 1 == 1 {
                        // the two phases alternate: pin T at the transition, keep both
                        let n = self.n_cond[c];
                        let (lo, hi) = if up { (c, c2) } else { (c2, c) };
                        self.n_cond[lo] = 0.5 * n;
                        self.n_cond[hi] = 0.5 * n;
                        self.active[c2] = true;
                        self.plateau = Some(Plateau {
                            phases: (lo, hi),
                            t_k: t_b,
                        });
                        self.t = t_b;
                    } else {
                        self.n_cond[c2] = self.n_cond[c];
                        self.n_cond[c] = 0.0;
                        self.active[c] = false;
                        self.active[c2] = true;
                        self.visited[g] |= 1 << pos2;
                        self.visited[g] |= 1 << pos;
                    }
                }
            }
            return Ok(true);
        }
        Ok(false)
    }

    /// Add the most favoured absent condensed phase (RP-1311 §3.5). Returns true if added.
    fn add_condensed(&mut self) -> bool {
        let margin = 1e-9;
        let sys = self.sys;
        let l = sys.elements.len();
        let mut best: Option<(usize, f64)> = None;
        for members in sys.groups.iter() {
            if members.iter().any(|&c| self.active[c]) {
                continue;
            }
            for &c in members {
                let sp = &sys.cond[c];
                if !(self.t >= sp.t_min_k && self.t <= sp.t_max_k) {
                    continue;
                }
                let mut s = 0.0;
                for i in 0..l {
                    s += sp.a[i] * self.pi[i];
                }
                let delta = self.cp[c].g_rt() - s;
                if delta < -margin && best.is_none_or(|(_, d)| delta < d) {
                    best = Some((c, delta));
                }
            }
        }
        let n_active = self.active.iter().filter(|&&a| a).count();
        if n_active > sys.elements.len() {
            return false; // the phase rule allows no more
        }
        if let Some((c, _)) = best {
            self.active[c] = true;
            self.n_cond[c] = 0.0;
            let g = sys.cond_group[c];
            let pos = sys.groups[g].iter().position(|&m| m == c).unwrap_or(0);
            self.visited[g] |= 1 << pos;
            self.last_added = Some(c);
            self.changes += 1;
            return self.changes <= MAX_SET_CHANGES;
        }
        false
    }

    /// (∂ln v/∂ln P)_s of the converged state with shifting equilibrium: the implicit-function
    /// derivative of the (S,P) Newton system (RP-1311 Eqs 2.24–2.28) at the solution, for a
    /// perturbation of ln P at fixed entropy. Valid also where T is pinned (melting plateau) or
    /// the condensed set is univariant, where the classical (∂/∂T)_P derivatives do not exist.
    fn isentropic_dlnv_dlnp(&mut self) -> Option<f64> {
        self.evaluate();
        let sum_n: f64 = self.gas_n.iter().sum();
        let p_pa = match self.c {
            Constraint::Tp { p_pa, .. }
            | Constraint::Hp { p_pa, .. }
            | Constraint::Sp { p_pa, .. } => p_pa,
            Constraint::Tv { v_m3_kg, .. } | Constraint::Uv { v_m3_kg, .. } => {
                sum_n * R_J_MOL_K * self.t / v_m3_kg
            }
        };
        if !self.fixed_p {
            self.n_var = sum_n;
        }
        self.fixed_p = true;
        self.t_fixed = false;
        self.c = Constraint::Sp {
            s_j_kg_k: 0.0,
            p_pa,
        };
        self.t_eval = f64::NAN;
        let mut m = SmallSystem::new(0);
        let lay = self.assemble(&mut m);
        m.b = self.isentropic_rhs(&lay, m.n);
        if !m.solve() {
            // degenerate system: rebuild (elimination overwrote it) and take the SVD solution
            let lay = self.assemble(&mut m);
            m.b = self.isentropic_rhs(&lay, m.n);
            if !m.solve_pinv() {
                return None;
            }
        }
        let dlnn = m.b[lay.col_n];
        let dlnt = if lay.t_free { m.b[lay.col_t] } else { 0.0 };
        let d = dlnn + dlnt - 1.0;
        (d.is_finite() && d < 0.0).then_some(d)
    }

    /// Right-hand side of the isentropic derivative system: ∂/∂ln P of the (S,P) residuals.
    fn isentropic_rhs(&self, lay: &Layout, n: usize) -> [f64; MAXN] {
        let mut b = [0.0; MAXN];
        let sys = self.sys;
        let l = sys.elements.len();
        let ln_pn = self.ln_pn();
        let n_cond_rows = lay.na - usize::from(self.plateau.is_some());
        let sum_n = lay.sum_n;
        let mut sum_ns = 0.0;
        for (j, sp) in sys.gas.iter().enumerate() {
            let nj = self.gas_n[j];
            for i in 0..l {
                b[i] += sp.a[i] * nj;
            }
            sum_ns += nj * self.energy_weight_gas(j, ln_pn);
        }
        let total_row = l + n_cond_rows;
        b[total_row] = sum_n;
        b[total_row + 1] = sum_ns + sum_n;
        debug_assert_eq!(total_row + 2, n);
        b
    }

    /// Verify the converged state independently and assemble the result.
    fn finish(mut self) -> Result<EquilibriumState> {
        self.evaluate();
        let sys = self.sys;
        let l = sys.elements.len();
        let sum_n: f64 = self.gas_n.iter().sum();
        let ln_tot = sum_n.ln();
        // element balance
        let elem = self.element_residual();
        // equilibrium condition
        let mut mu_res = 0.0f64;
        let mut excluded = Vec::new();
        for (j, sp) in sys.gas.iter().enumerate() {
            if !self.gas_ok[j] {
                excluded.push(sp.name.clone());
                continue;
            }
            let x = (self.ln_n[j] - ln_tot).exp();
            if x > PRESENT_MOLE_FRACTION {
                let mut s = 0.0;
                for i in 0..l {
                    s += sp.a[i] * self.pi[i];
                }
                mu_res = mu_res.max((self.gas_mu[j] - s).abs());
            }
        }
        let mut cond_mass = 0.0;
        for (c, sp) in sys.cond.iter().enumerate() {
            let mut s = 0.0;
            for i in 0..l {
                s += sp.a[i] * self.pi[i];
            }
            let delta = self.cp[c].g_rt() - s;
            if self.active[c] {
                let pinned_second = self.plateau.map(|p| p.phases.1) == Some(c);
                if !pinned_second {
                    mu_res = mu_res.max(delta.abs());
                }
                if !sp.in_range(self.t) {
                    return Err(self.no_conv(&format!(
                        "condensed {} left at T outside its range",
                        sp.name
                    )));
                }
                cond_mass += self.n_cond[c] * sp.molar_mass_kg_mol;
            } else if sp.t_min_k <= self.t && self.t <= sp.t_max_k && delta < -1e-6 {
                let g = sys.cond_group[c];
                if !sys.groups[g].iter().any(|&m| self.active[m]) {
                    return Err(self.no_conv(&format!("absent condensed {} is favoured", sp.name)));
                }
            }
        }
        let n_cond_tot: f64 = (0..sys.cond.len())
            .filter(|&c| self.active[c])
            .map(|c| self.n_cond[c])
            .sum();
        if sum_n < GAS_FREE_FRACTION * (sum_n + n_cond_tot) {
            // vapour pressure of the condensed assemblage: p_j = P° exp(Σ a_ij π_i - g°_j/RT)
            let mut p_vap = 0.0;
            for (j, sp) in sys.gas.iter().enumerate() {
                if self.gas_ok[j] {
                    let s: f64 = (0..l).map(|i| sp.a[i] * self.pi[i]).sum();
                    p_vap += P_STANDARD_PA * (s - self.gp[j].g_rt()).exp();
                }
            }
            let p_pa = match self.c {
                Constraint::Tp { p_pa, .. }
                | Constraint::Hp { p_pa, .. }
                | Constraint::Sp { p_pa, .. } => p_pa,
                Constraint::Tv { v_m3_kg, .. } | Constraint::Uv { v_m3_kg, .. } => {
                    sum_n * R_J_MOL_K * self.t / v_m3_kg
                }
            };
            if p_vap > p_pa * (1.0 + 1e-6) {
                return Err(self.no_conv(
                    "gas moles vanished although the condensed set's vapour pressure exceeds P",
                ));
            }
            return Err(ThermoError::NoGasPhase {
                t_k: self.t,
                p_pa,
                vapor_pressure_pa: p_vap,
            });
        }
        let gap = self.constraint_gap();
        let cons = (gap / sum_n).abs();
        let n_cons = if self.fixed_p {
            ((self.n_var - sum_n) / sum_n).abs()
        } else {
            0.0
        };
        if elem > VERIFY_ELEMENT_REL
            || mu_res > VERIFY_MU
            || cons > VERIFY_CONSTRAINT_REL
            || n_cons > VERIFY_MOLES_REL
            || !self.t.is_finite()
        {
            return Err(ThermoError::NoConvergence {
                solver: "equilibrium",
                iterations: self.iterations,
                residual: elem.max(mu_res).max(cons).max(n_cons),
                reason: format!(
                    "verification failed: element {elem:.2e}, equilibrium {mu_res:.2e}, constraint {cons:.2e}, moles {n_cons:.2e} ({:?})",
                    self.c
                ),
            });
        }
        if self.c.fixed_temperature().is_none()
            && (self.t <= self.sys.t_span.0 * 1.000001 || self.t >= self.sys.t_span.1 * 0.999999)
        {
            return Err(ThermoError::Infeasible(format!(
                "equilibrium temperature reached the solver bound {:.0} K for {:?}",
                self.t, self.c
            )));
        }
        let (p_pa, v_m3_kg) = match self.c {
            Constraint::Tp { p_pa, .. }
            | Constraint::Hp { p_pa, .. }
            | Constraint::Sp { p_pa, .. } => (p_pa, sum_n * R_J_MOL_K * self.t / p_pa),
            Constraint::Tv { v_m3_kg, .. } | Constraint::Uv { v_m3_kg, .. } => {
                (sum_n * R_J_MOL_K * self.t / v_m3_kg, v_m3_kg)
            }
        };
        let n_cond: Vec<f64> = (0..sys.cond.len())
            .map(|c| if self.active[c] { self.n_cond[c] } else { 0.0 })
            .collect();
        let mut st = EquilibriumState {
            t_k: self.t,
            p_pa,
            v_m3_kg,
            n_gas: self.gas_n.clone(),
            n_cond,
            pi: self.pi[..l].to_vec(),
            plateau: self.plateau,
            props: MixtureProperties::default(),
            convergence: Convergence {
                iterations: self.iterations,
                phase_changes: self.changes,
                element_residual: elem,
                equilibrium_residual: mu_res,
                constraint_residual: cons.max(n_cons),
            },
            excluded,
            ln_n: self.ln_n.clone(),
            n_var: if self.fixed_p { self.n_var } else { sum_n },
            active: self.active.clone(),
        };
        let dlnv_dlnp_s =
            self.isentropic_dlnv_dlnp()
                .ok_or_else(|| ThermoError::NoConvergence {
                    solver: "equilibrium derivatives",
                    iterations: st.convergence.iterations,
                    residual: 0.0,
                    reason: format!(
                        "singular isentropic derivative system at T {:.1} K, P {:.1} Pa",
                        st.t_k, st.p_pa
                    ),
                })?;
        st.props = sys.properties_with(&st, &self.gp, &self.cp, cond_mass, Some(dlnv_dlnp_s))?;
        Ok(st)
    }
}

/// Column layout of an assembled Newton system.
struct Layout {
    act: [usize; MAXN],
    na: usize,
    col_cond: usize,
    col_n: usize,
    col_t: usize,
    t_free: bool,
    sum_n: f64,
}

enum StepFailure {
    Singular,
    NegativeCondensed(usize),
    /// T sits at the edge of an active condensed phase's data and the iteration pushes past it.
    OutOfData(f64),
}

impl ChemicalSystem {
    /// Recompute the properties of an equilibrium state (e.g. after deserialisation).
    pub fn properties(&self, st: &EquilibriumState) -> Result<MixtureProperties> {
        let b = self.element_amounts(st);
        let c = Constraint::Tp {
            t_k: st.t_k,
            p_pa: st.p_pa,
        };
        let mut w = Work::new(self, &b, c, None, false);
        if st.n_gas.len() != self.gas.len() || st.n_cond.len() != self.cond.len() {
            return Err(ThermoError::InvalidMixture(
                "state does not belong to this chemical system".into(),
            ));
        }
        for (d, n) in w.ln_n.iter_mut().zip(&st.n_gas) {
            *d = n.max(1e-300).ln();
        }
        for (c, n) in st.n_cond.iter().enumerate() {
            w.n_cond[c] = *n;
            w.active[c] = *n > 0.0
                || st
                    .plateau
                    .is_some_and(|p| p.phases.0 == c || p.phases.1 == c);
        }
        w.t = st.t_k;
        w.n_var = st.n_gas.iter().sum();
        w.plateau = st.plateau;
        let d = w.isentropic_dlnv_dlnp();
        let (gp, cp, cond_mass) = self.eval_at(st);
        self.properties_with(st, &gp, &cp, cond_mass, d)
    }

    /// Properties of a state whose composition is frozen (no equilibrium derivatives: the
    /// isentropic exponent is the frozen one).
    pub fn frozen_properties(&self, st: &EquilibriumState) -> Result<MixtureProperties> {
        let (gp, cp, cond_mass) = self.eval_at(st);
        self.properties_with(st, &gp, &cp, cond_mass, None)
    }

    fn eval_at(&self, st: &EquilibriumState) -> (Vec<Dimensionless>, Vec<Dimensionless>, f64) {
        let p = TPowers::new(st.t_k);
        let gp: Vec<Dimensionless> = self.gas.iter().map(|s| s.eval_clamped(&p)).collect();
        let cp: Vec<Dimensionless> = self.cond.iter().map(|s| s.eval_clamped(&p)).collect();
        let cond_mass = self
            .cond
            .iter()
            .zip(&st.n_cond)
            .map(|(s, n)| s.molar_mass_kg_mol * n)
            .sum();
        (gp, cp, cond_mass)
    }

    /// Mixture properties and equilibrium derivatives (RP-1311 §2.5, Eqs 2.50–2.75).
    fn properties_with(
        &self,
        st: &EquilibriumState,
        gp: &[Dimensionless],
        cp: &[Dimensionless],
        cond_mass: f64,
        dlnv_dlnp_s: Option<f64>,
    ) -> Result<MixtureProperties> {
        let l = self.elements.len();
        let t = st.t_k;
        let rt = R_J_MOL_K * t;
        let n: f64 = st.n_gas.iter().sum();
        let ln_pn = (st.p_pa / P_STANDARD_PA).ln() - n.ln();
        let mut h = 0.0;
        let mut s = 0.0;
        let mut cpf = 0.0;
        for (j, g) in gp.iter().enumerate() {
            let nj = st.n_gas[j];
            h += nj * g.h_rt;
            cpf += nj * g.cp_r;
            if nj > 0.0 {
                s += nj * (g.s_r - nj.ln() - ln_pn);
            }
        }
        // condensed species present in the derivative system: active ones, but a plateau's
        // two phases act as one compound (identical element rows)
        let mut act = [0usize; MAXN];
        let mut na = 0;
        for (c, d) in cp.iter().enumerate() {
            let nc = st.n_cond[c];
            if nc > 0.0 || st.active.get(c).copied().unwrap_or(false) {
                h += nc * d.h_rt;
                s += nc * d.s_r;
                cpf += nc * d.cp_r;
                if st.plateau.map(|p| p.phases.1) != Some(c) {
                    act[na] = c;
                    na += 1;
                }
            }
        }
        // derivative system: TP Newton matrix, two right-hand sides (RP-1311 Eqs 2.56–2.58)
        let nunk = l + na + 1;
        let col_n = l + na;
        let build = || {
            let mut mt = SmallSystem::new(nunk);
            let mut rhs_t = [0.0; MAXN];
            let mut rhs_p = [0.0; MAXN];
            for i in 0..l {
                for (j, sp) in self.gas.iter().enumerate() {
                    let anj = sp.a[i] * st.n_gas[j];
                    if anj == 0.0 {
                        continue;
                    }
                    for k in 0..l {
                        mt[(i, k)] += sp.a[k] * anj;
                    }
                    mt[(i, col_n)] += anj;
                    rhs_t[i] -= anj * gp[j].h_rt;
                    rhs_p[i] += anj;
                }
                for (k, &c) in act[..na].iter().enumerate() {
                    mt[(i, l + k)] = self.cond[c].a[i];
                }
            }
            for (k, &c) in act[..na].iter().enumerate() {
                for i in 0..l {
                    mt[(l + k, i)] = self.cond[c].a[i];
                }
                rhs_t[l + k] = -cp[c].h_rt;
            }
            for (j, sp) in self.gas.iter().enumerate() {
                let nj = st.n_gas[j];
                for i in 0..l {
                    mt[(col_n, i)] += sp.a[i] * nj;
                }
                rhs_t[col_n] -= nj * gp[j].h_rt;
                rhs_p[col_n] += nj;
            }
            mt.b = rhs_t;
            (mt, rhs_p)
        };
        // Singular when T is not free at fixed P (as many condensed phases as elements: a
        // univariant state); then cp and the (∂/∂T)_P derivatives do not exist.
        let (mut mt, mut rp) = build();
        let (t_ok, p_ok) = if mt.solve_with(Some(&mut rp)) {
            (true, true)
        } else {
            let (mut m1, _) = build();
            let t_ok = m1.solve_pinv();
            mt = m1;
            let (mut m2, rp2) = build();
            m2.b = rp2;
            let p_ok = m2.solve_pinv();
            rp = m2.b;
            (t_ok, p_ok)
        };
        let mp_b = rp;
        let pinned = st.plateau.is_some() || !t_ok;
        let dlnv_dlnp_t = p_ok.then(|| -1.0 + mp_b[col_n]);
        let dlnv_dlnt_p = (!pinned).then(|| 1.0 + mt.b[col_n]);
        let cp_eq = if pinned {
            None
        } else {
            let mut c = 0.0;
            for i in 0..l {
                let mut w = 0.0;
                for (j, sp) in self.gas.iter().enumerate() {
                    w += sp.a[i] * st.n_gas[j] * gp[j].h_rt;
                }
                c += w * mt.b[i];
            }
            for (k, &cc) in act[..na].iter().enumerate() {
                c += cp[cc].h_rt * mt.b[l + k];
            }
            let mut hsum = 0.0;
            let mut h2 = 0.0;
            for (j, g) in gp.iter().enumerate() {
                hsum += st.n_gas[j] * g.h_rt;
                h2 += st.n_gas[j] * g.h_rt * g.h_rt;
            }
            c += hsum * mt.b[col_n] + cpf + h2;
            Some(c * R_J_MOL_K)
        };
        let cpf_j = cpf * R_J_MOL_K;
        let gamma_f = cpf / (cpf - n);
        let gamma_s = match dlnv_dlnp_s {
            Some(d) => -1.0 / d,
            None => gamma_f,
        };
        let pv = n * rt; // P v = n R T per kg
        let total_mass_gas: f64 = self
            .gas
            .iter()
            .zip(&st.n_gas)
            .map(|(sp, nj)| sp.molar_mass_kg_mol * nj)
            .sum();
        let props = MixtureProperties {
            h_j_kg: h * rt,
            s_j_kg_k: s * R_J_MOL_K,
            u_j_kg: h * rt - pv,
            rho_kg_m3: 1.0 / st.v_m3_kg,
            molar_mass_kg_mol: 1.0 / n,
            gas_molar_mass_kg_mol: total_mass_gas / n,
            condensed_mass_fraction: cond_mass,
            cp_frozen_j_kg_k: cpf_j,
            gamma_frozen: gamma_f,
            cp_equilibrium_j_kg_k: cp_eq,
            gamma_s,
            dlnv_dlnt_p,
            dlnv_dlnp_t,
            sound_speed_m_s: (gamma_s * pv).sqrt(),
            sound_speed_frozen_m_s: (gamma_f * pv).sqrt(),
        };
        let all_finite = [
            props.h_j_kg,
            props.s_j_kg_k,
            props.gamma_s,
            props.sound_speed_m_s,
            props.gamma_frozen,
        ]
        .iter()
        .all(|v| v.is_finite());
        if !all_finite || props.gamma_s <= 0.0 {
            return Err(ThermoError::NoConvergence {
                solver: "equilibrium derivatives",
                iterations: 0,
                residual: 0.0,
                reason: format!(
                    "non-physical derivatives at T {t:.1} K, P {:.1} Pa",
                    st.p_pa
                ),
            });
        }
        Ok(props)
    }
}

impl EquilibriumState {
    /// Total gas moles per kg.
    pub fn gas_moles_per_kg(&self) -> f64 {
        self.n_gas.iter().sum()
    }

    /// The same state with composition frozen: used to start frozen expansions.
    pub fn is_active(&self, cond_index: usize) -> bool {
        self.active.get(cond_index).copied().unwrap_or(false)
    }
}

impl ChemicalSystem {
    /// Frozen-composition state at pressure `p_pa` with entropy `s_j_kg_k`, composition taken
    /// from `from` (CEA's frozen expansion). Condensed phases keep their identity, so a
    /// temperature outside any present condensed phase's range is an error.
    pub fn frozen_isentropic(
        &self,
        from: &EquilibriumState,
        s_j_kg_k: f64,
        p_pa: f64,
    ) -> Result<EquilibriumState> {
        if !(p_pa.is_finite() && p_pa > 0.0) {
            return Err(ThermoError::InvalidInput {
                field: "pressure (Pa)",
                value: p_pa,
                expected: "must be > 0".into(),
            });
        }
        let n: f64 = from.n_gas.iter().sum();
        let ln_pn = (p_pa / P_STANDARD_PA).ln() - n.ln();
        let mut t = from.t_k;
        let mut it = 0;
        let entropy = |t: f64| -> (f64, f64) {
            let p = TPowers::new(t);
            let mut s = 0.0;
            let mut cp = 0.0;
            for (j, sp) in self.gas.iter().enumerate() {
                let nj = from.n_gas[j];
                if nj > 0.0 {
                    let d = sp.eval_clamped(&p);
                    s += nj * (d.s_r - nj.ln() - ln_pn);
                    cp += nj * d.cp_r;
                }
            }
            for (c, sp) in self.cond.iter().enumerate() {
                let nc = from.n_cond[c];
                if nc > 0.0 {
                    let d = sp.eval_clamped(&p);
                    s += nc * d.s_r;
                    cp += nc * d.cp_r;
                }
            }
            (s * R_J_MOL_K, cp * R_J_MOL_K)
        };
        let resid = loop {
            let (s, cp) = entropy(t);
            let r = (s_j_kg_k - s) / cp; // Δln T
            t = (t * r.clamp(-0.5, 0.5).exp()).clamp(self.t_span.0, self.t_span.1);
            it += 1;
            if r.abs() < 1e-12 {
                break r;
            }
            if it > 100 {
                return Err(ThermoError::NoConvergence {
                    solver: "frozen expansion",
                    iterations: it,
                    residual: r.abs(),
                    reason: format!("entropy not matched at P {p_pa:.1} Pa"),
                });
            }
        };
        for (j, sp) in self.gas.iter().enumerate() {
            if from.n_gas[j] > FROZEN_TRACE_FRACTION * n && !sp.in_range(t) {
                return Err(ThermoError::Infeasible(format!(
                    "frozen expansion to {t:.2} K: `{}` (carried from the chamber) has data only \
                     in {:.2}-{:.2} K; use shifting equilibrium or a milder expansion",
                    sp.name, sp.t_min_k, sp.t_max_k
                )));
            }
        }
        for (c, sp) in self.cond.iter().enumerate() {
            if from.n_cond[c] > 0.0 && !sp.in_range(t) {
                return Err(ThermoError::Infeasible(format!(
                    "frozen expansion to {t:.2} K: the chamber's condensed `{}` has data only \
                     in {:.2}-{:.2} K and a frozen nozzle keeps its phase; use shifting \
                     equilibrium or a milder expansion",
                    sp.name, sp.t_min_k, sp.t_max_k
                )));
            }
        }
        let mut st = from.clone();
        st.t_k = t;
        st.p_pa = p_pa;
        st.v_m3_kg = n * R_J_MOL_K * t / p_pa;
        st.plateau = None;
        st.convergence = Convergence {
            iterations: it,
            constraint_residual: resid.abs(),
            ..from.convergence
        };
        let mut props = self.frozen_properties(&st)?;
        // frozen flow: the frozen sound speed and exponent govern the nozzle
        props.gamma_s = props.gamma_frozen;
        props.sound_speed_m_s = props.sound_speed_frozen_m_s;
        props.cp_equilibrium_j_kg_k = Some(props.cp_frozen_j_kg_k);
        st.props = props;
        Ok(st)
    }
}
