//! Ignition and burning-time studies: Eq 21, the "did not ignite" outcomes, the Mg(s)
//! enthalpy-equivalent start (§2.4.2) and the overshoot rule (§2.4.3).

use absrp_kinetics::combustion::{
    crossing_time, feed_state, induction_temperature, simulate_feed, temperature_peak,
};
use absrp_kinetics::{
    burn_time, ignition, BurnRule, Feed, Ignition, Magnesium, Mechanism, NoIgnition, StudyOptions,
};
use absrp_thermo::mixture::reactant_enthalpy;
use absrp_thermo::ThermoDb;

#[test]
fn eq21_induction_temperature() {
    assert_eq!(induction_temperature(1000.0, 3000.0), 2800.0);
}

#[test]
fn solid_magnesium_start_conserves_enthalpy() {
    let db = ThermoDb::embedded();
    let mech = Mechanism::mg_co2().unwrap();
    for (t_ox, t_f) in [(2500.0, 2500.0), (1500.0, 600.0), (3000.0, 3000.0)] {
        let feed = Feed {
            of_ratio: 4.0,
            p_pa: 1e5,
            t_oxidizer_k: t_ox,
            t_fuel_k: t_f,
            magnesium: Magnesium::Solid,
        };
        let st = feed_state(&mech, &db, &feed).unwrap();
        // H of Mg(cr/L) at T_f plus CO2 at T_ox, by hand from the thermo records
        let mg_c = absrp_thermo::mixture::condensed_phase_at(&db, "Mg(cr)", t_f).unwrap();
        let n_mg = 0.2 / db.get("Mg").unwrap().molar_mass_kg_mol;
        let n_co2 = 0.8 / db.get("CO2").unwrap().molar_mass_kg_mol;
        let h = n_mg * reactant_enthalpy(&db, mg_c, t_f).unwrap()
            + n_co2 * db.get("CO2").unwrap().h_j_mol(t_ox).unwrap();
        // the mechanism's records (Mg(g) extrapolated below 300 K with c_p = 2.5 R)
        let rec = |n: &str| mech.records.iter().find(|s| s.name == n).unwrap();
        let h_gas =
            n_mg * rec("Mg").h_j_mol(st.t_k).unwrap() + n_co2 * rec("CO2").h_j_mol(st.t_k).unwrap();
        assert!((st.h_j_kg - h).abs() < 1e-6 * h.abs());
        assert!((h_gas - h).abs() < 1e-6 * h.abs(), "{h_gas} vs {h}");
        // vaporising the Mg costs the mixture several hundred kelvin
        assert!(st.t_k < t_ox - 300.0, "{} K", st.t_k);
    }
}

#[test]
fn not_ignited_is_an_outcome_not_a_delay() {
    let db = ThermoDb::embedded();
    let mech = Mechanism::mg_co2().unwrap();
    let o = StudyOptions::default();
    // Mach 4 post-shock state without compression: warms by tens of kelvin in 0.1 s
    let slow = Feed {
        of_ratio: 4.0,
        p_pa: 3960.0,
        t_oxidizer_k: 751.0,
        t_fuel_k: 751.0,
        magnesium: Magnesium::Gas,
    };
    let r = ignition(&mech, &db, &slow, &o).unwrap();
    assert!(
        matches!(r.outcome, Ignition::NotIgnited(NoIgnition::NoRise { .. })),
        "{r:?}"
    );
    assert_eq!(r.delay_s(), None);
    assert!(r.t_max_k < r.t_initial_k + 0.9 * (r.t_equilibrium_k - r.t_initial_k));
    // Mach 1 with Mg(s) at 298 K: no gas-phase state exists (vaporisation enthalpy too large)
    let cold = Feed {
        of_ratio: 4.0,
        p_pa: 430.0,
        t_oxidizer_k: 236.7,
        t_fuel_k: 298.15,
        magnesium: Magnesium::Solid,
    };
    let r = ignition(&mech, &db, &cold, &o).unwrap();
    match r.outcome {
        Ignition::NotIgnited(NoIgnition::ColdMixture { h_deficit_j_kg }) => {
            assert!(h_deficit_j_kg > 0.0)
        }
        other => panic!("{other:?}"),
    }
    // hot and compressed: ignites, delay at the Eq 21 crossing of the simulated profile
    let hot = Feed {
        of_ratio: 4.0,
        p_pa: 1e5,
        t_oxidizer_k: 1200.0,
        t_fuel_k: 1200.0,
        magnesium: Magnesium::Gas,
    };
    let r = ignition(&mech, &db, &hot, &o).unwrap();
    let d = r.delay_s().expect("ignites");
    let (_, sol, _) = simulate_feed(&mech, &db, &hot, &o).unwrap();
    let (_, t_max) = temperature_peak(&sol);
    let d2 = crossing_time(&sol, induction_temperature(sol.temperature(0), t_max)).unwrap();
    assert!((d - d2).abs() <= 1e-12 * d, "{d} vs {d2}");
    assert!(d > 0.0 && d < 1e-3);
}

#[test]
fn overshoot_rule_takes_the_peak() {
    let db = ThermoDb::embedded();
    let mech = Mechanism::mg_co2().unwrap();
    let o = StudyOptions::default();
    let r = burn_time(&mech, &db, 3000.0, 101_325.0, 4.0, Magnesium::Solid, &o).unwrap();
    let feed = Feed {
        of_ratio: 4.0,
        p_pa: 101_325.0,
        t_oxidizer_k: 3000.0,
        t_fuel_k: 3000.0,
        magnesium: Magnesium::Solid,
    };
    let (_, sol, _) = simulate_feed(&mech, &db, &feed, &o).unwrap();
    let (k, t_max) = temperature_peak(&sol);
    assert_eq!(r.t_max_k, t_max);
    match r.rule {
        BurnRule::Overshoot => {
            assert!(r.t_max_k - r.t_end_k > 0.01 * (r.t_max_k - r.t_start_k));
            assert_eq!(r.burn_time_s, Some(sol.t_s[k]));
        }
        BurnRule::Asymptotic => {
            let t = crossing_time(&sol, induction_temperature(r.t_start_k, t_max));
            assert_eq!(r.burn_time_s, t);
        }
    }
    // the long-time temperature is the equilibrium one
    assert!((r.t_end_k / r.t_equilibrium_k - 1.0).abs() < 1e-3);
}

#[test]
fn constant_volume_reactor_runs_the_same_studies() {
    let db = ThermoDb::embedded();
    let mech = Mechanism::mg_co2().unwrap();
    let o = StudyOptions {
        constant_volume: true,
        ..StudyOptions::default()
    };
    let r = burn_time(&mech, &db, 2500.0, 101_325.0, 4.0, Magnesium::Solid, &o).unwrap();
    let p = burn_time(
        &mech,
        &db,
        2500.0,
        101_325.0,
        4.0,
        Magnesium::Solid,
        &StudyOptions::default(),
    )
    .unwrap();
    // same start, hotter end at constant volume (no expansion work)
    assert_eq!(r.t_start_k, p.t_start_k);
    assert!(r.t_equilibrium_k > p.t_equilibrium_k);
    assert!((r.t_end_k / r.t_equilibrium_k - 1.0).abs() < 1e-3);
}

/// The thesis put carbon in partial equilibrium through its Eq 17b; with kinetic carbon that
/// state emerges: Q/K_c of CO + O <=> C + O2 within 2 % once the flame is established.
#[test]
fn carbon_reaches_partial_equilibrium() {
    use absrp_thermo::species::TPowers;
    use absrp_thermo::{P_STANDARD_PA, R_J_MOL_K};
    let db = ThermoDb::embedded();
    let mech = Mechanism::mg_co2().unwrap();
    let feed = Feed {
        of_ratio: 4.0,
        p_pa: 101_325.0,
        t_oxidizer_k: 2500.0,
        t_fuel_k: 2500.0,
        magnesium: Magnesium::Solid,
    };
    let (_, sol, r) = simulate_feed(&mech, &db, &feed, &StudyOptions::default()).unwrap();
    let rx = mech
        .reactions
        .iter()
        .find(|x| x.equation == "CO + O <=> C + O2")
        .unwrap();
    let mut checked = 0;
    for k in 0..sol.len() {
        if sol.t_s[k] < 1e-4 {
            continue;
        }
        let y = sol.state(k);
        let t = y[0];
        let v = r.volume_m3_kg(t, &y[1..]);
        let p = TPowers::new(t);
        let mut ln_qk = -(rx.delta_gas as f64) * (P_STANDARD_PA / (R_J_MOL_K * t)).ln();
        for (i, &nu) in rx.net.iter().enumerate() {
            if nu != 0 {
                let tp = mech.species[i].eval(&p);
                ln_qk += nu as f64 * ((y[1 + i] / v).ln() + tp.h_rt - tp.s_r);
            }
        }
        assert!(
            ln_qk.abs() < 0.02,
            "t {:.3e} s: ln Q/K = {ln_qk:.4}",
            sol.t_s[k]
        );
        checked += 1;
    }
    assert!(checked > 10);
}
