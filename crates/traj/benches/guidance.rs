//! One fuel-optimal landing-guidance solve (t_f search, N = 40 nodes) without and with drag,
//! from the bundled `land_example.toml` state (80 t at 3 km, 250 m/s horizontal, 150 m/s
//! down; 1.2 MN rocket at 40 % minimum throttle), and one closed-loop flown landing from a
//! supersonic state: `cargo bench -p absrp-traj --bench guidance`.
use absrp_traj::atmosphere::{Exponential, LayeredExponential};
use absrp_traj::guidance::{solve, GuidanceDrag, GuidanceSettings, LandingProblem};
use absrp_traj::integrator::Settings;
use absrp_traj::landing::{fly_landing, LandingEngine, LandingOptions};
use absrp_traj::planet::Planet;
use absrp_traj::sim::{Flight, Initial};
use absrp_traj::vehicle::Aeroshell;
use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let atm = Exponential {
        rho0_kg_m3: 0.0132,
        scale_height_m: 11_100.0,
        t_k: 210.0,
    };
    let mut p = LandingProblem {
        mass_kg: 80e3,
        min_mass_kg: 50e3,
        position_m: [0.0, 0.0, 3000.0],
        velocity_m_s: [250.0, 0.0, -150.0],
        gravity_m_s2: 3.71,
        thrust_min_n: 480e3,
        thrust_max_n: 1.2e6,
        isp_s: 370.0,
        pointing_max_rad: std::f64::consts::FRAC_PI_2,
        drag: None,
        target_m: None,
        glide_slope_rad: None,
        vertical_descent_fraction: 0.0,
        t_f_hint_s: None,
    };
    let set = GuidanceSettings::default();
    c.bench_function("landing_solve_no_drag_n40", |b| {
        b.iter(|| solve(&p, &set).unwrap())
    });
    p.drag = Some(GuidanceDrag {
        cd_area_m2: 111.8,
        atmosphere: &atm,
    });
    c.bench_function("landing_solve_drag_n40", |b| {
        b.iter(|| solve(&p, &set).unwrap())
    });
    let mars = LayeredExponential::mars_mean();
    let f = Flight {
        planet: Planet::mars(),
        atmosphere: &mars,
        aeroshell: Aeroshell::blunt_10m(),
        settings: Settings {
            log_interval_s: 0.5,
            ..Settings::default()
        },
    };
    let y = f.state_from(&Initial {
        altitude_m: 6000.0,
        latitude_rad: 0.3,
        longitude_rad: 1.0,
        speed_m_s: 450.0,
        gamma_rad: -25f64.to_radians(),
        heading_rad: 1.2,
        mass_kg: 80e3,
    });
    let engine = LandingEngine::rocket(1.2e6, 370.0, 0.4).unwrap();
    let mut g = c.benchmark_group("closed_loop");
    g.sample_size(10);
    g.bench_function("flown_landing_6km_mach2", |b| {
        b.iter(|| {
            let l = fly_landing(
                &f,
                &y,
                0.0,
                &engine,
                20e3,
                &LandingOptions::default(),
                3000.0,
            )
            .unwrap();
            assert!(l.landed);
            l
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
