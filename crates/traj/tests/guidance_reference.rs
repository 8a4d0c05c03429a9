//! The landing guidance's free-final-time solve against tightly solved references: for each
//! case the reference is this file's own brute-force optimum at the full interval count — a
//! scan of fixed-final-time solves over ±40 % of the solver's t_f in 1 % steps, then golden
//! section on the best bracket to 10⁻⁵ of t_f (drag converged at every trial). The solve must be
//! within 0.1 % of it (the target), on vertical, planar, heavy, drag, high-T/W,
//! pinpoint-with-cross-range and near-infeasible cases. (A glide-slope constraint is not yet
//! in the guidance.) Run with `cargo test --release -p absrp-traj --test guidance_reference
//! -- --nocapture` to print the table.

use absrp_traj::atmosphere::Exponential;
use absrp_traj::guidance::{
    solve, solve_fixed_final_time, GuidanceDrag, GuidanceSettings, LandingProblem,
};

const G_MARS: f64 = 3.711;

fn base() -> LandingProblem<'static> {
    LandingProblem {
        mass_kg: 10_000.0,
        min_mass_kg: 4_000.0,
        position_m: [0.0, 0.0, 2500.0],
        velocity_m_s: [120.0, 0.0, -80.0],
        gravity_m_s2: G_MARS,
        thrust_min_n: 25_000.0,
        thrust_max_n: 100e3,
        isp_s: 300.0,
        pointing_max_rad: 75f64.to_radians(),
        drag: None,
        target_m: None,
        glide_slope_rad: None,
        vertical_descent_fraction: 0.0,
        t_f_hint_s: None,
    }
}

/// Propellant at a fixed t_f (infinite when no landing arrives then).
fn at(p: &LandingProblem, set: &GuidanceSettings, t: f64) -> f64 {
    solve_fixed_final_time(p, set, t)
        .unwrap()
        .map_or(f64::INFINITY, |s| s.propellant_kg)
}

/// The reference optimum (module docs): (t_f, propellant).
fn reference(p: &LandingProblem, set: &GuidanceSettings, t0: f64) -> (f64, f64) {
    let grid: Vec<(f64, f64)> = (-40..=40)
        .map(|i| {
            let t = t0 * (1.0 + 0.01 * i as f64);
            (t, at(p, set, t))
        })
        .collect();
    let k = (0..grid.len())
        .min_by(|&a, &b| grid[a].1.total_cmp(&grid[b].1))
        .unwrap();
    let (mut a, mut b) = (
        grid[k.saturating_sub(1)].0,
        grid[(k + 1).min(grid.len() - 1)].0,
    );
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (at(p, set, c), at(p, set, d));
    while b - a > 1e-5 * t0 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = at(p, set, c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = at(p, set, d);
        }
    }
    [(c, fc), (d, fd), grid[k]]
        .into_iter()
        .min_by(|x, y| x.1.total_cmp(&y.1))
        .unwrap()
}

#[test]
fn free_final_time_is_within_a_tenth_of_a_percent_of_the_reference() {
    let atm = Exponential {
        rho0_kg_m3: 0.0159,
        scale_height_m: 11_100.0,
        t_k: 210.0,
    };
    let set = GuidanceSettings::default();
    let mut cases: Vec<(&str, LandingProblem)> = Vec::new();
    let mut vertical = base();
    vertical.velocity_m_s = [0.0, 0.0, -100.0];
    vertical.position_m = [0.0, 0.0, 2000.0];
    cases.push(("vertical", vertical));
    cases.push(("planar divert", base()));
    let mut heavy = base();
    heavy.mass_kg = 20_000.0;
    heavy.min_mass_kg = 9_000.0;
    heavy.thrust_max_n = 120e3;
    cases.push(("heavy (T/W 1.6)", heavy));
    let mut drag = base();
    drag.velocity_m_s = [150.0, 0.0, -120.0];
    drag.drag = Some(GuidanceDrag {
        cd_area_m2: 1.4 * 20.0,
        atmosphere: &atm,
    });
    cases.push(("drag", drag));
    let mut high = base();
    high.thrust_max_n = 300e3;
    high.thrust_min_n = 60e3;
    cases.push(("high T/W (8)", high));
    let mut pinpoint = base();
    pinpoint.velocity_m_s = [120.0, 40.0, -80.0];
    pinpoint.target_m = Some([1500.0, -600.0]);
    cases.push(("pinpoint with cross-range", pinpoint));
    // a 3 km downrange + 1.5 km cross-range divert under a 35° glide slope (binding: the
    // unconstrained plan dips 10 m below it)
    let mut cone = base();
    cone.velocity_m_s = [100.0, 0.0, -90.0];
    cone.target_m = Some([3000.0, 1500.0]);
    cone.glide_slope_rad = Some(35f64.to_radians());
    cases.push(("pinpoint under a glide slope", cone));
    let mut free_cone = base();
    free_cone.glide_slope_rad = Some(60f64.to_radians());
    cases.push(("free under a glide slope", free_cone));
    let mut vd = base();
    vd.vertical_descent_fraction = 0.1;
    cases.push(("terminal vertical descent", vd));
    // just above the infeasibility edge: the lowest maximum thrust (1 % steps) that lands,
    // plus 1 %
    let mut edge = base();
    let mut t = 100e3;
    while solve(
        &LandingProblem {
            thrust_max_n: 0.99 * t,
            ..edge
        },
        &set,
    )
    .is_ok()
    {
        t *= 0.99;
    }
    edge.thrust_max_n = 1.01 * t;
    cases.push(("near-infeasible", edge));
    let coarse = GuidanceSettings {
        refine_final_time: false,
        ..set
    };
    println!(
        "case                            solve kg   ref kg   gap      t_f solve / ref  SOCPs  gap without the refinement"
    );
    for (name, p) in cases {
        let s = solve(&p, &set).unwrap();
        let (t_ref, m_ref) = reference(&p, &set, s.t_f_s);
        let gap = s.propellant_kg / m_ref - 1.0;
        let unrefined = solve(&p, &coarse).map_or(f64::NAN, |c| c.propellant_kg / m_ref - 1.0);
        println!(
            "{name:<30} {:>9.2} {:>9.2} {:>+8.1e}  {:>6.2} / {:>6.2} s  {:>5}  {unrefined:+.1e}",
            s.propellant_kg, m_ref, gap, s.t_f_s, t_ref, s.socp_solves
        );
        assert!(
            gap <= 1e-3,
            "{name}: {:.3} kg vs reference {m_ref:.3} kg",
            s.propellant_kg
        );
        // and the reference is a true optimum nearby: the solve cannot beat it by much
        assert!(
            gap >= -1e-4,
            "{name}: the reference search missed the optimum"
        );
    }
}
