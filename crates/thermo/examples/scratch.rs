use absrp_thermo::*;
fn main() {
    let db = ThermoDb::embedded();
    for of in [2.0, 4.0, 8.0] {
        let prop =
            Propellant::magnesium(&db, FuelPhase::Condensed, 298.15, Oxidizer::Co2, 200.0, of)
                .unwrap();
        let r = prop.reactants(&db).unwrap();
        let rocket = Rocket::new(&db, &r).unwrap();
        match rocket.performance(
            &r,
            of,
            1.0e6,
            &[1.0e3],
            CombustionModel::Cp,
            Expansion::Shifting,
        ) {
            Ok(p) => {
                println!("OF {of}: Tc {:.2} Isp {:.2} c* {:.2} mdot/A {:.2} cond {:.4} Tt {:.1} Pt {:.0} Te {:.1} it {} thr {} plateau {:?}",
                    p.chamber.t_k, p.isp_s, p.cstar_m_s, p.throat.mdot_per_area_kg_m2s, p.chamber.condensed_mass_fraction,
                    p.throat.t_k, p.throat.p_pa, p.exits[0].t_k, p.iterations, p.throat_iterations, p.chamber.plateau);
                println!(
                    "   chamber comp {:?}",
                    &p.chamber.composition[..p.chamber.composition.len().min(6)]
                );
                println!(
                    "   exit comp {:?}",
                    &p.exits[0].composition[..p.exits[0].composition.len().min(6)]
                );
                println!("   conv {:?}", p.states[0].convergence);
            }
            Err(e) => println!("OF {of}: error {e}"),
        }
        match rocket.performance(
            &r,
            of,
            1.0e6,
            &[1.0e3],
            CombustionModel::Cv,
            Expansion::Shifting,
        ) {
            Ok(p) => println!(
                "  CV: Pc {:.0} Tc {:.2} Isp {:.2}",
                p.chamber.p_pa, p.chamber.t_k, p.isp_s
            ),
            Err(e) => println!("  CV error {e}"),
        }
    }
}
