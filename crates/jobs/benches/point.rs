//! One rocket point as `absrp-map point --json` computes it (propellant, reactants, rocket
//! set-up, performance, JSON value): the Rust time the Python package's `absrp.rocket` is
//! compared with (`python crates/py/bench/bench.py`). Run: `cargo bench -p absrp-cli --bench point`.
use absrp_jobs::point::{point_value, FuelPhaseArg, ModelArg, OxidizerArg, PointArgs};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let args = PointArgs {
        of: 4.0,
        p_comb: 1e6,
        p_exp: Some(1e3),
        area_ratio: None,
        t_fuel: 298.15,
        t_ox: 200.0,
        fuel_phase: FuelPhaseArg::Condensed,
        oxidizer: OxidizerArg::Co2,
        model: ModelArg::Cp,
        frozen: false,
        thermo: None,
        json: true,
    };
    c.bench_function("point_value_of4_10bar_10mbar", |b| {
        b.iter(|| point_value(black_box(&args)).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
