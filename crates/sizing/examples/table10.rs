//! Re-run the thesis Table 10 favourable designs from one staging state (no staging map or
//! bank optimisation yet): `cargo run --release -p absrp-sizing --example table10`.
use absrp_sizing::design::*;
use absrp_sizing::evaluate::*;
use absrp_traj::atmosphere::LayeredExponential;
use absrp_traj::integrator::Settings;
use absrp_traj::planet::Planet;
use absrp_traj::sim::*;
use absrp_traj::vehicle::{Aeroshell, BankProfile};
use std::sync::Arc;

fn main() {
    let atm = LayeredExponential::mars_mean();
    let mach: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5.0);
    let db = absrp_thermo::ThermoDb::embedded();
    let map =
        Arc::new(absrp_propmap::generate_one(&db, 12.0, absrp_propmap::MapModel::Mean).unwrap());
    for kind in [AeroshellKind::Blunt, AeroshellKind::Slender] {
        let shell = if kind == AeroshellKind::Blunt {
            Aeroshell::blunt_10m()
        } else {
            Aeroshell::slender_10m()
        };
        let flight = Flight {
            planet: Planet::mars(),
            atmosphere: &atm,
            aeroshell: shell,
            settings: Settings::default(),
        };
        let ic = Initial {
            altitude_m: 125e3,
            latitude_rad: 0.0,
            longitude_rad: 0.0,
            speed_m_s: 4000.0,
            gamma_rad: (-14.5f64).to_radians(),
            heading_rad: std::f64::consts::FRAC_PI_2,
            mass_kg: 72e3,
        };
        let entry = [Phase {
            name: "entry".into(),
            propulsion: Propulsion::None,
            bank: Some(BankProfile::constant(0.0)),
            stops: vec![Stop::MachBelow(mach)],
        }];
        let tr = flight.fly(&ic, &entry, 3000.0).unwrap();
        let e = tr.last();
        let st = Staging {
            altitude_m: e.altitude_m,
            speed_m_s: e.speed_m_s,
            gamma_rad: e.gamma_deg.to_radians(),
            heading_rad: e.heading_deg.to_radians(),
            latitude_rad: e.latitude_deg.to_radians(),
            longitude_rad: e.longitude_deg.to_radians(),
            heat_load_j_cm2: e.heat_load_j_cm2,
            q_max_pa: tr.peak(|s| s.dynamic_pressure_pa),
        };
        println!("{kind:?}: staging at Mach {mach}: h {:.0} m, V {:.0} m/s, gamma {:.1} deg, Q {:.0} J/cm2, q_max {:.0} Pa", st.altitude_m, st.speed_m_s, e.gamma_deg, st.heat_load_j_cm2, st.q_max_pa);
        let setup = Setup::thesis(&atm);
        for arch in [
            Architecture::AbsrpOnly,
            Architecture::RocketImpulsive,
            Architecture::RocketOnly,
        ] {
            let d = Design::thesis_table10(arch, kind);
            match evaluate(&setup, arch, kind, &d, Some(map.clone()), &st) {
                Ok(ev) => println!(
                    "  {arch:?}: payload {:.1} % ({:.1} t) entry {:.1} t prop {:.2} t engine {:.2} struct {:.2} back {:.2} TPS {:.2} RCS {:.2} | ox {:.0} kg imp {:.0} kg at {:.0} m {:.0} m/s | {} {} it {}/{}",
                    100.0 * ev.mass.payload_fraction, ev.mass.payload_kg * 1e-3, ev.mass.entry_mass_kg * 1e-3, ev.propellant_kg * 1e-3,
                    ev.mass.engine_kg * 1e-3, ev.mass.structure_kg * 1e-3, ev.mass.backshell_kg * 1e-3, ev.mass.tps_kg * 1e-3, ev.mass.rcs_kg * 1e-3,
                    ev.oxidizer_stored_kg, ev.impulsive_m_prop_kg, ev.impulsive_start_altitude_m, ev.impulsive_start_speed_m_s,
                    if ev.feasible { "feasible" } else { "INFEASIBLE:" }, ev.reason, ev.mass_iterations, ev.targeting_iterations),
                Err(e) => println!("  {arch:?}: error {e}"),
            }
        }
    }
}
