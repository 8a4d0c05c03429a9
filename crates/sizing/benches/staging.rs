//! One design evaluation, one design's staging map (600 states, rayon on all cores) and the
//! whole per-design chain (staging map + hypersonic bank GA with default settings), the
//! issue's 60 s/design target: `cargo bench -p absrp-sizing`.
use absrp_sizing::design::*;
use absrp_sizing::evaluate::*;
use absrp_sizing::hypersonic::{optimise, EntryState, GaSettings};
use absrp_sizing::staging::{StagingGrid, StagingMap};
use absrp_traj::atmosphere::LayeredExponential;
use criterion::{criterion_group, criterion_main, Criterion};
use std::sync::Arc;

fn bench(c: &mut Criterion) {
    let atm = LayeredExponential::mars_mean();
    let setup = Setup::thesis(&atm);
    let db = absrp_thermo::ThermoDb::embedded();
    let map =
        Arc::new(absrp_propmap::generate_one(&db, 12.0, absrp_propmap::MapModel::Mean).unwrap());
    let d = Design::thesis_table10(Architecture::AbsrpOnly, AeroshellKind::Blunt);
    let st = Staging {
        altitude_m: 8275.0,
        speed_m_s: 1117.0,
        gamma_rad: 2f64.to_radians(),
        heading_rad: std::f64::consts::FRAC_PI_2,
        latitude_rad: 0.0,
        longitude_rad: 0.0,
        heat_load_j_cm2: 2100.0,
        q_max_pa: 28_484.0,
    };
    c.bench_function("evaluate_absrp_only_table10", |b| {
        b.iter(|| {
            evaluate(
                &setup,
                Architecture::AbsrpOnly,
                AeroshellKind::Blunt,
                &d,
                Some(map.clone()),
                &st,
            )
            .unwrap()
        })
    });
    let mut g = c.benchmark_group("staging_map");
    g.sample_size(10);
    g.bench_function("absrp_only_600_states", |b| {
        b.iter(|| {
            StagingMap::build(
                &setup,
                Architecture::AbsrpOnly,
                AeroshellKind::Blunt,
                &d,
                Some(map.clone()),
                StagingGrid::default_grid(),
                std::f64::consts::FRAC_PI_2,
            )
            .unwrap()
        })
    });
    g.bench_function("design_chain_absrp_only_map_and_ga", |b| {
        b.iter(|| {
            let sm = StagingMap::build(
                &setup,
                Architecture::AbsrpOnly,
                AeroshellKind::Blunt,
                &d,
                Some(map.clone()),
                StagingGrid::default_grid(),
                std::f64::consts::FRAC_PI_2,
            )
            .unwrap();
            optimise(
                &setup,
                AeroshellKind::Blunt,
                &sm,
                &EntryState::thesis(),
                &[],
                &GaSettings::default(),
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
