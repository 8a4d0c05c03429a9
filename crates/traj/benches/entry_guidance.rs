//! The hypersonic phase of the sized slender ABSRP-Only vehicle (data/config/fly_absrp_only.toml)
//! flown open loop on its bank profile and under the entry guidance (2 s cycles), nominal:
//! what the predictor–corrector costs per flight. `cargo bench -p absrp-traj --bench
//! entry_guidance`.
use absrp_traj::entry_guidance::EntryGuidanceConfig;
use absrp_traj::mission::MissionConfig;
use criterion::{criterion_group, criterion_main, Criterion};

const MISSION: &str = include_str!("../../../data/config/fly_absrp_only.toml");

fn bench(c: &mut Criterion) {
    let mut open = MissionConfig::from_toml(MISSION).unwrap();
    open.phases.truncate(1);
    open.landing = None;
    open.engine = None;
    let h = open.run(None).unwrap().trajectory.last().altitude_m;
    let mut guided = open.clone();
    guided.phases[0].guidance = Some(EntryGuidanceConfig::new(h));
    let mut g = c.benchmark_group("entry");
    g.sample_size(20);
    g.bench_function("open_loop_slender", |b| b.iter(|| open.run(None).unwrap()));
    g.bench_function("guided_slender", |b| b.iter(|| guided.run(None).unwrap()));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
