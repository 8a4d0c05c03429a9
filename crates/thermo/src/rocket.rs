//! Rocket performance (thesis Eqs 6–8 and 26): adiabatic chamber at constant pressure or
//! constant volume (§2.6.3), shifting-equilibrium (or frozen) isentropic expansion to any exit
//! pressure, the throat as the maximum of ṁ/A along the expansion, I_SP and I_SP,eff.

use crate::db::ThermoDb;
use crate::equilibrium::{ChemicalSystem, Constraint, EquilibriumState};
use crate::error::{Result, ThermoError};
use crate::mixture::Reactants;
use serde::{Deserialize, Serialize};

/// Standard gravity (the g_e of thesis Eq 6) and the O/F range the tools accept.
pub use absrp_core::{G0_M_S2, OF_MAX, OF_MIN};

/// Chamber model (thesis §2.6.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CombustionModel {
    /// Adiabatic constant-pressure combustion (HP), thesis Eq 15.
    Cp,
    /// Adiabatic constant-volume combustion (UV) from the reactant density at the given
    /// pressure, thesis Eq 28.
    Cv,
}

/// Expansion model of the nozzle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Expansion {
    /// Composition shifts with equilibrium (thesis §2.3.1).
    Shifting,
    /// Composition frozen at the chamber.
    Frozen,
}

/// Thermodynamic and flow state at one nozzle station.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Station {
    pub t_k: f64,
    pub p_pa: f64,
    pub rho_kg_m3: f64,
    pub h_j_kg: f64,
    pub s_j_kg_k: f64,
    /// Mixture mass per mole of gas (CEA's M), kg/mol.
    pub molar_mass_kg_mol: f64,
    pub gas_molar_mass_kg_mol: f64,
    pub cp_equilibrium_j_kg_k: Option<f64>,
    pub cp_frozen_j_kg_k: f64,
    pub gamma_s: f64,
    pub sound_speed_m_s: f64,
    pub velocity_m_s: f64,
    pub mach: f64,
    pub mdot_per_area_kg_m2s: f64,
    /// A/A_throat (infinite for the chamber, reported as 0).
    pub area_ratio: f64,
    pub condensed_mass_fraction: f64,
    /// Largest mole fractions (gas and condensed), above 1e-6, largest first (serialised as
    /// a name → fraction map).
    #[serde(serialize_with = "serialize_as_map")]
    pub composition: Vec<(String, f64)>,
    /// Compound pinned at its transition temperature, if any.
    pub plateau: Option<String>,
    /// Condensed species present below the start of their data (lowest interval extrapolated
    /// by at most [`crate::CONDENSED_EXTRAPOLATION_K`]).
    pub extrapolated: Vec<String>,
}

fn serialize_as_map<S: serde::Serializer>(
    v: &[(String, f64)],
    s: S,
) -> std::result::Result<S::Ok, S::Error> {
    s.collect_map(v.iter().map(|(k, x)| (k, x)))
}

/// Full rocket solution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RocketPerformance {
    pub model: CombustionModel,
    pub expansion: Expansion,
    pub of_ratio: f64,
    pub chamber: Station,
    pub throat: Station,
    pub exits: Vec<Station>,
    /// Specific impulse at the first exit, s (Eq 6).
    pub isp_s: f64,
    /// I_SP (1 + OF), s (Eq 8).
    pub isp_eff_s: f64,
    /// Vacuum specific impulse at the first exit, s.
    pub isp_vac_s: f64,
    /// Characteristic velocity P_c / (ṁ/A)_throat, m/s.
    pub cstar_m_s: f64,
    /// Thrust coefficient at the first exit for ambient = exit pressure.
    pub cf: f64,
    /// False when the first exit pressure is above the throat pressure (subsonic nozzle).
    pub supersonic: bool,
    pub converged: bool,
    /// Newton iterations over all equilibrium solves, and throat-search iterations.
    pub iterations: usize,
    pub throat_iterations: usize,
    #[serde(skip)]
    pub states: Vec<EquilibriumState>,
}

/// A propellant's product system, reused across many rocket points.
#[derive(Debug, Clone)]
pub struct Rocket {
    pub system: ChemicalSystem,
}

/// Throat search result.
#[derive(Debug, Clone)]
pub struct Throat {
    pub state: EquilibriumState,
    pub velocity_m_s: f64,
    pub mdot_per_area_kg_m2s: f64,
    pub iterations: usize,
}

/// A station found by its area ratio ([`Rocket::expand_to_area_ratio`]).
#[derive(Debug, Clone)]
pub struct AreaRatioExit {
    pub state: EquilibriumState,
    pub velocity_m_s: f64,
    pub mdot_per_area_kg_m2s: f64,
    /// Exit-pressure iterations (one expansion each).
    pub iterations: usize,
}

/// Where an exit station is given: its pressure, or its area over the throat's (supersonic).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ExitCondition {
    /// Exit pressure, Pa (below the chamber's).
    Pressure(f64),
    /// A_exit / A_throat ≥ 1, on the supersonic branch (CEA's `supar`).
    AreaRatio(f64),
}

/// Largest area ratio accepted (CEA prints up to a few thousand; beyond 1e5 the exit
/// pressure falls below the condensed species' data).
pub const AREA_RATIO_MAX: f64 = 1e5;
/// Tolerance on ln(A/A*) of an exit found by its area ratio, and its iteration cap.
const AREA_RATIO_TOL: f64 = 1e-11;
const AREA_RATIO_ITERATIONS: usize = 60;

impl Rocket {
    /// Product system for the elements of `reactants`.
    pub fn new(db: &ThermoDb, reactants: &Reactants) -> Result<Self> {
        Ok(Self {
            system: ChemicalSystem::new(db, &reactants.element_names())?,
        })
    }

    fn check_elements(&self, r: &Reactants) -> Result<()> {
        if r.elements != self.system.elements() {
            return Err(ThermoError::InvalidMixture(format!(
                "reactant elements {:?} differ from the rocket's product system {:?}",
                r.elements,
                self.system.elements()
            )));
        }
        Ok(())
    }

    /// Adiabatic chamber: HP at `p_pa`, or UV at the reactants' density at `p_pa`.
    pub fn chamber(
        &self,
        r: &Reactants,
        p_pa: f64,
        model: CombustionModel,
        guess: Option<&EquilibriumState>,
    ) -> Result<EquilibriumState> {
        self.check_elements(r)?;
        if !(p_pa.is_finite() && p_pa > 0.0) {
            return Err(ThermoError::InvalidInput {
                field: "p_comb (Pa)",
                value: p_pa,
                expected: "must be > 0".into(),
            });
        }
        let c = match model {
            CombustionModel::Cp => Constraint::Hp {
                h_j_kg: r.h_j_kg,
                p_pa,
            },
            CombustionModel::Cv => {
                if r.gas_nrt_j_kg <= 0.0 {
                    return Err(ThermoError::InvalidMixture(
                        "constant-volume chamber needs a gaseous reactant to define the density"
                            .into(),
                    ));
                }
                Constraint::Uv {
                    u_j_kg: r.u_j_kg(),
                    v_m3_kg: r.v_m3_kg(p_pa),
                }
            }
        };
        self.system.equilibrate_from(&r.b0_mol_kg, c, guess)
    }

    /// Isentropic expansion of `chamber` to `p_pa`, warm-started from `guess`.
    pub fn expand(
        &self,
        b0: &[f64],
        chamber: &EquilibriumState,
        p_pa: f64,
        expansion: Expansion,
        guess: Option<&EquilibriumState>,
    ) -> Result<EquilibriumState> {
        let s = chamber.props.s_j_kg_k;
        match expansion {
            Expansion::Shifting => self.system.equilibrate_from(
                b0,
                Constraint::Sp { s_j_kg_k: s, p_pa },
                guess.or(Some(chamber)),
            ),
            Expansion::Frozen => self.system.frozen_isentropic(chamber, s, p_pa),
        }
    }

    /// The throat: the maximum of ṁ/A = ρu along the isentrope, where u equals the (shifting
    /// or frozen) sound speed. Newton on ln P from the ideal-gas estimate, with a golden-section
    /// maximisation of ρu as fallback.
    pub fn throat(
        &self,
        b0: &[f64],
        chamber: &EquilibriumState,
        expansion: Expansion,
    ) -> Result<Throat> {
        let h_c = chamber.props.h_j_kg;
        let p_c = chamber.p_pa;
        let g = match expansion {
            Expansion::Shifting => chamber.props.gamma_s,
            Expansion::Frozen => chamber.props.gamma_frozen,
        }
        .clamp(1.01, 1.7);
        let mut p = p_c / ((g + 1.0) / 2.0).powf(g / (g - 1.0));
        let mut guess = chamber.clone();
        let mut iters = 0;
        for _ in 0..40 {
            iters += 1;
            let st = self.expand(b0, chamber, p, expansion, Some(&guess))?;
            let u2 = 2.0 * (h_c - st.props.h_j_kg);
            let a2 = st.props.sound_speed_m_s.powi(2);
            let pv = st.p_pa * st.v_m3_kg;
            let gs = st.props.gamma_s;
            let f = (u2 - a2) / a2;
            if f.abs() < 1e-9 {
                let u = u2.max(0.0).sqrt();
                return Ok(Throat {
                    mdot_per_area_kg_m2s: st.props.rho_kg_m3 * u,
                    velocity_m_s: u,
                    state: st,
                    iterations: iters,
                });
            }
            let dlnp = ((u2 - a2) / (2.0 * pv + a2 * (gs - 1.0) / gs)).clamp(-0.3, 0.3);
            p = (p * dlnp.exp()).min(p_c * 0.999_999);
            guess = st;
        }
        self.throat_golden(b0, chamber, expansion, iters)
    }

    fn throat_golden(
        &self,
        b0: &[f64],
        chamber: &EquilibriumState,
        expansion: Expansion,
        start: usize,
    ) -> Result<Throat> {
        let h_c = chamber.props.h_j_kg;
        let p_c = chamber.p_pa;
        let flux = |lnp: f64, guess: &EquilibriumState| -> Result<(f64, EquilibriumState)> {
            let st = self.expand(b0, chamber, lnp.exp(), expansion, Some(guess))?;
            let u = (2.0 * (h_c - st.props.h_j_kg)).max(0.0).sqrt();
            Ok((st.props.rho_kg_m3 * u, st))
        };
        let (mut a, mut b) = ((p_c * 0.2).ln(), (p_c * 0.95).ln());
        let r = 0.5 * (5f64.sqrt() - 1.0);
        let mut x1 = b - r * (b - a);
        let mut x2 = a + r * (b - a);
        let (mut f1, mut s1) = flux(x1, chamber)?;
        let (mut f2, mut s2) = flux(x2, &s1)?;
        let mut it = start;
        while (b - a) > 1e-10 {
            it += 1;
            if it > start + 200 {
                return Err(ThermoError::NoConvergence {
                    solver: "throat search",
                    iterations: it,
                    residual: b - a,
                    reason: "golden-section maximisation of rho*u did not narrow".into(),
                });
            }
            if f1 > f2 {
                b = x2;
                x2 = x1;
                f2 = f1;
                s2 = s1.clone();
                x1 = b - r * (b - a);
                let (f, s) = flux(x1, &s2)?;
                f1 = f;
                s1 = s;
            } else {
                a = x1;
                x1 = x2;
                f1 = f2;
                s1 = s2.clone();
                x2 = a + r * (b - a);
                let (f, s) = flux(x2, &s1)?;
                f2 = f;
                s2 = s;
            }
        }
        let (st, f) = if f1 > f2 { (s1, f1) } else { (s2, f2) };
        let u = (2.0 * (h_c - st.props.h_j_kg)).max(0.0).sqrt();
        if !(f > 0.0) {
            return Err(ThermoError::Infeasible(
                "no positive mass flux along the expansion".into(),
            ));
        }
        Ok(Throat {
            state: st,
            velocity_m_s: u,
            mdot_per_area_kg_m2s: f,
            iterations: it,
        })
    }

    /// The supersonic station whose flow area is `area_ratio` times the throat's (CEA's
    /// `supar`): the exit pressure solving ln(ṁ/A)_throat − ln(ρu) = ln ε. Newton on ln P with
    /// the isentropic derivative d ln(ρu)/d ln P = (1 − 1/M²)/γ_s, kept inside a bracket that
    /// starts at the throat (bisection when a step leaves it). `area_ratio` = 1 is the throat.
    pub fn expand_to_area_ratio(
        &self,
        b0: &[f64],
        chamber: &EquilibriumState,
        throat: &Throat,
        area_ratio: f64,
        expansion: Expansion,
    ) -> Result<AreaRatioExit> {
        if !(area_ratio.is_finite() && (1.0..=AREA_RATIO_MAX).contains(&area_ratio)) {
            return Err(ThermoError::InvalidInput {
                field: "area_ratio (A_exit/A_throat)",
                value: area_ratio,
                expected: format!("must be in [1, {AREA_RATIO_MAX:e}] (supersonic branch)"),
            });
        }
        let h_c = chamber.props.h_j_kg;
        let target = area_ratio.ln();
        let p_t = throat.state.p_pa;
        if target == 0.0 {
            return Ok(AreaRatioExit {
                state: throat.state.clone(),
                velocity_m_s: throat.velocity_m_s,
                mdot_per_area_kg_m2s: throat.mdot_per_area_kg_m2s,
                iterations: 0,
            });
        }
        // ln ε − ln ε_target at ln P, and its derivative in ln P
        let eval = |lnp: f64,
                    guess: &EquilibriumState|
         -> Result<(f64, f64, EquilibriumState, f64, f64)> {
            let st = self.expand(b0, chamber, lnp.exp(), expansion, Some(guess))?;
            let u = (2.0 * (h_c - st.props.h_j_kg)).max(0.0).sqrt();
            let flux = st.props.rho_kg_m3 * u;
            if !(flux > 0.0) {
                return Err(ThermoError::Infeasible(format!(
                    "no flow at {:.6e} Pa along the expansion",
                    lnp.exp()
                )));
            }
            let mach = u / st.props.sound_speed_m_s;
            let f = (throat.mdot_per_area_kg_m2s / flux).ln() - target;
            let df = -(1.0 - 1.0 / (mach * mach)) / st.props.gamma_s;
            Ok((f, df, st, u, flux))
        };
        // first guess: the ideal-gas supersonic relation at the throat's γ_s (P falls about
        // as ε^-γ far from the throat), never above the throat
        let g = throat.state.props.gamma_s.clamp(1.01, 1.7);
        let mut lnp = p_t.ln() - g * target - 0.5;
        // bracket in ln P: f < 0 at `hi` (towards the throat), f > 0 at `lo`
        let mut hi = p_t.ln();
        let mut lo = f64::NEG_INFINITY;
        let mut guess = throat.state.clone();
        let mut residual = f64::INFINITY;
        for it in 1..=AREA_RATIO_ITERATIONS {
            let (f, df, st, u, flux) = eval(lnp, &guess)?;
            residual = f.abs();
            if residual < AREA_RATIO_TOL {
                return Ok(AreaRatioExit {
                    state: st,
                    velocity_m_s: u,
                    mdot_per_area_kg_m2s: flux,
                    iterations: it,
                });
            }
            if f < 0.0 {
                hi = hi.min(lnp);
            } else {
                lo = lo.max(lnp);
            }
            let newton = lnp - f / df;
            lnp = if df < 0.0 && newton < hi && newton > lo && (newton - lnp).abs() < 3.0 {
                newton
            } else if lo.is_finite() {
                0.5 * (lo + hi)
            } else {
                // no lower end yet: step well below the upper end
                hi - 1.0
            };
            guess = st;
        }
        Err(ThermoError::NoConvergence {
            solver: "exit at an area ratio",
            iterations: AREA_RATIO_ITERATIONS,
            residual,
            reason: format!("|ln(A/A*) - ln {area_ratio}| did not fall below {AREA_RATIO_TOL:e}"),
        })
    }

    /// Chamber, throat and exit stations for the given exit pressures (the first one defines
    /// I_SP). Exit pressures must lie below the chamber pressure.
    pub fn performance(
        &self,
        r: &Reactants,
        of_ratio: f64,
        p_comb_pa: f64,
        exit_pressures_pa: &[f64],
        model: CombustionModel,
        expansion: Expansion,
    ) -> Result<RocketPerformance> {
        let exits: Vec<ExitCondition> = exit_pressures_pa
            .iter()
            .map(|&p| ExitCondition::Pressure(p))
            .collect();
        self.performance_at(r, of_ratio, p_comb_pa, &exits, model, expansion)
    }

    /// Chamber, throat and exit stations for exits given by pressure or by area ratio (the
    /// first one defines I_SP; CEA's `pi/p` and `supar`).
    pub fn performance_at(
        &self,
        r: &Reactants,
        of_ratio: f64,
        p_comb_pa: f64,
        exit_conditions: &[ExitCondition],
        model: CombustionModel,
        expansion: Expansion,
    ) -> Result<RocketPerformance> {
        if exit_conditions.is_empty() {
            return Err(ThermoError::InvalidInput {
                field: "p_exp (Pa)",
                value: 0.0,
                expected: "at least one exit pressure".into(),
            });
        }
        let ch = self.chamber(r, p_comb_pa, model, None)?;
        for e in exit_conditions {
            if let ExitCondition::Pressure(pe) = *e {
                if !(pe.is_finite() && pe > 0.0 && pe < ch.p_pa) {
                    return Err(ThermoError::InvalidInput {
                        field: "p_exp (Pa)",
                        value: pe,
                        expected: format!(
                            "must be > 0 and below the chamber pressure {:.6e} Pa",
                            ch.p_pa
                        ),
                    });
                }
            }
        }
        let b0 = &r.b0_mol_kg;
        let th = self.throat(b0, &ch, expansion)?;
        let h_c = ch.props.h_j_kg;
        let mut iterations = ch.convergence.iterations + th.state.convergence.iterations;
        let mut exits = Vec::with_capacity(exit_conditions.len());
        let mut states = vec![ch.clone(), th.state.clone()];
        let mut prev = th.state.clone();
        for e in exit_conditions {
            let (st, u, flux, area_ratio) = match *e {
                ExitCondition::Pressure(pe) => {
                    let st = self.expand(b0, &ch, pe, expansion, Some(&prev))?;
                    let u = (2.0 * (h_c - st.props.h_j_kg)).max(0.0).sqrt();
                    let flux = st.props.rho_kg_m3 * u;
                    let area_ratio = if flux > 0.0 {
                        th.mdot_per_area_kg_m2s / flux
                    } else {
                        f64::INFINITY
                    };
                    (st, u, flux, area_ratio)
                }
                ExitCondition::AreaRatio(eps) => {
                    let x = self.expand_to_area_ratio(b0, &ch, &th, eps, expansion)?;
                    (x.state, x.velocity_m_s, x.mdot_per_area_kg_m2s, eps)
                }
            };
            iterations += st.convergence.iterations;
            exits.push(self.station(&st, u, flux, area_ratio));
            prev = st.clone();
            states.push(st);
        }
        let e0 = &exits[0];
        let isp_s = e0.velocity_m_s / G0_M_S2;
        let cstar = ch.p_pa / th.mdot_per_area_kg_m2s;
        let isp_vac_s = (e0.velocity_m_s + e0.p_pa / e0.mdot_per_area_kg_m2s.max(1e-300)) / G0_M_S2;
        let supersonic = match exit_conditions[0] {
            ExitCondition::Pressure(pe) => pe < th.state.p_pa,
            ExitCondition::AreaRatio(_) => true,
        };
        Ok(RocketPerformance {
            model,
            expansion,
            of_ratio,
            chamber: self.station(&ch, 0.0, 0.0, 0.0),
            throat: self.station(&th.state, th.velocity_m_s, th.mdot_per_area_kg_m2s, 1.0),
            isp_s,
            isp_eff_s: isp_s * (1.0 + of_ratio),
            isp_vac_s,
            cstar_m_s: cstar,
            cf: e0.velocity_m_s / cstar,
            supersonic,
            converged: true,
            iterations,
            throat_iterations: th.iterations,
            exits,
            states,
        })
    }

    /// Flow station from an equilibrium state and its velocity.
    pub fn station(&self, st: &EquilibriumState, u: f64, flux: f64, area_ratio: f64) -> Station {
        let p = &st.props;
        Station {
            t_k: st.t_k,
            p_pa: st.p_pa,
            rho_kg_m3: p.rho_kg_m3,
            h_j_kg: p.h_j_kg,
            s_j_kg_k: p.s_j_kg_k,
            molar_mass_kg_mol: p.molar_mass_kg_mol,
            gas_molar_mass_kg_mol: p.gas_molar_mass_kg_mol,
            cp_equilibrium_j_kg_k: p.cp_equilibrium_j_kg_k,
            cp_frozen_j_kg_k: p.cp_frozen_j_kg_k,
            gamma_s: p.gamma_s,
            sound_speed_m_s: p.sound_speed_m_s,
            velocity_m_s: u,
            mach: u / p.sound_speed_m_s,
            mdot_per_area_kg_m2s: flux,
            area_ratio,
            condensed_mass_fraction: p.condensed_mass_fraction,
            composition: self.system.mole_fractions(st, 1e-6),
            plateau: st.plateau.map(|pl| {
                let a = &self.system.condensed_species()[pl.phases.0].name;
                a.split('(').next().unwrap_or(a).to_string()
            }),
            extrapolated: st.extrapolated.clone(),
        }
    }
}
