//! Invariants of the equilibrium solver over the state grid (P 300 Pa–5 MPa,
//! T 200–4500 K, O/F 0.5–20, CO2 and Mars-air oxidizer), checked independently of the
//! solver's own verification: element conservation, the equilibrium condition from the species
//! data, cp = dh/dT, and that HP, SP and UV solves reproduce the TP state they were given.

use absrp_thermo::species::TPowers;
use absrp_thermo::*;
use proptest::prelude::*;

/// Element balance: the solver closes it to round-off; 1e-10 relative is the bound.
const ELEMENT_RTOL: f64 = 1e-10;
/// |μ_j/RT - Σ a_ij π_i| for every present species (dimensionless).
const MU_TOL: f64 = 1e-6;
/// Richardson-extrapolated central difference of h against the analytic equilibrium cp
/// (steps [`CP_FD_STEP`] T and half that: truncation O(dt^4), round-off ~1e-9 relative).
const CP_FD_RTOL: f64 = 1e-5;
/// Relative temperature step of that difference. Near the onset of a condensed phase h(T)
/// curves sharply (cp ~ 1e6 J/(kg K) at 1905 K, 29 kPa, O/F 1): a step of 1e-4 T leaves a
/// truncation error of 2.9e-5 there, 1e-5 T leaves 2.9e-9.
const CP_FD_STEP: f64 = 1e-5;
/// Round trips through HP/SP/UV reproduce T and P to this relative accuracy.
const ROUNDTRIP_RTOL: f64 = 1e-7;

struct Case {
    db: ThermoDb,
    r: Reactants,
    sys: ChemicalSystem,
}

fn case(of: f64, mars: bool) -> Case {
    let db = ThermoDb::embedded();
    let ox = if mars { Oxidizer::Mars } else { Oxidizer::Co2 };
    let prop = Propellant::magnesium(&db, FuelPhase::Condensed, 298.15, ox, 200.0, of).unwrap();
    let r = prop.reactants(&db).unwrap();
    let sys = ChemicalSystem::new(&db, &r.element_names()).unwrap();
    Case { db, r, sys }
}

/// Independent check of a state against the species data.
fn check_state(c: &Case, st: &EquilibriumState) -> std::result::Result<(), TestCaseError> {
    let l = c.sys.elements().len();
    // element balance
    let b = c.sys.element_amounts(st);
    let bmax = c.r.b0_mol_kg.iter().cloned().fold(0.0, f64::max);
    for i in 0..l {
        let e = (b[i] - c.r.b0_mol_kg[i]).abs() / bmax;
        prop_assert!(
            e < ELEMENT_RTOL,
            "element {} residual {e:e}",
            c.sys.elements()[i]
        );
    }
    // equilibrium condition from the database records
    let n: f64 = st.n_gas.iter().sum();
    for (j, sp) in c.sys.gas_species().iter().enumerate() {
        let x = st.n_gas[j] / n;
        if st.excluded.contains(&sp.name) {
            prop_assert!(st.n_gas[j] == 0.0 && c.db.get(&sp.name).unwrap().props(st.t_k).is_err());
            continue;
        }
        if x < 1e-14 {
            continue;
        }
        let rec = c.db.get(&sp.name).unwrap();
        let Ok(d) = rec.props(st.t_k) else {
            prop_assert!(
                false,
                "{} present (x {x:e}) outside its data range at {} K",
                sp.name,
                st.t_k
            );
            continue;
        };
        let mu = d.g_rt() + x.ln() + (st.p_pa / P_STANDARD_PA).ln();
        let s: f64 = (0..l).map(|i| sp.a[i] * st.pi[i]).sum();
        prop_assert!(
            (mu - s).abs() < MU_TOL,
            "gas {} at T {}: mu-sum {:e}",
            sp.name,
            st.t_k,
            mu - s
        );
    }
    for (k, sp) in c.sys.condensed_species().iter().enumerate() {
        let rec = c.db.get(&sp.name).unwrap();
        // a compound's lowest phase may be used up to CONDENSED_EXTRAPOLATION_K below its
        // data (its first interval extrapolated); the state must then say so
        let usable = st.t_k >= sp.t_min_k && st.t_k < sp.data_t_min_k;
        if usable {
            prop_assert_eq!(
                st.extrapolated.contains(&sp.name),
                st.n_cond[k] > 0.0,
                "{} at {} K",
                &sp.name,
                st.t_k
            );
        }
        let props = match rec.interval_index(st.t_k, 0.0) {
            None if usable => Ok(rec.intervals[0].eval(&TPowers::new(st.t_k))),
            _ => rec.props(st.t_k),
        };
        let Ok(d) = props else {
            prop_assert!(
                st.n_cond[k] == 0.0,
                "condensed {} present outside its range at {}",
                sp.name,
                st.t_k
            );
            continue;
        };
        let s: f64 = (0..l).map(|i| sp.a[i] * st.pi[i]).sum();
        let delta = d.g_rt() - s;
        if st.n_cond[k] > 0.0 {
            if st.plateau.map(|p| p.phases.1) != Some(k) {
                prop_assert!(
                    delta.abs() < MU_TOL,
                    "condensed {} present but delta {delta:e}",
                    sp.name
                );
            }
        } else {
            prop_assert!(
                delta > -MU_TOL,
                "absent condensed {} favoured, delta {delta:e} at T {}",
                sp.name,
                st.t_k
            );
        }
        prop_assert!(st.n_cond[k] >= 0.0);
    }
    for v in &st.n_gas {
        prop_assert!(v.is_finite() && *v >= 0.0);
    }
    Ok(())
}

/// A TP solve, where a reported gas-free state is checked for consistency: its vapour pressure
/// is below the requested pressure, and a solve below that vapour pressure does hold gas.
fn tp_or_gas_free(
    c: &Case,
    t: f64,
    p: f64,
) -> std::result::Result<Option<EquilibriumState>, TestCaseError> {
    match c
        .sys
        .equilibrate(&c.r.b0_mol_kg, Constraint::Tp { t_k: t, p_pa: p })
    {
        Ok(st) => Ok(Some(st)),
        Err(ThermoError::TemperatureOutOfRange { t_min_k, .. }) => {
            // more than CONDENSED_EXTRAPOLATION_K below MgO(cr)'s data (300 K) product
            // equilibrium is refused
            prop_assert!(
                t < t_min_k && t_min_k == 300.0 - CONDENSED_EXTRAPOLATION_K,
                "refused at {t} K (span from {t_min_k})"
            );
            Ok(None)
        }
        Err(ThermoError::NoGasPhase {
            vapor_pressure_pa, ..
        }) => {
            prop_assert!(
                vapor_pressure_pa < p,
                "gas-free claim with vapour pressure {vapor_pressure_pa} >= {p}"
            );
            let low = c.sys.equilibrate(
                &c.r.b0_mol_kg,
                Constraint::Tp {
                    t_k: t,
                    p_pa: 0.5 * vapor_pressure_pa,
                },
            );
            prop_assert!(
                low.is_ok(),
                "below the vapour pressure a gas phase must exist: {:?}",
                low.err()
            );
            Ok(None)
        }
        Err(e) => {
            prop_assert!(false, "TP T {t} P {p}: {e}");
            unreachable!()
        }
    }
}

fn cond_set(st: &EquilibriumState) -> Vec<bool> {
    st.n_cond.iter().map(|n| *n > 0.0).collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    /// TP solves over the grid satisfy element balance and the equilibrium condition, and
    /// their equilibrium cp equals the finite-difference dh/dT.
    #[test]
    fn tp_grid_invariants(t in 200.0f64..4500.0, lp in (300f64).log10()..(5e6f64).log10(),
                          lof in (0.5f64).ln()..(20.0f64).ln(), mars in any::<bool>()) {
        let c = case(lof.exp(), mars);
        let p = 10f64.powf(lp);
        tp_invariants(&c, t, p)?;
    }
}

/// The TP invariants at one state (see `tp_grid_invariants`).
fn tp_invariants(c: &Case, t: f64, p: f64) -> std::result::Result<(), TestCaseError> {
    let Some(st) = tp_or_gas_free(c, t, p)? else {
        return Ok(());
    };
    check_state(c, &st)?;
    prop_assert!(
        (st.t_k - t).abs() < 1e-12 * t && (st.p_pa - p).abs() < 1e-12 * p,
        "T and P unchanged by a TP solve"
    );
    // cp = dh/dT at fixed P, away from phase changes
    // Richardson-extrapolated central difference, O(dt^4)
    let dt = CP_FD_STEP * t;
    let h_at = |tt: f64| {
        c.sys.equilibrate_from(
            &c.r.b0_mol_kg,
            Constraint::Tp { t_k: tt, p_pa: p },
            Some(&st),
        )
    };
    let pts: Vec<_> = [-dt, -0.5 * dt, 0.5 * dt, dt]
        .iter()
        .map(|d| h_at(t + d))
        .collect();
    if let (true, Some(cp)) = (
        pts.iter()
            .all(|r| r.as_ref().is_ok_and(|s| cond_set(s) == cond_set(&st))),
        st.props.cp_equilibrium_j_kg_k,
    ) {
        let h: Vec<f64> = pts
            .iter()
            .map(|r| r.as_ref().unwrap().props.h_j_kg)
            .collect();
        let d1 = (h[3] - h[0]) / (2.0 * dt);
        let d2 = (h[2] - h[1]) / dt;
        let fd = (4.0 * d2 - d1) / 3.0;
        prop_assert!(
            ((fd - cp) / cp).abs() < CP_FD_RTOL,
            "cp {cp} vs dh/dT {fd} at T {t} P {p}"
        );
    }
    Ok(())
}

/// A state proptest found where a step of 1e-4 T was too coarse for cp = dh/dT: the onset of
/// condensation, cp 1.19e6 J/(kg K) (CO2 oxidizer, O/F 1, 1904.6 K, 29.0 kPa).
#[test]
fn cp_at_condensation_onset() {
    let c = case(1.0, false);
    tp_invariants(&c, 1904.590758195449, 10f64.powf(4.462227558089874)).unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    /// HP, SP and UV solves of the enthalpy, entropy and (u, v) of a TP state give back that
    /// state; each meets its own constraint.
    #[test]
    fn hp_sp_uv_roundtrip(t in 300.0f64..4500.0, lp in (300f64).log10()..(5e6f64).log10(),
                          lof in (0.5f64).ln()..(20.0f64).ln(), mars in any::<bool>()) {
        let c = case(lof.exp(), mars);
        let p = 10f64.powf(lp);
        let Some(tp) = tp_or_gas_free(&c, t, p)? else { return Ok(()) };
        let h = tp.props.h_j_kg;
        let s = tp.props.s_j_kg_k;
        let hp = c.sys.equilibrate(&c.r.b0_mol_kg, Constraint::Hp { h_j_kg: h, p_pa: p }).unwrap();
        check_state(&c, &hp)?;
        prop_assert!(((hp.t_k - t) / t).abs() < ROUNDTRIP_RTOL, "HP T {} vs {t}", hp.t_k);
        prop_assert!(((hp.props.h_j_kg - h) / h.abs().max(1e3)).abs() < 1e-9);
        let sp = c.sys.equilibrate(&c.r.b0_mol_kg, Constraint::Sp { s_j_kg_k: s, p_pa: p }).unwrap();
        check_state(&c, &sp)?;
        prop_assert!(((sp.t_k - t) / t).abs() < ROUNDTRIP_RTOL, "SP T {} vs {t}", sp.t_k);
        let uv = c.sys.equilibrate(&c.r.b0_mol_kg, Constraint::Uv { u_j_kg: tp.props.u_j_kg, v_m3_kg: tp.v_m3_kg }).unwrap();
        check_state(&c, &uv)?;
        prop_assert!(((uv.t_k - t) / t).abs() < ROUNDTRIP_RTOL, "UV T {} vs {t}", uv.t_k);
        prop_assert!(((uv.p_pa - p) / p).abs() < ROUNDTRIP_RTOL, "UV P {} vs {p}", uv.p_pa);
    }

    /// Constant-volume chamber: the products' internal energy (gas u = h - RT, condensed
    /// u = h) equals the reactants' exactly, at the reactants' density.
    #[test]
    fn uv_chamber_energy_balance(lp in (1e3f64).log10()..(2e6f64).log10(), lof in (1.0f64).ln()..(20.0f64).ln(),
                                 t_react in 200.0f64..1500.0, mars in any::<bool>()) {
        let db = ThermoDb::embedded();
        let ox = if mars { Oxidizer::Mars } else { Oxidizer::Co2 };
        let of = lof.exp();
        let prop = Propellant::magnesium(&db, FuelPhase::Condensed, t_react.max(298.15), ox, t_react, of).unwrap();
        let r = prop.reactants(&db).unwrap();
        let rocket = Rocket::new(&db, &r).unwrap();
        let p = 10f64.powf(lp);
        let st = rocket.chamber(&r, p, CombustionModel::Cv, None).unwrap();
        let u0 = r.u_j_kg();
        prop_assert!(((st.props.u_j_kg - u0) / u0.abs()).abs() < 1e-10, "u {} vs {u0}", st.props.u_j_kg);
        prop_assert!(((st.v_m3_kg - r.v_m3_kg(p)) / r.v_m3_kg(p)).abs() < 1e-14);
        // the product u counts condensed species with u = h: recompute it from the records
        let mut u = 0.0;
        for (j, sp) in rocket.system.gas_species().iter().enumerate() {
            if st.n_gas[j] > 0.0 {
                if let Ok(h) = db.get(&sp.name).unwrap().h_j_mol(st.t_k) {
                    u += st.n_gas[j] * (h - R_J_MOL_K * st.t_k);
                }
            }
        }
        for (k, sp) in rocket.system.condensed_species().iter().enumerate() {
            if st.n_cond[k] > 0.0 {
                u += st.n_cond[k] * db.get(&sp.name).unwrap().h_j_mol(st.t_k).unwrap();
            }
        }
        prop_assert!(((u - u0) / u0.abs()).abs() < 1e-8, "recomputed u {u} vs {u0}");
        prop_assert!(st.p_pa > p, "constant-volume combustion raises the pressure");
    }
}

/// The shifting-equilibrium sound speed of a regular state equals the classical formula
/// γ_s = -(cp/cv)/(∂ln v/∂ln P)_T with cv = cp + nR (∂ln v/∂ln T)²/(∂ln v/∂ln P) (RP-1311
/// Eqs 2.70–2.73), although the solver computes it from the isentropic Newton system.
#[test]
fn isentropic_exponent_matches_classical_formula() {
    for (of, t, p) in [
        (4.0, 2500.0, 1e6),
        (8.0, 1500.0, 1e5),
        (2.0, 3500.0, 3e4),
        (12.0, 900.0, 5e3),
    ] {
        let c = case(of, false);
        let st = c
            .sys
            .equilibrate(&c.r.b0_mol_kg, Constraint::Tp { t_k: t, p_pa: p })
            .unwrap();
        let pr = st.props;
        let cp = pr.cp_equilibrium_j_kg_k.unwrap();
        let (dt, dp) = (pr.dlnv_dlnt_p.unwrap(), pr.dlnv_dlnp_t.unwrap());
        let nr = st.gas_moles_per_kg() * R_J_MOL_K;
        let cv = cp + nr * dt * dt / dp;
        let g = -(cp / cv) / dp;
        assert!(
            ((g - pr.gamma_s) / g).abs() < 1e-9,
            "OF {of} T {t}: gamma {} vs {g}",
            pr.gamma_s
        );
    }
}

/// The throat is the maximum of ṁ/A along the isentrope: a direct scan of ρu over pressure
/// never beats it.
#[test]
fn throat_is_mass_flux_maximum() {
    let c = case(4.0, false);
    let rocket = Rocket::new(&c.db, &c.r).unwrap();
    let ch = rocket
        .chamber(&c.r, 1e6, CombustionModel::Cp, None)
        .unwrap();
    let th = rocket
        .throat(&c.r.b0_mol_kg, &ch, Expansion::Shifting)
        .unwrap();
    let mut best: f64 = 0.0;
    let mut guess = ch.clone();
    for k in 0..400 {
        let p = 1e6 * (0.3 + 0.7 * k as f64 / 400.0);
        let st = rocket
            .expand(&c.r.b0_mol_kg, &ch, p, Expansion::Shifting, Some(&guess))
            .unwrap();
        let u = (2.0 * (ch.props.h_j_kg - st.props.h_j_kg)).max(0.0).sqrt();
        best = best.max(st.props.rho_kg_m3 * u);
        guess = st;
    }
    assert!(
        best <= th.mdot_per_area_kg_m2s * (1.0 + 1e-9),
        "scan {best} > throat {}",
        th.mdot_per_area_kg_m2s
    );
    assert!(
        best > th.mdot_per_area_kg_m2s * (1.0 - 1e-4),
        "scan resolution"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, .. ProptestConfig::default() })]
    /// An exit found by its area ratio (CEA's `supar`) is the exit found by its pressure: the
    /// area ratio a pressure solve reports, solved back, gives that pressure (shifting and
    /// frozen), and ε = 1 is the throat.
    #[test]
    fn exit_by_area_ratio_inverts_exit_by_pressure(lof in (1.0f64).ln()..(20.0f64).ln(),
            lpc in (1e4f64).log10()..(5e6f64).log10(), lratio in 0.5f64..3.5, mars: bool,
            frozen: bool) {
        let of = lof.exp();
        let pc = 10f64.powf(lpc);
        let pe = pc / 10f64.powf(lratio);
        let c = case(of, mars);
        let rocket = Rocket::new(&c.db, &c.r).unwrap();
        let expansion = if frozen { Expansion::Frozen } else { Expansion::Shifting };
        // a frozen nozzle whose condensed phase leaves its data is refused by either solve
        let by_p = rocket.performance(&c.r, of, pc, &[pe], CombustionModel::Cp, expansion);
        prop_assume!(by_p.is_ok());
        let by_p = by_p.unwrap();
        let eps = by_p.exits[0].area_ratio;
        prop_assume!(by_p.supersonic && eps > 1.0 + 1e-6);
        let by_eps = rocket
            .performance_at(&c.r, of, pc, &[ExitCondition::AreaRatio(eps), ExitCondition::AreaRatio(1.0)],
                CombustionModel::Cp, expansion)
            .unwrap();
        let e = &by_eps.exits[0];
        prop_assert!(((e.p_pa - pe) / pe).abs() < 1e-8, "OF {of} Pc {pc} Pe {pe}: {} at eps {eps}", e.p_pa);
        prop_assert!(((by_eps.isp_s - by_p.isp_s) / by_p.isp_s).abs() < 1e-9);
        prop_assert!(e.mach > 1.0);
        prop_assert!((by_eps.exits[1].p_pa - by_p.throat.p_pa).abs() < 1e-12 * pc);
    }
}

/// Area ratios below 1 (subsonic) or beyond [`AREA_RATIO_MAX`] are refused, naming the input.
#[test]
fn exit_by_area_ratio_refuses_out_of_range() {
    let c = case(4.0, false);
    let rocket = Rocket::new(&c.db, &c.r).unwrap();
    for eps in [0.5, f64::NAN, 2.0 * AREA_RATIO_MAX] {
        let e = rocket
            .performance_at(
                &c.r,
                4.0,
                1e6,
                &[ExitCondition::AreaRatio(eps)],
                CombustionModel::Cp,
                Expansion::Shifting,
            )
            .unwrap_err();
        assert!(e.to_string().contains("area_ratio"), "{e}");
    }
}
