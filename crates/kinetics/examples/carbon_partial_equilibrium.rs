//! How close the kinetic gas-phase carbon is to partial equilibrium of the Park carbon steps
//! (the thesis's Eq 17b assumption) along a burn: log10(Q/K_c) of each reaction.
use absrp_kinetics::combustion::simulate_feed;
use absrp_kinetics::{Feed, Magnesium, Mechanism, StudyOptions};
use absrp_thermo::species::TPowers;
use absrp_thermo::{ThermoDb, P_STANDARD_PA, R_J_MOL_K};

fn main() {
    let db = ThermoDb::embedded();
    let mech = Mechanism::mg_co2().unwrap();
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (t0, p) = (
        args.first().copied().unwrap_or(2500.0),
        args.get(1).copied().unwrap_or(101_325.0),
    );
    let feed = Feed {
        of_ratio: 4.0,
        p_pa: p,
        t_oxidizer_k: t0,
        t_fuel_k: t0,
        magnesium: Magnesium::Solid,
    };
    let (_, sol, r) = simulate_feed(&mech, &db, &feed, &StudyOptions::default()).unwrap();
    let carbon: Vec<usize> = (0..mech.reactions.len())
        .filter(|&k| mech.reactions[k].net[mech.species_index("C").unwrap()] != 0)
        .collect();
    for k in (0..sol.len()).step_by((sol.len() / 25).max(1)) {
        let y = sol.state(k);
        let t = y[0];
        let v = r.volume_m3_kg(t, &y[1..]);
        let pw = TPowers::new(t);
        print!("t {:.3e} T {:7.1}", sol.t_s[k], t);
        for &j in &carbon {
            let rx = &mech.reactions[j];
            let mut ln_q = 0.0;
            let mut ln_k = rx.delta_gas as f64 * (P_STANDARD_PA / (R_J_MOL_K * t)).ln();
            for (i, &nu) in rx.net.iter().enumerate() {
                if nu != 0 {
                    ln_q += nu as f64 * (y[1 + i] / v).ln();
                    let tp = mech.species[i].eval(&pw);
                    ln_k -= nu as f64 * (tp.h_rt - tp.s_r);
                }
            }
            print!(
                " | {}: log10 Q/K {:+.3}",
                rx.equation,
                (ln_q - ln_k) / std::f64::consts::LN_10
            );
        }
        println!();
    }
}
