//! The thesis's answer (Tables 10–12) with this toolkit: each favourable Table 10 design gets
//! its staging map (600 states), a GA over the bank profile, and a verifying flight of the
//! chosen staging point; printed beside Tables 10–12:
//! `cargo run --release -p absrp-sizing --example thesis_answer`.
use absrp_sizing::sweep::{run_sweep, SweepConfig};
use absrp_traj::atmosphere::LayeredExponential;
use std::time::Instant;

fn main() {
    let atm = LayeredExponential::mars_mean();
    let db = absrp_thermo::ThermoDb::embedded();
    let cfg = SweepConfig::from_toml("name = \"table10\"").unwrap();
    let t0 = Instant::now();
    let r = run_sweep(&cfg, &atm, &db, &|_, _| {}).unwrap();
    // thesis Tables 10-12: payload %, propellant, engine, structure, backshell, TPS (t)
    let thesis = |a: usize, k: usize| -> [f64; 6] {
        [
            [
                [47.9, 1.6, 6.7, 9.7, 10.0, 3.4],
                [16.3, 1.4, 3.8, 19.6, 23.7, 2.7],
            ],
            [
                [40.9, 6.1, 7.4, 10.5, 10.7, 3.6],
                [10.2, 4.8, 5.0, 20.1, 24.8, 2.9],
            ],
            [
                [40.6, 12.6, 2.5, 11.6, 11.6, 3.9],
                [10.8, 8.0, 2.6, 20.2, 25.9, 3.0],
            ],
        ][a][k]
    };
    for d in &r.results {
        let t = thesis(d.architecture as usize, d.aeroshell as usize);
        println!(
            "{:?} {:?}: payload {:.1} % (thesis {}) staging Mach {:.2}, impulsive Mach {:.2}; map {} of {} feasible, {} verification(s){}",
            d.aeroshell,
            d.architecture,
            100.0 * d.payload_fraction,
            t[0],
            d.staging_mach,
            d.impulsive_mach,
            d.staging_feasible_states,
            d.staging_states,
            d.verification_attempts,
            if d.feasible { String::new() } else { format!(" -- {}", d.reason) }
        );
        if let (true, Some(m)) = (d.feasible, d.mass) {
            println!(
                "    t: prop {:.2} ({}) engine {:.2} ({}) struct {:.2} ({}) back {:.2} ({}) TPS {:.2} ({}) | entry {:.1} payload {:.1}",
                m.propellant_kg * 1e-3, t[1], m.engine_kg * 1e-3, t[2], m.structure_kg * 1e-3, t[3],
                m.backshell_kg * 1e-3, t[4], m.tps_kg * 1e-3, t[5], m.entry_mass_kg * 1e-3, m.payload_kg * 1e-3
            );
        }
    }
    println!("total {:.1} s", t0.elapsed().as_secs_f64());
}
