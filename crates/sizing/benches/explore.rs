//! The §4.3 exploration study (`data/config/explore_43.toml`, 36,300 points): the engine at
//! every point, the exact ANOVA, and the 20 cross-validated response surfaces.
//! Targets (issue): the study ≤ 30 s on 2 cores, the fits ≤ 1 s.

use absrp_sizing::explore::{analyze_variance, fit_surfaces, run_points, ExploreConfig};
use criterion::{criterion_group, criterion_main, Criterion};

fn explore(c: &mut Criterion) {
    let text = include_str!("../../../data/config/explore_43.toml");
    let cfg = ExploreConfig::from_toml(text).unwrap();
    let atm = cfg.atmosphere.build().unwrap();
    let db = absrp_thermo::ThermoDb::embedded();
    // the maps once into a directory, as a cluster job or the cache would hold them
    let dir = std::env::temp_dir().join(format!("absrp-bench-explore-{}", std::process::id()));
    for &of in &cfg.levels.of {
        absrp_propmap::store_in(&dir, &db, of, absrp_sizing::sweep::SWEEP_MAP_MODEL).unwrap();
    }
    let source = absrp_propmap::MapSource::Dir(dir.clone());
    let points = run_points(&cfg, atm.as_ref(), &db, &source, &|_| true, &|_, _| {}).unwrap();
    assert_eq!(points.len(), 36_300);
    let mut g = c.benchmark_group("explore_43");
    g.sample_size(10);
    g.bench_function("points_36300", |b| {
        b.iter(|| run_points(&cfg, atm.as_ref(), &db, &source, &|_| true, &|_, _| {}).unwrap())
    });
    g.bench_function("anova_5_metrics", |b| {
        b.iter(|| analyze_variance(&cfg, &points))
    });
    g.bench_function("fits_20_cross_validated", |b| {
        b.iter(|| fit_surfaces(&cfg, &points))
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, explore);
criterion_main!(benches);
