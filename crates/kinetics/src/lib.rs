//! # absrp-kinetics
//!
//! Finite-rate Mg/CO2 chemistry for the ABSRP chamber check (thesis §2.4): will the mixture
//! ignite, and does an established flame burn out within a chamber of reasonable size?
//!
//! ## Mechanism files
//!
//! TOML with Cantera's YAML field names (`data/mechanisms/mg_co2.toml` is the bundled one):
//!
//! ```toml
//! species = ["CO2", "CO", "O", "O2", "C", "Mg", "MgO", "MgO(L)"]   # thermo database names
//! [units]
//! length = "cm"            # cm | m
//! quantity = "mol"         # mol | kmol
//! activation-energy = "cal/mol"   # cal/mol | kcal/mol | J/mol | kJ/mol | K
//! [[reactions]]
//! equation = "O + CO (+M) <=> CO2 (+M)"      # `<=>`/`=` reversible, `=>` irreversible
//! type = "falloff"                           # elementary (default) | three-body | falloff
//! low-P-rate-constant = { A = 6.02e14, b = 0.0, Ea = 3000.0 }
//! high-P-rate-constant = { A = 1.8e10, b = 0.0, Ea = 2385.0 }
//! efficiencies = { CO2 = 3.5, CO = 1.5 }     # default-efficiency = 1
//! note = "source of every number"
//! ```
//!
//! Species thermo comes from `absrp-thermo` (NASA-9); no thermo is duplicated in the
//! mechanism. `python/kinetics_cantera.py` converts a mechanism to Cantera YAML.
//!
//! ## Model (equations numbered K1–K8 as in the code)
//!
//! - **K1** law of mass action, q_r = k_f,r Π x_i^ν'_ir − k_r,r Π x_i^ν''_ir, where x_i is
//!   the concentration c_i = n_i / v (mol/m³) of a gas species and the activity θ_i of a
//!   condensed one.
//! - **K2** modified Arrhenius k = A T^b exp(−E_a/RT); three-body k C_M, C_M = Σ ε_j c_j;
//!   Lindemann fall-off k = k∞ P_r/(1 + P_r), P_r = k_0 C_M/k∞.
//! - **K3** condensed activity θ = n/(|n| + ε), ε = 10⁻⁹ of the total element amount: θ ≈ 1
//!   whenever condensate is present (pure-phase activity) and → 0 when none is, so
//!   evaporation stops when the condensate is gone. MgO(L) is the only condensed phase, as in
//!   the thesis (§2.4.1: the tables do not separate MgO phases; its Eq 17f was ignored).
//! - **K4** reverse rates k_r = k_f / K_c, ln K_c = −Σ_i ν_i g°_i/RT + Δν_gas ln(P°/RT), with
//!   g° from the same NASA-9 records the equilibrium solver uses, so the long-time state is
//!   the equilibrium solver's answer.
//! - **K5** gas volume per kg v = R T N_gas / P (constant pressure) or fixed (constant
//!   volume); condensed volume neglected.
//! - **K6** species: dn_i/dt = v ω_i, ω_i = Σ_r ν_ir q_r (n in mol per kg of mixture: element
//!   amounts are linear invariants).
//! - **K7** energy: dT/dt = −Σ e_i dn_i/dt / Σ n_i c_i with e = h, c = c_p at constant
//!   pressure and e = u = h − RT (gas), c = c_v at constant volume (thesis Eq 20). After every
//!   accepted step T is re-solved from the conserved H (or U), so energy holds exactly.
//! - **K8** the Jacobian ∂(dy/dt)/∂(T, n) is exact: derivatives of K1–K7 including the
//!   dependence of c on T and on N_gas at constant pressure (checked against finite
//!   differences in `tests/jacobian.rs`).
//!
//! **Carbon.** The thesis put carbon in partial equilibrium through its Eq 17b because C made
//! its RK4 integration ill-conditioned. With the stiff integrator here, gas-phase C is kept
//! as a kinetic species with Park's CO + O ⇌ C + O2 and CO + M ⇌ C + O + M, whose fast
//! reverse steps hold it at its partial-equilibrium level; condensed carbon (thesis Eq 17j,
//! also dropped there) is not formed, which is exact for lean mixtures (O/F > 1.81, no C(gr)
//! at equilibrium) such as the O/F 4 of the studies. The thesis's assumption then emerges from
//! the kinetics: in a 2500 K / 1 atm Mg(s) burn, |log10 Q/K_c| of CO + O ⇌ C + O2 falls below
//! 0.01 after 30 µs and stays there (`examples/carbon_partial_equilibrium.rs`).
//!
//! **Thermo outside the data.** Records are evaluated with their end intervals extrapolated:
//! MgO(L) below 3100 K is a supercooled liquid with the record's constant c_p (the thesis's
//! choice of MgO(l) as the single condensed phase); gas records below their 200–300 K start
//! (Mg, O and C are monatomic with c_p = 2.5 R, exact). The equilibrium reference is built from
//! the same extended records.
//!
//! **Magnesium rates.** No published rate constants were found for the Mg steps (the thesis's
//! source, its ref. 93, did not survive). The exothermic directions of MgO + CO → Mg + CO2
//! and MgO + O → Mg + O2 and the MgO condensation run at the hard-sphere collision limit
//! (d = 3.5 Å); Mg + O + M recombination takes the GRI-Mech O + O + M rate. The endothermic
//! Mg + CO2 → MgO + CO (+175 kJ/mol) follows from K_c. These are upper bounds, so the model
//! ignites and burns faster than the thesis's: at O/F 4 it reproduces "never ignites" at
//! Mach 1 and for Mg(s) at Mach 1–3, "Mach 3 needs compression, Mach 4 ignites at low
//! compression", the pressure-ratio dominance over preheat and burning times < 1 ms (3000 K)
//! and < 2 ms (2500 K); it differs in igniting Mg(g) at Mach 2 above pressure ratio ~22,
//! Mg(s) at Mach 4 above ~26, and in burning out at 2029 K in ≤ 0.11 ms instead of 15–25 ms
//! (`crates/cli/tests/kinetics_thesis.rs` prints the comparison). A user with better rates
//! edits the mechanism file; nothing is tuned. Sensitivity (measured, not adopted): slowing
//! the MgO + CO ⇌ Mg + CO2 channel by 10⁻² / 10⁻⁴ moves the lowest igniting pressure ratio of
//! Mg(g) at Mach 2 to 46 / 100 and of Mg(s) at Mach 4 to 38 / 56, and the 2029 K burning time
//! to ≤ 10 ms / ≤ 84 ms, while 3000 K then burns in up to 0.45 / 26 ms: no single factor
//! reproduces all of the thesis's findings, so its rate set differed in more than one step.
//!
//! ## Integrator
//!
//! [`integrator`]: L-stable Rosenbrock–W pair of Shampine & Reichelt (1997) with error
//! control, exact Jacobian, dense LU; element amounts preserved to round-off.
//!
//! ## Studies (thesis §2.4.2–2.4.3)
//!
//! [`combustion::ignition`]: ignition delay per Eq 21 (T_ind = 0.9 T_max + 0.1 T_0) within a
//! 0.1 s cap, "did not ignite" reported with its reason; [`combustion::burn_time`]: burning
//! time with the overshoot rule; Mg(s) reactant by enthalpy-equivalent Mg(g) temperature.

/// Ignition delay, burning time, feed states and equilibrium reference.
pub mod combustion;
/// Typed errors.
pub mod error;
/// Stiff Rosenbrock integration.
pub mod integrator;
/// Mechanism file format and compiled mechanism.
pub mod mechanism;
/// The 0-D adiabatic reactor.
pub mod reactor;

pub use combustion::{
    burn_time, equilibrium_reference, feed_state, ignition, BurnResult, BurnRule, Feed, FeedState,
    Ignition, IgnitionResult, Magnesium, NoIgnition, StudyOptions,
};
pub use error::{KineticsError, Result};
pub use integrator::{integrate, integrate_until, Solution, SolverOptions, Stats};
pub use mechanism::{Mechanism, MG_CO2_MECHANISM};
pub use reactor::{Reactor, ReactorKind};
