//! The thesis's answer (Tables 10–12) with this toolkit: each favourable Table 10 design gets
//! its staging map (600 states) and a GA over the bank profile, then its sized payload:
//! `cargo run --release -p absrp-sizing --example thesis_answer`.
use absrp_sizing::design::*;
use absrp_sizing::evaluate::Setup;
use absrp_sizing::hypersonic::{optimise, EntryState, GaSettings};
use absrp_sizing::staging::{StagingGrid, StagingMap};
use absrp_traj::atmosphere::LayeredExponential;
use std::sync::Arc;
use std::time::Instant;

fn main() {
    let atm = LayeredExponential::mars_mean();
    let setup = Setup::thesis(&atm);
    let db = absrp_thermo::ThermoDb::embedded();
    let map =
        Arc::new(absrp_propmap::generate_one(&db, 12.0, absrp_propmap::MapModel::Mean).unwrap());
    let thesis = [(47.9, 40.9, 40.6), (16.3, 10.2, 10.8)];
    for (si, kind) in [AeroshellKind::Blunt, AeroshellKind::Slender]
        .into_iter()
        .enumerate()
    {
        for (ai, arch) in [
            Architecture::AbsrpOnly,
            Architecture::RocketImpulsive,
            Architecture::RocketOnly,
        ]
        .into_iter()
        .enumerate()
        {
            let t0 = Instant::now();
            let d = Design::thesis_table10(arch, kind);
            let m = (arch != Architecture::RocketOnly).then(|| map.clone());
            let sm = StagingMap::build(
                &setup,
                arch,
                kind,
                &d,
                m,
                StagingGrid::default_grid(),
                std::f64::consts::FRAC_PI_2,
            )
            .unwrap();
            let t_map = t0.elapsed().as_secs_f64();
            // the ABSRP engine is sized from the peak thrust flown at each staging state (read
            // from the map); the rocket engines from the design's thrusts
            let rockets = match arch {
                Architecture::AbsrpOnly => vec![],
                Architecture::RocketImpulsive => vec![d.impulsive_thrust_n],
                Architecture::RocketOnly => vec![d.descent_thrust_n, d.impulsive_thrust_n],
            };
            let r = optimise(
                &setup,
                kind,
                &sm,
                &EntryState::thesis(),
                &rockets,
                &GaSettings::default(),
            )
            .unwrap();
            let b = &r.best;
            let th = [thesis[si].0, thesis[si].1, thesis[si].2][ai];
            println!(
                "{kind:?} {arch:?}: payload {:.1} % (thesis {th}) staging h {:.1} km V {:.0} m/s gamma {:.1} deg | map {:.2} s ({} of 600 feasible), GA {:.2} s ({} flights)",
                100.0 * b.payload_fraction,
                b.staging_altitude_m * 1e-3,
                b.staging_speed_m_s,
                b.staging_gamma_deg,
                t_map,
                sm.feasible_states,
                t0.elapsed().as_secs_f64() - t_map,
                r.evaluations
            );
            if let Some(m) = b.mass {
                println!(
                    "    entry {:.1} t prop {:.2} engine {:.2} struct {:.2} back {:.2} TPS {:.2} RCS {:.2} payload {:.1} t",
                    m.entry_mass_kg * 1e-3, m.propellant_kg * 1e-3, m.engine_kg * 1e-3, m.structure_kg * 1e-3, m.backshell_kg * 1e-3, m.tps_kg * 1e-3, m.rcs_kg * 1e-3, m.payload_kg * 1e-3
                );
            }
        }
    }
}
