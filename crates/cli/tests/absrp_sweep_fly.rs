//! End-to-end: `absrp-sweep fly` on the bundled configs, and bad input.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_absrp-sweep"))
}

fn data(name: &str) -> String {
    format!("{}/../../data/config/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn fly_bundled_configs_write_csv_mcap_png() {
    let d = std::env::temp_dir().join(format!("absrp-fly-e2e-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    for (cfg, stem) in [
        ("fly_absrp_only.toml", "absrp_only_blunt"),
        ("fly_rocket_only.toml", "rocket_only_blunt"),
        ("fly_first_order.toml", "first_order_study"),
    ] {
        let out = bin()
            .args(["fly", "--config", &data(cfg), "--out"])
            .arg(&d)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{cfg}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("peak heating"), "{text}");
        let csv = std::fs::read_to_string(d.join(format!("{stem}.csv"))).unwrap();
        let mut lines = csv.lines();
        let header = lines.next().unwrap();
        assert!(
            header.contains("altitude_m") && header.contains("thrust_n") && header.contains("mach")
        );
        assert!(lines.count() > 5);
        let mcap = std::fs::read(d.join(format!("{stem}.mcap"))).unwrap();
        assert_eq!(&mcap[..8], b"\x89MCAP0\r\n", "MCAP magic");
        assert_eq!(
            &mcap[mcap.len() - 8..],
            b"\x89MCAP0\r\n",
            "MCAP footer magic (finished file)"
        );
        for png in ["altitude_mach", "forces_mach"] {
            let b = std::fs::read(d.join(format!("{stem}_{png}.png"))).unwrap();
            assert_eq!(&b[..4], b"\x89PNG");
        }
        let s: serde_json::Value =
            serde_json::from_slice(&std::fs::read(d.join(format!("{stem}_summary.json"))).unwrap())
                .unwrap();
        assert!(s["peak_heat_flux_w_cm2"].as_f64().is_some());
    }
    // the ABSRP-Only flight stores its oxidizer, then burns fuel in the descent
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("absrp_only_blunt_summary.json")).unwrap())
            .unwrap();
    assert!((s["oxidizer_stored_kg"].as_f64().unwrap() - 3000.0).abs() < 1e-3);
    assert!(s["fuel_used_kg"].as_f64().unwrap() > 0.0);
    assert!(s["impulsive"]["tank_pressure_pa"].as_f64().unwrap() > 0.0);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn fly_bad_input() {
    let d = std::env::temp_dir().join(format!("absrp-fly-bad-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let good = std::fs::read_to_string(data("fly_rocket_only.toml")).unwrap();
    for (text, needle) in [
        (
            good.replace("mass_kg = 70000.0", "mass_kg = -5.0"),
            "vehicle.mass_kg",
        ),
        (
            good.replace("aeroshell = \"blunt\"", "aeroshell = \"cube\""),
            "vehicle.aeroshell",
        ),
        (
            good.replace("gamma_deg = -14.5", "gamma_deg = -140.0"),
            "entry.gamma_deg",
        ),
        (good.replace("[vehicle]", "[vehicle\n"), "malformed TOML"),
        (
            good.replace("propulsion = \"rocket\"", "propulsion = \"warp\""),
            "warp",
        ),
    ] {
        let p = d.join("bad.toml");
        std::fs::write(&p, text).unwrap();
        let out = bin()
            .args(["fly", "--config"])
            .arg(&p)
            .arg("--out")
            .arg(d.join("o"))
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(2),
            "{needle}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{needle}: {err}");
        assert!(!d.join("o").exists(), "nothing written on bad input");
    }
    std::fs::remove_dir_all(&d).unwrap();
}
