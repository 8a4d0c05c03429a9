//! Speed of the equilibrium and rocket solves (issue targets: HP cold ≤ 10 µs, full rocket
//! point ≤ 40 µs on one core). Run: `cargo bench -p absrp-thermo`.
use absrp_thermo::*;
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let db = ThermoDb::embedded();
    let prop = Propellant::magnesium(&db, FuelPhase::Condensed, 298.15, Oxidizer::Co2, 200.0, 4.0)
        .unwrap();
    let r = prop.reactants(&db).unwrap();
    let rocket = Rocket::new(&db, &r).unwrap();
    let sys = &rocket.system;
    let hp = Constraint::Hp {
        h_j_kg: r.h_j_kg,
        p_pa: 1.0e6,
    };
    c.bench_function("hp_cold_of4_10bar", |b| {
        b.iter(|| {
            sys.equilibrate(black_box(&r.b0_mol_kg), black_box(hp))
                .unwrap()
        })
    });
    let warm = sys.equilibrate(&r.b0_mol_kg, hp).unwrap();
    let hp2 = Constraint::Hp {
        h_j_kg: r.h_j_kg * 1.001,
        p_pa: 1.1e6,
    };
    c.bench_function("hp_warm_of4_10bar", |b| {
        b.iter(|| {
            sys.equilibrate_from(black_box(&r.b0_mol_kg), black_box(hp2), Some(&warm))
                .unwrap()
        })
    });
    c.bench_function("rocket_point_of4_10bar_10mbar", |b| {
        b.iter(|| {
            rocket
                .performance(
                    black_box(&r),
                    4.0,
                    1.0e6,
                    &[1.0e3],
                    CombustionModel::Cp,
                    Expansion::Shifting,
                )
                .unwrap()
        })
    });
    c.bench_function("rocket_point_cv_of4_10bar_10mbar", |b| {
        b.iter(|| {
            rocket
                .performance(
                    black_box(&r),
                    4.0,
                    1.0e6,
                    &[1.0e3],
                    CombustionModel::Cv,
                    Expansion::Shifting,
                )
                .unwrap()
        })
    });
    let prop2 = Propellant::magnesium(&db, FuelPhase::Condensed, 298.15, Oxidizer::Co2, 200.0, 2.0)
        .unwrap();
    let r2 = prop2.reactants(&db).unwrap();
    c.bench_function("rocket_point_of2_plateau", |b| {
        b.iter(|| {
            rocket
                .performance(
                    black_box(&r2),
                    2.0,
                    1.0e6,
                    &[1.0e3],
                    CombustionModel::Cp,
                    Expansion::Shifting,
                )
                .unwrap()
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
