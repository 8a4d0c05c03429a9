//! The flown landing in the 3DOF simulation: closed-loop guidance lands from supersonic
//! states, the gravity-turn ignition search, and the engines' throttle models.

mod common;
use absrp_traj::atmosphere::LayeredExponential;
use absrp_traj::landing::{fly_landing, gravity_turn_burn, LandingEngine, LandingOptions};
use absrp_traj::sim::Initial;
use common::flight;

#[test]
fn closed_loop_rocket_landing_touches_down_softly() {
    let atm = LayeredExponential::mars_mean();
    let f = flight(&atm);
    let engine = LandingEngine::rocket(1.2e6, 370.0, 0.4).unwrap();
    for (h, v, gamma) in [
        (6000.0, 450.0, -25.0),
        (3000.0, 250.0, -40.0),
        (8000.0, 600.0, -15.0),
    ] {
        let y = f.state_from(&Initial {
            altitude_m: h,
            latitude_rad: 0.3,
            longitude_rad: 1.0,
            speed_m_s: v,
            gamma_rad: f64::to_radians(gamma),
            heading_rad: 1.2,
            mass_kg: 80e3,
        });
        let opts = LandingOptions::default();
        let l = fly_landing(&f, &y, 0.0, &engine, 20e3, &opts, 3000.0).unwrap();
        let plan = l.first_plan.as_ref().unwrap();
        println!(
            "{h} m {v} m/s {gamma} deg: landed {} ({}) vz {:.3} vh {:.3} m/s, {:.0} kg flown vs {:.0} kg planned, {:.1} s, {} solves, gap {:.1e}",
            l.landed, l.reason, l.touchdown_vertical_m_s, l.touchdown_horizontal_m_s, l.propellant_kg,
            plan.propellant_kg, l.duration_s, l.guidance_solves, l.max_relaxation_gap
        );
        assert!(l.landed, "{}", l.reason);
        assert!(l.touchdown_vertical_m_s.abs() <= opts.touchdown_vertical_m_s);
        assert!(l.touchdown_horizontal_m_s <= opts.touchdown_horizontal_m_s);
        // closed loop costs little over the first plan (model differences are small)
        assert!((l.propellant_kg - plan.propellant_kg).abs() < 0.05 * plan.propellant_kg);
    }
}

#[test]
fn gravity_turn_from_too_low_reaches_the_ground() {
    let atm = LayeredExponential::mars_mean();
    let f = flight(&atm);
    let engine = LandingEngine::rocket(1.2e6, 370.0, 0.4).unwrap();
    let at = |h: f64| {
        f.state_from(&Initial {
            altitude_m: h,
            latitude_rad: 0.0,
            longitude_rad: 0.0,
            speed_m_s: 500.0,
            gamma_rad: -0.5,
            heading_rad: 1.57,
            mass_kg: 80e3,
        })
    };
    let high = gravity_turn_burn(&f, &at(8000.0), 0.0, &engine, true, 1000.0).unwrap();
    let low = gravity_turn_burn(&f, &at(500.0), 0.0, &engine, true, 1000.0).unwrap();
    assert!(high.is_some_and(|(h, _)| h > 0.0));
    assert!(low.is_none());
}

/// Re-solves that keep the time to go between final-time searches (`full_search_every`) land
/// the same flights with fewer SOCPs and within 0.5 % of the propellant of searching every
/// time.
#[test]
fn held_time_to_go_re_solves_land_with_fewer_socps() {
    let atm = LayeredExponential::mars_mean();
    let f = flight(&atm);
    let engine = LandingEngine::rocket(1.2e6, 370.0, 0.4).unwrap();
    let y = f.state_from(&Initial {
        altitude_m: 6000.0,
        latitude_rad: 0.3,
        longitude_rad: 1.0,
        speed_m_s: 450.0,
        gamma_rad: f64::to_radians(-25.0),
        heading_rad: 1.2,
        mass_kg: 80e3,
    });
    let fly = |every: usize| {
        let opts = LandingOptions {
            full_search_every: every,
            ..LandingOptions::default()
        };
        fly_landing(&f, &y, 0.0, &engine, 20e3, &opts, 3000.0).unwrap()
    };
    let each = fly(1);
    let held = fly(4);
    println!(
        "search every re-solve: {} SOCPs, {:.1} kg; every 4th: {} SOCPs, {:.1} kg",
        each.socp_solves, each.propellant_kg, held.socp_solves, held.propellant_kg
    );
    assert!(
        each.landed && held.landed,
        "{} / {}",
        each.reason,
        held.reason
    );
    assert!(held.socp_solves < each.socp_solves);
    assert!((held.propellant_kg - each.propellant_kg).abs() < 5e-3 * each.propellant_kg);
    // out of range is refused with the field
    let bad = LandingOptions {
        full_search_every: 0,
        ..LandingOptions::default()
    };
    assert!(bad
        .validate()
        .unwrap_err()
        .to_string()
        .contains("landing.full_search_every"));
}
