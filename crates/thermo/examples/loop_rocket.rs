//! Profiling driver: repeated cold HP solves or rocket points (`cargo run --release --example
//! loop_rocket -- hp|rocket N`).
use absrp_thermo::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let what = args.get(1).map(String::as_str).unwrap_or("rocket");
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(20000);
    let db = ThermoDb::embedded();
    let prop = Propellant::magnesium(&db, FuelPhase::Condensed, 298.15, Oxidizer::Co2, 200.0, 4.0)
        .unwrap();
    let r = prop.reactants(&db).unwrap();
    let rocket = Rocket::new(&db, &r).unwrap();
    let mut acc = 0.0;
    let mut its = 0;
    for _ in 0..n {
        if what == "hp" {
            let st = rocket
                .system
                .equilibrate(
                    &r.b0_mol_kg,
                    Constraint::Hp {
                        h_j_kg: r.h_j_kg,
                        p_pa: 1e6,
                    },
                )
                .unwrap();
            acc += st.t_k;
            its += st.convergence.iterations;
        } else {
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
            its += p.iterations;
        }
    }
    println!("{acc} iterations/solve {}", its as f64 / n as f64);
}
