//! Conservation (elements to 1e-10 relative, energy at every accepted step) and the
//! long-time state against the thermo equilibrium solver at the same H and P (or U and V).

use absrp_kinetics::combustion::{equilibrium_reference, feed_state};
use absrp_kinetics::reactor::gas_volume_m3_kg;
use absrp_kinetics::{integrate, Feed, Magnesium, Mechanism, Reactor, ReactorKind, SolverOptions};
use absrp_thermo::ThermoDb;
use proptest::prelude::*;

fn reactor_case<'m>(
    mech: &'m Mechanism,
    db: &ThermoDb,
    feed: &Feed,
    constant_volume: bool,
) -> (Reactor<'m>, Vec<f64>) {
    let st = feed_state(mech, db, feed).unwrap();
    let kind = if constant_volume {
        ReactorKind::ConstantVolume {
            v_m3_kg: gas_volume_m3_kg(mech, st.t_k, st.p_pa, &st.n_mol_kg),
        }
    } else {
        ReactorKind::ConstantPressure { p_pa: st.p_pa }
    };
    let r = Reactor::new(mech, kind, st.t_k, &st.n_mol_kg).unwrap();
    let y0 = Reactor::state(st.t_k, &st.n_mol_kg);
    (r, y0)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    #[test]
    fn elements_and_energy_are_conserved_at_every_step(
        t in 900.0f64..3000.0, lp in 2.6f64..5.6, of in 2.0f64..12.0, cv in any::<bool>(),
        solid in any::<bool>(),
    ) {
        let db = ThermoDb::embedded();
        let mech = Mechanism::mg_co2().unwrap();
        let feed = Feed {
            of_ratio: of,
            p_pa: 10f64.powf(lp),
            t_oxidizer_k: t,
            t_fuel_k: t,
            magnesium: if solid { Magnesium::Solid } else { Magnesium::Gas },
        };
        let st = feed_state(&mech, &db, &feed);
        prop_assume!(st.is_ok());
        let (r, y0) = reactor_case(&mech, &db, &feed, cv);
        let sol = integrate(&r, &y0, 0.01, &SolverOptions::default()).unwrap();
        prop_assert!(sol.stats.max_element_error <= 1e-10, "element error {:e}", sol.stats.max_element_error);
        prop_assert!(sol.stats.max_energy_error <= 1e-9, "energy error {:e}", sol.stats.max_energy_error);
        // mass per kg is 1 at every accepted step
        for k in 0..sol.len() {
            let m = mech.mass_kg(&sol.state(k)[1..]);
            prop_assert!((m - 1.0).abs() <= 1e-10, "mass {m}");
        }
    }
}

/// Long-time state vs equilibrium: T within 0.5 %, species above 1 % mole fraction within 1 %.
#[test]
fn long_time_state_is_the_equilibrium_solvers() {
    let db = ThermoDb::embedded();
    let mech = Mechanism::mg_co2().unwrap();
    let cases = [
        (3000.0, 101_325.0, Magnesium::Solid, false),
        (2029.0, 405_300.0, Magnesium::Solid, false),
        (2500.0, 4053.0, Magnesium::Solid, false),
        (1500.0, 100_000.0, Magnesium::Gas, false),
        (2029.0, 101_325.0, Magnesium::Solid, true),
        (1200.0, 20_000.0, Magnesium::Gas, true),
    ];
    println!("T0 K    P Pa      CV | T kin    T eq     | worst species deviation");
    for (t, p, mg, cv) in cases {
        let feed = Feed {
            of_ratio: 4.0,
            p_pa: p,
            t_oxidizer_k: t,
            t_fuel_k: t,
            magnesium: mg,
        };
        let (r, y0) = reactor_case(&mech, &db, &feed, cv);
        let sol = integrate(
            &r,
            &y0,
            100.0,
            &SolverOptions {
                rtol: 1e-7,
                atol_fraction: 1e-14,
                ..Default::default()
            },
        )
        .unwrap();
        let y = sol.last();
        let eq = equilibrium_reference(&r, &y0[1..]).unwrap();
        let gas_total: f64 = y[1..]
            .iter()
            .zip(&mech.species)
            .filter(|(_, s)| s.gas)
            .map(|(x, _)| x)
            .sum();
        let eq_gas: f64 = eq
            .n_mol_kg
            .iter()
            .zip(&mech.species)
            .filter(|(_, s)| s.gas)
            .map(|(x, _)| x)
            .sum();
        let mut worst = (String::new(), 0.0f64);
        for (i, s) in mech.species.iter().enumerate() {
            let (xk, xe) = if s.gas {
                (y[1 + i] / gas_total, eq.n_mol_kg[i] / eq_gas)
            } else {
                (y[1 + i], eq.n_mol_kg[i])
            };
            let major = if s.gas { xe > 0.01 } else { xe > 1e-3 };
            if major {
                let d = (xk / xe - 1.0).abs();
                if d > worst.1 {
                    worst = (s.name.clone(), d);
                }
            }
        }
        println!(
            "{t:6.0} {p:9.0} {cv:5} | {:8.2} {:8.2} | {} {:.2e}",
            y[0], eq.t_k, worst.0, worst.1
        );
        assert!(
            (y[0] / eq.t_k - 1.0).abs() < 0.005,
            "T {} vs {}",
            y[0],
            eq.t_k
        );
        assert!(worst.1 < 0.01, "{} off by {:.3e}", worst.0, worst.1);
    }
}
