//! Mechanism files: the bundled one compiles with every reaction balanced and sourced;
//! malformed files fail with one-line errors that name the field.

use absrp_kinetics::mechanism::RateLaw;
use absrp_kinetics::{KineticsError, Mechanism, MG_CO2_MECHANISM};
use absrp_thermo::ThermoDb;

#[test]
fn bundled_mechanism_compiles_with_sources() {
    let m = Mechanism::mg_co2().unwrap();
    assert_eq!(m.n_species(), 8);
    assert_eq!(m.reactions.len(), 9);
    assert!(
        m.reactions.iter().all(|r| !r.note.is_empty()),
        "every reaction cites a source"
    );
    // unit conversion: O + O + M, A = 1.2e17 cm^6/(mol^2 s) -> 1.2e5 m^6/(mol^2 s)
    let r = m
        .reactions
        .iter()
        .find(|r| r.equation == "2 O + M <=> O2 + M")
        .unwrap();
    match r.law {
        RateLaw::ThreeBody(a) => {
            assert!((a.a / 1.2e5 - 1.0).abs() < 1e-12);
            assert_eq!(a.b, -1.0);
        }
        _ => panic!("three-body expected"),
    }
    // GRI O2 + CO: Ea 47800 cal/mol -> Ta = 47800 * 4.184 / R
    let r = m
        .reactions
        .iter()
        .find(|r| r.equation == "O2 + CO <=> O + CO2")
        .unwrap();
    match r.law {
        RateLaw::Elementary(a) => {
            assert!((a.ta_k - 47800.0 * 4.184 / 8.314_462_618).abs() < 1e-9);
            assert!((a.a / 2.5e6 - 1.0).abs() < 1e-12);
        }
        _ => panic!("elementary expected"),
    }
    // falloff: k_inf bimolecular (m^3), k_0 termolecular (m^6)
    match m.reactions[0].law {
        RateLaw::Falloff { low, high } => {
            assert!((low.a / 6.02e2 - 1.0).abs() < 1e-12);
            assert!((high.a / 1.8e4 - 1.0).abs() < 1e-12);
        }
        _ => panic!("falloff expected"),
    }
    // condensed species have no third-body efficiency
    let il = m.species_index("MgO(L)").unwrap();
    assert!(m.reactions.iter().all(|r| r.efficiencies[il] == 0.0));
    let gas = m.gas_phase().unwrap();
    assert_eq!(gas.n_species(), 7);
    assert_eq!(gas.reactions.len(), 8);
}

fn err(text: &str) -> String {
    match Mechanism::from_toml(text, &ThermoDb::embedded()) {
        Err(e @ KineticsError::Mechanism { .. }) => {
            let s = e.to_string();
            assert!(!s.contains('\n'), "one-line error: {s}");
            s
        }
        other => panic!("expected a mechanism error, got {other:?}"),
    }
}

#[test]
fn malformed_mechanisms_fail_with_named_fields() {
    let unbalanced = MG_CO2_MECHANISM.replace("O2 + CO <=> O + CO2", "O2 + CO <=> CO2");
    assert!(err(&unbalanced).contains("does not balance"));
    let unknown = MG_CO2_MECHANISM.replace("MgO + O <=> Mg + O2", "MgO + H <=> Mg + O2");
    assert!(err(&unknown).contains("unknown species `H`"));
    let units = MG_CO2_MECHANISM.replace(
        "activation-energy = \"cal/mol\"",
        "activation-energy = \"eV\"",
    );
    assert!(err(&units).contains("units.activation-energy"));
    let missing = MG_CO2_MECHANISM.replace(
        "high-P-rate-constant = { A = 1.8e10, b = 0.0, Ea = 2385.0 }\n",
        "",
    );
    assert!(err(&missing).contains("high-P-rate-constant"));
    let not_in_db = MG_CO2_MECHANISM.replace("\"C\", \"Mg\"", "\"C\", \"Xe\", \"Mg\"");
    assert!(err(&not_in_db).contains("species"));
    let negative = MG_CO2_MECHANISM.replace("A = 2.5e12", "A = -2.5e12");
    assert!(err(&negative).contains("A must be finite"));
    assert!(err("species = [").contains("line"));
}
