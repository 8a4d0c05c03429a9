//! Monte Carlo: zero dispersions reproduce the nominal flight bit for bit; a small dispersion
//! of one input gives the linear response; the landing-probability interval covers; the
//! perturbed atmosphere stays hydrostatic.

use absrp_traj::montecarlo::stats::{wilson_interval, Z95};
use absrp_traj::montecarlo::*;
use absrp_traj::planet::{MARS_GM_M3_S2, MARS_MEAN_RADIUS_M};
use absrp_traj::{Atmosphere, LayeredExponential, MissionConfig, PerturbedAtmosphere};
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

const ROCKET_ONLY: &str = include_str!("../../../data/config/fly_rocket_only.toml");

/// A short flight (entry to Mach 5, no engine): fast enough for hundreds of runs.
const ENTRY_ONLY: &str = r#"
name = "entry"
max_time_s = 1000.0
log_interval_s = 0.0
[vehicle]
aeroshell = "blunt"
mass_kg = 70000.0
[entry]
altitude_m = 125000.0
speed_m_s = 4000.0
gamma_deg = -14.5
[[phases]]
name = "hypersonic"
propulsion = "none"
bank_deg = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
stop = [{ mach_below = 5.0 }]
"#;

fn zero(d: f64) -> Option<Dist> {
    Some(Dist::Normal {
        mean: d,
        sigma: 0.0,
        min: None,
        max: None,
    })
}

#[test]
fn zero_dispersions_reproduce_the_nominal_flight_bit_for_bit() {
    let nominal = MissionConfig::from_toml(ROCKET_ONLY).unwrap();
    let d = Dispersions {
        entry_gamma_deg: zero(0.0),
        entry_speed_m_s: zero(0.0),
        entry_heading_deg: zero(0.0),
        cd_scale: zero(0.0),
        l_over_d_scale: zero(0.0),
        mass_kg: zero(0.0),
        isp_factor: zero(0.0),
        rocket_thrust_scale: zero(0.0),
        rocket_isp_scale: zero(0.0),
        atmosphere: Some(AtmosphereDispersion {
            density_scale: zero(0.0),
            sigma_surface: 0.0,
            sigma_top: 0.0,
            top_altitude_m: 100e3,
            correlation_length_m: 10e3,
        }),
        nav_altitude_fraction: zero(0.0),
        nav_velocity_fraction: zero(0.0),
        wind_east_m_s: zero(0.0),
        wind_north_m_s: zero(0.0),
    };
    d.validate().unwrap();
    let reference = nominal.run(None).unwrap();
    let ref_outcome = fly_run(
        &nominal,
        None,
        &sample_inputs(&Dispersions::default(), 1, 0),
        0,
    )
    .unwrap();
    for run in 0..3 {
        let x = sample_inputs(&d, 7, run);
        assert_eq!(x.values, [0.0; absrp_traj::montecarlo::N_INPUTS]);
        assert!(x.density_factor.is_none());
        let m = dispersed_mission(&nominal, &x).unwrap();
        assert_eq!(m, nominal, "an undispersed config is the nominal one");
        let r = m.run(None).unwrap();
        assert_eq!(r.trajectory.samples, reference.trajectory.samples);
        let o = fly_run(&nominal, None, &x, 0).unwrap();
        // NaN-safe bitwise comparison of every field
        assert_eq!(format!("{o:?}"), format!("{ref_outcome:?}"));
    }
}

#[test]
fn small_gamma_dispersion_gives_the_linear_response() {
    let nominal = MissionConfig::from_toml(ENTRY_ONLY).unwrap();
    // the altitude where the vehicle crosses Mach 5 (a located event, smooth in the inputs;
    // a peak over integrator steps is not)
    let staging_altitude = |m: &MissionConfig| {
        let r = m.run(None).unwrap();
        r.trajectory.last().altitude_m
    };
    let sigma = 0.01; // deg
    let at = |dg: f64| {
        let mut m = nominal.clone();
        m.entry.gamma_deg += dg;
        staging_altitude(&m)
    };
    let slope = (at(sigma) - at(-sigma)) / (2.0 * sigma);
    let d = Dispersions {
        entry_gamma_deg: Some(Dist::Normal {
            mean: 0.0,
            sigma,
            min: None,
            max: None,
        }),
        ..Dispersions::default()
    };
    let n = 400;
    let y: Vec<f64> = (0..n)
        .into_par_iter()
        .map(|k| {
            fly_run(&nominal, None, &sample_inputs(&d, 3, k), k)
                .unwrap()
                .staging_altitude_m
        })
        .collect();
    let mean = y.iter().sum::<f64>() / n as f64;
    let sd = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
    let expected = slope.abs() * sigma;
    eprintln!("linear response: sd {sd:.3} m, |dy/dx| sigma {expected:.3} m");
    // sampling error of a standard deviation from 400 draws is ~3.5 %; the issue's bound is 10 %
    assert!(
        (sd - expected).abs() < 0.10 * expected,
        "sd {sd:.3} m vs |dy/dx| sigma {expected:.3} m (slope {slope:.1} m/deg)"
    );
}

#[test]
fn wilson_interval_covers_a_synthetic_bernoulli_probability() {
    // 2000 sets of 100 Bernoulli(0.9) trials: the 95 % interval should hold p about 95 % of
    // the time (Wilson's coverage at n = 100, p = 0.9 oscillates within ~93-97 %)
    let p = 0.9;
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut covered = 0;
    let sets = 2000;
    for _ in 0..sets {
        let k = (0..100)
            .filter(|_| ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64) < p)
            .count();
        let (lo, hi) = wilson_interval(k, 100, Z95);
        if lo <= p && p <= hi {
            covered += 1;
        }
    }
    let c = covered as f64 / sets as f64;
    assert!((0.92..=0.975).contains(&c), "coverage {c}");
}

#[test]
fn runs_draw_the_same_inputs_whatever_order_they_run_in() {
    let d = Dispersions {
        entry_gamma_deg: Some(Dist::Uniform {
            min: -0.2,
            max: 0.2,
        }),
        mass_kg: Some(Dist::Normal {
            mean: 0.0,
            sigma: 100.0,
            min: Some(-300.0),
            max: Some(300.0),
        }),
        atmosphere: Some(AtmosphereDispersion {
            density_scale: Some(Dist::Normal {
                mean: 0.0,
                sigma: 0.05,
                min: None,
                max: None,
            }),
            sigma_surface: 0.02,
            sigma_top: 0.1,
            top_altitude_m: 100e3,
            correlation_length_m: 10e3,
        }),
        ..Dispersions::default()
    };
    let forward: Vec<RunInputs> = (0..20).map(|k| sample_inputs(&d, 5, k)).collect();
    let backward: Vec<RunInputs> = (0..20).rev().map(|k| sample_inputs(&d, 5, k)).collect();
    for (a, b) in forward.iter().zip(backward.iter().rev()) {
        assert_eq!(a, b);
    }
    assert_ne!(forward[0], forward[1]);
    assert_ne!(sample_inputs(&d, 6, 0), forward[0]);
    for x in &forward {
        assert!((-0.2..=0.2).contains(&x.values[0]));
        assert!((-300.0..=300.0).contains(&x.values[5]));
    }
}

#[test]
fn perturbed_atmosphere_is_hydrostatic_and_exact_without_perturbation() {
    let g = |h: f64| MARS_GM_M3_S2 / (MARS_MEAN_RADIUS_M + h).powi(2);
    let base = LayeredExponential::mars_mean();
    let dh = 500.0;
    let n = 261;
    let flat = PerturbedAtmosphere::new(Box::new(base.clone()), 0.0, dh, vec![1.0; n], g).unwrap();
    for h in [0.0, 1234.5, 40e3, 125e3, 200e3] {
        assert_eq!(flat.state(h), base.state(h));
    }
    let f: Vec<f64> = (0..n)
        .map(|k| 1.0 + 0.1 * (k as f64 * 0.07).sin())
        .collect();
    let pert = PerturbedAtmosphere::new(Box::new(base.clone()), 0.0, dh, f.clone(), g).unwrap();
    for k in [2usize, 40, 120, 200] {
        let h = k as f64 * dh;
        let (a, b) = (pert.state(h), base.state(h));
        assert!((a.rho_kg_m3 / b.rho_kg_m3 - f[k]).abs() < 1e-12);
        // d(p' - p)/dh = -(rho' - rho) g, checked across one node interval
        let (a1, b1) = (pert.state(h + dh), base.state(h + dh));
        let lhs = ((a1.p_pa - b1.p_pa) - (a.p_pa - b.p_pa)) / dh;
        let drho_g =
            0.5 * ((a.rho_kg_m3 - b.rho_kg_m3) * g(h) + (a1.rho_kg_m3 - b1.rho_kg_m3) * g(h + dh));
        assert!(
            (lhs + drho_g).abs() <= 1e-9 * drho_g.abs().max(1e-12),
            "h {h}: {lhs} vs {}",
            -drho_g
        );
        // ideal gas: T'/T = (p'/p)/(rho'/rho)
        let tr = (a.p_pa / b.p_pa) / (a.rho_kg_m3 / b.rho_kg_m3);
        assert!((a.t_k / b.t_k - tr).abs() < 1e-12);
    }
}

#[test]
fn bad_dispersions_are_refused_with_the_field() {
    for (text, field) in [
        ("runs = 0", "runs"),
        (
            "[dispersions]\nentry_gamma_deg = { dist = \"normal\", sigma = -1.0 }",
            "dispersions.entry_gamma_deg",
        ),
        (
            "[dispersions]\ncd_scale = { dist = \"uniform\", min = 0.1, max = -0.1 }",
            "dispersions.cd_scale",
        ),
        (
            "[dispersions.atmosphere]\nsigma_top = 2.0",
            "dispersions.atmosphere.sigma_top",
        ),
        (
            "[dispersions]\ncd_scal = { dist = \"uniform\", min = 0.0, max = 0.1 }",
            "cd_scal",
        ),
    ] {
        let toml = format!("name = \"x\"\nmission = \"m.toml\"\n{text}\n");
        let e = McConfig::from_toml(&toml).unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
}

/// Dispersions that would fly impossible vehicles are refused before any run, naming the
/// field: C_D scaled through zero, a σ of 1e300, a mass, speed or flight-path angle past
/// physical bounds, and an engine dispersion the mission has no engine for.
#[test]
fn dispersions_of_impossible_vehicles_are_refused_up_front() {
    let nominal = MissionConfig::from_toml(ROCKET_ONLY).unwrap();
    let m = nominal.vehicle.mass_kg;
    for (text, field) in [
        (
            "cd_scale = { dist = \"uniform\", min = -3.0, max = -2.0 }",
            "dispersions.cd_scale",
        ),
        (
            "cd_scale = { dist = \"uniform\", min = -1.5, max = 0.0 }",
            "dispersions.cd_scale",
        ),
        (
            "l_over_d_scale = { dist = \"normal\", sigma = 1e300 }",
            "dispersions.l_over_d_scale",
        ),
        (
            &format!(
                "mass_kg = {{ dist = \"uniform\", min = {}, max = 0.0 }}",
                -1.01 * m
            ),
            "dispersions.mass_kg",
        ),
        (
            "entry_speed_m_s = { dist = \"uniform\", min = -1e5, max = 1e5 }",
            "dispersions.entry_speed_m_s",
        ),
        (
            "entry_gamma_deg = { dist = \"uniform\", min = 0.0, max = 165.0 }",
            "dispersions.entry_gamma_deg",
        ),
        (
            "isp_factor = { dist = \"normal\", sigma = 0.01, min = -0.03, max = 0.03 }",
            "dispersions.isp_factor",
        ),
    ] {
        let toml = format!("name = \"x\"\nmission = \"m.toml\"\n[dispersions]\n{text}\n");
        let e = McConfig::from_toml(&toml)
            .and_then(|c| c.dispersions.validate_for(&nominal, true))
            .unwrap_err()
            .to_string();
        assert!(e.contains(field), "{field}: {e}");
        assert!(!e.contains('\n'), "{e}");
    }
    // the bundled Rocket-Only set passes; its isp_factor-free table is what the check wants
    let bundled =
        McConfig::from_toml(include_str!("../../../data/config/mc_rocket_only.toml")).unwrap();
    bundled.dispersions.validate_for(&nominal, true).unwrap();
}

/// The exact lower bound against its closed forms (k = n: p^n = α; k = 1: 1 − (1 − p)^n = α)
/// and its coverage on synthetic Bernoulli sets (it must hold p at least 95 % of the time).
#[test]
fn clopper_pearson_lower_bound_is_exact_and_covers() {
    use absrp_traj::montecarlo::stats::clopper_pearson_lower;
    for n in [10, 200, 1000, 5000] {
        let want = 0.05f64.powf(1.0 / n as f64);
        let got = clopper_pearson_lower(n, n, 0.95);
        assert!((got - want).abs() < 1e-9, "k = n = {n}: {got} vs {want}");
        let want1 = 1.0 - 0.95f64.powf(1.0 / n as f64);
        let got1 = clopper_pearson_lower(1, n, 0.95);
        assert!(
            (got1 - want1).abs() < 1e-9,
            "k = 1, n = {n}: {got1} vs {want1}"
        );
    }
    assert_eq!(clopper_pearson_lower(0, 100, 0.95), 0.0);
    // 1000 landings in 1000 runs bound the probability below by 0.997: a 99 % claim holds
    assert!(clopper_pearson_lower(1000, 1000, 0.95) > 0.99);
    // 990 of 1000 do not support "≥ 99 %" at 95 % confidence
    assert!(clopper_pearson_lower(990, 1000, 0.95) < 0.99);
    let p = 0.97;
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let sets = 1000;
    let mut covered = 0;
    for _ in 0..sets {
        let k = (0..300)
            .filter(|_| ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64) < p)
            .count();
        if clopper_pearson_lower(k, 300, 0.95) <= p {
            covered += 1;
        }
    }
    let c = covered as f64 / sets as f64;
    assert!(c >= 0.94, "coverage {c}");
}
