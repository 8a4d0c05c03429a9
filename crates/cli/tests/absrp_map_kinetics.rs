//! End-to-end: `absrp-map kinetics ignition|burn` on the bundled thesis configs (Figs 22–23;
//! the full studies take about a second), outputs checked, and bad input.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_absrp-map"))
}

fn data(name: &str) -> String {
    format!("{}/../../data/config/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn records(path: &std::path::Path) -> (csv::StringRecord, Vec<csv::StringRecord>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let h = r.headers().unwrap().clone();
    (h, r.records().map(|x| x.unwrap()).collect())
}

#[test]
fn kinetics_bundled_configs_write_csv_png() {
    let d = std::env::temp_dir().join(format!("absrp-kinetics-e2e-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    // ignition (Fig 22)
    let out = bin()
        .args([
            "kinetics",
            "ignition",
            "--quiet",
            "--config",
            &data("kinetics_fig22.toml"),
            "--out",
        ])
        .arg(&d)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("4200 runs"), "{text}");
    let (h, recs) = records(&d.join("kinetics_fig22.csv"));
    assert_eq!(recs.len(), 4200);
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    for r in &recs {
        let outcome = &r[col("outcome")];
        let delay = &r[col("delay_s")];
        let clipped: f64 = r[col("delay_clipped_s")].parse().unwrap();
        // "did not ignite" is an outcome, never a 0.1 s delay
        if outcome == "ignited" {
            let d: f64 = delay.parse().unwrap();
            assert!(d > 0.0 && d <= 0.1 && clipped == d);
        } else {
            assert!(delay.is_empty(), "{outcome} with a delay {delay}");
            assert_eq!(clipped, 0.1);
        }
    }
    for pt in ["M1", "M2", "M3", "M4"] {
        for mg in ["gas", "solid"] {
            let png = std::fs::read(d.join(format!("kinetics_fig22_{pt}_mg_{mg}.png"))).unwrap();
            assert_eq!(&png[1..4], b"PNG");
        }
    }
    // burn (Fig 23)
    let out = bin()
        .args([
            "kinetics",
            "burn",
            "--quiet",
            "--config",
            &data("kinetics_fig23.toml"),
            "--out",
        ])
        .arg(&d)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (h, recs) = records(&d.join("kinetics_fig23.csv"));
    assert_eq!(recs.len(), 5 * 31);
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    for r in &recs {
        let rule = &r[col("rule")];
        assert!(rule == "asymptotic" || rule == "overshoot", "{rule}");
        let t_eq: f64 = r[col("t_equilibrium_k")].parse().unwrap();
        let t_end: f64 = r[col("t_end_k")].parse().unwrap();
        assert!(t_eq > 2000.0 && t_end > 2000.0);
    }
    let png = std::fs::read(d.join("kinetics_fig23.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn kinetics_bad_input_is_one_line() {
    let d = std::env::temp_dir().join(format!("absrp-kinetics-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let ign = std::fs::read_to_string(data("kinetics_fig22.toml")).unwrap();
    let burn = std::fs::read_to_string(data("kinetics_fig23.toml")).unwrap();
    let bad_mech = d.join("bad_mech.toml");
    std::fs::write(
        &bad_mech,
        absrp_kinetics_mech().replace("\"MgO(L)\"]", "\"MgO(L)\", \"Unobtainium\"]"),
    )
    .unwrap();
    for (k, (study, bad, needle)) in [
        (
            "ignition",
            ign.replace("of_ratio = 4.0", "of_ratio = 80.0"),
            "of_ratio",
        ),
        (
            "ignition",
            ign.replace("min = 1.0, max = 100.0", "min = 0.5, max = 100.0"),
            "pressure_ratio",
        ),
        (
            "ignition",
            ign.replace("max = 1.0, n = 21", "max = 1.5, n = 21"),
            "preheat",
        ),
        (
            "ignition",
            ign.replace("p_pa = 430.0", "p_pa = -430.0"),
            "points",
        ),
        (
            "ignition",
            ign.replace(
                "magnesium = [\"gas\", \"solid\"]",
                "magnesium = [\"plasma\"]",
            ),
            "plasma",
        ),
        (
            "ignition",
            ign.replace("t_cap_s = 0.1", "t_cap_s = -1.0"),
            "t_cap_s",
        ),
        (
            "ignition",
            format!("mechanism = \"{}\"\n{ign}", bad_mech.display()),
            "Unobtainium",
        ),
        (
            "burn",
            burn.replace("min = 405.3", "min = -405.3"),
            "pressure_pa",
        ),
        ("burn", burn.replace("2029.0, ", "-5.0, "), "temperatures_k"),
        ("burn", "name = [".to_string(), "kinetics_bad"),
    ]
    .into_iter()
    .enumerate()
    {
        let p = d.join(format!("kinetics_bad{k}.toml"));
        std::fs::write(&p, bad).unwrap();
        let out_dir = d.join(format!("out{k}"));
        let o = bin()
            .args(["kinetics", study, "--quiet", "--config"])
            .arg(&p)
            .arg("--out")
            .arg(&out_dir)
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(2),
            "{needle}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{needle} in {err}");
        assert!(!out_dir.exists(), "no output on bad input");
    }
    let _ = std::fs::remove_dir_all(&d);
}

fn absrp_kinetics_mech() -> String {
    std::fs::read_to_string(format!(
        "{}/../../data/mechanisms/mg_co2.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

#[test]
fn kinetics_profile_writes_history() {
    let d = std::env::temp_dir().join(format!("absrp-kinetics-profile-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    let out = bin()
        .args([
            "kinetics", "profile", "--p", "101325", "--t-ox", "2500", "--name", "p2500", "--out",
        ])
        .arg(&d)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("delay"), "{text}");
    let (h, recs) = records(&d.join("p2500.csv"));
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    assert!(recs.len() > 50);
    // time increases; gas mole fractions sum to one; pressure constant
    let mut t_prev = -1.0;
    for r in &recs {
        let t: f64 = r[col("t_s")].parse().unwrap();
        assert!(t > t_prev);
        t_prev = t;
        let xs: f64 = h
            .iter()
            .enumerate()
            .filter(|(_, n)| n.starts_with("x_"))
            .map(|(i, _)| r[i].parse::<f64>().unwrap())
            .sum();
        assert!((xs - 1.0).abs() < 1e-12);
        let p: f64 = r[col("p_Pa")].parse().unwrap();
        assert!((p / 101_325.0 - 1.0).abs() < 1e-12);
    }
    assert_eq!(&std::fs::read(d.join("p2500.png")).unwrap()[1..4], b"PNG");
    // bad input: one line, exit 2, nothing written
    let bad = d.join("bad");
    let o = bin()
        .args([
            "kinetics", "profile", "--p", "-5", "--t-ox", "2500", "--out",
        ])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim().lines().count(), 1);
    assert!(err.contains("pressure"), "{err}");
    assert!(!bad.exists());
    let _ = std::fs::remove_dir_all(&d);
}
