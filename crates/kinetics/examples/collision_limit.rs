//! Hard-sphere collision-limit rate constants of the derived magnesium steps in
//! `data/mechanisms/mg_co2.toml`: k = N_A π d² sqrt(8 R T / (π μ)) = A T^0.5, A printed in
//! cm³/(mol s), d = 3.5 Å (assumed; see the mechanism file).
use absrp_thermo::{ThermoDb, R_J_MOL_K};

const AVOGADRO: f64 = 6.022_140_76e23;
const DIAMETER_M: f64 = 3.5e-10;

fn main() {
    let db = ThermoDb::embedded();
    for (a, b, step) in [
        ("MgO", "CO", "MgO + CO -> Mg + CO2"),
        ("MgO", "O", "MgO + O -> Mg + O2"),
        ("MgO", "CO2", "MgO + M -> MgO(L) + M (M = CO2)"),
    ] {
        let ma = db.get(a).expect("species").molar_mass_kg_mol;
        let mb = db.get(b).expect("species").molar_mass_kg_mol;
        let mu = ma * mb / (ma + mb);
        let a_si = AVOGADRO
            * std::f64::consts::PI
            * DIAMETER_M
            * DIAMETER_M
            * (8.0 * R_J_MOL_K / (std::f64::consts::PI * mu)).sqrt();
        println!(
            "{step:34} mu {:.2} g/mol  A = {:.4e} cm3/(mol s) K^-0.5",
            mu * 1e3,
            a_si * 1e6
        );
    }
}
