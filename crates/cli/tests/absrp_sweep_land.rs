//! End-to-end: `absrp-sweep land` on the bundled example (JSON keys, a landing that the
//! re-flown integrator confirms), an impossible landing (exit 1, status "infeasible") and bad
//! input (exit 2, one line naming the field).

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_absrp-sweep"))
}

fn example() -> String {
    std::fs::read_to_string(format!(
        "{}/../../data/config/land_example.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

fn land(text: &str, json: bool) -> std::process::Output {
    let d = std::env::temp_dir().join(format!("absrp-land-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let p = d.join(format!("land-{k}.toml"));
    std::fs::write(&p, text).unwrap();
    let mut c = bin();
    c.args(["land", "--config"]).arg(&p);
    if json {
        c.arg("--json");
    }
    c.output().unwrap()
}

#[test]
fn land_example_solves_and_reflies_to_a_soft_touchdown() {
    let out = land(&example(), true);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["status"], "solved");
    let prop = j["propellant_kg"].as_f64().unwrap();
    assert!(prop > 0.0 && prop < 30_000.0, "{prop}");
    assert!(j["t_f_s"].as_f64().unwrap() > 0.0);
    assert!(j["reflown_touchdown_speed_m_s"].as_f64().unwrap() < 1.0);
    assert!(j["relaxation_gap"].as_f64().unwrap() < 1e-4);
    assert!(j["socp_solves"].as_u64().unwrap() > 0);
    // no drag costs more propellant from the same descending state
    let no_drag = land(
        &example().replace("cd_area_m2 = 111.8", "cd_area_m2 = 0.0"),
        true,
    );
    let k: serde_json::Value = serde_json::from_slice(&no_drag.stdout).unwrap();
    assert!(k["propellant_kg"].as_f64().unwrap() > prop);
    // text output
    let t = land(&example(), false);
    assert!(String::from_utf8_lossy(&t.stdout).contains("status: solved"));
}

/// A pinpoint landing with cross-range: the plan's last node is on the target, and a free
/// landing from the same state needs less propellant.
#[test]
fn pinpoint_landing_with_crossrange_ends_on_its_target() {
    let base = example().replace(
        "vertical_speed_m_s = -150.0   # positive up",
        "vertical_speed_m_s = -150.0\ncrossrange_speed_m_s = 40.0",
    );
    let free = land(&base, true);
    assert!(
        free.status.success(),
        "{}",
        String::from_utf8_lossy(&free.stderr)
    );
    let f: serde_json::Value = serde_json::from_slice(&free.stdout).unwrap();
    let pin = land(
        &base.replace(
            "# target_downrange_m = 5000.0   # pinpoint; default: free downrange",
            "target_downrange_m = 3000.0\ntarget_crossrange_m = -500.0",
        ),
        true,
    );
    assert!(
        pin.status.success(),
        "{}",
        String::from_utf8_lossy(&pin.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&pin.stdout).unwrap();
    let last = j["nodes"].as_array().unwrap().last().unwrap().clone();
    let (x, y) = (
        last["downrange_m"].as_f64().unwrap(),
        last["crossrange_m"].as_f64().unwrap(),
    );
    assert!(
        (x - 3000.0).abs() < 1.0 && (y + 500.0).abs() < 1.0,
        "ends at {x}, {y}"
    );
    assert!(j["propellant_kg"].as_f64().unwrap() > f["propellant_kg"].as_f64().unwrap());
}

/// A glide slope keeps every node above its cone about the (pinpoint) site and costs
/// propellant where it binds; an angle out of range is refused naming the key.
#[test]
fn glide_slope_keeps_the_plan_above_its_cone() {
    let pin = example().replace(
        "# target_downrange_m = 5000.0   # pinpoint; default: free downrange",
        "target_downrange_m = 1500.0\ntarget_crossrange_m = 750.0",
    );
    let solve = |text: &str| {
        let out = land(text, true);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let depth = |j: &serde_json::Value, gs_deg: f64| {
        let nodes = j["nodes"].as_array().unwrap();
        let site = nodes.last().unwrap();
        let (xs, ys) = (
            site["downrange_m"].as_f64().unwrap(),
            site["crossrange_m"].as_f64().unwrap(),
        );
        nodes
            .iter()
            .map(|n| {
                let d = (n["downrange_m"].as_f64().unwrap() - xs)
                    .hypot(n["crossrange_m"].as_f64().unwrap() - ys);
                gs_deg.to_radians().tan() * d - n["altitude_m"].as_f64().unwrap()
            })
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let free = solve(&pin);
    let gs = 40.0;
    assert!(
        depth(&free, gs) > 1.0,
        "the cone must bind: {}",
        depth(&free, gs)
    );
    let cone = solve(&pin.replace("[guidance]", &format!("[guidance]\nglide_slope_deg = {gs}")));
    assert!(
        depth(&cone, gs) < 1e-2,
        "{} m below the cone",
        depth(&cone, gs)
    );
    assert!(cone["propellant_kg"].as_f64().unwrap() > free["propellant_kg"].as_f64().unwrap());
    let bad = land(
        &pin.replace("[guidance]", "[guidance]\nglide_slope_deg = 95.0"),
        false,
    );
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("guidance.glide_slope_deg"), "{err}");
}

#[test]
fn impossible_landing_exits_1_as_infeasible() {
    let text = example()
        .replace("altitude_m = 3000.0", "altitude_m = 200.0")
        .replace("vertical_speed_m_s = -150.0", "vertical_speed_m_s = -300.0");
    let out = land(&text, true);
    assert_eq!(out.status.code(), Some(1));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["status"], "infeasible");
    assert!(!j["reason"].as_str().unwrap().is_empty());
}

#[test]
fn bad_land_input_names_the_field() {
    for (from, to, needle) in [
        ("isp_s = 370.0", "isp_s = -1.0", "engine.isp_s"),
        ("mass_kg = 80000.0", "mass_kg = 0.0", "vehicle.mass_kg"),
        // the vehicle's own key, not the propellant or the solver's min_mass_kg
        ("mass_kg = 80000.0", "mass_kg = -80000.0", "vehicle.mass_kg"),
        ("mass_kg = 80000.0", "mass_kg = 1e300", "vehicle.mass_kg"),
        // a refusal, not an "infeasible" NumericalError solve
        ("isp_s = 370.0", "isp_s = 1e-300", "engine.isp_s"),
        (
            "thrust_min_n = 480000.0",
            "thrust_min_n = 2.0e6",
            "engine.thrust_min_n",
        ),
        (
            "altitude_m = 3000.0",
            "altitude_m = -5.0",
            "state.altitude_m",
        ),
        (
            "scale_height_m = 11100.0",
            "scale_height_m = 0.0",
            "scale_height_m",
        ),
        ("[state]", "[state]\naltitude_ft = 3.0", "altitude_ft"),
    ] {
        let text = example().replace(from, to);
        assert_ne!(text, example());
        let out = land(&text, false);
        assert_eq!(out.status.code(), Some(2), "{needle}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{needle}: {err}");
        // numbers in exponent form, never hundreds of digits
        assert!(
            err.len() < 400 && !err.contains("0000000000"),
            "{needle}: {} bytes: {err}",
            err.len()
        );
    }
}
