//! End-to-end: `absrp-sweep fly` on the bundled configs, and bad input.

mod common;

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
        ("fly_absrp_only.toml", "absrp_only_slender_table10"),
        ("fly_rocket_only.toml", "rocket_only_blunt_table10"),
        ("fly_first_order.toml", "first_order_study"),
    ] {
        // one run asks for SVG twins of its plots
        let svg = stem == "first_order_study";
        let out = bin()
            .args(["fly", "--config", &data(cfg), "--out"])
            .arg(d.join(stem))
            .args(svg.then_some("--svg"))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{cfg}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("peak heating"), "{text}");
        let csv = std::fs::read_to_string(d.join(stem).join(format!("{stem}.csv"))).unwrap();
        let mut lines = csv.lines();
        let header = lines.next().unwrap();
        assert!(
            header.contains("altitude_m") && header.contains("thrust_n") && header.contains("mach")
        );
        assert!(lines.count() > 5);
        let mcap = std::fs::read(d.join(stem).join(format!("{stem}.mcap"))).unwrap();
        assert_eq!(&mcap[..8], b"\x89MCAP0\r\n", "MCAP magic");
        assert_eq!(
            &mcap[mcap.len() - 8..],
            b"\x89MCAP0\r\n",
            "MCAP footer magic (finished file)"
        );
        assert!(
            common::assert_mcap_schemas_hold(&mcap) > 10,
            "{cfg}: MCAP messages"
        );
        for png in ["altitude_mach", "forces_mach"] {
            let b = std::fs::read(d.join(stem).join(format!("{stem}_{png}.png"))).unwrap();
            assert_eq!(&b[..4], b"\x89PNG");
            let twin = d.join(stem).join(format!("{stem}_{png}.svg"));
            assert_eq!(twin.is_file(), svg, "{}", twin.display());
        }
        if svg {
            // the altitude-Mach plot numbers each phase end and lists the events
            let t = std::fs::read_to_string(d.join(stem).join(format!("{stem}_altitude_mach.svg")))
                .unwrap();
            assert!(
                t.contains("<svg") && t.contains("1  "),
                "event list missing"
            );
        }
        let s: serde_json::Value = serde_json::from_slice(
            &std::fs::read(d.join(stem).join(format!("{stem}_summary.json"))).unwrap(),
        )
        .unwrap();
        assert!(s["peak_heat_flux_w_cm2"].as_f64().is_some());
    }
    // both landing configs touch down within the criteria; the ABSRP-Only landing burns its
    // stored oxidizer; the first-order study is a demonstration, not a landing
    let summary = |stem: &str| -> serde_json::Value {
        serde_json::from_slice(
            &std::fs::read(d.join(stem).join(format!("{stem}_summary.json"))).unwrap(),
        )
        .unwrap()
    };
    for stem in ["absrp_only_slender_table10", "rocket_only_blunt_table10"] {
        let s = summary(stem);
        assert_eq!(s["landed"], true, "{stem}: {}", s["landed_reason"]);
        let l = &s["landing"];
        assert!(l["touchdown_vertical_m_s"].as_f64().unwrap().abs() <= 2.0);
        assert!(l["touchdown_horizontal_m_s"].as_f64().unwrap() <= 1.0);
        assert!(s["final_altitude_m"].as_f64().unwrap().abs() < 0.5);
        // the landing drawn at a scale where its last metres show
        let b = std::fs::read(d.join(stem).join(format!("{stem}_landing.png"))).unwrap();
        assert_eq!(&b[..4], b"\x89PNG", "{stem}: landing plot");
    }
    let a = summary("absrp_only_slender_table10");
    let stored = a["landing"]["stored_oxidizer_kg"].as_f64().unwrap();
    // the landing burns at most what the ingestion phase stored (its target)
    let cfg = absrp_traj::mission::MissionConfig::from_toml(
        &std::fs::read_to_string(data("fly_absrp_only.toml")).unwrap(),
    )
    .unwrap();
    let target = cfg.phases[1]
        .stop
        .iter()
        .find_map(|s| match s {
            absrp_traj::Stop::OxidizerStoredAbove(x) => Some(*x),
            _ => None,
        })
        .unwrap();
    assert!(
        stored > 0.0 && stored <= target + 1e-6,
        "stored oxidizer burned {stored} of {target}"
    );
    let f = summary("first_order_study");
    assert_eq!(f["landed"], false);
    assert!(f["landed_reason"]
        .as_str()
        .unwrap()
        .contains("no [landing]"));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn fly_that_does_not_land_exits_1_with_the_reason() {
    let d = std::env::temp_dir().join(format!("absrp-fly-noland-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    // a landing rocket too weak to stop the vehicle from anywhere on the coast
    let good = std::fs::read_to_string(data("fly_rocket_only.toml")).unwrap();
    let text = set_line(&good, "thrust_n = 1656000.0", "thrust_n = 1.0e5");
    assert_ne!(text, good);
    let p = d.join("noland.toml");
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
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("DID NOT LAND"), "{text}");
    let s: serde_json::Value = serde_json::from_slice(
        &std::fs::read(d.join("o").join("rocket_only_blunt_table10_summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(s["landed"], false);
    assert!(!s["landed_reason"].as_str().unwrap().is_empty());
    std::fs::remove_dir_all(&d).unwrap();
}

/// `text` with its (only) line starting with `prefix` replaced by `line`.
fn set_line(text: &str, prefix: &str, line: &str) -> String {
    let n = text.lines().filter(|l| l.starts_with(prefix)).count();
    assert_eq!(n, 1, "one line starting with {prefix}");
    text.lines()
        .map(|l| if l.starts_with(prefix) { line } else { l })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn fly_bad_input() {
    let d = std::env::temp_dir().join(format!("absrp-fly-bad-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let good = std::fs::read_to_string(data("fly_rocket_only.toml")).unwrap();
    for (text, needle) in [
        (
            set_line(&good, "mass_kg = ", "mass_kg = -5.0"),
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
            good.replace("propulsion = \"none\"", "propulsion = \"warp\""),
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

/// O/F and combustion model are stated twice, by the engine config and by the map it flies;
/// a mismatch is refused (naming the field), not flown on the map's numbers.
#[test]
fn fly_refuses_a_map_made_for_another_engine() {
    let dir = std::env::temp_dir().join(format!("absrp-hostile-mismatch-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // a small real map: O/F 4, mean model
    let cfg = dir.join("maps.toml");
    std::fs::write(
        &cfg,
        "[grid]\nn_p_comb = 8\nn_p_exp = 8\nn_mdot = 8\n[propellant]\nof = [4.0]\n\
         models = [\"mean\"]\n[output]\ndir = \"x\"\nplots = false\n",
    )
    .unwrap();
    let st = Command::new(env!("CARGO_BIN_EXE_absrp-map"))
        .args(["generate", "--quiet", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(dir.join("maps"))
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let map = dir.join("maps").join("mg_co2_of4_mean.map");
    let good = std::fs::read_to_string(data("fly_absrp_only.toml")).unwrap();
    assert!(good.contains("of = 12.0") && good.contains("model = \"mean\""));
    // the engine's own map, but made with other thermo data
    let foreign = dir.join("foreign.map");
    let mut m = absrp_propmap::map::PropMap::open(&map).unwrap();
    m.header.thermo_hash = "0123456789abcdef".into();
    m.save_as(&foreign, true).unwrap();
    let of4 = good.replace("of = 12.0", "of = 4.0");
    for (text, map, needle) in [
        // the bundled engine is O/F 12; the map is for O/F 4
        (good.clone(), &map, "engine.of"),
        (of4.clone(), &foreign, "thermo_hash"),
        (
            of4.replace("model = \"mean\"", "model = \"cp\""),
            &map,
            "engine.model",
        ),
    ] {
        let cfg = dir.join("fly.toml");
        std::fs::write(&cfg, text).unwrap();
        let out = bin()
            .args(["fly", "--config"])
            .arg(&cfg)
            .arg("--map")
            .arg(map)
            .arg("--out")
            .arg(dir.join("out"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{needle}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{needle}: {err}");
        assert!(!dir.join("out").exists(), "nothing written");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
