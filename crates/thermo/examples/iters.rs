use absrp_thermo::*;
fn main() {
    let db = ThermoDb::embedded();
    let prop = Propellant::magnesium(&db, FuelPhase::Condensed, 298.15, Oxidizer::Co2, 200.0, 4.0)
        .unwrap();
    let r = prop.reactants(&db).unwrap();
    let rocket = Rocket::new(&db, &r).unwrap();
    let sys = &rocket.system;
    println!(
        "gas {} cond {}",
        sys.gas_species().len(),
        sys.condensed_species().len()
    );
    let tp = sys
        .equilibrate(
            &r.b0_mol_kg,
            Constraint::Tp {
                t_k: 3000.0,
                p_pa: 1e6,
            },
        )
        .unwrap();
    println!(
        "TP 3000: it {} changes {}",
        tp.convergence.iterations, tp.convergence.phase_changes
    );
    let hp = sys
        .equilibrate(
            &r.b0_mol_kg,
            Constraint::Hp {
                h_j_kg: r.h_j_kg,
                p_pa: 1e6,
            },
        )
        .unwrap();
    println!(
        "HP: it {} changes {}",
        hp.convergence.iterations, hp.convergence.phase_changes
    );
    let hp2 = sys
        .equilibrate_from(
            &r.b0_mol_kg,
            Constraint::Hp {
                h_j_kg: r.h_j_kg,
                p_pa: 1e6,
            },
            Some(&tp),
        )
        .unwrap();
    println!("HP from TP: it {} ", hp2.convergence.iterations);
    let sp = sys
        .equilibrate_from(
            &r.b0_mol_kg,
            Constraint::Sp {
                s_j_kg_k: hp.props.s_j_kg_k,
                p_pa: 5.8e5,
            },
            Some(&hp),
        )
        .unwrap();
    println!(
        "SP throat-ish from chamber: it {} ",
        sp.convergence.iterations
    );
    let sp = sys
        .equilibrate_from(
            &r.b0_mol_kg,
            Constraint::Sp {
                s_j_kg_k: hp.props.s_j_kg_k,
                p_pa: 1e3,
            },
            Some(&sp),
        )
        .unwrap();
    println!(
        "SP exit from throat: it {} changes {}",
        sp.convergence.iterations, sp.convergence.phase_changes
    );
    let p = rocket
        .performance(
            &r,
            4.0,
            1.0e6,
            &[1.0e3],
            CombustionModel::Cp,
            Expansion::Shifting,
        )
        .unwrap();
    for s in &p.states {
        println!("  state it {}", s.convergence.iterations);
    }
}
