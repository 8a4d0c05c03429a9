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
pub const MAX_ELEMENTS: usize = 8;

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
/// Newton iterations on one condensed set before favoured phases may enter early.
const EARLY_INCLUSION_AFTER: usize = 2;
/// How strongly (in units of RT) a condensed phase must be favoured to enter early.
const EARLY_INCLUSION_MARGIN: f64 = 0.5;
/// ln of [`PRESENT_MOLE_FRACTION`].
const LN_PRESENT: f64 = -57.564_627_324_851_14;
/// Gas species with mole fraction above this are "present" for the equilibrium-condition check.
pub const PRESENT_MOLE_FRACTION: f64 = 1e-25;
/// Lowest and highest temperature the iteration may visit, K.
const T_FLOOR_K: f64 = 100.0;
const T_CEIL_K: f64 = 20_000.0;
const MAX_NEWTON: usize = 400;
/// Temperature of the fixed-T first stage of a cold (H,P), (S,P) or (U,V) solve, K.
const COLD_START_T_K: f64 = 3000.0;
const MAX_SET_CHANGES: usize = 60;
/// A phase is out of its range when T passes the bound by more than this relative amount.
const RANGE_EPS_REL: f64 = 1e-9;
/// Acceptance thresholds of the final verification.
const VERIFY_ELEMENT_REL: f64 = 1e-11;
const VERIFY_MU: f64 = 1e-7;
const VERIFY_CONSTRAINT_REL: f64 = 1e-9;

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
    /// Gas species present (mole fraction above 1e-10 is refused) at a temperature outside
    /// their data range; their polynomials were extrapolated. Only trace species may appear.
    pub extrapolated: Vec<String>,
    #[serde(skip)]
    ln_n: Vec<f64>,
    #[serde(skip)]
    n_var: f64,
    #[serde(skip)]
    active: Vec<bool>,
}

/// Trace gases may be extrapolated outside their data range only below this mole fraction.
pub const EXTRAPOLATION_MAX_MOLE_FRACTION: f64 = 1e-10;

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
        let nrows = elements.len() + cond.len() + 2;
        if nrows > MAXN {
            return Err(ThermoError::InvalidMixture(format!(
                "system too large: {} elements and {} condensed species (at most {} equations)",
                elements.len(),
                cond.len(),
                MAXN
            )));
        }
        Ok(Self {
            elements,
            gas,
            cond,
            cond_group,
            groups,
        })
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
        if guess.is_none() && c.fixed_temperature().is_none() {
            // Cold start of an energy- or entropy-constrained problem: first converge the
            // composition, condensed phases included, at a fixed temperature (thesis §2.3.1),
            // then release T. Starting the (H,P) Newton iteration from a gas-only estimate can
            // drive T far below the data ranges before condensed MgO is ever tested.
            let t0 = COLD_START_T_K;
            let tc = match c {
                Constraint::Uv { v_m3_kg, .. } => Constraint::Tv { t_k: t0, v_m3_kg },
                Constraint::Hp { p_pa, .. } | Constraint::Sp { p_pa, .. } => {
                    Constraint::Tp { t_k: t0, p_pa }
                }
                _ => unreachable!("fixed-T constraints handled above"),
            };
            let mut w0 = Work::new(self, b0, tc, None);
            w0.run()?;
            let start = w0.snapshot();
            let mut w = Work::new(self, b0, c, Some(&start));
            w.iterations = w0.iterations;
            w.changes = w0.changes;
            w.run()?;
            return w.finish();
        }
        let mut w = Work::new(self, b0, c, guess);
        w.run()?;
        w.finish()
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
    gas_mu: Vec<f64>,
    gas_e: Vec<f64>,
    iterations: usize,
    changes: usize,
    last_added: Option<usize>,
}

impl<'a> Work<'a> {
    fn new(
        sys: &'a ChemicalSystem,
        b0: &'a [f64],
        c: Constraint,
        guess: Option<&EquilibriumState>,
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
            gas_mu: vec![0.0; ng],
            gas_e: vec![0.0; ng],
            iterations: 0,
            changes: 0,
            last_added: None,
        };
        if guess.is_none() {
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
        for sp in &sys.gas {
            cols.push(&sp.a[..l]);
            let c = sp.eval_clamped(&p).g_rt() + ln_gas;
            cost.push(c);
            gcost.push(c);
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
        let ng = sys.gas.len();
        let mut n_tot: f64 = sol.x[..ng].iter().sum();
        if !(n_tot > 0.0) {
            n_tot = nbar;
        }
        let ln_tot = n_tot.ln();
        for (j, sp) in sys.gas.iter().enumerate() {
            let ln_est = if sol.x[j] > 1e-12 * n_tot {
                sol.x[j].ln()
            } else {
                let mut s = 0.0;
                for i in 0..l {
                    s += sp.a[i] * sol.pi[i];
                }
                ln_tot + (s - gcost[j]).min(0.0)
            };
            self.ln_n[j] = ln_est.max(ln_tot - 50.0);
        }
        for (k, &c) in cond_cols.iter().enumerate() {
            let x = sol.x[ng + k];
            if x > 1e-12 * n_tot {
                self.active[c] = true;
                self.n_cond[c] = x;
                let g = sys.cond_group[c];
                let pos = sys.groups[g].iter().position(|&m| m == c).unwrap_or(0);
                self.visited[g] |= 1 << pos;
            }
        }
        self.n_var = self.ln_n.iter().map(|x| x.exp()).sum();
        for i in 0..l {
            self.pi[i] = sol.pi[i];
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
            extrapolated: Vec::new(),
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
            self.t_eval = self.t;
        }
        for j in 0..self.ln_n.len() {
            self.gas_n[j] = self.ln_n[j].exp();
        }
        // ln(p_j/P0) = ln n_j + ln_pn
        let ln_pn = self.ln_pn();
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

        // --- element rows
        for i in 0..l {
            let mut rhs = self.b0[i];
            for (j, sp) in sys.gas.iter().enumerate() {
                let aij = sp.a[i];
                if aij == 0.0 {
                    continue;
                }
                let nj = self.gas_n[j];
                let anj = aij * nj;
                for k in 0..l {
                    let akj = sp.a[k];
                    if akj != 0.0 {
                        m[(i, k)] += akj * anj;
                    }
                }
                if self.fixed_p {
                    m[(i, col_n)] += anj;
                }
                if t_free {
                    m[(i, col_t)] += anj * self.gas_e[j];
                }
                rhs += anj * (self.gas_mu[j] - 1.0);
            }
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
            return Err(StepFailure::Singular);
        }
        let x = &m.b;
        for i in 0..l {
            self.pi[i] = x[i];
        }
        let dln_n = if self.fixed_p { x[col_n] } else { 0.0 };
        let dln_t = if t_free { x[col_t] } else { 0.0 };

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
            let d = -self.gas_mu[j] + s + dln_n + self.gas_e[j] * dln_t;
            if use_stack {
                dlnj[j] = d;
            } else {
                dvec[j] = d;
            }
            let lnx = self.ln_n[j] - ln_tot;
            if lnx > LN_TRACE {
                if d > 0.0 {
                    big = big.max(d);
                }
            } else if d >= 0.0 && d - dln_n > 0.0 {
                lam2 = lam2.min(((-lnx - LN_TRACE_GROWTH) / (d - dln_n)).abs());
            }
            if self.gas_n[j] * d.abs() > self.tol * sum_n
                || (lnx > LN_PRESENT && d.abs() > 100.0 * self.tol)
            {
                conv = false;
            }
        }
        let lam1 = if big > 2.0 { 2.0 / big } else { 1.0 };
        let lam = 1.0f64.min(lam1).min(lam2);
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
            self.t = (self.t * (lam * dln_t).exp()).clamp(T_FLOOR_K, T_CEIL_K);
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
            match self.newton_step(&mut m) {
                Ok(true) => return Ok(()),
                Ok(false) => {
                    // Early inclusion: a condensed phase that is strongly favoured by the
                    // current element potentials enters without waiting for the gas-only
                    // iteration to converge (the final set is verified after convergence).
                    if it >= EARLY_INCLUSION_AFTER
                        && self.tol > STEP_TOL
                        && self.add_condensed_if(EARLY_INCLUSION_MARGIN)
                    {
                        it = 0;
                    }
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
            reason: format!("{reason} ({:?}, T {:.1} K)", self.c, self.t),
        }
    }

    fn element_residual(&self) -> f64 {
        let l = self.sys.elements.len();
        let bmax = self.b0.iter().cloned().fold(0.0, f64::max);
        let mut worst = 0.0f64;
        for i in 0..l {
            let mut b = 0.0;
            for (j, sp) in self.sys.gas.iter().enumerate() {
                b += sp.a[i] * self.ln_n[j].exp();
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
            if self.tol > STEP_TOL {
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
        self.add_condensed_if(1e-9)
    }

    /// Add the absent condensed phase with the most negative δ = g°/RT - Σ a π, if below -margin.
    fn add_condensed_if(&mut self, margin: f64) -> bool {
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
        let sys = self.sys;
        let l = sys.elements.len();
        let ln_pn = self.ln_pn();
        let n_cond_rows = lay.na - usize::from(self.plateau.is_some());
        for i in 0..m.n {
            m.b[i] = 0.0;
        }
        let mut sum_ns = 0.0;
        for (j, sp) in sys.gas.iter().enumerate() {
            let nj = self.gas_n[j];
            for i in 0..l {
                m.b[i] += sp.a[i] * nj;
            }
            sum_ns += nj * self.energy_weight_gas(j, ln_pn);
        }
        let total_row = l + n_cond_rows;
        m.b[total_row] = sum_n;
        m.b[total_row + 1] = sum_ns + sum_n;
        if !m.solve() {
            return None;
        }
        let dlnn = m.b[lay.col_n];
        let dlnt = if lay.t_free { m.b[lay.col_t] } else { 0.0 };
        let d = dlnn + dlnt - 1.0;
        (d.is_finite() && d < 0.0).then_some(d)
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
        let mut extrapolated = Vec::new();
        for (j, sp) in sys.gas.iter().enumerate() {
            let x = (self.ln_n[j] - ln_tot).exp();
            if x > PRESENT_MOLE_FRACTION {
                let mut s = 0.0;
                for i in 0..l {
                    s += sp.a[i] * self.pi[i];
                }
                mu_res = mu_res.max((self.gas_mu[j] - s).abs());
            }
            if !sp.in_range(self.t) && x > 1e-30 {
                if x > EXTRAPOLATION_MAX_MOLE_FRACTION {
                    return Err(ThermoError::TemperatureOutOfRange {
                        species: sp.name.clone(),
                        t_k: self.t,
                        t_min_k: sp.t_min_k,
                        t_max_k: sp.t_max_k,
                        hint: format!(" (equilibrium mole fraction {x:.2e}; product data do not reach this state)"),
                    });
                }
                extrapolated.push(sp.name.clone());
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
            || n_cons > VERIFY_CONSTRAINT_REL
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
        if self.t <= T_FLOOR_K * 1.000001 || self.t >= T_CEIL_K * 0.999999 {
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
            extrapolated,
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
}

impl ChemicalSystem {
    /// Recompute the properties of an equilibrium state (e.g. after deserialisation).
    pub fn properties(&self, st: &EquilibriumState) -> Result<MixtureProperties> {
        let b = self.element_amounts(st);
        let c = Constraint::Tp {
            t_k: st.t_k,
            p_pa: st.p_pa,
        };
        let mut w = Work::new(self, &b, c, None);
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
        let mut mt = SmallSystem::new(nunk);
        let col_n = l + na;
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
        let mut mp = mt.clone();
        mt.b = rhs_t;
        mp.b = rhs_p;
        // Singular when T is not free at fixed P (as many condensed phases as elements: a
        // univariant state); then cp and the (∂/∂T)_P derivatives do not exist.
        let t_ok = mt.solve();
        let p_ok = mp.solve();
        let pinned = st.plateau.is_some() || !t_ok;
        let dlnv_dlnp_t = p_ok.then(|| -1.0 + mp.b[col_n]);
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
            t = (t * r.clamp(-0.5, 0.5).exp()).clamp(T_FLOOR_K, T_CEIL_K);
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
        for (c, sp) in self.cond.iter().enumerate() {
            if from.n_cond[c] > 0.0 && !sp.in_range(t) {
                return Err(ThermoError::TemperatureOutOfRange {
                    species: sp.name.clone(),
                    t_k: t,
                    t_min_k: sp.t_min_k,
                    t_max_k: sp.t_max_k,
                    hint: " (frozen expansion keeps the chamber's condensed phases)".into(),
                });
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
