//! NASA-9 parsing and species evaluation.

use absrp_thermo::*;

#[test]
fn embedded_database_inventory() {
    let db = ThermoDb::embedded();
    let sp = db.species();
    let gas = sp.iter().filter(|s| s.is_gas() && !s.reactant_only).count();
    let cond = sp
        .iter()
        .filter(|s| !s.is_gas() && !s.reactant_only)
        .count();
    let reac = sp.iter().filter(|s| s.reactant_only).count();
    // shared/data/README.md: 37 gas products, 8 condensed products, 6 reactant-only records
    assert_eq!((gas, cond, reac), (37, 8, 6));
    assert_eq!(db.get("Mg(L)").unwrap().phase, Phase::Condensed(2));
}

/// Heats of formation at 298.15 K equal the records' assigned values (NASA/TP-2002-211556).
#[test]
fn formation_enthalpies_at_reference() {
    let db = ThermoDb::embedded();
    for (name, hf) in [
        ("CO2", -393_510.0),
        ("CO", -110_535.196),
        ("O2", 0.0),
        ("Mg(cr)", 0.0),
    ] {
        let s = db.get(name).unwrap();
        let h = s.h_j_mol(298.15).unwrap();
        assert!((h - hf).abs() < 5.0, "{name}: {h} vs {hf}");
        assert!(
            (s.h_assigned_j_mol - hf).abs() < 1.0,
            "{name} record value {}",
            s.h_assigned_j_mol
        );
    }
    // MgO(cr) data start at 300 K: h(300) = hf + ~1.85 K x 37 J/(mol K)
    let h = db.get("MgO(cr)").unwrap().h_j_mol(300.0).unwrap();
    assert!(
        (h - (-601_600.0 + 1.85 * 37.2)).abs() < 10.0,
        "MgO(cr) h(300) {h}"
    );
}

/// At every internal interval boundary the two fits agree in h and s to 1e-4 (the database is
/// fitted with continuity constraints) and in cp to 1 % (Mg(cr) at 298.15 K differs by 0.2 %).
#[test]
fn fits_are_continuous_at_interval_boundaries() {
    let db = ThermoDb::embedded();
    for s in db.species() {
        for w in s.intervals.windows(2) {
            let t = w[0].t_max_k;
            assert!(
                (t - w[1].t_min_k).abs() < 1e-9,
                "{}: gap in intervals at {t}",
                s.name
            );
            let p = species::TPowers::new(t);
            let (a, b) = (w[0].eval(&p), w[1].eval(&p));
            let rel = |x: f64, y: f64| (x - y).abs() / x.abs().max(y.abs()).max(1.0);
            assert!(
                rel(a.cp_r, b.cp_r) < 1e-2,
                "{} cp at {t}: {} vs {}",
                s.name,
                a.cp_r,
                b.cp_r
            );
            assert!(rel(a.h_rt, b.h_rt) < 1e-4, "{} h at {t}", s.name);
            assert!(rel(a.s_r, b.s_r) < 1e-4, "{} s at {t}", s.name);
        }
    }
}

/// cp = dh/dT and cp/T = ds/dT for the species polynomials (central differences).
#[test]
fn species_cp_consistent_with_h_and_s() {
    let db = ThermoDb::embedded();
    for s in db.species().iter().filter(|s| !s.intervals.is_empty()) {
        let (lo, hi) = s.t_range_k();
        for k in 1..10 {
            let t = lo + (hi - lo) * k as f64 / 10.0;
            let dt = 1e-3;
            let (Ok(hm), Ok(hp), Ok(sm), Ok(sp), Ok(cp)) = (
                s.h_j_mol(t - dt),
                s.h_j_mol(t + dt),
                s.s_j_mol_k(t - dt),
                s.s_j_mol_k(t + dt),
                s.cp_j_mol_k(t),
            ) else {
                continue;
            };
            let fd_h = (hp - hm) / (2.0 * dt);
            let fd_s = (sp - sm) / (2.0 * dt) * t;
            assert!(
                (fd_h - cp).abs() < 1e-5 * cp.abs().max(1.0),
                "{} at {t}: dh/dT {fd_h} cp {cp}",
                s.name
            );
            assert!(
                (fd_s - cp).abs() < 1e-5 * cp.abs().max(1.0),
                "{} at {t}: T ds/dT {fd_s} cp {cp}",
                s.name
            );
        }
    }
}

/// Mg(cr) above its 923 K range is refused, and the error names the phase that holds T.
#[test]
fn condensed_phase_out_of_range_is_refused_with_hint() {
    let db = ThermoDb::embedded();
    let sp = db.get("Mg(cr)").unwrap();
    let e = mixture::reactant_enthalpy(&db, sp, 1000.0).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(e, ThermoError::TemperatureOutOfRange { .. }),
        "{e:?}"
    );
    assert!(msg.contains("Mg(L)") && msg.contains("923"), "{msg}");
    // the Propellant helper picks the proper phase by itself
    let p = Propellant::magnesium(
        &db,
        FuelPhase::Condensed,
        1000.0,
        Oxidizer::Co2,
        1000.0,
        4.0,
    )
    .unwrap();
    assert_eq!(p.fuel[0].species, "Mg(L)");
    let p =
        Propellant::magnesium(&db, FuelPhase::Condensed, 923.0, Oxidizer::Co2, 300.0, 4.0).unwrap();
    assert_eq!(p.fuel[0].species, "Mg(cr)");
}

#[test]
fn unknown_species_error_suggests_names() {
    let db = ThermoDb::embedded();
    let e = db.get("MgO(s)").unwrap_err().to_string();
    assert!(e.contains("MgO(s)") && e.contains("MgO(cr)"), "{e}");
}

/// Features of the full NASA database file: comment lines, ions with negative electron counts,
/// records after END PRODUCTS, Fortran D exponents.
#[test]
fn parses_full_database_features() {
    let co2 = DEFAULT_THERMO_DATA
        .lines()
        .skip_while(|l| !l.starts_with("CO2 "))
        .take(11)
        .collect::<Vec<_>>()
        .join("\n");
    let mut ion = co2.replacen("CO2   ", "CO2+  ", 1);
    // formula field: C 1, O 2, E -1 (an ion record of the full database)
    ion = ion
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 1 {
                format!("{}E  -1.00{}", &l[..26], &l[34..])
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let text = format!(
        "! NASA Glenn thermo data, full file\n! comment line\nthermo\n    200.00   1000.00   6000.00  20000.   9/8/2021\n{co2}\n{ion}\nEND PRODUCTS\n{}\nEND REACTANTS\n",
        DEFAULT_THERMO_DATA.lines().skip_while(|l| !l.starts_with("N2(L)")).take(3).collect::<Vec<_>>().join("\n")
    );
    let db = ThermoDb::from_nasa9_str(&text).unwrap();
    assert_eq!(db.species().len(), 3);
    let ion = db.get("CO2+").unwrap();
    assert!(
        ion.elements.iter().any(|(e, n)| e == "E" && *n == -1.0),
        "{:?}",
        ion.elements
    );
    let n2l = db.get("N2(L)").unwrap();
    assert!(n2l.reactant_only && n2l.intervals.is_empty());
    assert!((n2l.h_j_mol(77.352).unwrap() - n2l.h_assigned_j_mol).abs() < 1e-9);
    assert!(
        n2l.h_j_mol(90.0).is_err(),
        "reactant-only records hold one temperature"
    );
}

#[test]
fn malformed_record_reports_line() {
    let mut lines: Vec<String> = DEFAULT_THERMO_DATA
        .lines()
        .take(30)
        .map(String::from)
        .collect();
    lines[5] = lines[5].replacen("0.000000000D+00", "0.0000x0000D+00", 1);
    let e = ThermoDb::from_nasa9_str(&lines.join("\n")).unwrap_err();
    match e {
        ThermoError::Parse { line, .. } => assert_eq!(line, 6),
        other => panic!("expected a parse error, got {other:?}"),
    }
    assert!(ThermoDb::from_path("/nonexistent/thermo.inp").is_err());
}
