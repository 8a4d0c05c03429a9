//! Landing guidance against independent solutions: the 1-D vertical bang-bang optimum by
//! shooting on the switch time, monotonicity in the thrust bound, free versus pinpoint
//! landing, drag, and the tightness of the relaxation at every node of every solve.

use absrp_traj::atmosphere::Exponential;
use absrp_traj::guidance::{
    reflow, solve, solve_fixed_final_time, GuidanceDrag, GuidanceSettings, GuidanceSolution,
    LandingProblem,
};
use absrp_traj::TrajError;

const G_MARS: f64 = 3.711;
const G0: f64 = 9.80665;

fn vertical(h: f64, vz: f64) -> LandingProblem<'static> {
    LandingProblem {
        mass_kg: 10_000.0,
        min_mass_kg: 5_000.0,
        position_m: [0.0, 0.0, h],
        velocity_m_s: [0.0, 0.0, vz],
        gravity_m_s2: G_MARS,
        thrust_min_n: 0.3 * 92_750.0,
        thrust_max_n: 92_750.0,
        isp_s: 300.0,
        pointing_max_rad: std::f64::consts::FRAC_PI_2,
        drag: None,
        target_m: None,
        glide_slope_rad: None,
        vertical_descent_fraction: 0.0,
        t_f_hint_s: None,
    }
}

/// The relaxation is lossless: ‖u‖ = σ at every node (to the solver's tolerance).
fn assert_tight(s: &GuidanceSolution) {
    assert!(
        s.relaxation_gap < 1e-4,
        "relaxation gap {:.2e} (status {})",
        s.relaxation_gap,
        s.status
    );
}

/// Vertical flight with thrust `t_n` for `dt`, RK4 with 1 ms steps: (h, v, m).
fn burn(mut y: [f64; 3], t_n: f64, dt: f64, isp: f64) -> [f64; 3] {
    let f = |y: [f64; 3]| [y[1], t_n / y[2] - G_MARS, -t_n / (G0 * isp)];
    let n = (dt / 1e-3).ceil().max(1.0) as usize;
    let h = dt / n as f64;
    for _ in 0..n {
        let k1 = f(y);
        let add =
            |a: [f64; 3], b: [f64; 3], s: f64| [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]];
        let k2 = f(add(y, k1, 0.5 * h));
        let k3 = f(add(y, k2, 0.5 * h));
        let k4 = f(add(y, k3, h));
        for c in 0..3 {
            y[c] += h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
        }
    }
    y
}

/// Time at full thrust that brings the vertical speed to zero (bisection).
fn stop_time(y: [f64; 3], t_max: f64, isp: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 200.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if burn(y, t_max, mid, isp)[1] < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The min-then-max optimum: the switch time at which the full-thrust stop ends on the ground.
fn bang_bang_fuel(p: &LandingProblem) -> f64 {
    let y0 = [p.position_m[2], p.velocity_m_s[2], p.mass_kg];
    let h_end = |ts: f64| {
        let y1 = burn(y0, p.thrust_min_n, ts, p.isp_s);
        let t2 = stop_time(y1, p.thrust_max_n, p.isp_s);
        (burn(y1, p.thrust_max_n, t2, p.isp_s)[0], t2)
    };
    let (mut lo, mut hi) = (0.0, 100.0);
    assert!(
        h_end(lo).0 > 0.0,
        "full thrust from the start must stop above ground"
    );
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if h_end(mid).0 > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let ts = 0.5 * (lo + hi);
    let t2 = h_end(ts).1;
    (p.thrust_min_n * ts + p.thrust_max_n * t2) / (G0 * p.isp_s)
}

#[test]
fn vertical_landing_matches_the_bang_bang_optimum() {
    for (h, vz) in [(2000.0, -100.0), (1500.0, -110.0), (3000.0, -60.0)] {
        // thrust held vertical: the 1-D problem of the shooting solution
        let mut p = vertical(h, vz);
        p.pointing_max_rad = 0.0;
        let exact = bang_bang_fuel(&p);
        let s = solve(&p, &GuidanceSettings::default()).unwrap();
        assert_tight(&s);
        let err = (s.propellant_kg - exact) / exact;
        println!(
            "h {h} v {vz}: SOCP {:.2} kg (t_f {:.2} s, {} SOCPs), shooting {exact:.2} kg, {:+.3} %",
            s.propellant_kg,
            s.t_f_s,
            s.socp_solves,
            100.0 * err
        );
        // N = 40 intervals cannot place the switch exactly: the discrete optimum is within
        // 0.5 % of the continuous one, never below it by more than the integration error
        assert!(err.abs() < 5e-3, "fuel error {:.3} %", 100.0 * err);
        let last = s.nodes.last().unwrap();
        assert!(last.position_m[2].abs() < 1e-3 && last.velocity_m_s[2].abs() < 1e-3);
        assert!(s.nodes.iter().all(|n| n.position_m[2] > -1e-3));
    }
}

fn divert(t_max: f64, target: Option<[f64; 2]>) -> LandingProblem<'static> {
    LandingProblem {
        mass_kg: 10_000.0,
        min_mass_kg: 4_000.0,
        position_m: [0.0, 0.0, 2500.0],
        velocity_m_s: [120.0, 0.0, -80.0],
        gravity_m_s2: G_MARS,
        thrust_min_n: 25_000.0,
        thrust_max_n: t_max,
        isp_s: 300.0,
        pointing_max_rad: 75f64.to_radians(),
        drag: None,
        target_m: target,
        glide_slope_rad: None,
        vertical_descent_fraction: 0.0,
        t_f_hint_s: None,
    }
}

#[test]
fn planar_divert_fuel_falls_with_thrust_and_free_beats_pinpoint() {
    let set = GuidanceSettings::default();
    let mut prev = f64::INFINITY;
    for t_max in [80e3, 100e3, 130e3, 170e3] {
        let s = solve(&divert(t_max, None), &set).unwrap();
        assert_tight(&s);
        println!(
            "T_max {t_max}: {:.2} kg in {:.2} s",
            s.propellant_kg, s.t_f_s
        );
        assert!(
            s.propellant_kg < prev + 1e-6,
            "fuel must fall as T_max grows"
        );
        prev = s.propellant_kg;
    }
    let free = solve(&divert(100e3, None), &set).unwrap();
    let x_free = free.nodes.last().unwrap().position_m[0];
    for x in [0.0, 500.0, x_free + 300.0, x_free - 300.0] {
        let s = solve(&divert(100e3, Some([x, 0.0])), &set).unwrap();
        assert_tight(&s);
        let end = s.nodes.last().unwrap().position_m;
        assert!((end[0] - x).abs() < 1e-2 && end[1].abs() < 1e-2);
        println!(
            "target {x:.0} m: {:.2} kg (free {:.2} kg)",
            s.propellant_kg, free.propellant_kg
        );
        assert!(free.propellant_kg <= s.propellant_kg + 1e-3 * free.propellant_kg);
    }
}

#[test]
fn drag_lowers_the_fuel_of_a_descending_vehicle() {
    let atm = Exponential {
        rho0_kg_m3: 0.0159,
        scale_height_m: 11_100.0,
        t_k: 210.0,
    };
    let mut p = divert(100e3, None);
    p.velocity_m_s = [150.0, 0.0, -120.0];
    let set = GuidanceSettings::default();
    let no = solve(&p, &set).unwrap();
    p.drag = Some(GuidanceDrag {
        cd_area_m2: 1.4 * 20.0,
        atmosphere: &atm,
    });
    let yes = solve(&p, &set).unwrap();
    assert_tight(&no);
    assert_tight(&yes);
    println!(
        "no drag {:.2} kg, drag {:.2} kg ({} drag iterations, residual {:.1e})",
        no.propellant_kg, yes.propellant_kg, yes.drag_iterations, yes.drag_residual_m_s2
    );
    assert!(yes.propellant_kg < no.propellant_kg);
    assert!(yes.drag_residual_m_s2 <= set.drag_tol_m_s2);
    // the plan flown open loop with the true drag arrives on the ground, nearly at rest
    let r = reflow(&p, &yes);
    println!("re-flown: {r:?}");
    assert!(
        r.altitude_m.abs() < 1.0,
        "altitude at t_f {:.2} m",
        r.altitude_m
    );
    assert!(r.vertical_speed_m_s.abs() <= 2.0 && r.horizontal_speed_m_s <= 1.0);
    assert!((r.propellant_kg - yes.propellant_kg).abs() < 1e-2 * yes.propellant_kg);
}

#[test]
fn impossible_landings_are_reported_as_infeasible() {
    // too fast, too low, weak engine
    let mut p = vertical(100.0, -200.0);
    p.thrust_max_n = 50e3;
    p.thrust_min_n = 10e3;
    match solve(&p, &GuidanceSettings::default()) {
        Err(TrajError::LandingInfeasible(m)) => assert!(m.contains("no landing")),
        other => panic!("expected infeasible, got {other:?}"),
    }
    // bad input is an input error, not infeasibility
    let mut p = vertical(1000.0, -50.0);
    p.isp_s = -1.0;
    assert!(matches!(
        solve(&p, &GuidanceSettings::default()),
        Err(TrajError::InvalidInput { field: "isp_s", .. })
    ));
}

/// A free landing is solved in the vertical plane of its velocity, a pinpoint one in 3-D: the
/// plane may be turned, and a pinpoint landing at the free landing point costs the same.
#[test]
fn planar_and_full_layouts_agree() {
    let set = GuidanceSettings::default();
    let along_x = solve(&divert(100e3, None), &set).unwrap();
    let mut turned = divert(100e3, None);
    let (s30, c30) = 30f64.to_radians().sin_cos();
    turned.velocity_m_s = [120.0 * c30, 120.0 * s30, -80.0];
    turned.position_m = [200.0, -50.0, 2500.0];
    let t = solve(&turned, &set).unwrap();
    let rel = (t.propellant_kg - along_x.propellant_kg).abs() / along_x.propellant_kg;
    assert!(rel < 1e-6, "turned plane changes the fuel by {rel:.1e}");
    let ex = along_x.nodes.last().unwrap().position_m;
    let et = t.nodes.last().unwrap().position_m;
    let want = [200.0 + ex[0] * c30, -50.0 + ex[0] * s30];
    assert!((et[0] - want[0]).abs() < 1e-3 * ex[0] && (et[1] - want[1]).abs() < 1e-3 * ex[0]);
    // the plan's horizontal path follows its velocity (integrated after the solve)
    for w in t.nodes.windows(2) {
        let dt = w[1].t_s - w[0].t_s;
        let mid = 0.5 * (w[0].velocity_m_s[1] + w[1].velocity_m_s[1]);
        assert!(
            (w[1].position_m[1] - w[0].position_m[1] - mid * dt).abs()
                < 0.05 * mid.abs() * dt + 0.5
        );
    }
    let mut pin = turned;
    pin.target_m = Some([et[0], et[1]]);
    let p3 = solve_fixed_final_time(&pin, &set, t.t_f_s)
        .unwrap()
        .unwrap();
    let rel = (p3.propellant_kg - t.propellant_kg).abs() / t.propellant_kg;
    assert!(
        rel < 1e-5,
        "3-D pinpoint at the free landing point differs by {rel:.1e}"
    );
}

/// The derivative of the propellant with t_f from the duals equals a central difference.
#[test]
fn propellant_derivative_matches_finite_difference() {
    let set = GuidanceSettings::default();
    let p = divert(100e3, None);
    let best = solve(&p, &set).unwrap();
    for k in [0.97, 1.1, 1.4] {
        let t = best.t_f_s * k;
        let at = |t: f64| solve_fixed_final_time(&p, &set, t).unwrap().unwrap();
        let h = 1e-3 * t;
        let fd = (at(t + h).propellant_kg - at(t - h).propellant_kg) / (2.0 * h);
        let g = at(t).dprop_dtf_kg_s;
        println!("t_f {t:.2} s: duals {g:.4} kg/s, difference {fd:.4} kg/s");
        assert!((g - fd).abs() < 0.01 * fd.abs() + 1e-3, "{g} against {fd}");
    }
}

/// No final time near the one found lands with less propellant (a scan at full resolution).
#[test]
fn search_finds_the_least_propellant() {
    let set = GuidanceSettings::default();
    for p in [
        divert(100e3, None),
        divert(170e3, None),
        vertical(2000.0, -100.0),
    ] {
        let s = solve(&p, &set).unwrap();
        let scan = (-10..=10)
            .filter_map(|i| {
                let t = s.t_f_s * (1.0 + 0.005 * i as f64);
                solve_fixed_final_time(&p, &set, t)
                    .unwrap()
                    .map(|x| x.propellant_kg)
            })
            .fold(f64::INFINITY, f64::min);
        println!(
            "search {:.3} kg at {:.3} s ({} SOCPs), scan ±5 % {scan:.3} kg",
            s.propellant_kg, s.t_f_s, s.socp_solves
        );
        assert!(s.propellant_kg <= scan * (1.0 + 1e-3));
    }
}

/// A closed-loop re-solve whose hint lies just below a narrow feasible window (ABSRP on
/// stored oxidizer short of propellant, from a sized slender design's landing): the scan
/// finds the window instead of stepping over it.
#[test]
fn hinted_resolve_finds_a_narrow_window() {
    let atm = absrp_traj::TableAtmosphere::mars_gram_mean();
    let p = LandingProblem {
        mass_kg: 90_084.7,
        min_mass_kg: 69_811.4,
        position_m: [0.0, 0.0, 3828.3],
        velocity_m_s: [344.25, 265.82, -165.24],
        gravity_m_s2: 3.7195,
        thrust_min_n: 447_504.9,
        thrust_max_n: 1_076_869.3,
        isp_s: 232.16,
        pointing_max_rad: std::f64::consts::FRAC_PI_2,
        drag: Some(GuidanceDrag {
            cd_area_m2: 134.54,
            atmosphere: &atm,
        }),
        target_m: None,
        glide_slope_rad: None,
        vertical_descent_fraction: 0.0,
        t_f_hint_s: Some(39.9),
    };
    let set = GuidanceSettings::default();
    // the window: no landing at the hint, one a little later, none much later
    assert!(solve_fixed_final_time(&p, &set, 39.9).unwrap().is_none());
    assert!(solve_fixed_final_time(&p, &set, 42.0).unwrap().is_some());
    assert!(solve_fixed_final_time(&p, &set, 39.9 * 1.5)
        .unwrap()
        .is_none());
    let s = solve(&p, &set).unwrap();
    assert_tight(&s);
    println!(
        "t_f {:.2} s, {:.0} kg, {} SOCPs",
        s.t_f_s, s.propellant_kg, s.socp_solves
    );
    assert!(s.t_f_s > 39.9 && s.t_f_s < 45.0);
    // a hint is searched near itself only: from half the time to go no landing is found
    // there, and the unhinted search (the closed loop's second pass) still finds it
    let far = LandingProblem {
        t_f_hint_s: Some(0.5 * 39.9),
        ..p
    };
    match solve(&far, &set) {
        Err(absrp_traj::TrajError::LandingInfeasible(why)) => {
            assert!(why.contains("every final time"), "{why}")
        }
        other => panic!("a hint far from every landing must report none, got {other:?}"),
    }
    let unhinted = solve(
        &LandingProblem {
            t_f_hint_s: None,
            ..far
        },
        &set,
    )
    .unwrap();
    assert!((unhinted.propellant_kg - s.propellant_kg).abs() < 1e-3 * s.propellant_kg);
}
