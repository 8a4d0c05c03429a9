//! One quasi-steady solve (cold and warm-started) and one full burn-time integration:
//! `cargo bench -p absrp-droplet`.
use absrp_droplet::*;
use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let p = Properties::embedded();
    let pr = Problem {
        surface_radius_m: 5e-5,
        ambient: Ambient {
            p_pa: 2e5,
            t_k: 1442.0,
            y_co2: 1.0,
        },
        emissivity: 0.5,
        surface: SurfaceReaction::Arrhenius {
            activation_cal_mol: 1e4,
        },
        flame: FlameModel::default(),
    };
    let q = solve(&p, &pr, None).unwrap();
    c.bench_function("quasi_steady_solve_cold", |b| {
        b.iter(|| solve(&p, &pr, None).unwrap())
    });
    let near = Problem {
        surface_radius_m: 4.8e-5,
        ..pr
    };
    c.bench_function("quasi_steady_solve_warm", |b| {
        b.iter(|| solve(&p, &near, Some(&q)).unwrap())
    });
    c.bench_function("burn_time_100um", |b| {
        b.iter(|| burn(&p, &pr, 100e-6, burn::DEFAULT_STEPS).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
