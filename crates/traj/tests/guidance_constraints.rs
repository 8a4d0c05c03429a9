//! Constraints of the landing guidance beyond the thrust bounds: the glide slope holds at
//! every node (and binds where the unconstrained plan breaks it), the terminal vertical
//! descent has no horizontal velocity, and the plan's reference state between nodes is the
//! exact integral of its first-order hold.

use absrp_traj::guidance::{solve, GuidanceSettings, GuidanceSolution, LandingProblem};

const G_MARS: f64 = 3.711;

/// A pinpoint divert 3 km downrange and 1.5 km cross-range from 2.5 km altitude, descending
/// at 90 m/s: the fuel-optimal path dips ~10 m below a 35° cone about the site.
fn divert() -> LandingProblem<'static> {
    LandingProblem {
        mass_kg: 10_000.0,
        min_mass_kg: 4_000.0,
        position_m: [0.0, 0.0, 2500.0],
        velocity_m_s: [100.0, 0.0, -90.0],
        gravity_m_s2: G_MARS,
        thrust_min_n: 25_000.0,
        thrust_max_n: 100e3,
        isp_s: 300.0,
        pointing_max_rad: 75f64.to_radians(),
        drag: None,
        target_m: Some([3000.0, 1500.0]),
        glide_slope_rad: None,
        vertical_descent_fraction: 0.0,
        t_f_hint_s: None,
    }
}

/// Largest depth below the cone of elevation `gs` about the landing site, m (≤ 0: above).
fn depth_below_cone(s: &GuidanceSolution, gs: f64) -> f64 {
    let site = s.nodes.last().unwrap().position_m;
    s.nodes
        .iter()
        .map(|n| {
            let d =
                ((n.position_m[0] - site[0]).powi(2) + (n.position_m[1] - site[1]).powi(2)).sqrt();
            gs.tan() * d - n.position_m[2]
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn the_glide_slope_holds_at_every_node_and_costs_propellant() {
    let set = GuidanceSettings::default();
    let gs = 35f64.to_radians();
    let free = solve(&divert(), &set).unwrap();
    // the unconstrained divert dips below the cone (measured: 10.0 m)
    let dip = depth_below_cone(&free, gs);
    assert!(
        dip > 1.0,
        "the unconstrained plan stays above the cone ({dip:.2} m)"
    );
    let cone = solve(
        &LandingProblem {
            glide_slope_rad: Some(gs),
            ..divert()
        },
        &set,
    )
    .unwrap();
    let d = depth_below_cone(&cone, gs);
    assert!(d < 1e-3, "{d} m below the cone");
    assert!(cone.propellant_kg >= free.propellant_kg * (1.0 - 1e-6));
    let end = cone.nodes.last().unwrap().position_m;
    assert!((end[0] - 3000.0).abs() < 1e-3 && (end[1] - 1500.0).abs() < 1e-3);
    // a free landing site under a glide slope: the cone moves with the site
    let mut free_site = divert();
    free_site.target_m = None;
    free_site.glide_slope_rad = Some(60f64.to_radians());
    let s = solve(&free_site, &set).unwrap();
    assert!(depth_below_cone(&s, 60f64.to_radians()) < 1e-3);
    let unconstrained = solve(
        &LandingProblem {
            glide_slope_rad: None,
            ..free_site
        },
        &set,
    )
    .unwrap();
    assert!(
        depth_below_cone(&unconstrained, 60f64.to_radians()) > 1.0,
        "the 60° cone must bind for the test to mean anything"
    );
    assert!(s.propellant_kg > unconstrained.propellant_kg);
}

#[test]
fn a_glide_slope_the_start_is_below_is_infeasible_and_out_of_range_is_refused() {
    let set = GuidanceSettings::default();
    // 2.5 km high and 3.35 km from the site: elevation 36.7°, below a 45° cone
    let below = LandingProblem {
        glide_slope_rad: Some(45f64.to_radians()),
        ..divert()
    };
    assert!(solve(&below, &set).is_err());
    let bad = LandingProblem {
        glide_slope_rad: Some(90f64.to_radians()),
        ..divert()
    };
    let e = solve(&bad, &set).unwrap_err().to_string();
    assert!(e.contains("glide_slope_deg"), "{e}");
}

#[test]
fn the_terminal_vertical_descent_has_no_horizontal_velocity() {
    let set = GuidanceSettings::default();
    let mut p = divert();
    p.target_m = None;
    p.vertical_descent_fraction = 0.1;
    let s = solve(&p, &set).unwrap();
    let n = s.nodes.len() - 1;
    // ⌈0.1 · 40⌉ + 1 = 5 nodes: the last 4 intervals
    for nd in &s.nodes[n - 4..] {
        let vh = (nd.velocity_m_s[0].powi(2) + nd.velocity_m_s[1].powi(2)).sqrt();
        assert!(vh < 1e-4, "node at {:.2} s: {vh} m/s horizontal", nd.t_s);
        assert!(
            nd.velocity_m_s[2] <= 1e-6,
            "climbing in the vertical descent"
        );
    }
    let before = &s.nodes[n - 5];
    assert!((before.velocity_m_s[0].powi(2) + before.velocity_m_s[1].powi(2)).sqrt() > 0.1);
    let plain = solve(
        &LandingProblem {
            vertical_descent_fraction: 0.0,
            ..p
        },
        &set,
    )
    .unwrap();
    assert!(s.propellant_kg > plain.propellant_kg);
}

#[test]
fn the_reference_state_integrates_the_plan() {
    let s = solve(&divert(), &GuidanceSettings::default()).unwrap();
    // at the nodes: the nodes themselves
    for (k, nd) in s.nodes.iter().enumerate().skip(1).take(s.nodes.len() - 2) {
        let (r, v) = s.reference_at(nd.t_s - 1e-12);
        for c in 0..3 {
            assert!(
                (r[c] - nd.position_m[c]).abs() < 1e-6 * 3000.0,
                "node {k} r{c}"
            );
            assert!(
                (v[c] - nd.velocity_m_s[c]).abs() < 1e-6 * 100.0,
                "node {k} v{c}"
            );
        }
    }
    // between nodes: the velocity's derivative is the planned acceleration
    let t = 0.37 * s.t_f_s;
    let h = 1e-4;
    let (_, v1) = s.reference_at(t - h);
    let (_, v2) = s.reference_at(t + h);
    let u = s.acceleration_at(t);
    for c in 0..3 {
        let g = if c == 2 { -G_MARS } else { 0.0 };
        let a = (v2[c] - v1[c]) / (2.0 * h);
        assert!(
            (a - u[c] - g).abs() < 1e-5,
            "component {c}: {a} vs {}",
            u[c] + g
        );
    }
}
