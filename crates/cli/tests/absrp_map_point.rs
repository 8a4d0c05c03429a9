//! End-to-end: run the real `absrp-map point` binary.

use std::process::Command;

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_absrp-map"))
        .args(args)
        .output()
        .expect("binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn field(v: &serde_json::Value, path: &str) -> f64 {
    path.split('.')
        .fold(v, |v, k| &v[k])
        .as_f64()
        .unwrap_or_else(|| panic!("{path} missing"))
}

/// The example; CEA: Tc 2344.51 K, c* 940.31 m/s, ṁ/A 1063.48, I_SP 188.15 s.
#[test]
fn point_json_matches_cea() {
    let (code, out, err) = run(&[
        "point", "--of", "4", "--p-comb", "1e6", "--p-exp", "1e3", "--t-fuel", "298.15", "--t-ox",
        "200", "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!((field(&v, "chamber.t_k") - 2344.51).abs() < 0.003 * 2344.51);
    assert!((field(&v, "chamber.condensed_mass_fraction") - 0.3316).abs() < 0.005);
    assert!((field(&v, "throat.mdot_per_area_kg_m2s") - 1063.48).abs() < 0.005 * 1063.48);
    assert!(field(&v, "exit.t_k") < field(&v, "throat.t_k"));
    assert!((field(&v, "isp_s") - 188.15).abs() < 0.005 * 188.15);
    assert!((field(&v, "isp_eff_s") - 5.0 * field(&v, "isp_s")).abs() < 1e-9);
    assert!((field(&v, "cstar_m_s") - 940.31).abs() < 0.005 * 940.31);
    assert_eq!(v["converged"], serde_json::Value::Bool(true));
    assert!(v["chamber"]["composition"]["CO2"].as_f64().unwrap() > 0.3);
}

#[test]
fn point_table_and_options() {
    let (code, out, err) = run(&["point", "--of", "2", "--p-comb", "1e6", "--p-exp", "1e3"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("CHAMBER") && out.contains("ISP, s") && out.contains("MgO"),
        "{out}"
    );
    assert!(
        out.contains("PHASE PLATEAU"),
        "OF 2 sits on the MgO melting plateau: {out}"
    );
    for extra in [
        &["--oxidizer", "mars"][..],
        &["--model", "cv"],
        &["--frozen"],
        &["--fuel-phase", "gas", "--t-fuel", "1400"],
    ] {
        let mut a = vec![
            "point", "--of", "4", "--p-comb", "2e5", "--p-exp", "2e3", "--json",
        ];
        a.extend_from_slice(extra);
        let (code, out, err) = run(&a);
        assert_eq!(code, 0, "{extra:?}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert!(field(&v, "isp_s") > 50.0, "{extra:?}");
    }
}

/// The exit given by its area ratio (CEA's `supar`) is the exit given by the pressure the
/// pressure solve reports for that ratio.
#[test]
fn point_by_area_ratio_matches_point_by_pressure() {
    let json = |a: &[&str]| -> serde_json::Value {
        let (code, out, err) = run(a);
        assert_eq!(code, 0, "{a:?}: {err}");
        serde_json::from_str(&out).unwrap()
    };
    let by_eps = json(&[
        "point",
        "--of",
        "4",
        "--p-comb",
        "1e6",
        "--area-ratio",
        "25",
        "--json",
    ]);
    let pe = by_eps["exit"]["p_pa"].as_f64().unwrap();
    assert!((by_eps["exit"]["area_ratio"].as_f64().unwrap() - 25.0).abs() < 1e-12);
    assert_eq!(by_eps["inputs"]["area_ratio"].as_f64(), Some(25.0));
    assert!(by_eps["inputs"].get("p_exp_pa").is_none());
    let pe_arg = format!("{pe:e}");
    let by_p = json(&[
        "point", "--of", "4", "--p-comb", "1e6", "--p-exp", &pe_arg, "--json",
    ]);
    let eps = by_p["exit"]["area_ratio"].as_f64().unwrap();
    assert!((eps - 25.0).abs() < 1e-7 * 25.0, "{eps}");
    let (a, b) = (field(&by_eps, "isp_s"), field(&by_p, "isp_s"));
    assert!((a - b).abs() < 1e-9 * b, "{a} vs {b}");
    // the table shows the area ratio asked for
    let (code, out, _) = run(&[
        "point",
        "--of",
        "4",
        "--p-comb",
        "1e6",
        "--area-ratio",
        "25",
    ]);
    assert_eq!(code, 0);
    assert!(
        out.lines()
            .any(|l| l.contains("AE/AT") && l.contains("25.0000")),
        "{out}"
    );
}

/// Bad input: one line on stderr naming the field, exit code 2, nothing on stdout.
#[test]
fn point_bad_input() {
    for (args, needle) in [
        (
            &["point", "--of", "0", "--p-comb", "1e6", "--p-exp", "1e3"][..],
            "--of",
        ),
        (
            &["point", "--of", "-3", "--p-comb", "1e6", "--p-exp", "1e3"],
            "--of",
        ),
        (
            &["point", "--of", "4", "--p-comb", "1e6", "--p-exp", "2e6"],
            "--p-exp",
        ),
        (
            &["point", "--of", "4", "--p-comb", "1e6", "--p-exp", "1e6"],
            "--p-exp",
        ),
        (
            &["point", "--of", "four", "--p-comb", "1e6", "--p-exp", "1e3"],
            "--of",
        ),
        (
            &[
                "point",
                "--of",
                "4",
                "--p-comb",
                "1e6",
                "--area-ratio",
                "0.5",
            ],
            "--area-ratio",
        ),
        (
            &[
                "point",
                "--of",
                "4",
                "--p-comb",
                "1e6",
                "--area-ratio",
                "1e6",
            ],
            "--area-ratio",
        ),
        (
            &[
                "point",
                "--of",
                "4",
                "--p-comb",
                "1e6",
                "--p-exp",
                "1e3",
                "--area-ratio",
                "10",
            ],
            "--area-ratio",
        ),
        (&["point", "--of", "4", "--p-comb", "1e6"], "--p-exp"),
        (
            &["point", "--of", "4", "--p-comb", "-1", "--p-exp", "1e3"],
            "--p-comb",
        ),
        (
            &[
                "point",
                "--of",
                "4",
                "--p-comb",
                "1e6",
                "--p-exp",
                "1e3",
                "--oxidizer",
                "air",
            ],
            "--oxidizer",
        ),
        (
            &[
                "point",
                "--of",
                "4",
                "--p-comb",
                "1e6",
                "--p-exp",
                "1e3",
                "--thermo",
                "/no/such/file",
            ],
            "/no/such/file",
        ),
    ] {
        let (code, out, err) = run(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?} printed {out}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// Standard output full or closed: a one-line error (exit 1) or a quiet end, never a panic.
#[test]
fn full_or_closed_stdout_does_not_panic() {
    let args = [
        "point", "--of", "4", "--p-comb", "1e6", "--p-exp", "1e3", "--json",
    ];
    if let Ok(full) = std::fs::File::create("/dev/full") {
        let out = Command::new(env!("CARGO_BIN_EXE_absrp-map"))
            .args(args)
            .stdout(full)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains("standard output"), "{err}");
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_absrp-map"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before the result is written
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert!(out.status.success(), "{:?}: {err}", out.status);
}
