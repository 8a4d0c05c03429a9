//! The thesis's literature check (§1.4.1.3, Fig 20): Mg + CO2 at room temperature, Pc 10 bar,
//! Pe 10 mbar. "At OF ratios by mass of 4-6, it achieved an I_SP of 190-170 s, combustion
//! temperatures of 2388-1845 K, and equilibrium condensed phase mass fractions of 0.33-0.24."

use absrp_thermo::*;

/// The thesis quotes 2-3 significant figures.
const TC_RTOL: f64 = 5e-3;
const ISP_ATOL_S: f64 = 1.5;
const COND_ATOL: f64 = 0.01;

#[test]
fn val_thesis_literature_isp_of4_to_6() {
    let db = ThermoDb::embedded();
    for (of, tc, isp, cond) in [(4.0, 2388.0, 190.0, 0.33), (6.0, 1845.0, 170.0, 0.24)] {
        let prop =
            Propellant::magnesium(&db, FuelPhase::Condensed, 298.15, Oxidizer::Co2, 298.15, of)
                .unwrap();
        let r = prop.reactants(&db).unwrap();
        let rocket = Rocket::new(&db, &r).unwrap();
        let p = rocket
            .performance(
                &r,
                of,
                1e6,
                &[1e3],
                CombustionModel::Cp,
                Expansion::Shifting,
            )
            .unwrap();
        assert!(
            (p.chamber.t_k - tc).abs() < TC_RTOL * tc,
            "OF {of}: Tc {}",
            p.chamber.t_k
        );
        assert!(
            (p.isp_s - isp).abs() < ISP_ATOL_S,
            "OF {of}: Isp {}",
            p.isp_s
        );
        assert!(
            (p.chamber.condensed_mass_fraction - cond).abs() < COND_ATOL,
            "OF {of}: cond {}",
            p.chamber.condensed_mass_fraction
        );
    }
}

/// Constant-volume combustion from the reactant density raises pressure and I_SP over the
/// constant-pressure model (thesis §2.6.3, Fig 29).
#[test]
fn cv_chamber_beats_cp_at_low_pressure_ratio() {
    let db = ThermoDb::embedded();
    let prop =
        Propellant::magnesium(&db, FuelPhase::Condensed, 751.0, Oxidizer::Co2, 751.0, 4.0).unwrap();
    let r = prop.reactants(&db).unwrap();
    let rocket = Rocket::new(&db, &r).unwrap();
    let pe = 3960.0;
    let cp = rocket
        .performance(
            &r,
            4.0,
            3.0 * pe,
            &[pe],
            CombustionModel::Cp,
            Expansion::Shifting,
        )
        .unwrap();
    let cv = rocket
        .performance(
            &r,
            4.0,
            3.0 * pe,
            &[pe],
            CombustionModel::Cv,
            Expansion::Shifting,
        )
        .unwrap();
    assert!(
        cv.chamber.p_pa > 3.0 * cp.chamber.p_pa,
        "CV pressure rise {}",
        cv.chamber.p_pa
    );
    assert!(
        cv.isp_s > cp.isp_s * 1.3,
        "CV Isp {} vs CP {}",
        cv.isp_s,
        cp.isp_s
    );
}

/// Frozen expansion gives less I_SP than shifting equilibrium (no recombination heat).
#[test]
fn frozen_below_shifting() {
    let db = ThermoDb::embedded();
    let prop = Propellant::magnesium(&db, FuelPhase::Condensed, 298.15, Oxidizer::Co2, 200.0, 4.0)
        .unwrap();
    let r = prop.reactants(&db).unwrap();
    let rocket = Rocket::new(&db, &r).unwrap();
    let sh = rocket
        .performance(
            &r,
            4.0,
            1e6,
            &[1e4],
            CombustionModel::Cp,
            Expansion::Shifting,
        )
        .unwrap();
    let fr = rocket
        .performance(&r, 4.0, 1e6, &[1e4], CombustionModel::Cp, Expansion::Frozen)
        .unwrap();
    assert!(
        fr.isp_s < sh.isp_s && fr.isp_s > 0.8 * sh.isp_s,
        "frozen {} shifting {}",
        fr.isp_s,
        sh.isp_s
    );
    // frozen: composition unchanged
    assert_eq!(fr.states[0].n_cond, fr.states[2].n_cond);
}
