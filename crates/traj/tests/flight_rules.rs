//! Flight rules of the landing: the guidance plans inside a thrust margin and falls back
//! (full thrust, then maximum braking) instead of ending the run; the guided ignition decides
//! from the current state only; the navigation error and the guidance's own atmosphere enter
//! what the vehicle plans, never what it flies.

mod common;
use absrp_traj::atmosphere::{LayeredExponential, PerturbedAtmosphere};
use absrp_traj::landing::{
    fly_landing, guidance_cd_area, navigated_state, plan_from, Knowledge, Lander, LandingEngine,
    LandingOptions, NavigationError,
};
use absrp_traj::mission::{Ignition, MissionConfig};
use absrp_traj::montecarlo::FailureCause;
use absrp_traj::sim::{Flight, Initial, State, VehicleState};
use common::flight;

fn state(f: &Flight, h: f64, v: f64, gamma_deg: f64) -> State {
    f.state_from(&Initial {
        altitude_m: h,
        latitude_rad: 0.2,
        longitude_rad: 0.4,
        speed_m_s: v,
        gamma_rad: gamma_deg.to_radians(),
        heading_rad: 1.3,
        mass_kg: 80e3,
    })
}

/// The planned peak thrust stays inside the margin; a margin of 1 plans to the full thrust.
#[test]
fn guidance_plans_inside_the_thrust_margin() {
    let atm = LayeredExponential::mars_mean();
    let f = flight(&atm);
    let engine = LandingEngine::rocket(1.2e6, 370.0, 0.4).unwrap();
    let y = state(&f, 4000.0, 400.0, -30.0);
    let peak = |margin: f64| {
        let opts = LandingOptions {
            thrust_margin: margin,
            ..LandingOptions::default()
        };
        let p = plan_from(&f, &y, &engine, 0.0, 20e3, &opts, None).unwrap();
        let t = p
            .nodes
            .iter()
            .map(|n| (n.thrust_n[0].powi(2) + n.thrust_n[1].powi(2) + n.thrust_n[2].powi(2)).sqrt())
            .fold(0.0, f64::max);
        (t, p.propellant_kg)
    };
    let (t08, m08) = peak(0.8);
    let (t10, m10) = peak(1.0);
    assert!(
        t08 <= 0.8 * 1.2e6 * (1.0 + 1e-6),
        "peak {t08} N above 0.8 T_max"
    );
    assert!(
        t10 > 0.95 * 1.2e6,
        "a fuel-optimal plan without margin burns near full thrust"
    );
    // the margin costs propellant (more gravity loss), never saves it
    assert!(m08 > m10, "margin {m08} kg vs none {m10} kg");
}

/// From a state the margin cannot land from but full thrust can, the landing spends the
/// reserve and lands; with no fallback budget and no reserve it does not.
#[test]
fn an_infeasible_plan_inside_the_margin_falls_back_and_lands() {
    let atm = LayeredExponential::mars_mean();
    let f = flight(&atm);
    let engine = LandingEngine::rocket(1.2e6, 370.0, 0.4).unwrap();
    let opts = LandingOptions::default();
    // descending from 3 km in 25 m steps, the first state the guidance cannot land from
    // inside the margin (even without the terminal vertical descent); full thrust still
    // lands from there
    let plan = |y: &State, margin: f64| {
        let o = LandingOptions {
            thrust_margin: margin,
            vertical_descent_fraction: 0.0,
            ..opts
        };
        let cd_area = guidance_cd_area(&f, &Knowledge::default(), y);
        plan_from(&f, y, &engine, cd_area, 20e3, &o, None)
    };
    let mut h = 3000.0;
    let y = loop {
        let y = state(&f, h, 300.0, -35.0);
        if plan(&y, 0.8).is_err() {
            break y;
        }
        h -= 25.0;
        assert!(h > 0.0, "the margin never became infeasible");
    };
    assert!(plan(&y, 1.0).is_ok(), "full thrust lands from {h} m");
    let l = fly_landing(&f, &y, 0.0, &engine, 20e3, &opts, 600.0).unwrap();
    assert!(l.landed, "{}", l.reason);
    assert!(
        l.full_thrust_plans + l.fallbacks > 0,
        "the reserve was needed"
    );
    // with no reserve and no fallback budget the same state ends in a classified failure
    let strict = LandingOptions {
        thrust_margin: 1.0,
        max_fallbacks: 0,
        ..opts
    };
    let mut h_late = h;
    let y_late = loop {
        let y = state(&f, h_late, 300.0, -35.0);
        if plan(&y, 1.0).is_err() {
            break y;
        }
        h_late -= 25.0;
        assert!(h_late > 0.0, "full thrust never became infeasible");
    };
    let l = fly_landing(&f, &y_late, 0.0, &engine, 20e3, &strict, 600.0).unwrap();
    assert!(!l.landed);
    let cause = FailureCause::classify(&l.reason, false, false);
    assert_eq!(cause, FailureCause::GuidanceInfeasible, "{}", l.reason);
}

/// The navigated state scales altitude and velocity and nothing else; zero error is the
/// true state bit for bit.
#[test]
fn navigation_error_changes_only_what_the_vehicle_believes() {
    let atm = LayeredExponential::mars_mean();
    let f = flight(&atm);
    let y = state(&f, 3000.0, 300.0, -30.0);
    assert_eq!(navigated_state(&f, &y, &NavigationError::default()), y);
    let nav = NavigationError {
        altitude_fraction: 0.02,
        velocity_fraction: [0.01; 3],
    };
    let yn = navigated_state(&f, &y, &nav);
    let h = |s: &State| s.position_m().norm() - f.planet.radius_m;
    assert!((h(&yn) - 3000.0 * 1.02).abs() < 1e-6);
    assert!((yn.velocity_m_s().norm() - 1.01 * y.velocity_m_s().norm()).abs() < 1e-9);
    assert_eq!(yn.mass_kg(), y.mass_kg());
    // the flown landing with a 2 % altitude error still lands (re-solves shrink the error
    // with altitude) and differs from the perfect-knowledge one
    let engine = LandingEngine::rocket(1.2e6, 370.0, 0.4).unwrap();
    let opts = LandingOptions::default();
    let perfect = fly_landing(&f, &y, 0.0, &engine, 20e3, &opts, 600.0).unwrap();
    let k = Knowledge {
        atmosphere: None,
        navigation: nav,
    };
    let l = Lander {
        flight: &f,
        knowledge: &k,
        engine: &engine,
        carried_min_mass_kg: 20e3,
        opts: &opts,
    }
    .fly(&y, 0.0, 600.0)
    .unwrap();
    assert!(
        perfect.landed && l.landed,
        "{} / {}",
        perfect.reason,
        l.reason
    );
    assert!((l.propellant_kg - perfect.propellant_kg).abs() > 1e-3);
}

/// Planning on a model atmosphere 15 % thinner than the true one changes the plan, not the
/// physics: the same vehicle still lands.
#[test]
fn guidance_on_its_own_atmosphere_model_still_lands() {
    let truth = LayeredExponential::mars_mean();
    let thin = PerturbedAtmosphere::new(
        Box::new(LayeredExponential::mars_mean()),
        0.0,
        500.0,
        vec![0.85; 261],
        |_| 3.71,
    )
    .unwrap();
    let f = flight(&truth);
    let engine = LandingEngine::rocket(1.2e6, 370.0, 0.4).unwrap();
    let y = state(&f, 5000.0, 450.0, -25.0);
    let k = Knowledge {
        atmosphere: Some(&thin),
        navigation: NavigationError::default(),
    };
    let opts = LandingOptions::default();
    let l = Lander {
        flight: &f,
        knowledge: &k,
        engine: &engine,
        carried_min_mass_kg: 20e3,
        opts: &opts,
    }
    .fly(&y, 0.0, 600.0)
    .unwrap();
    assert!(l.landed, "{}", l.reason);
}

const MISSION: &str = r#"
name = "rocket_descent"
max_time_s = 2000.0
log_interval_s = 0.25
[vehicle]
aeroshell = "blunt"
mass_kg = 60000.0
[entry]
altitude_m = 10000.0
speed_m_s = 500.0
gamma_deg = -20.0
[atmosphere]
model = "mars_mean"
[[phases]]
name = "coast"
propulsion = "none"
[[phases.stop]]
altitude_below = 200.0
[landing]
engine = "rocket"
thrust_n = 1500000.0
isp_s = 370.0
"#;

/// The guided ignition fires before the latest-possible screen (it keeps a margin), its
/// predictor at the ignition stops the vehicle at least the margin above the ground, and a
/// later cycle would have been past the margin. The flight it ignites from is the one the
/// rule saw: the decision uses no later sample.
#[test]
fn guided_ignition_fires_at_the_altitude_margin_and_lands() {
    let guided = MissionConfig::from_toml(MISSION).unwrap();
    assert_eq!(guided.landing.as_ref().unwrap().ignition, Ignition::Guided);
    let g = guided.run(None).unwrap();
    let lg = g.landing.unwrap();
    assert!(lg.landed, "{}", lg.reason);
    assert!(
        [
            "altitude margin",
            "propellant minimum",
            "feasibility margin"
        ]
        .contains(&lg.ignition_rule.as_str()),
        "{}",
        lg.ignition_rule
    );
    let mut latest = guided.clone();
    latest.landing.as_mut().unwrap().ignition = Ignition::Latest;
    let l = latest.run(None).unwrap().landing.unwrap();
    assert!(
        lg.start_altitude_m > l.start_altitude_m + 100.0,
        "guided {:.0} m vs latest {:.0} m",
        lg.start_altitude_m,
        l.start_altitude_m
    );
    // the trajectory up to ignition is the coast flown without a landing: the rule cut it,
    // it did not change it
    let mut coast = guided.clone();
    coast.landing = None;
    let c = coast.run(None).unwrap();
    let ign = g
        .trajectory
        .samples
        .iter()
        .position(|s| s.phase == 1)
        .unwrap()
        - 1;
    assert_eq!(g.trajectory.samples[ign], c.trajectory.samples[ign]);
}

/// The closed-loop re-solves' looser tolerances (drag 1e-2 m/s², gap 1e-6) and the ignition
/// predictions on 10 intervals fly the landing the tight settings fly (every re-solve at the
/// first plan's 1e-3 m/s² and 1e-8, predictions on the flown plans' 40 intervals): the same
/// ignition rule and state, the propellant within 0.1 %, fewer SOCPs.
#[test]
fn looser_resolve_tolerances_and_coarse_predictions_fly_the_same_landing() {
    let loose = MissionConfig::from_toml(MISSION).unwrap();
    let mut tight = loose.clone();
    {
        let o = &mut tight.landing.as_mut().unwrap().options;
        o.resolve_drag_tol_m_s2 = 1e-3;
        o.resolve_solver_tol = 1e-8;
        o.ignition_prediction_nodes = o.guidance_nodes;
    }
    let l = loose.run(None).unwrap().landing.unwrap();
    let t = tight.run(None).unwrap().landing.unwrap();
    assert!(l.landed && t.landed, "{} / {}", l.reason, t.reason);
    assert_eq!(l.ignition_rule, t.ignition_rule);
    assert!((l.start_altitude_m - t.start_altitude_m).abs() < 1e-6);
    let rel = (l.propellant_kg - t.propellant_kg).abs() / t.propellant_kg;
    assert!(
        rel < 1e-3,
        "propellant {:.2} kg loose vs {:.2} kg tight",
        l.propellant_kg,
        t.propellant_kg
    );
    assert!(
        l.socp_solves < t.socp_solves,
        "{} SOCPs loose vs {} tight",
        l.socp_solves,
        t.socp_solves
    );
}

/// Every reason the failure taxonomy is meant to recognise is recognised.
#[test]
fn failure_reasons_are_classified() {
    use FailureCause as C;
    for (reason, first, ingest, want) in [
        (
            "guidance infeasible: cannot land from 3 m",
            false,
            false,
            C::GuidanceInfeasible,
        ),
        (
            "propellant exhausted: the stored oxidizer ran out 40 m above the ground",
            false,
            false,
            C::PropellantExhausted,
        ),
        (
            "touchdown too fast: 3.1 m/s vertical",
            false,
            false,
            C::TouchdownTooFast,
        ),
        (
            "the landing ended 3.0 m above the ground",
            false,
            false,
            C::StalledAboveGround,
        ),
        (
            "still 4.0 m above the ground 60 s after the plan ended",
            false,
            false,
            C::StalledAboveGround,
        ),
        (
            "no feasible ignition: the flight ended in phase",
            false,
            false,
            C::NoFeasibleIgnition,
        ),
        (
            "no landing: a full-thrust burn from the first state",
            false,
            false,
            C::NoFeasibleIgnition,
        ),
        (
            "no landing: the flight ended in phase \"hypersonic\" by ground",
            true,
            false,
            C::StagingNeverTriggered,
        ),
        (
            "no landing: the flight ended in phase \"ingestion\" by ground",
            false,
            true,
            C::GroundWhileIngesting,
        ),
        (
            "the flight time limit was reached during the landing",
            false,
            false,
            C::TimeLimit,
        ),
        (
            "invalid dispersed input: mass",
            false,
            false,
            C::InvalidInput,
        ),
        ("flight failed: integrator", false, false, C::FlightError),
    ] {
        assert_eq!(
            FailureCause::classify(reason, first, ingest),
            want,
            "{reason}"
        );
        assert_eq!(FailureCause::from_name(want.name()), Some(want));
    }
}

/// A fuel-optimal plan arrives along its path at full deceleration, so a velocity
/// under-estimate of 0.5 % (the vehicle reaches the ground ~0.1 s early) touches down with
/// the horizontal speed it had not yet shed. With the terminal vertical descent and the plan
/// tracking (the defaults) the error goes into the vertical speed and the vehicle lands.
#[test]
fn terminal_vertical_descent_absorbs_a_velocity_underestimate() {
    let atm = LayeredExponential::mars_mean();
    let f = flight(&atm);
    let y = state(&f, 3000.0, 300.0, -30.0);
    let engine = LandingEngine::rocket(1.2e6, 370.0, 0.4).unwrap();
    let k = Knowledge {
        atmosphere: None,
        navigation: NavigationError {
            altitude_fraction: 0.0,
            velocity_fraction: [-0.005; 3],
        },
    };
    let fly = |opts: &LandingOptions| {
        Lander {
            flight: &f,
            knowledge: &k,
            engine: &engine,
            carried_min_mass_kg: 20e3,
            opts,
        }
        .fly(&y, 0.0, 600.0)
        .unwrap()
    };
    let opts = LandingOptions::default();
    let l = fly(&opts);
    assert!(l.landed, "{}", l.reason);
    assert!(
        l.touchdown_horizontal_m_s < 0.5 * opts.touchdown_horizontal_m_s,
        "horizontal touchdown {} m/s",
        l.touchdown_horizontal_m_s
    );
    assert_eq!(l.plans_without_vertical_descent, 0);
    let open = fly(&LandingOptions {
        vertical_descent_fraction: 0.0,
        tracking_bandwidth_rad_s: 0.0,
        ..opts
    });
    // measured: 0.07 m/s with the defaults, 1.32 m/s (touchdown too fast) without
    assert!(
        !open.landed && open.touchdown_horizontal_m_s > opts.touchdown_horizontal_m_s,
        "without the vertical descent: {} m/s horizontal ({})",
        open.touchdown_horizontal_m_s,
        open.reason
    );
}

/// The landing engine is armed once the entry phase has ended: a flight whose staging trigger never
/// fires (here an altitude below the ground) is not landed by lighting
/// the engine in the entry phase, with either ignition rule.
#[test]
fn no_ignition_before_the_last_phase() {
    let cfg = MISSION.replace(
        "[[phases]]\nname = \"coast\"",
        "[[phases]]\nname = \"entry\"\npropulsion = \"none\"\n[[phases.stop]]\n\
         altitude_below = -10.0\n[[phases]]\nname = \"coast\"",
    );
    let m = MissionConfig::from_toml(&cfg).unwrap();
    assert_eq!(m.phases.len(), 2);
    for ignition in [Ignition::Guided, Ignition::Latest] {
        let mut c = m.clone();
        c.landing.as_mut().unwrap().ignition = ignition;
        let r = c.run(None).unwrap();
        assert_eq!(r.trajectory.last().phase, 0, "{ignition:?}");
        let l = r.landing.unwrap();
        assert!(!l.landed, "{ignition:?}");
        assert!(
            l.reason.contains("before staging"),
            "{ignition:?}: {}",
            l.reason
        );
    }
    // the same flight with its trigger reached lands
    let ok =
        MissionConfig::from_toml(&cfg.replace("altitude_below = -10.0", "altitude_below = 6000.0"))
            .unwrap()
            .run(None)
            .unwrap();
    let l = ok.landing.unwrap();
    assert!(l.landed, "{}", l.reason);
}

#[test]
fn an_altitude_floor_fires_only_once_armed_by_mach() {
    use absrp_traj::sim::{Phase, Propulsion, Stop};
    let atm = LayeredExponential::mars_mean();
    let f = flight(&atm);
    let ic = Initial {
        altitude_m: 20e3,
        latitude_rad: 0.2,
        longitude_rad: 0.4,
        speed_m_s: 1500.0,
        gamma_rad: (-30f64).to_radians(),
        heading_rad: 1.3,
        // β ≈ 40 kg/m²: slows through Mach 2 below 8 km
        mass_kg: 5e3,
    };
    let fly = |stop: Stop| {
        let phases = [Phase {
            name: "entry".into(),
            propulsion: Propulsion::None,
            bank: None,
            stops: vec![stop],
        }];
        f.fly(&ic, &phases, 2000.0).unwrap()
    };
    // the same steep ballistic entry: a plain floor fires at 8 km whatever the Mach number
    let plain = fly(Stop::AltitudeBelow(8000.0));
    let at_plain = plain.last();
    assert!((at_plain.altitude_m - 8000.0).abs() < 1.0);
    assert!(at_plain.mach > 2.0, "Mach {}", at_plain.mach);
    // armed below Mach 2: it passes 8 km supersonic and fires once the Mach number falls to 2
    let armed = fly(Stop::Floor {
        altitude_m: 8000.0,
        armed_below_mach: 2.0,
    });
    let e = armed.last();
    println!("{:?} at {} m Mach {}", armed.events, e.altitude_m, e.mach);
    assert_eq!(
        armed
            .events
            .last()
            .and_then(|r| r.stop)
            .map(|s| s.to_string()),
        Some("altitude floor 8000 m (armed below Mach 2)".to_string())
    );
    assert!(
        e.altitude_m < 8000.0 && (e.mach - 2.0).abs() < 1e-3,
        "{} m Mach {}",
        e.altitude_m,
        e.mach
    );
    // armed far above the flown Mach numbers it is the plain floor
    let always = fly(Stop::Floor {
        altitude_m: 8000.0,
        armed_below_mach: 50.0,
    });
    assert!((always.last().t_s - at_plain.t_s).abs() < 1e-6);
}

/// A staging below the last phase's floor: the last phase ends where it begins, before it logs
/// a sample. The landing is armed (staging did fire) and ignites at the handover state, never
/// back in the entry and never as "before staging".
#[test]
fn a_last_phase_that_ends_at_once_ignites_at_the_handover() {
    let cfg = MISSION
        .replace(
            "[[phases]]\nname = \"coast\"",
            "[[phases]]\nname = \"entry\"\npropulsion = \"none\"\n[[phases.stop]]\n\
             altitude_below = 6000.0\n[[phases]]\nname = \"coast\"",
        )
        .replace("altitude_below = 200.0", "altitude_below = 7000.0");
    let r = MissionConfig::from_toml(&cfg).unwrap().run(None).unwrap();
    let l = r.landing.unwrap();
    assert!(!l.reason.contains("before staging"), "{}", l.reason);
    assert!(
        (l.start_altitude_m - 6000.0).abs() < 1.0,
        "ignited at {} m",
        l.start_altitude_m
    );
    assert!(l.landed, "{}", l.reason);
}
