//! The full bundled Fig 22 ignition sweep (4200 runs, rayon on all cores) and the Fig 23
//! burning-time sweep (155 runs), outputs included: `cargo bench -p absrp-cli`.
use absrp_jobs::kinetics::{run_burn, run_ignition, KineticsOptions};
use criterion::{criterion_group, criterion_main, Criterion};
use std::path::PathBuf;

fn cfg(name: &str) -> PathBuf {
    PathBuf::from(format!(
        "{}/../../data/config/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
}

fn bench(c: &mut Criterion) {
    let out = std::env::temp_dir().join(format!("absrp-kinetics-bench-{}", std::process::id()));
    let mut g = c.benchmark_group("kinetics_sweeps");
    g.sample_size(10);
    g.bench_function("fig22_ignition_4200_runs", |b| {
        b.iter(|| {
            run_ignition(
                KineticsOptions {
                    config: cfg("kinetics_fig22.toml"),
                    out_dir: Some(out.clone()),
                },
                &absrp_jobs::Quiet,
            )
            .unwrap()
        })
    });
    g.bench_function("fig23_burn_155_runs", |b| {
        b.iter(|| {
            run_burn(
                KineticsOptions {
                    config: cfg("kinetics_fig23.toml"),
                    out_dir: Some(out.clone()),
                },
                &absrp_jobs::Quiet,
            )
            .unwrap()
        })
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&out);
}

criterion_group!(benches, bench);
criterion_main!(benches);
