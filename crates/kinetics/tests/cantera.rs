//! Cross-check of the reactor and integrator against Cantera 3.2 on the same mechanism
//! (gas-phase part, converted to YAML by `python/kinetics_cantera.py`, which also wrote the
//! golden CSV), at constant pressure and (cases `*_cv`) constant volume. Profiles are compared at Cantera's output times by interpolating ours.

use absrp_kinetics::reactor::gas_volume_m3_kg;
use absrp_kinetics::{integrate, Mechanism, Reactor, ReactorKind, SolverOptions};
use std::collections::BTreeMap;

const GOLDEN: &str = include_str!("../../../data/mechanisms/golden/cantera_mg_co2_gas.csv");

struct Case {
    p_pa: f64,
    rows: Vec<(f64, f64, Vec<f64>)>,
}

/// Pressures of the cases in the script (the CSV records T and X only).
fn pressure(name: &str) -> f64 {
    match name {
        "mg_co2_2500K_1atm" => 101_325.0,
        "co2_o2_3200K_10kPa" => 1.0e4,
        "mg_co2_o2_1800K_1MPa" => 1.0e6,
        "co_o2_o_3500K_1atm" => 101_325.0,
        "mg_co2_2200K_1atm_cv" => 101_325.0,
        "co2_3600K_10kPa_cv" => 1.0e4,
        other => panic!("unknown case {other} in the golden file"),
    }
}

#[test]
fn profiles_match_cantera() {
    let mech = Mechanism::mg_co2().unwrap().gas_phase().unwrap();
    let mut lines = GOLDEN
        .lines()
        .filter(|l| !l.starts_with('"') && !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let names: Vec<&str> = header[3..]
        .iter()
        .map(|h| h.trim_start_matches("X_"))
        .collect();
    let idx: Vec<usize> = names
        .iter()
        .map(|n| mech.species_index(n).unwrap())
        .collect();
    assert_eq!(
        names.len(),
        mech.n_species(),
        "golden file species = gas-phase species"
    );
    let mut cases: BTreeMap<String, Case> = BTreeMap::new();
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        let c = cases.entry(f[0].to_string()).or_insert_with(|| Case {
            p_pa: pressure(f[0]),
            rows: Vec::new(),
        });
        let v: Vec<f64> = f[1..].iter().map(|x| x.parse().unwrap()).collect();
        c.rows.push((v[0], v[1], v[2..].to_vec()));
    }
    assert_eq!(cases.len(), 6);
    println!(
        "case                   | max |dT|/T   | max |dX| (X > 1e-3, relative) | max |dX| absolute"
    );
    for (name, case) in &cases {
        let (_, t0, x0) = &case.rows[0];
        // mol/kg from mole fractions
        let mut x = vec![0.0; mech.n_species()];
        for (k, &i) in idx.iter().enumerate() {
            x[i] = x0[k];
        }
        let m_mix: f64 = x
            .iter()
            .zip(&mech.species)
            .map(|(a, s)| a * s.molar_mass_kg_mol)
            .sum();
        let n: Vec<f64> = x.iter().map(|a| a / m_mix).collect();
        let kind = if name.ends_with("_cv") {
            ReactorKind::ConstantVolume {
                v_m3_kg: gas_volume_m3_kg(&mech, *t0, case.p_pa, &n),
            }
        } else {
            ReactorKind::ConstantPressure { p_pa: case.p_pa }
        };
        let r = Reactor::new(&mech, kind, *t0, &n).unwrap();
        let y0 = Reactor::state(*t0, &n);
        let t_end = case.rows.last().unwrap().0;
        let sol = integrate(
            &r,
            &y0,
            t_end,
            &SolverOptions {
                rtol: 1e-8,
                atol_fraction: 1e-16,
                h0_s: 1e-13,
                ..Default::default()
            },
        )
        .unwrap();
        let (mut dt, mut dx_rel, mut dx_abs) = (0.0f64, 0.0f64, 0.0f64);
        for (t, t_ref, x_ref) in &case.rows {
            let y = sol.interpolate(*t);
            let ng: f64 = y[1..].iter().sum();
            dt = dt.max((y[0] - t_ref).abs() / t_ref);
            for (k, &i) in idx.iter().enumerate() {
                let xi = y[1 + i] / ng;
                let d = (xi - x_ref[k]).abs();
                dx_abs = dx_abs.max(d);
                if x_ref[k] > 1e-3 {
                    dx_rel = dx_rel.max(d / x_ref[k]);
                }
            }
        }
        println!("{name:22} | {dt:.3e}    | {dx_rel:.3e}                     | {dx_abs:.3e}");
        assert!(dt < 1e-5, "{name}: temperature off by {dt:.3e} relative");
        assert!(
            dx_rel < 1e-3,
            "{name}: major species off by {dx_rel:.3e} relative"
        );
        assert!(
            dx_abs < 1e-5,
            "{name}: species off by {dx_abs:.3e} absolute"
        );
    }
}
