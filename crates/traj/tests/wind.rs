//! Horizontal wind (`atmosphere::Windy`): the aerodynamics and inlets see the air-relative
//! velocity, a still wind changes nothing, a light body drifts with the wind, and the closed-loop
//! landing, whose guidance does not know the wind, still lands in a 30 m/s crosswind.

mod common;
use absrp_traj::atmosphere::{Atmosphere, LayeredExponential, Windy};
use absrp_traj::landing::{fly_landing, LandingEngine, LandingOptions};
use absrp_traj::montecarlo::{sample_inputs, Dispersions, Dist};
use absrp_traj::sim::{Initial, Phase, Propulsion, Sample};
use absrp_traj::vehicle::Aeroshell;
use common::flight;

fn coast() -> Vec<Phase> {
    vec![Phase {
        name: "coast".into(),
        propulsion: Propulsion::None,
        bank: None,
        stops: vec![],
    }]
}

fn east_north(s: &Sample) -> (f64, f64) {
    let (g, psi) = (s.gamma_deg.to_radians(), s.heading_deg.to_radians());
    let vh = s.speed_m_s * g.cos();
    (vh * psi.sin(), vh * psi.cos())
}

fn drop_from(h: f64, mass_kg: f64) -> Initial {
    Initial {
        altitude_m: h,
        latitude_rad: 0.2,
        longitude_rad: 0.7,
        speed_m_s: 1e-3,
        gamma_rad: -1.5,
        heading_rad: 0.0,
        mass_kg,
    }
}

#[test]
fn a_still_wind_reproduces_the_still_atmosphere_bit_for_bit() {
    let base = LayeredExponential::mars_mean();
    let still = Windy::new(Box::new(base.clone()), 0.0, 0.0).unwrap();
    let ic = Initial {
        altitude_m: 20e3,
        latitude_rad: 0.1,
        longitude_rad: 0.3,
        speed_m_s: 1500.0,
        gamma_rad: -0.2,
        heading_rad: 1.0,
        mass_kg: 60e3,
    };
    let a = flight(&base).fly(&ic, &coast(), 200.0).unwrap();
    let b = flight(&still).fly(&ic, &coast(), 200.0).unwrap();
    assert_eq!(a.samples, b.samples);
}

#[test]
fn a_body_moving_with_the_air_feels_no_drag() {
    let base = LayeredExponential::mars_mean();
    // 25 m/s toward the east at the start of a flight heading east at 25 m/s
    let wind = Windy::new(Box::new(base.clone()), 25.0, 0.0).unwrap();
    let ic = Initial {
        altitude_m: 3000.0,
        latitude_rad: 0.0,
        longitude_rad: 0.0,
        speed_m_s: 25.0,
        gamma_rad: 0.0,
        heading_rad: std::f64::consts::FRAC_PI_2,
        mass_kg: 1000.0,
    };
    let moving = flight(&wind).fly(&ic, &coast(), 0.5).unwrap();
    let still = flight(&base).fly(&ic, &coast(), 0.5).unwrap();
    let s0 = &moving.samples[0];
    assert!(s0.drag_n.abs() < 1e-9, "drag {} N", s0.drag_n);
    assert!(s0.mach < 1e-12, "Mach {}", s0.mach);
    // the same state in still air: 25 m/s airspeed, drag = q C_D A
    let q = 0.5 * base.state(3000.0).rho_kg_m3 * 25.0 * 25.0;
    let d = q
        * Aeroshell::blunt_10m().cd_at(still.samples[0].mach)
        * Aeroshell::blunt_10m().reference_area_m2;
    assert!((still.samples[0].drag_n - d).abs() < 1e-9 * d);
    // the logged speed stays the ground speed
    assert!((s0.speed_m_s - 25.0).abs() < 1e-9);
}

#[test]
fn a_light_body_falling_through_a_wind_drifts_with_it() {
    // β = m/(C_D A) ≈ 4 kg/m²: terminal speed ~60 m/s near the ground and a horizontal
    // relaxation time m/(ρ C_D A V) ≈ 8 s against a fall of ~90 s, so it lands moving with
    // the air (Coriolis over 90 s at this latitude adds ~0.1 m/s)
    let base = LayeredExponential::mars_mean();
    let (we, wn) = (18.0, -12.0);
    let wind = Windy::new(Box::new(base.clone()), we, wn).unwrap();
    let tr = flight(&wind)
        .fly(&drop_from(5000.0, 500.0), &coast(), 600.0)
        .unwrap();
    let end = tr.last();
    assert!(end.altitude_m.abs() < 1.0);
    let (ve, vn) = east_north(end);
    println!("drift at the ground: east {ve:.3} north {vn:.3} m/s (wind {we} {wn})");
    assert!((ve - we).abs() < 0.5 && (vn - wn).abs() < 0.5);
    // and without the wind it falls nearly straight down
    let calm = flight(&base)
        .fly(&drop_from(5000.0, 500.0), &coast(), 600.0)
        .unwrap();
    let (ce, cn) = east_north(calm.last());
    assert!(ce.hypot(cn) < 0.5, "{ce} {cn}");
}

#[test]
fn closed_loop_landing_lands_in_a_crosswind_it_does_not_know() {
    let base = LayeredExponential::mars_mean();
    let engine = LandingEngine::rocket(1.2e6, 370.0, 0.4).unwrap();
    let opts = LandingOptions::default();
    let ic = Initial {
        altitude_m: 6000.0,
        latitude_rad: 0.3,
        longitude_rad: 1.0,
        speed_m_s: 450.0,
        gamma_rad: f64::to_radians(-25.0),
        heading_rad: 0.0,
        mass_kg: 80e3,
    };
    let calm_f = flight(&base);
    let calm = fly_landing(
        &calm_f,
        &calm_f.state_from(&ic),
        0.0,
        &engine,
        20e3,
        &opts,
        3000.0,
    )
    .unwrap();
    assert!(calm.landed, "{}", calm.reason);
    // 30 m/s from the west across a northbound descent, and 30 m/s head and tail winds
    for (we, wn) in [(30.0, 0.0), (0.0, -30.0), (0.0, 30.0)] {
        let atm = Windy::new(Box::new(base.clone()), we, wn).unwrap();
        let f = flight(&atm);
        let l = fly_landing(&f, &f.state_from(&ic), 0.0, &engine, 20e3, &opts, 3000.0).unwrap();
        println!(
            "wind ({we}, {wn}) m/s: landed {} ({}), vz {:.2} vh {:.2} m/s, {:.0} kg (calm {:.0} kg), {} solves",
            l.landed,
            l.reason,
            l.touchdown_vertical_m_s,
            l.touchdown_horizontal_m_s,
            l.propellant_kg,
            calm.propellant_kg,
            l.guidance_solves
        );
        assert!(l.landed, "wind ({we}, {wn}): {}", l.reason);
        assert!(l.touchdown_horizontal_m_s <= opts.touchdown_horizontal_m_s);
        // the wind changes the drag of a 450 m/s descent by a few percent at most
        assert!((l.propellant_kg - calm.propellant_kg).abs() < 0.03 * calm.propellant_kg);
    }
}

#[test]
fn wind_is_drawn_after_every_other_input_and_bounded() {
    let n = |s: f64| {
        Some(Dist::Normal {
            mean: 0.0,
            sigma: s,
            min: None,
            max: None,
        })
    };
    let mut d = Dispersions {
        entry_gamma_deg: n(0.1),
        nav_velocity_fraction: n(0.003),
        ..Dispersions::default()
    };
    let without: Vec<_> = (0..20).map(|k| sample_inputs(&d, 3, k)).collect();
    d.wind_east_m_s = n(8.7);
    d.wind_north_m_s = n(8.7);
    d.validate().unwrap();
    for (k, w) in without.iter().enumerate() {
        let x = sample_inputs(&d, 3, k);
        assert_eq!(x.values[..14], w.values[..14]);
        assert!(x.wind_m_s()[0] != 0.0 && x.wind_m_s()[1] != 0.0);
    }
    // a 6-sigma range past 200 m/s is refused, naming the field
    d.wind_north_m_s = n(40.0);
    let e = d.validate().unwrap_err().to_string();
    assert!(e.contains("dispersions.wind_north_m_s"), "{e}");
}
