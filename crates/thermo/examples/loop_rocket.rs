use absrp_thermo::*;
fn main() {
    let db = ThermoDb::embedded();
    let prop = Propellant::magnesium(&db, FuelPhase::Condensed, 298.15, Oxidizer::Co2, 200.0, 4.0)
        .unwrap();
    let r = prop.reactants(&db).unwrap();
    let rocket = Rocket::new(&db, &r).unwrap();
    let mut acc = 0.0;
    for _ in 0..20000 {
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
        acc += p.isp_s;
    }
    println!("{acc}");
}
