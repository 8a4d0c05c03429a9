//! A full entry-to-touchdown ABSRP-Only trajectory on a propulsion map (target ≤ 1 ms on one
//! core): `cargo bench -p absrp-traj`.
use absrp_traj::mission::MissionConfig;
use criterion::{criterion_group, criterion_main, Criterion};
use std::sync::Arc;

fn bench(c: &mut Criterion) {
    let text = include_str!("../../../data/config/fly_absrp_only.toml");
    let cfg = MissionConfig::from_toml(text).unwrap();
    let e = cfg.engine.as_ref().unwrap();
    let db = absrp_thermo::ThermoDb::embedded();
    let map = Arc::new(absrp_propmap::generate_one(&db, e.of, e.model).unwrap());
    c.bench_function("absrp_only_entry_to_touchdown", |b| {
        b.iter(|| cfg.run(Some(map.clone())).unwrap())
    });
    let rocket =
        MissionConfig::from_toml(include_str!("../../../data/config/fly_rocket_only.toml"))
            .unwrap();
    c.bench_function("rocket_only_entry_to_touchdown", |b| {
        b.iter(|| rocket.run(None).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
