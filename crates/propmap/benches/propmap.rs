//! Map lookups (target ≤ 50 ns) and generation per point (target: at least as fast as CEA's
//! 26 µs per shifting-equilibrium point). Run: `cargo bench -p absrp-propmap`.
use absrp_propmap::*;
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let db = absrp_thermo::ThermoDb::embedded();
    let mut cfg = MapConfig::default();
    cfg.propellant.of = vec![4.0];
    cfg.propellant.models = vec![MapModel::Cp];
    let maps = generate(&db, &cfg, &|_, _| {}).unwrap();
    let m = &maps[0];
    let pts: Vec<(f64, f64, f64)> = (0..64)
        .map(|k| {
            let pc = 2e3 * (1.1f64).powi(k);
            let pe = m.p_throat_pa(pc).unwrap() * 0.01;
            (pc, pe, 0.3 * m.mdot_per_area_choke(pc).unwrap())
        })
        .collect();
    let mut k = 0;
    c.bench_function("lookup_isp", |b| {
        b.iter(|| {
            k = (k + 1) & 63;
            let (pc, pe, _) = pts[k];
            m.isp_s(black_box(pc), black_box(pe)).unwrap()
        })
    });
    c.bench_function("lookup_mdot_choke", |b| {
        b.iter(|| {
            k = (k + 1) & 63;
            m.mdot_per_area_choke(black_box(pts[k].0)).unwrap()
        })
    });
    c.bench_function("lookup_p_exp_inverse", |b| {
        b.iter(|| {
            k = (k + 1) & 63;
            let (pc, _, f) = pts[k];
            m.p_exp_pa(black_box(pc), black_box(f)).unwrap()
        })
    });
    // generation: one CP map, 56 x 64 points (single thread inside criterion's loop)
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut group = c.benchmark_group("generate");
    group.sample_size(10);
    group.bench_function("cp_map_of4_56x64_1thread", |b| {
        b.iter(|| pool.install(|| generate(&db, &cfg, &|_, _| {}).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
