//! One 0.1 s ignition run (igniting and not igniting), one burning-time run, and the
//! right-hand side and Jacobian evaluations: `cargo bench -p absrp-kinetics`.
use absrp_kinetics::reactor::Work;
use absrp_kinetics::*;
use absrp_thermo::ThermoDb;
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::DMatrix;

fn bench(c: &mut Criterion) {
    let db = ThermoDb::embedded();
    let mech = Mechanism::mg_co2().unwrap();
    let o = StudyOptions::default();
    // Mach 4 point, pressure ratio 10, preheat 0.5 (thesis Fig 22b): ignites in ~1e-5 s
    let ignites = Feed {
        of_ratio: 4.0,
        p_pa: 39_500.0,
        t_oxidizer_k: 1250.0,
        t_fuel_k: 774.0,
        magnesium: Magnesium::Gas,
    };
    let r = ignition(&mech, &db, &ignites, &o).unwrap();
    assert!(r.delay_s().is_some());
    c.bench_function("ignition_0p1s_ignites", |b| {
        b.iter(|| ignition(&mech, &db, &ignites, &o).unwrap())
    });
    // slowest case of the sweep: ignites just before the cap (≈ 0.07 s)
    let late = Feed {
        of_ratio: 4.0,
        p_pa: 40_000.0,
        t_oxidizer_k: 700.0,
        t_fuel_k: 700.0,
        magnesium: Magnesium::Gas,
    };
    c.bench_function("ignition_0p1s_late", |b| {
        b.iter(|| ignition(&mech, &db, &late, &o).unwrap())
    });
    let cold = Feed {
        of_ratio: 4.0,
        p_pa: 3960.0,
        t_oxidizer_k: 751.0,
        t_fuel_k: 751.0,
        magnesium: Magnesium::Gas,
    };
    c.bench_function("ignition_0p1s_no_ignition", |b| {
        b.iter(|| ignition(&mech, &db, &cold, &o).unwrap())
    });
    c.bench_function("burn_time_2029K_4e-3atm", |b| {
        b.iter(|| burn_time(&mech, &db, 2029.0, 405.3, 4.0, Magnesium::Solid, &o).unwrap())
    });
    c.bench_function("burn_time_3000K_1atm", |b| {
        b.iter(|| burn_time(&mech, &db, 3000.0, 101_325.0, 4.0, Magnesium::Solid, &o).unwrap())
    });
    let st = combustion::feed_state(&mech, &db, &ignites).unwrap();
    let r = Reactor::new(
        &mech,
        ReactorKind::ConstantPressure { p_pa: st.p_pa },
        st.t_k,
        &st.n_mol_kg,
    )
    .unwrap();
    let mut y = Reactor::state(st.t_k, &st.n_mol_kg);
    y[3] = 1e-3; // some O
    y[7] = 1e-2; // some MgO
    let mut w = Work::new(&mech);
    let mut f = vec![0.0; y.len()];
    let mut jac = DMatrix::zeros(y.len(), y.len());
    c.bench_function("rhs", |b| b.iter(|| r.rhs(&y, &mut f, &mut w)));
    c.bench_function("rhs_and_jacobian", |b| {
        b.iter(|| r.rhs_jacobian(&y, &mut f, &mut jac, &mut w))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
